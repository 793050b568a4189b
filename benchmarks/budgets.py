"""Planning budgets: does every planner stop within its time limit on large instances?

    python benchmarks/budgets.py                               # every planner, n = 100 and 300
    python benchmarks/budgets.py --planners greedy fchs --n 300
    python benchmarks/budgets.py --time-limit 5 --seed 3

For each planner and n: one ordered-goal instance
(:func:`cdar.generators.random_instance`, density D, overlap rho; ``single``
plans only for rho = 1 and gets an instance of its own with rho = 1), planned
once with ``time_limit=T``, one run at a time in this process. A run is
*within* its budget when ``plan_time <= max(T + 0.5, 1.05 T)``. Printed as a
markdown table, with the machine and its load averages; ``wall`` adds the
validation of a successful plan, which ``plan_time`` does not count.
"""

from __future__ import annotations

import argparse
import os
import time

from machine import machine_line

PLANNERS = ("mchs", "single", "split", "greedy", "fchs")


def allowed(time_limit: float) -> float:
    """The longest ``plan_time`` a budget of ``time_limit`` seconds may take.

    >>> allowed(2.0), allowed(20.0)
    (2.5, 21.0)
    """
    return max(time_limit + 0.5, 1.05 * time_limit)


def run_one(name: str, n: int, density: float, overlap: float, seed: int, time_limit: float) -> dict:
    """Plan one generated instance with planner ``name``; the row of the table."""
    from cdar.generators import random_instance
    from cdar.planners import get_planner

    rho = 1.0 if name == "single" else overlap
    inst = random_instance(n=n, density=density, overlap=rho, seed=seed)
    wall = time.perf_counter()
    result = get_planner(name)(time_limit=time_limit).solve(inst)
    wall = time.perf_counter() - wall
    return {
        "planner": name,
        "n": n,
        "D": density,
        "rho": rho,
        "status": result.status,
        "plan_time": result.plan_time,
        "wall": wall,
        "nodes": result.nodes,
        "within": result.plan_time <= allowed(time_limit),
        "message": result.message,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planners", nargs="+", default=list(PLANNERS), choices=PLANNERS)
    ap.add_argument("--n", nargs="+", type=int, default=[100, 300])
    ap.add_argument("--density", type=float, default=0.4)
    ap.add_argument("--overlap", type=float, default=0.5, help="rho of every planner but single (rho = 1)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=2.0)
    args = ap.parse_args()

    T = args.time_limit
    load0 = os.getloadavg()
    print(
        f"Ordered goals, D = {args.density:g}, seed {args.seed}, time_limit = {T:g} s; within: plan_time <= "
        f"max(T + 0.5, 1.05 T) = {allowed(T):g} s. One run at a time.\n",
        flush=True,
    )
    print("| planner | n | rho | status | plan_time (s) | wall (s) | nodes | within | message |")
    print("|---|---:|---:|---|---:|---:|---:|---|---|")
    for name in args.planners:
        for n in args.n:
            r = run_one(name, n, args.density, args.overlap, args.seed, T)
            message = r["message"].replace("|", "/")[:60]
            print(
                f"| {name} | {n} | {r['rho']:g} | {r['status']} | {r['plan_time']:.2f} | {r['wall']:.2f} | "
                f"{r['nodes']} | {'yes' if r['within'] else 'NO'} | {message} |",
                flush=True,
            )
    print(f"\n{machine_line(load0, os.getloadavg())}")


if __name__ == "__main__":
    main()
