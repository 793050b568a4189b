"""Robustness of the PyBullet executor: plans of several planners over sizes, densities, overlaps and seeds.

Each cell (n, D, rho, planner, seed) plans a generated instance and executes the
plan with ``executor=pybullet``; one Markdown row per plan, then the count of
successful executions and a list of the failures (each names what touched the
object that failed it), and how often an arm's own links or an object an arm
holds touched a resting object (``meta["touches"]`` of the PyBullet result).
Plans the planner could not make are listed, not counted. ``--plans DIR`` keeps every plan as a
``cdar-plan/1`` file there and reuses it on the next run, so two versions of the
executor can be compared on the very same plans.

Usage::

    python benchmarks/pybullet_sweep.py                 # n = 10 (D = 0.3), 20 (D = 0.4), 30 (D = 0.3)
    python benchmarks/pybullet_sweep.py --seeds 2 --sizes 10:0.2,10:0.3,20:0.4 \\
        --overlaps 0.25,0.5,0.75,1 --planners mchs,greedy,split --plans /tmp/plans
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path
from typing import Optional

from cdar.executors.pybullet_exec import PybulletExecutor
from cdar.formats import load_plan, save_plan
from cdar.generators import random_instance
from cdar.planners import get_planner


def main(argv: Optional[list[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sizes", default="10:0.3,20:0.4,30:0.3", help="n:D pairs")
    ap.add_argument("--overlaps", default="0,0.25,0.5,1")
    ap.add_argument("--planners", default="mchs,greedy")
    ap.add_argument("--time-limit", type=float, default=60.0, help="planning budget per plan (s)")
    ap.add_argument("--plans", type=Path, default=None, help="folder of plan files: reused when present")
    args = ap.parse_args(argv)
    sizes = [(int(a), float(b)) for a, b in (s.split(":") for s in args.sizes.split(","))]
    overlaps = [float(x) for x in args.overlaps.split(",")]
    if args.plans:
        args.plans.mkdir(parents=True, exist_ok=True)
    print(
        "| n | D | rho | planner | seed | actions | handoffs | executed | max error (mm) | yields "
        "| conflict | arm contact (s) | touches: arm, held | simulated (s) | wall (s) |"
    )
    print("|---:|---:|---:|---|---:|---:|---:|---|---:|---:|---:|---:|---|---:|---:|")
    done = ok = 0
    failures = []
    touched = {"arm": [0, 0], "held": [0, 0]}  # plans with such a touch, touches
    for (n, D), rho, planner, seed in itertools.product(sizes, overlaps, args.planners.split(","), range(args.seeds)):
        inst = random_instance(n=n, density=D, overlap=rho, seed=seed)
        cell = f"| {n} | {D:g} | {rho:g} | {planner} | {seed} |"
        path = args.plans / f"n{n}_D{D:g}_rho{rho:g}_{planner}_s{seed}.json" if args.plans else None
        if path is not None and path.exists():
            plan = load_plan(path)
        else:
            result = get_planner(planner)(time_limit=args.time_limit).solve(inst)
            if result.plan is None:
                print(f"{cell} no plan ({result.status}) | | | | | | | | | |", flush=True)
                continue
            plan = result.plan
            if path is not None:
                save_plan(plan, path)
        res = PybulletExecutor().execute(inst, plan)
        done += 1
        ok += res.success
        if not res.success:
            failures.append(f"{cell.strip('| ').replace(' | ', ', ')}: {res.message}")
        handoffs = sum(len(a.arms) == 2 for a in plan.actions)
        kinds = {"arm": 0, "held": 0}
        for touch in res.meta["touches"]:
            kinds["held" if " held by " in touch["by"] else "arm"] += 1
        for kind, count in kinds.items():
            touched[kind][0] += count > 0
            touched[kind][1] += count
        print(
            f"{cell} {len(plan.actions)} | {handoffs} | {'yes' if res.success else 'no: ' + res.message} | "
            f"{1000 * max(res.pose_errors):.1f} | {res.n_yields} | {res.conflict_proportion:.3f} | "
            f"{res.meta['arm_contact_time']:.2f} | {kinds['arm']}, {kinds['held']} | {res.execution_time:.1f} | "
            f"{res.wall_time:.1f} |",
            flush=True,
        )
    print(f"\n{ok} of {done} plans executed successfully")
    print(
        f"resting objects touched by an arm's links: in {touched['arm'][0]} plans ({touched['arm'][1]} touches); "
        f"by a held object: in {touched['held'][0]} plans ({touched['held'][1]} touches)"
    )
    for line in failures:
        print(f"- {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
