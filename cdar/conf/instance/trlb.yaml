# A TRLB benchmark instance: start = arrangement k, goal = arrangement k + 1 of the
# cell (density, n) of cdar/datasets/trlb, scaled to a square table of side `size`.
defaults:
  - base_trlb

density: 0.3
n: 10
k: 0
size: 0.6
overlap: 1.0
