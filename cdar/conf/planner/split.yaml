# Single-MCHS-Split (Sec. VI, baseline 1): the single-arm optimum shared between the arms.
# Keys and defaults: the constructor of cdar.planners.split.SplitPlanner.
defaults:
  - base_split
