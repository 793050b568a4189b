# MCHS (paper Sec. IV-A): A* over arrangement states for the fewest action steps,
# with lazy buffer allocation (Sec. V) and the bi-directional fall-back.
# Every key and its default come from the constructor of cdar.planners.mchs.MchsPlanner
# (cdar.config.constructor_schema); this file holds only what differs.
defaults:
  - base_mchs
