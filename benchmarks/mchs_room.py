"""MCHS with buffer room: success, makespan against its bounds, fall-backs and plan time, one grid per invocation.

    python benchmarks/mchs_room.py ordered       # run the grid (resumes), then print its report
    python benchmarks/mchs_room.py large --report
    python benchmarks/mchs_room.py random300 --workers 2

Grids (generator, seeds and budgets of ``planners.py``; ordered goals, rho = 0.5 unless stated):

* ``ordered``: exact ``mchs``, D in {0.3, 0.4}, n in {10, 20, 30, 40}, seeds 0-19, 60 s.
* ``large``: ``mchs planner.anytime=true`` (weights 2, 1.5, 1.25, 1.1, 1), D = 0.4, n in {60, 100}, seeds 0-9, 60 s.
* ``trlb``: ``single planner.anytime=true``, the TRLB cells (rho = 1, D in {0.3, 0.4, 0.5},
  n in {10, ..., 50}, start file k, goal file k + 1, k in {0, 2, 4, 6, 8}), 30 s.
* ``random300``: 300 instances drawn by :func:`random_cases` (seed 0), ``mchs``, ``greedy``
  and ``split``, 30 s each.

Every record keeps the row's certificate (``mc_lower_bound``, ``model_lower_bound``,
``bound_factor``, ``fallback_used``, ``repairs``...) and ``root_bound``: Algorithm 1 plus one
buffer move per component that needs one (:class:`~cdar.planners.heuristic.BufferBound`), the
bound the earlier benchmark divided by. Records go to ``benchmarks/out/mchs_<grid>.jsonl``,
keyed by the planning code's fingerprint, so a killed run resumes and other code is recomputed.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import runlog
from planners import lower_bound as root_bound  # the bound the earlier benchmark divided by
from runlog import fmt

HERE = Path(__file__).resolve().parent
GRIDS = ("ordered", "large", "trlb", "random300")


def random_cases(count: int = 300, seed: int = 0) -> list:
    """``count`` instance parameter sets: n uniform on 3..25, D on [0.05, 0.55], rho in {0, 0.2, 0.5, 0.8, 1}, goal."""
    from cdar.errors import GenerationError
    from cdar.generators import random_instance

    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        case = {
            "n": int(rng.integers(3, 26)),
            "D": round(float(rng.uniform(0.05, 0.55)), 3),
            "rho": float(rng.choice([0.0, 0.2, 0.5, 0.8, 1.0])),
            "goal": str(rng.choice(["ordered", "random"])),
            "seed": int(rng.integers(0, 10_000)),
        }
        try:  # keep to what the generator can realise (an ordered goal has a maximum density)
            random_instance(n=case["n"], density=case["D"], overlap=case["rho"], seed=case["seed"], goal=case["goal"])
        except GenerationError:
            continue
        out.append(case)
    return out


def jobs_of(grid: str) -> list:
    if grid == "ordered":
        return [
            {
                "grid": grid,
                "D": D,
                "n": n,
                "rho": 0.5,
                "goal": "ordered",
                "seed": s,
                "planner": "mchs",
                "options": {},
                "budget": 60.0,
            }
            for D in (0.3, 0.4)
            for n in (10, 20, 30, 40)
            for s in range(20)
        ]
    if grid == "large":
        return [
            {
                "grid": grid,
                "D": 0.4,
                "n": n,
                "rho": 0.5,
                "goal": "ordered",
                "seed": s,
                "planner": "mchs",
                "options": {"anytime": True},
                "budget": 60.0,
            }
            for n in (60, 100)
            for s in range(10)
        ]
    if grid == "trlb":
        return [
            {
                "grid": grid,
                "D": D,
                "n": n,
                "rho": 1.0,
                "k": k,
                "seed": k,
                "planner": "single",
                "options": {"anytime": True},
                "budget": 30.0,
            }
            for D in (0.3, 0.4, 0.5)
            for n in (10, 20, 30, 40, 50)
            for k in (0, 2, 4, 6, 8)
        ]
    if grid == "random300":
        return [
            {"grid": grid, **case, "case": i, "planner": p, "options": {}, "budget": 30.0}
            for i, case in enumerate(random_cases())
            for p in ("mchs", "greedy", "split")
        ]
    raise SystemExit(f"unknown grid {grid!r}; grids: {', '.join(GRIDS)}")


def make_instance(job: dict):
    from cdar.generators import random_instance, trlb_instance

    if job["grid"] == "trlb":
        return trlb_instance(density=job["D"], n=job["n"], k=job["k"], overlap=job["rho"])
    return random_instance(n=job["n"], density=job["D"], overlap=job["rho"], seed=job["seed"], goal=job["goal"])


def run_one(job: dict) -> dict:
    from cdar.planners import get_planner
    from cdar.results import CERTIFICATE_KEYS

    inst = make_instance(job)
    w, c = time.perf_counter(), time.process_time()
    res = get_planner(job["planner"])(time_limit=job["budget"], **job["options"]).solve(inst)
    wall, cpu = time.perf_counter() - w, time.process_time() - c
    return {
        **job,
        "status": res.status,
        "message": res.message[:200],
        "plan_time": res.plan_time,
        "wall": wall,
        "cpu": cpu,
        "root_bound": root_bound(inst, job["planner"] == "single"),
        **{k: res.metrics.get(k) for k in ("mc_makespan", "n_actions", "buffer_moves", "handoffs")},
        **{k: res.stats.get(k) for k in (*CERTIFICATE_KEYS, "h_start", "expanded")},
    }


def key(job: dict) -> tuple:
    return (
        job["grid"],
        job["D"],
        job["n"],
        job["rho"],
        job.get("goal"),
        job["seed"],
        job.get("k"),
        job["planner"],
        tuple(sorted(job["options"].items())),
        job["rev"],
    )


def runner(grid: str, out: Path):
    def run(workers: int) -> None:
        rev, done = runlog.stored(out, key)
        out.parent.mkdir(parents=True, exist_ok=True)
        jobs = [j for j in ({**j, "rev": rev} for j in jobs_of(grid)) if key(j) not in done]
        with ProcessPoolExecutor(max_workers=workers) as pool, out.open("a") as fh:
            runlog.run_jobs(pool, run_one, jobs, done, key, fh, grid, time.perf_counter())

    return run


def _mean(xs):
    xs = [x for x in xs if x is not None]
    return statistics.mean(xs) if xs else None


def trlb_comparison(have: list) -> list:
    """Instance by instance against TRLB's own runs (``trlb_reference.json``: same instances, 30 s, seed 0)."""
    import json

    ref = json.loads((HERE / "trlb_reference.json").read_text())
    theirs = {(r["D"], r["n"], r["k"]): r for r in ref["runs"]}
    both, fewer, equal, more = 0, 0, 0, []
    for r in have:
        t = theirs.get((r["D"], r["n"], r["k"]))
        if r["status"] != "success" or not t or not t["solved"]:
            continue
        both += 1
        if r["n_actions"] < t["actions"]:
            fewer += 1
        elif r["n_actions"] == t["actions"]:
            equal += 1
        else:
            more.append((r, t))
    solved = sum(r["status"] == "success" for r in have)
    lines = [
        f"Against TRLB ({ref['source']}, its own runs on the same {len(theirs)} instances, "
        f"{sum(t['solved'] for t in theirs.values())} solved): cdar `single` solved {solved}/{len(have)}; "
        f"on the {both} both solve, fewer actions on {fewer}, equal on {equal}, more on {len(more)} "
        f"({(fewer + equal) / both:.1%} at most TRLB's)."
        if both
        else "No instance solved by both."
    ]
    for r, t in more:
        lines.append(
            f"- D = {r['D']}, n = {r['n']}, k = {r['k']}: {r['n_actions']} actions vs TRLB {t['actions']}; "
            f"bound_factor {fmt(r['bound_factor'], '.3f')}, fall-back {r['fallback_used']}, "
            f"model lower bound {r['model_lower_bound']}"
        )
    return lines


def report_of(grid: str, out: Path):
    def report() -> str:
        rev, done = runlog.stored(out, key)
        recs = [done.get(key({**j, "rev": rev})) for j in jobs_of(grid)]
        have = [r for r in recs if r]
        lines = [
            f"Grid `{grid}`: {len(have)} of {len(recs)} runs stored, planning code `{rev}`; "
            f"{os.cpu_count()} cores, load average now {os.getloadavg()[0]:.1f}.",
            "",
        ]
        if grid in ("ordered", "large", "trlb"):
            metric = "n_actions" if grid == "trlb" else "mc_makespan"
            lines += [
                "| D | n | solved | fall-back | repairs (mean) | makespan / root bound | makespan / model bound "
                "| makespan / mc_lower_bound | model-optimal | median / max wall (s) | median CPU (s) |",
                "|---|---|---|---|---|---|---|---|---|---|---|",
            ]
            cells = sorted({(r["D"], r["n"]) for r in have})
            for D, n in cells:
                cell = [r for r in have if (r["D"], r["n"]) == (D, n)]
                ok = [r for r in cell if r["status"] == "success"]
                lines.append(
                    f"| {D} | {n} | {len(ok)}/{len(cell)} | {sum(bool(r['fallback_used']) for r in ok)} | "
                    f"{fmt(_mean([r['repairs'] for r in ok]))} | "
                    f"{fmt(_mean([r[metric] / r['root_bound'] for r in ok]), '.3f')} | "
                    f"{fmt(_mean([r[metric] / r['model_lower_bound'] for r in ok if r['model_lower_bound']]), '.3f')}"
                    " | "
                    f"{fmt(_mean([r[metric] / r['mc_lower_bound'] for r in ok if r['mc_lower_bound']]), '.3f')} | "
                    f"{sum(bool(r['model_optimal']) for r in ok)} | "
                    f"{fmt(statistics.median(r['wall'] for r in cell), '.2f')} / "
                    f"{fmt(max(r['wall'] for r in cell), '.1f')} | "
                    f"{fmt(statistics.median(r['cpu'] for r in cell), '.2f')} |"
                )
            if grid == "trlb":
                lines += ["", *trlb_comparison(have)]
        else:
            by_case: dict = {}
            for r in have:
                by_case.setdefault(r["case"], {})[r["planner"]] = r
            longer = []
            both = 0
            for i, c in sorted(by_case.items()):
                m = c.get("mchs")
                if not m or m["status"] != "success":
                    continue
                for other in ("greedy", "split"):
                    o = c.get(other)
                    if o and o["status"] == "success":
                        both += 1
                        if m["mc_makespan"] > o["mc_makespan"]:
                            longer.append((i, other, m, o))
            solved = {
                p: sum(1 for c in by_case.values() if c.get(p, {}).get("status") == "success")
                for p in ("mchs", "greedy", "split")
            }
            lb_ok = all(
                r["mc_makespan"] >= r["mc_lower_bound"]
                for r in have
                if r["status"] == "success" and r["mc_lower_bound"] is not None
            )
            lines += [
                f"Solved: {solved} of {len(by_case)} instances. Paired comparisons where both succeed: {both}.",
                f"Instances where an mchs success is longer than greedy's or split's: "
                f"{len({i for i, *_ in longer})} of {len(by_case)}.",
                f"mc_lower_bound at most every valid makespan: {lb_ok}.",
                "",
            ]
            for i, other, m, o in longer:
                lines.append(
                    f"- case {i} (n={m['n']}, D={m['D']}, rho={m['rho']}, {m['goal']}, seed {m['seed']}): "
                    f"mchs {m['mc_makespan']} vs {other} {o['mc_makespan']}; mchs fall-back "
                    f"{m['fallback_used']}, repairs {m['repairs']}, schedule {m['schedule_steps']}"
                )
        return "\n".join(lines)

    return report


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1].startswith("-"):
        raise SystemExit(f"usage: mchs_room.py GRID [--report] [--fresh] [--workers N]; grids: {', '.join(GRIDS)}")
    grid = sys.argv.pop(1)
    jobs_of(grid)  # an unknown grid stops here with the list of grids
    out = HERE / "out" / f"mchs_{grid}.jsonl"
    runlog.main(__doc__, out, runner(grid, out), report_of(grid, out))


if __name__ == "__main__":
    main()
