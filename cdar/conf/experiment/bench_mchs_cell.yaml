# MCHS's plan time on one cell, measured one run at a time: run it with n_jobs=1 on an otherwise
# quiet machine (the report gives median CPU time, plan_cpu, beside the wall clock, plan_time).
defaults:
  - base_experiment

name: bench_mchs_cell
description: exact MCHS plan time, ordered goals, rho = 0.5, D = 0.4, n = 20, 20 seeds, 60 s (run with n_jobs=1)
overrides: [planner=mchs, executor=none, planner.time_limit=60]
grid:
  instance:
    goal: [ordered]
    overlap: [0.5]
    density: [0.4]
    n: [20]
    seed: range(0, 20)
