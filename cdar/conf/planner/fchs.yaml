# FCHS (paper Sec. III-A, Fig. 7): best-first search for the FC (full cost) makespan over
# the MCHS repertoire, with lazy buffer allocation; the plan is timed in seconds.
# Keys and defaults: the constructor of cdar.planners.fchs.FchsPlanner.
defaults:
  - base_fchs

# The FC model FCHS optimises: the run's own `fc` node, so the search and the result
# row's FC makespan speak of the same robot.
fc: ${fc}
