# The planners on TRLB's instances (start = arrangement k, goal = arrangement k + 1 of
# cdar/datasets/trlb, 10 per cell): the single-arm planner and MCHS at rho = 1, MCHS and
# Greedy at rho = 0.5. Report: analysis/bench.py (actions per object beside TRLB's).
defaults:
  - base_experiment

name: bench_planners_trlb
description: single and MCHS at rho = 1, MCHS and Greedy at rho = 0.5, TRLB cells D 0.3-0.5, n 10-50, k 0-18, 60 s
overrides: [instance=trlb, executor=none, planner.time_limit=60]
grid:
  # (planner, rho) pairs: a points axis, each point one planner at one overlap
  rows:
    - {planner: single, instance.overlap: 1.0}
    - {planner: mchs, instance.overlap: 1.0}
    - {planner: mchs, instance.overlap: 0.5}
    - {planner: greedy, instance.overlap: 0.5}
  instance:
    density: [0.3, 0.4, 0.5]
    n: [10, 20, 30, 40, 50]
    k: range(0, 19, 2)
