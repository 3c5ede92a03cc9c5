# F-16 with the low-bandwidth probe autopilot, Strategy 1, small turbulence
name: maneuverability-low
description: "F-16 with the low-bandwidth probe autopilot, Strategy 1, small turbulence"
seed: 1
run: {window_steps: 8, dt_s: 0.01, duration_s: 260}
atmosphere:
  turbulence: {level: small}
  wake: {enabled: true}
tanker: {speed_mps: 120, altitude_m: 3000, bow_wave: true, drogues: [{id: 1}]}
receivers:
  - id: 1
    drogue: 1
    model: f16
    maneuverability: low
    guidance: {strategy: 1, attempts: 5, initial_value: false}
