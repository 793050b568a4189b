"""FCHS on one fig7 instance (rho 0.5, D 0.3, ordered goal, n = 10) alone, with a 300 s budget.

    python benchmarks/fchs_seed.py SEED

Used to re-run, on a quiet machine, the fig7 instances that FCHS did not solve within 300 s in
the loaded benchmark run (``fig7.py``); prints status, wall and CPU time.
"""

import os
import sys
import time

from cdar.generators import random_instance
from cdar.planners.fchs import FchsPlanner

seed = int(sys.argv[1])  # a seed of fig7.py's n = 10 cell
inst = random_instance(n=10, density=0.3, overlap=0.5, seed=seed)
l0 = os.getloadavg()[0]
w, c = time.perf_counter(), time.process_time()
r = FchsPlanner(time_limit=300).solve(inst)
print(
    f"seed {seed}: {r.status} wall {time.perf_counter() - w:.1f} s cpu {time.process_time() - c:.1f} s"
    f" load {l0:.1f}->{os.getloadavg()[0]:.1f} expanded {r.stats.get('expanded')} fc {r.stats.get('fc_makespan')}",
    flush=True,
)
