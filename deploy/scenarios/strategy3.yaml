# ILC Strategy 3 (Eq. 16, fixed aim then tracking within x_a = 1 m), F-16 medium maneuverability, small turbulence
name: strategy3
description: "ILC Strategy 3 (Eq. 16, fixed aim then tracking within x_a = 1 m), F-16 medium maneuverability, small turbulence"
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
    maneuverability: medium
    guidance: {strategy: 3, attempts: 5, initial_value: true}
