# Base scenario of the Table 2 campaign: Table 1 condition, bow wave and wake on, the
# reduced receiver. The campaign sets strategy, turbulence level, seed and (with its
# `attempts` key) the number of attempts and run.duration_s; alone it flies 10 attempts.
name: table2-base
description: "base of the Table 2 campaign"
seed: 1
run: {dt_s: 0.01, duration_s: 530}
atmosphere:
  turbulence: {level: light}
  wake: {enabled: true}
tanker: {speed_mps: 120, altitude_m: 3000, bow_wave: true, drogues: [{id: 1}]}
receivers:
  - id: 1
    drogue: 1
    model: reduced
    maneuverability: high
    # Learning gain K_p 0.3 (within Eqs. 9 and 15): in light turbulence the terminal
    # error is mostly the drogue's random motion, and the learned term's noise-driven
    # wander grows with the gain (services/guidance/README.md, "Learning gains": F-16,
    # light, 100 counted attempts per cell: S1/S2/S3 14/24/52 % at 0.3 against 6/13/36 %
    # at 0.8).
    guidance: {strategy: 2, attempts: 10, initial_value: false, store_save: false, kp: [0.3, 0.3, 0.3]}
