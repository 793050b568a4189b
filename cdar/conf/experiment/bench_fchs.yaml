defaults:
  - base_experiment

name: bench_fchs
description: FCHS exact / weighted / anytime vs MCHS, rho = 0.5, D = 0.3
overrides: [executor=none, planner.time_limit=60]
grid:
  planner: [fchs, mchs]
  planner.weight: [1.0, 1.1]
  planner.anytime: [false, true]
  instance:
    overlap: [0.5]
    density: [0.3]
    n: [10, 15, 20, 30, 40]
    seed: range(0, 20)
