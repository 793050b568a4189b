# The Greedy baseline of the paper (Sec. VI); rules in cdar/planners/greedy.py.
# Keys and defaults: the constructor of cdar.planners.greedy.GreedyPlanner.
defaults:
  - base_greedy
