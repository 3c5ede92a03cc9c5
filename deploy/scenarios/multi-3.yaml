# Three receivers on one tanker: a centreline hose (drogue 1) and two wing pods
# (drogues 2 left, 3 right), each with its own mount point and hose, one receiver per
# drogue with its own receiver, sensor and guidance processes, strategy and seeds. Each
# receiver's bow wave acts on its own drogue; the tanker wake and the (frozen-field)
# turbulence act on all. Reduced receiver model (paper Eq. 4) and a short docking cycle
# (2 attempts, ~30 s) so it runs in well under a minute: the multi-receiver tests
# (tests/multi) and `deploy/aar bench scale` use it. Place it on hosts with a deployment
# file: deploy/aar run deploy/scenarios/multi-3.yaml --deployment deploy/deployments/three-hosts.yaml
name: multi-3
description: one tanker, centreline hose and two wing pods, three reduced receivers, 2 attempts each
seed: 7
run: {window_steps: 8, dt_s: 0.02, duration_s: 30}
atmosphere:
  turbulence: {level: light}
  wake: {enabled: true}
tanker:
  speed_mps: 120
  altitude_m: 3000
  bow_wave: true
  drogues:
    - {id: 1, mount_m: [-10, 0, 1]}      # centreline hose (fuselage tail)
    - {id: 2, mount_m: [-2, -12, 0.5]}   # left wing pod (about 0.6 semi-span)
    - {id: 3, mount_m: [-2, 12, 0.5]}    # right wing pod
receivers:
  - id: 1
    drogue: 1
    model: reduced
    maneuverability: high
    start_d_m: [-6, 0, 0]
    guidance: {strategy: 2, attempts: 2, standby_m: 4, observe_s: 2, closing_speed_mps: 1.0, start_s: 2, cycle_s: 13,
               abort_error_m: 2}
  - id: 2
    drogue: 2
    model: reduced
    maneuverability: high
    start_d_m: [-6, 0, 0]
    guidance: {strategy: 1, attempts: 2, standby_m: 4, observe_s: 2, closing_speed_mps: 1.0, start_s: 2, cycle_s: 13,
               abort_error_m: 2, initial_value: true}
  - id: 3
    drogue: 3
    model: reduced
    maneuverability: medium
    start_d_m: [-6, 0, 0]
    guidance: {strategy: 3, attempts: 2, standby_m: 4, observe_s: 2, closing_speed_mps: 1.0, start_s: 2, cycle_s: 13,
               abort_error_m: 2}
