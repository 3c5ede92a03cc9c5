# Generic test federation: three scripted counter participants and the time master,
# each a real process over DDS (no physics). Useful to check the lockstep runtime.
name: counters
description: three scripted test participants in strict lockstep (runtime check)
seed: 3
run: {window_steps: 8, dt_s: 0.01, duration_s: 20}
participants:
  - {name: counter-a, role: test}
  - {name: counter-b, role: test, test: {initial: 5}}
  - {name: counter-c, role: test, test: {mode: sum, initial: 3}}
