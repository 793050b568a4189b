# Single-MCHS-Split (Sec. VI, baseline 1): the single-arm optimum shared between the arms.
defaults:
  - base_split

time_limit: 300.0
max_nodes: null
max_states: 2000000
buffer_samples: 400
seed: 0
fallback: true
weight: 1.0
anytime: false
