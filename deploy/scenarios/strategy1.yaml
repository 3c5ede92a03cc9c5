# ILC Strategy 1 (Eqs. 7-8, pure feed-forward aim), F-16 low maneuverability, small turbulence
name: strategy1
description: "ILC Strategy 1 (Eqs. 7-8, pure feed-forward aim), F-16 low maneuverability, small turbulence"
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
    guidance: {strategy: 1, attempts: 5, initial_value: true}
