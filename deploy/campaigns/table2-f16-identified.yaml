# table2-f16 with the drogue wind law of the paper's group's simulation (tanker.drogues[].drogue_wind_force:
# identified; services/tanker/README.md, "Wind on the drogue"); otherwise exactly table2-f16.yaml.
# The paper's Table 2 with the paper's receiver: the nonlinear F-16 (Stevens & Lewis data,
# PI-LQR probe autopilot, high maneuverability, with the guidance's drogue tracker on, as in
# the default scenario) instead of the reduced model; otherwise the
# design of table2.yaml: Strategies 1, 2, 3 under small, light and moderate turbulence,
# 2 seeds x 53 attempts per cell, attempts 4..53 counted = 100 counted attempts per cell.
# A receiver that departs from its envelope (summary.json "departed") flies no further
# attempt; those it did not reach count as failures, so every cell keeps its 100 counted
# attempts, and the departures are listed per cell (campaign.json cells[].departures).
name: table2-f16-identified
description: "paper Table 2 with the F-16 receiver: success rate per strategy and turbulence level, drogue wind law identified"
base: campaign-base.yaml
strategies: [1, 2, 3]
turbulence: [small, light, moderate]
seeds: 2
attempts: 53                # run.duration_s = start_s + 52 cycle_s + tail_s = 2700 s
tail_s: 80
count_from_attempt: 4
min_counted_attempts: 100
mode: in-process
set: {"tanker.drogues[0].drogue_wind_force": identified, "receivers[0].model": f16, "receivers[0].guidance.drogue_tracker": true}
