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
    guidance: {strategy: 2, attempts: 10, initial_value: false, store_save: false}
