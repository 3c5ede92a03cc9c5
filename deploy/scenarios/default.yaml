# The default run: the paper's Table 1 condition (3000 m, 120 m/s, KC-135-like tanker,
# 20-link hose), the nonlinear F-16 receiver, ILC Strategy 2, small turbulence
# (MIL-F-8785C 1e-1), bow wave and tanker wake on, five docking attempts.
# Small, not light, turbulence: the F-16 holds station in light turbulence, but its
# approaches there still end in a departure (README, "Known limitations");
# deploy/scenarios/reduced.yaml flies light.
name: default
description: Table 1 condition, F-16, Strategy 2, small turbulence, bow wave and wake, 5 attempts
seed: 1
run: {window_steps: 16, dt_s: 0.01, duration_s: 260}
atmosphere:
  turbulence: {level: small}
  wake: {enabled: true}
tanker:
  speed_mps: 120
  altitude_m: 3000
  bow_wave: true
  drogues: [{id: 1}]
receivers:
  - id: 1
    drogue: 1
    model: f16
    maneuverability: high
    guidance: {strategy: 2, attempts: 5, initial_value: false, kp: [0.5, 0.5, 0.5], drogue_tracker: true}
