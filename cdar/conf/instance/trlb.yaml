# A TRLB benchmark instance: start = arrangement k, goal = arrangement k + 1 of the
# cell (density, n) of cdar/datasets/trlb, scaled to a square table of side `size`.
# Keys and defaults: the parameters of cdar.generators.trlb_instance (size, overlap);
# density, n and k have none there.
defaults:
  - base_trlb

density: 0.3
n: 10
k: 0
