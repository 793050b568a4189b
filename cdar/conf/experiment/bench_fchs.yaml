# FCHS's modes at the paper's Fig. 7 setting: rho = 0.5, D = 0.3, ordered goals, 20 instances per
# point, 60 s per run (planner.time_limit=300 gives the paper's budget). Exact FCHS
# (planner.weight=1, planner.anytime=false), the bounded-suboptimal search (planner.weight=1.1),
# the anytime search seeded with the MCHS plan (planner.anytime=true), and MCHS, whose plans timed
# by the FC model are the reference. The whole grid (every mode at every n, 800 jobs) is more than a
# shared machine runs in an afternoon: it is run in parts, a mode at the sizes it is meant for, by
# replacing axes of the grid, e.g.
#   python -m cdar.sweep experiment=bench_fchs n_jobs=1 out=runs/sweeps/bench_fchs \
#     'experiment.grid={planner:[fchs],planner.weight:[1.1],planner.anytime:[false],instance:{n:[20]}}'
# benchmarks/bench_fchs_parts.sh lists the parts run for benchmarks/README.md (which says which ran);
# analysis/bench_fchs.py prints the figures and draws them.
defaults:
  - base_experiment

name: bench_fchs
description: FCHS exact / weighted / anytime vs MCHS, rho = 0.5, D = 0.3 (Fig. 7 setting)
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
