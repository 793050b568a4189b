# Paper Fig. 7 (Sec. VI): FCHS (FC-optimal) vs MCHS (MC-optimal) plans at rho = 0.5, D = 0.3.
# 20 instances per point as in the paper. The paper's budget is 300 s per instance;
# 60 s here (the planner benchmark's budget): planner.time_limit=300 restores it.
defaults:
  - base_experiment

name: fig7
description: FCHS vs MCHS, rho = 0.5, D = 0.3 (paper Fig. 7)
overrides: [executor=kinematic, planner.time_limit=60]
grid:
  planner: [fchs, mchs]
  instance:
    overlap: [0.5]
    density: [0.3]
    n: [10, 15, 20, 25, 30]
    seed: range(0, 20)
