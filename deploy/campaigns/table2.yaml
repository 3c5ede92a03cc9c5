# The design of the paper's Table 2: Strategies 1, 2, 3 under small, light and moderate
# turbulence (MIL-F-8785C probability of exceedance 1e-1, 1e-2, 1e-3).
name: table2
description: "paper Table 2: success rate per strategy and turbulence level"
base: campaign-base.yaml
strategies: [1, 2, 3]
turbulence: [small, light, moderate]
seeds: 3
count_from_attempt: 4
