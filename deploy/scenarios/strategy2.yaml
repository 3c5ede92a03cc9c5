# ILC Strategy 2 (Eqs. 13-14, drogue tracking + learned offset), F-16 high maneuverability, small turbulence
name: strategy2
description: "ILC Strategy 2 (Eqs. 13-14, drogue tracking + learned offset), F-16 high maneuverability, small turbulence"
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
    maneuverability: high
    guidance: {strategy: 2, attempts: 5, initial_value: false}
