# MCHS on large instances in anytime mode (weights 2, 1.5, 1.25, 1.1, then exact, within the
# budget): success and makespan against the root bound. Report: analysis/bench.py.
defaults:
  - base_experiment

name: bench_mchs_large
description: MCHS planner.anytime=true, ordered goals, rho = 0.5, D = 0.4, n in {60, 100}, 10 seeds, 60 s
overrides: [planner=mchs, planner.anytime=true, executor=none, planner.time_limit=60]
grid:
  instance:
    goal: [ordered]
    overlap: [0.5]
    density: [0.4]
    n: [60, 100]
    seed: range(0, 10)
