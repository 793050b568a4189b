# The single-arm planner on TRLB's own instances (start = arrangement k, goal = arrangement
# k + 1 of cdar/datasets/trlb, rho = 1): 75 instances, one configuration, 30 s each. The report
# (analysis/bench.py) compares actions with TRLB's own runs (benchmarks/trlb_reference.json).
defaults:
  - base_experiment

name: bench_mchs_trlb
description: single planner.anytime=true on the TRLB cells, rho = 1, D 0.3-0.5, n 10-50, k 0-8, 30 s
overrides: [instance=trlb, planner=single, planner.anytime=true, executor=none, planner.time_limit=30]
grid:
  instance:
    overlap: [1.0]
    density: [0.3, 0.4, 0.5]
    n: [10, 20, 30, 40, 50]
    k: [0, 2, 4, 6, 8]
