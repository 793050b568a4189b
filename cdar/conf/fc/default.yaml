# The FC (full cost) time model of cdar/timing.py: every result row carries the FC makespan.
# Durations null = t_d, the time to cross the table's diagonal at `speed` (paper, Sec. VI).
speed: 0.5
t_grasp: null
t_release: null
t_handoff: null
rest_margin: 0.1
handoff_point: null
