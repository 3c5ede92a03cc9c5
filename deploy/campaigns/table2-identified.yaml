# table2 with the drogue wind law of the paper's group's simulation (tanker.drogues[].drogue_wind_force:
# identified; services/tanker/README.md, "Wind on the drogue"); otherwise exactly table2.yaml.
# The design of the paper's Table 2: Strategies 1, 2, 3 under small, light and moderate
# turbulence (MIL-F-8785C probability of exceedance 1e-1, 1e-2, 1e-3).
# Per cell: 2 seeds x 53 attempts, attempts 4..53 counted = 100 counted attempts. Few
# long runs amortise the learning transient (attempts 1-3 of every run); 18 runs keep 2
# cores busy to the end. Runs are in-process compositions (aar-federation) unless
# `deploy/aar campaign --dds`: the same bits, about 1/15 of the CPU.
name: table2-identified
description: "paper Table 2: success rate per strategy and turbulence level, drogue wind law identified"
base: campaign-base.yaml
strategies: [1, 2, 3]
turbulence: [small, light, moderate]
seeds: 2
attempts: 53                # run.duration_s = start_s + 52 cycle_s + tail_s = 2700 s
tail_s: 80                  # room for a few no-go observations before the last attempt
count_from_attempt: 4
min_counted_attempts: 100
mode: in-process
set: {"tanker.drogues[0].drogue_wind_force": identified}
