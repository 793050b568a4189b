"""MCHS's plan time on one cell, one run after another in one process (wall and CPU time).

    python benchmarks/mchs_cell.py                       # ordered goals, rho 0.5, D 0.4, n 20, seeds 0-19
    python benchmarks/mchs_cell.py --density 0.4 --n 30

The planner benchmark (``planners.py``) runs two jobs at a time on a machine
that others share, so its wall times carry the load; this script measures the
plan-time target cell (n = 20, D = 0.4) alone and reports CPU time beside wall time.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time


def main() -> None:
    from cdar.generators import random_instance
    from cdar.planners.mchs import MchsPlanner

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--density", type=float, default=0.4)
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--overlap", type=float, default=0.5)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--budget", type=float, default=60.0)
    args = ap.parse_args()
    load0 = os.getloadavg()[0]
    wall, cpu, ok, fallback = [], [], 0, 0
    for seed in range(args.seeds):
        inst = random_instance(n=args.n, density=args.density, overlap=args.overlap, seed=seed)
        w, c = time.perf_counter(), time.process_time()
        res = MchsPlanner(time_limit=args.budget).solve(inst)
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
        ok += res.status == "success"
        fallback += bool(res.stats.get("fallback_used"))
    print(
        f"MCHS, ordered goals, rho = {args.overlap}, D = {args.density}, n = {args.n}, {args.seeds} seeds, "
        f"budget {args.budget:g} s; {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, load average {load0:.1f} -> {os.getloadavg()[0]:.1f}"
    )
    print(
        f"solved {ok}/{args.seeds} ({fallback} with the fall-back); plan time median wall "
        f"{statistics.median(wall):.3f} s, median CPU {statistics.median(cpu):.3f} s; "
        f"max wall {max(wall):.3f} s"
    )


if __name__ == "__main__":
    main()
