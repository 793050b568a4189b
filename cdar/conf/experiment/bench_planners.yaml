# MCHS, Split and Greedy on ordered goals: success, plan time, makespan against the root bound,
# MCHS against the other two instance by instance. Report: analysis/bench.py.
defaults:
  - base_experiment

name: bench_planners
description: MCHS, Split, Greedy, ordered goals, rho = 0.5, D in {0.2, 0.3, 0.4}, n 10-40, 20 seeds, 60 s
overrides: [executor=none, planner.time_limit=60]
grid:
  planner: [mchs, split, greedy]
  instance:
    goal: [ordered]
    overlap: [0.5]
    density: [0.2, 0.3, 0.4]
    n: [10, 20, 30, 40]
    seed: range(0, 20)
