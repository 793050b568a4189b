"""Measure the PyBullet UR5e arms' pick, place, handoff and travel times; write cdar/conf/fc/ur5e.yaml.

Runs single-object plans (pick-n-places by each arm and handoffs, on the
default 0.9 x 0.6 table at rho = 0.5) through ``executor=pybullet`` and reads
the executor's log of finished moves (``meta["op_log"]``):

* ``speed``: total horizontal length / total time of the level moves at carry
  height between table points (travel empty and carry loaded);
* ``t_grasp``: descend + grip + ascend of a pick (the FC pick: from above the
  object until it is lifted);
* ``t_release``: descend + release + ascend of a place;
* ``t_handoff``: the receiver's last approach from the handoff pose to the
  object and the exchange grip (the span in which both arms hold it).

``--check`` then compares, on MCHS plans of generated instances (n = 10,
D = 0.3, rho = 0, 0.5, 1), the FC makespan under the measured parameters with
the PyBullet execution time: they should agree where the arms do not yield,
and the PyBullet time exceed the FC one by about the yielding where they do.

Usage::

    python benchmarks/calibrate_ur5e.py            # writes cdar/conf/fc/ur5e.yaml
    python benchmarks/calibrate_ur5e.py --out FILE --runs 12 --seed 0 --check
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from cdar.executors.pybullet_exec import CARRY_HEIGHT, PybulletExecutor
from cdar.formats import atomic_write_bytes
from cdar.model import Instance, strip_reach
from cdar.plan import Action, Plan
from cdar.resources import CONF_DIR
from cdar.timing import FCParams


def _plans(runs: int, seed: int):
    rng = np.random.default_rng(seed)
    W, H, r = 0.9, 0.6, 0.04
    (a0, b0), (a1, b1) = strip_reach(W, 0.5)
    for j in range(runs):
        kind = ("pnp0", "pnp1", "handoff")[j % 3]
        y0, y1 = rng.uniform(r, H - r, 2)
        if kind == "pnp0":
            x0, x1 = rng.uniform(r, b0, 2)
            arms = (0,)
        elif kind == "pnp1":
            x0, x1 = rng.uniform(a1, W - r, 2)
            arms = (1,)
        else:
            x0, x1 = rng.uniform(r, a1 - r), rng.uniform(b0 + r, W - r)
            arms = (0, 1)
        if np.hypot(x1 - x0, y1 - y0) < 2 * r:
            y1 = H - y0 if abs(H - 2 * y0) > 2 * r else (y0 + 0.2) % (H - 2 * r) + r
        inst = Instance(W, H, r, strip_reach(W, 0.5), [[x0, y0]], [[x1, y1]])
        yield kind, inst, Plan("steps", (Action(0, arms, (x0, y0), (x1, y1), 0, 1),))


def measure(runs: int = 12, seed: int = 0) -> dict:
    ex = PybulletExecutor()
    level_len = level_time = 0.0
    picks, places, handoffs, wall, sim = [], [], [], 0.0, 0.0
    for kind, inst, plan in _plans(runs, seed):
        res = ex.execute(inst, plan)
        if not res.success:
            raise SystemExit(f"calibration run ({kind}) failed: {res.message}")
        wall += res.wall_time
        sim += res.execution_time
        log = res.meta["op_log"]
        for j, (_, label, _, t0, t1, p0, p1) in enumerate(log):
            on_table = all(0.0 <= q[0] <= inst.width for q in (p0, p1))
            if (
                label in ("travel", "carry")
                and on_table
                and abs(p0[2] - CARRY_HEIGHT) < 1e-3
                and abs(p1[2] - CARRY_HEIGHT) < 1e-3
                and t1 > t0
            ):
                level_len += float(np.hypot(p1[0] - p0[0], p1[1] - p0[1]))
                level_time += t1 - t0
            if label in ("pick", "place"):
                before, after = log[j - 1], log[j + 1]
                span = after[4] - before[3]  # descend start .. ascend end
                (picks if label == "pick" else places).append(span)
            if label == "exchange":
                handoffs.append(t1 - log[j - 1][3])  # the receiver's approach to the object + the exchange
    return {
        "speed": level_len / level_time,
        "t_grasp": statistics.mean(picks),
        "t_release": statistics.mean(places),
        "t_handoff": statistics.mean(handoffs),
        "runs": runs,
        "picks": len(picks),
        "places": len(places),
        "handoffs": len(handoffs),
        "level_metres": level_len,
        "sim_seconds": sim,
        "wall_seconds": wall,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(CONF_DIR / "fc" / "ur5e.yaml"))
    ap.add_argument("--runs", type=int, default=12)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--check", action="store_true", help="compare FC makespans with PyBullet times after writing")
    args = ap.parse_args(argv)
    started = time.perf_counter()
    m = measure(args.runs, args.seed)
    text = (
        "# FC parameters measured on the PyBullet UR5e arms (executor=pybullet, default settings)\n"
        f"# by `python benchmarks/calibrate_ur5e.py` ({m['runs']} single-object plans, seed {args.seed}:\n"
        f"# {m['picks']} picks, {m['places']} places, {m['handoffs']} handoffs, {m['level_metres']:.2f} m of level\n"
        f"# moves at carry height; {m['sim_seconds']:.1f} s simulated in {m['wall_seconds']:.1f} s).\n"
        "# speed: horizontal length / time of level travel and carry moves; t_grasp: descend + grip +\n"
        "# ascend; t_release: descend + release + ascend; t_handoff: the receiver's last approach + exchange.\n"
        f"speed: {m['speed']:.4f}\n"
        f"t_grasp: {m['t_grasp']:.4f}\n"
        f"t_release: {m['t_release']:.4f}\n"
        f"t_handoff: {m['t_handoff']:.4f}\n"
    )
    atomic_write_bytes(args.out, text.encode())
    print(text, end="")
    print(f"wrote {args.out} in {time.perf_counter() - started:.1f} s", file=sys.stderr)
    if args.check:
        check(FCParams(m["speed"], m["t_grasp"], m["t_release"], m["t_handoff"]))
    return 0


def check(fc: FCParams, seeds: int = 3) -> None:
    """Print FC makespan (measured parameters) against PyBullet execution time, as a Markdown table."""
    from cdar.generators import random_instance
    from cdar.planners import get_planner
    from cdar.timing import fc_makespan

    print("\n| rho | seed | handoffs | FC makespan (s) | PyBullet (s) | PyBullet / FC | conflict proportion |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for rho in (0.0, 0.5, 1.0):
        for seed in range(seeds):
            inst = random_instance(n=10, density=0.3, overlap=rho, seed=seed)
            plan = get_planner("mchs")(time_limit=60).solve(inst).plan
            res = PybulletExecutor(fc=fc).execute(inst, plan)
            m = fc_makespan(inst, plan, fc)
            ok = "" if res.success else f" (failed: {res.message})"
            print(
                f"| {rho:g} | {seed} | {sum(a.is_handoff for a in plan.actions)} | {m:.1f} | "
                f"{res.execution_time:.1f}{ok} | {res.execution_time / m:.2f} | {res.conflict_proportion:.3f} |",
                flush=True,
            )


if __name__ == "__main__":
    sys.exit(main())
