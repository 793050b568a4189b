# A random start and an ordered goal (rows and columns, paper Fig. 6).
# r follows from the density D = n pi r^2 / (W H); the default table is
# 0.9 x 0.6 m for rho < 1 and the paper's 0.6 x 0.6 m square for rho = 1.
# Keys and defaults: the parameters of cdar.generators.random_instance (overlap, seed,
# goal: ordered or random, width, height, min_gap); n and density have none there.
defaults:
  - base_generated

n: 10
density: 0.3
