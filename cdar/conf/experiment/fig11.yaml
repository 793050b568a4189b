# Paper Fig. 11 (Sec. VI): full overlap (rho = 1, the 0.6 m square of Fig. 10): dual-arm MCHS
# vs the single-arm optimum. D = 0.3 (the paper's text does not name the density of Fig. 11).
defaults:
  - base_experiment

name: fig11
description: rho = 1, dual-arm MCHS vs single-arm (paper Fig. 11)
overrides: [executor=kinematic, planner.time_limit=60]
grid:
  planner: [mchs, single]
  instance:
    overlap: [1.0]
    density: [0.3]
    n: [10, 15, 20, 25, 30]
    seed: range(0, 20)
