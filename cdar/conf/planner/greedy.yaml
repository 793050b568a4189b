# The Greedy baseline of the paper (Sec. VI); rules in cdar/planners/greedy.py.
defaults:
  - base_greedy

time_limit: 300.0
max_nodes: null
max_steps: null
buffer_samples: 200
seed: 0
rest_margin: 0.1
