# Still air (wake and bow wave only), Strategy 2: the repeatable disturbances alone
name: no-turbulence
description: "Still air (wake and bow wave only), Strategy 2: the repeatable disturbances alone"
seed: 1
run: {window_steps: 8, dt_s: 0.01, duration_s: 260}
atmosphere:
  turbulence: {level: none}
  wake: {enabled: true}
tanker: {speed_mps: 120, altitude_m: 3000, bow_wave: true, drogues: [{id: 1}]}
receivers:
  - id: 1
    drogue: 1
    model: f16
    maneuverability: high
    guidance: {strategy: 2, attempts: 5, initial_value: false}
