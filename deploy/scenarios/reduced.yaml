# Reduced receiver (paper Eq. 4: closed-loop probe response, offset d, bounded random w), Strategy 2, light turbulence
name: reduced
description: "Reduced receiver (paper Eq. 4: closed-loop probe response, offset d, bounded random w), Strategy 2, light turbulence"
seed: 1
run: {window_steps: 8, dt_s: 0.01, duration_s: 260}
atmosphere:
  turbulence: {level: light}
  wake: {enabled: true}
tanker: {speed_mps: 120, altitude_m: 3000, bow_wave: true, drogues: [{id: 1}]}
receivers:
  - id: 1
    drogue: 1
    model: reduced
    maneuverability: high
    guidance: {strategy: 2, attempts: 5, initial_value: false}
