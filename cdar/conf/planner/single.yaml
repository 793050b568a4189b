# The single-arm optimum (Fig. 11's baseline): arm 0 alone, fewest actions. Needs rho = 1.
defaults:
  - base_single

time_limit: 300.0
max_nodes: null
max_states: 2000000
buffer_samples: 400
seed: 0
fallback: true
weight: 1.0
anytime: false
