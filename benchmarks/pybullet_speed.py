"""Simulated / real time of the PyBullet executor on 20-object plans (target: >= 10x real time).

Plans MCHS on generated instances (n = 20, D = 0.3, rho = 0.5, seeds 0..2 by
default), executes each with ``executor=pybullet`` (headless, default physics:
1/240 s steps, 10 solver iterations) and prints one Markdown table row per plan:
simulated time over wall time, and over the process's CPU time, of the
fastest of ``--repeat`` identical runs (the machine is shared, so wall time
depends on what else runs; CPU time less so).

Usage::

    python benchmarks/pybullet_speed.py [--n 20] [--density 0.3] [--overlap 0.5] [--seeds 3]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

from cdar.executors.pybullet_exec import PybulletExecutor
from cdar.generators import random_instance
from cdar.planners import get_planner


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--density", type=float, default=0.3)
    ap.add_argument("--overlap", type=float, default=0.5)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--planner", default="mchs")
    ap.add_argument("--repeat", type=int, default=3, help="runs per plan; the fastest is reported")
    args = ap.parse_args(argv)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}"
    )
    print(
        f"n={args.n} D={args.density} rho={args.overlap} planner={args.planner}, "
        f"fastest of {args.repeat} runs per plan\n"
    )
    print(
        "| seed | actions | handoffs | success | max error (mm) | yields | conflict | simulated (s) "
        "| wall (s) | sim / wall | CPU (s) | sim / CPU |"
    )
    print("|---:|---:|---:|:---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    ratios, cpu_ratios = [], []
    for seed in range(args.seeds):
        inst = random_instance(n=args.n, density=args.density, overlap=args.overlap, seed=seed)
        result = get_planner(args.planner)(time_limit=120).solve(inst)
        if result.plan is None:
            print(f"| {seed} | planner {result.status} | | | | | | | | |")
            continue
        best = None
        for _ in range(args.repeat):  # the machine is shared: keep the fastest of a few identical runs
            cpu0 = time.process_time()
            res = PybulletExecutor().execute(inst, result.plan)
            cpu = time.process_time() - cpu0
            if best is None or res.wall_time < best[0].wall_time:
                best = (res, cpu)
        res, cpu = best
        ratio = res.execution_time / res.wall_time
        ratios.append(ratio)
        cpu_ratios.append(res.execution_time / cpu)
        print(
            f"| {seed} | {result.metrics['n_actions']} | {result.metrics['handoffs']} | "
            f"{'yes' if res.success else 'no: ' + res.message} | {1000 * max(res.pose_errors):.1f} | "
            f"{res.n_yields} | {res.conflict_proportion:.3f} | {res.execution_time:.1f} | {res.wall_time:.2f} "
            f"| {ratio:.1f}x | {cpu:.2f} | {res.execution_time / cpu:.1f}x |",
            flush=True,
        )
    if ratios:
        print(
            f"\nslowest: {min(ratios):.1f}x real (wall) time, mean {sum(ratios) / len(ratios):.1f}x; "
            f"per CPU second (independent of other load on the machine): slowest {min(cpu_ratios):.1f}x, "
            f"mean {sum(cpu_ratios) / len(cpu_ratios):.1f}x"
        )
        print(f"load average while measuring: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
