# The single-arm optimum (Fig. 11's baseline): arm 0 alone, fewest actions. Needs rho = 1.
# Keys and defaults: the constructor of cdar.planners.single.SinglePlanner.
defaults:
  - base_single
