# Exact MCHS with buffer room on ordered goals: success, fall-backs, makespan against the root
# bound, the room model's bound and mc_lower_bound; the generator, seeds and 60 s budget of the
# planner benchmark (bench_planners). Report: analysis/bench.py.
defaults:
  - base_experiment

name: bench_mchs_ordered
description: exact MCHS, ordered goals, rho = 0.5, D in {0.3, 0.4}, n 10-40, 20 seeds, 60 s
overrides: [planner=mchs, executor=none, planner.time_limit=60]
grid:
  instance:
    goal: [ordered]
    overlap: [0.5]
    density: [0.3, 0.4]
    n: [10, 20, 30, 40]
    seed: range(0, 20)
