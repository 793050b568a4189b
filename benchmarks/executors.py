"""Executor benchmark: speed of the kinematic executor on MCHS and Greedy plans.

    python benchmarks/executors.py                  # every part, markdown report on stdout
    python benchmarks/executors.py --part kinematic

Kinematic part: random start, ordered goal, D = 0.3, rho = 0.5 (the paper's
default cell, Sec. VI), n in {20, 40}; for each cell the first 5 seeds whose
plan the planner finds within 20 s (MCHS, Greedy). Each plan is executed 3
times with conflicts on (the median wall time of the three is the plan's
time; the mean process CPU time of the three is reported too, as the machine
is shared) and once with conflicts off. Reported per cell: the median wall time,
the median speed ratio (simulated execution time / wall time), the median
execution time against the FC makespan, the conflict proportion, yields, and
how many executions succeeded without the arms touching. The report is
markdown; its latest output is committed in ``benchmarks/README.md``
(section "Executors").
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time

from cdar.executors.kinematic import KinematicExecutor
from cdar.generators import random_instance
from cdar.planners import get_planner
from cdar.timing import fc_makespan

CELLS = [(20, "mchs"), (20, "greedy"), (40, "mchs"), (40, "greedy")]
DENSITY, OVERLAP, PLANS_PER_CELL, SEEDS, PLAN_BUDGET, REPEATS = 0.3, 0.5, 5, range(12), 20.0, 3


def kinematic_part() -> str:
    rows = []
    for n, planner in CELLS:
        walls, ratios, ex_fc, cps, yields, ok, off_walls, seeds, cpus = [], [], [], [], [], 0, [], [], []
        for seed in SEEDS:
            if len(seeds) == PLANS_PER_CELL:
                break
            inst = random_instance(n=n, density=DENSITY, overlap=OVERLAP, seed=seed)
            result = get_planner(planner)(time_limit=PLAN_BUDGET).solve(inst)
            if result.plan is None:
                continue
            seeds.append(seed)
            plan = result.plan
            cpu0 = time.process_time()
            runs = [KinematicExecutor().execute(inst, plan) for _ in range(REPEATS)]
            cpus.append((time.process_time() - cpu0) / REPEATS)
            res = runs[0]
            wall = statistics.median(r.wall_time for r in runs)
            walls.append(wall)
            ratios.append(res.execution_time / wall)
            ex_fc.append(res.execution_time / fc_makespan(inst, plan))
            cps.append(res.conflict_proportion)
            yields.append(res.n_yields)
            ok += res.success and res.meta["contact_time"] == 0.0
            off_walls.append(KinematicExecutor(conflicts=False).execute(inst, plan).wall_time)
        m = len(seeds)
        rows.append(
            f"| {n} | {planner} | {m} | {statistics.median(walls) * 1000:.0f} | {max(walls) * 1000:.0f} "
            f"| {statistics.median(cpus) * 1000:.0f} "
            f"| {statistics.median(ratios):,.0f}× | {statistics.median(off_walls) * 1000:.1f} "
            f"| {statistics.median(ex_fc):.3f} | {statistics.mean(cps):.3f} | {statistics.mean(yields):.1f} "
            f"| {ok}/{m} | {', '.join(map(str, seeds))} |"
        )
    head = [
        "### Kinematic executor",
        "",
        f"`python benchmarks/executors.py --part kinematic` — D = {DENSITY}, rho = {OVERLAP}, ordered goals, "
        f"default FC model (0.5 m/s, t_grasp = t_release = t_handoff = t_d) and executor "
        f"(dt = 10 ms, arm radius 0.045 m, clearance 0.01 m); {platform.python_implementation()} "
        f"{platform.python_version()}, {os.cpu_count()} cores (shared with other jobs).",
        "",
        "| n | planner | plans | median wall (ms) | max wall (ms) | median CPU (ms) | median sim/real "
        "| conflicts off, median wall (ms) "
        "| exec / FC makespan (median) | conflict proportion (mean) | yields (mean) | success, no contact | seeds |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    return "\n".join(head + rows) + "\n"


PARTS = {"kinematic": kinematic_part}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=sorted(PARTS), action="append", help="run only these parts")
    args = ap.parse_args(argv)
    started = time.perf_counter()
    for name in args.part or sorted(PARTS):
        sys.stdout.write(PARTS[name]() + "\n")
    sys.stdout.write(f"(benchmark took {time.perf_counter() - started:.0f} s)\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
