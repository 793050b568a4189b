# FCHS (paper Sec. III-A, Fig. 7): best-first search for the FC (full cost) makespan over
# the MCHS repertoire, with lazy buffer allocation; the plan is timed in seconds.
# It optimises the run's `fc` time model (cdar/timing.py) unless given another.
defaults:
  - base_fchs

time_limit: 300.0
max_nodes: null
max_states: 2000000
buffer_samples: 400
seed: 0
fallback: true
weight: 1.0
anytime: false
fc: ${fc}
stay_weights: [0.01, 0.1, 1.0]
