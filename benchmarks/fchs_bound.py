"""FCHS's root bound against the optimum that its exact search proves, on fixed instances.

    python benchmarks/fchs_bound.py [--n 10] [--seeds 0 1 2] [--time-limit 60]
    PYTHONPATH=/path/to/other/checkout python benchmarks/fchs_bound.py ...   # another version's bound

Each seed is the fig7 instance (rho = 0.5, D = 0.3, ordered goals) of that
seed. The exact search (:func:`cdar.planners.fchs.fchs_search`, stay weight
0) runs to its end or to the time limit; a finished search's schedule is the
optimum of FCHS's model, so ``root / optimum`` is how far below it the bound
starts. One line per seed: the root bound, the optimum (or the best schedule
and the bound proved when the time ran out), their ratio, expansions, process
CPU seconds and how the optimum spends its time (both arms summed: empty
travel, carries, fixed durations, waits, the return to rest; buffer
set-downs), then the means over the finished seeds.

The two versions' figures are comparable only on the same machine at a
similar load: expansions are deterministic, CPU seconds are not.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from typing import Any

from cdar.generators import random_instance
from cdar.planners.actions import B0
from cdar.planners.base import Budget, BudgetExceeded
from cdar.planners.fchs import FcModel, fchs_search
from cdar.timing import FCParams


def spending(model: FcModel, commits: list) -> dict:
    """How a schedule's arms spend their time, summed over both arms (seconds), and its buffer set-downs.

    Replays the commits from the root with :meth:`FcModel.commit`: each move's
    empty travel (from where its arm was free), carry, fixed durations and the
    waits (pick: for a buffered object to be down; exchange: for the other arm;
    place: for blockers to be lifted), then each arm's return to rest.
    """
    D, hand = model.D, model.HAND
    out = dict.fromkeys(("empty", "carry", "fixed", "wait", "return"), 0.0)
    state = model.root()
    buffers = 0
    for c in commits:
        t, pos, where = state.t, state.pos, state.where
        for m, (lift, ex0, _ex1, place0, _end) in zip(c.moves, c.events):
            giver, p, q = m.arms[0], where[m.object], model.target(m)
            travel = D[pos[giver]][p]
            out["empty"] += travel
            out["wait"] += lift - model.tg - t[giver] - travel
            if len(m.arms) == 2:
                recv = m.arms[1]
                out["empty"] += D[pos[recv]][hand]
                out["carry"] += D[p][hand] + D[hand][q]
                out["fixed"] += model.tg + 2 * model.th + model.tr
                out["wait"] += (ex0 - lift - D[p][hand]) + (ex0 - t[recv] - D[pos[recv]][hand])
                out["wait"] += place0 - (ex0 + model.th) - D[hand][q]
            else:
                out["carry"] += D[p][q]
                out["fixed"] += model.tg + model.tr
                out["wait"] += place0 - lift - D[p][q]
            buffers += m.dst >= B0
        state, _ = model.commit(state, c.moves)
    out["return"] = sum(D[state.pos[k]][model.REST[k]] for k in (0, 1))
    return {**out, "buffers": buffers}


def run(n: int, seed: int, time_limit: float) -> dict[str, Any]:
    """One instance: its root bound and what the exact search proves."""
    inst = random_instance(n=n, density=0.3, overlap=0.5, seed=seed)
    model = FcModel(inst, FCParams().resolve(inst))
    root = model.lower_bound(model.root())
    c0 = time.process_time()
    try:
        commits, stats = fchs_search(model, Budget(time_limit, None))
    except BudgetExceeded as exc:
        return {"seed": seed, "root": root, "finished": False, "cpu": time.process_time() - c0, **exc.stats}
    cpu = time.process_time() - c0
    finished = not stats.get("settled")
    return {"seed": seed, "root": root, "finished": finished, "cpu": cpu, **stats, **spending(model, commits)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2])
    ap.add_argument("--time-limit", type=float, default=60.0)
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; n = {args.n}, time limit {args.time_limit:g} s")
    done = []
    for seed in args.seeds:
        r = run(args.n, seed, args.time_limit)
        best = r.get("schedule_fc", math.nan)
        if r["finished"]:
            reached = f"optimum {best:.3f}, root/optimum"
        else:
            reached = f"best {best:.3f} proved >= {r.get('lower_bound', math.nan):.3f}, root/best"
        line = (
            f"seed {seed}: root {r['root']:.3f}, {reached} {r['root'] / best:.4f}, "
            f"{r.get('expanded', 0)} expanded, {r['cpu']:.1f} s CPU"
        )
        if "empty" in r:
            line += (
                f"; arms' time: empty {r['empty']:.2f}, carry {r['carry']:.2f}, fixed {r['fixed']:.2f}, "
                f"wait {r['wait']:.2f}, return {r['return']:.2f}, buffer set-downs {r['buffers']}"
            )
        print(line, flush=True)
        if r["finished"]:
            done.append(r)
    if done:
        ratio = sum(r["root"] / r["schedule_fc"] for r in done) / len(done)
        print(
            f"finished {len(done)}/{len(args.seeds)}: mean root/optimum {ratio:.4f}, "
            f"{sum(r['expanded'] for r in done)} expanded, {sum(r['cpu'] for r in done):.1f} s CPU"
        )


if __name__ == "__main__":
    main()
