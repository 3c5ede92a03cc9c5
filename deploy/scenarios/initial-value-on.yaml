# Strategy 1 with the pendulum initial value estimator (Eqs. 17-21), small turbulence: docks sooner
name: initial-value-on
description: "Strategy 1 with the pendulum initial value estimator (Eqs. 17-21), small turbulence: docks sooner"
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
    guidance: {strategy: 1, attempts: 5, initial_value: true}
