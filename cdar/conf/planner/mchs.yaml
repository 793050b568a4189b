# MCHS (paper Sec. IV-A): A* over arrangement states for the fewest action steps,
# with lazy buffer allocation (Sec. V) and the bi-directional fall-back.
defaults:
  - base_mchs

time_limit: 300.0
max_nodes: null
max_states: 2000000
buffer_samples: 400
seed: 0
fallback: true
weight: 1.0
anytime: false
