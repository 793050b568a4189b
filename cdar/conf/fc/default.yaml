# The FC (full cost) time model of cdar/timing.py: every result row carries the FC makespan.
# The paper's durations: every key and its default come from cdar.timing.FCParams (speed 0.5 m/s;
# durations null = t_d, the time to cross the table's diagonal at `speed`, paper Sec. VI).
