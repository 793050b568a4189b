"""Robustness of the PyBullet executor: MCHS and Greedy plans over overlaps, sizes and seeds.

Each cell (n, D, rho, planner, seed) plans a generated instance and executes the
plan with ``executor=pybullet``; one Markdown row per plan, then the count of
successful executions. Plans the planner could not make are listed, not counted.

Usage::

    python benchmarks/pybullet_sweep.py                 # n = 10 (D = 0.3), 20 (D = 0.4), 30 (D = 0.3)
    python benchmarks/pybullet_sweep.py --seeds 2 --sizes 10:0.3
"""

from __future__ import annotations

import argparse
import itertools
import sys

from cdar.executors.pybullet_exec import PybulletExecutor
from cdar.generators import random_instance
from cdar.planners import get_planner


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sizes", default="10:0.3,20:0.4,30:0.3", help="n:D pairs")
    ap.add_argument("--overlaps", default="0,0.25,0.5,1")
    ap.add_argument("--planners", default="mchs,greedy")
    args = ap.parse_args(argv)
    sizes = [(int(a), float(b)) for a, b in (s.split(":") for s in args.sizes.split(","))]
    overlaps = [float(x) for x in args.overlaps.split(",")]
    print(
        "| n | D | rho | planner | seed | actions | handoffs | executed | max error (mm) | yields "
        "| conflict | arm contact (s) | simulated (s) | wall (s) |"
    )
    print("|---:|---:|---:|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|")
    done = ok = 0
    for (n, D), rho, planner, seed in itertools.product(sizes, overlaps, args.planners.split(","), range(args.seeds)):
        inst = random_instance(n=n, density=D, overlap=rho, seed=seed)
        result = get_planner(planner)(time_limit=60).solve(inst)
        if result.plan is None:
            print(f"| {n} | {D:g} | {rho:g} | {planner} | {seed} | no plan ({result.status}) | | | | | | | | |")
            continue
        res = PybulletExecutor().execute(inst, result.plan)
        done += 1
        ok += res.success
        print(
            f"| {n} | {D:g} | {rho:g} | {planner} | {seed} | {result.metrics['n_actions']} | "
            f"{result.metrics['handoffs']} | {'yes' if res.success else 'no: ' + res.message} | "
            f"{1000 * max(res.pose_errors):.1f} | {res.n_yields} | {res.conflict_proportion:.3f} | "
            f"{res.meta['arm_contact_time']:.2f} | {res.execution_time:.1f} | {res.wall_time:.1f} |",
            flush=True,
        )
    print(f"\n{ok} of {done} plans executed successfully")
    return 0


if __name__ == "__main__":
    sys.exit(main())
