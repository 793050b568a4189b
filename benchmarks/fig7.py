"""FCHS against MCHS as in the paper's Fig. 7: success, plan time and FC makespan.

    python benchmarks/fig7.py                 # run (resumes), then print the report
    python benchmarks/fig7.py --report        # only print the report from the stored runs
    python benchmarks/fig7.py --fresh         # forget stored runs first

Cells: random start, ordered goal, rho = 0.5, D = 0.3, n in {5, 10, 15, 20},
20 seeds, 60 s budget per run (the paper's Fig. 7 setting, with cdar's budget
of the planner benchmark). MCHS plans are timed by ``fc_schedule`` with the
default FC model; FCHS optimises that same model. Cells run in order of n; a
planner whose success rate in a cell is below 50% is dropped from the larger
cells. Afterwards every FCHS run at n <= 10 that did not succeed within 60 s
is run again with 300 s (the target: FCHS solves 100% at n <= 10
within 300 s).

Runs are appended to ``benchmarks/out/fig7.jsonl`` as they finish, keyed by
cell, seed, planner, budget and a fingerprint of the planning code (the
modules a plan depends on), so a killed run resumes and runs of other planning
code are recomputed. The report is markdown; its latest output is committed in
``benchmarks/README.md``.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import runlog
from runlog import fmt, pct

HERE = Path(__file__).resolve().parent
OUT = HERE / "out" / "fig7.jsonl"
BUDGET, RETRY_BUDGET = 60.0, 300.0
CELLS = {"D": 0.3, "rho": 0.5, "n": (5, 10, 15, 20), "seeds": range(20), "planners": ("mchs", "fchs")}


def run_one(job: dict) -> dict:
    """Plan one job in a worker process and return its record."""
    from cdar.generators import random_instance
    from cdar.planners import get_planner
    from cdar.timing import FCParams, fc_schedule

    inst = random_instance(n=job["n"], density=CELLS["D"], overlap=CELLS["rho"], seed=job["seed"])
    res = get_planner(job["planner"])(time_limit=job["budget"]).solve(inst)
    fc = fc_schedule(inst, res.plan, FCParams())[1] if res.plan is not None else None
    return {
        **job,
        "status": res.status,
        "message": res.message[:200],
        "plan_time": res.plan_time,
        "fc_makespan": fc,
        "buffer_moves": res.metrics.get("buffer_moves"),
        "handoffs": res.metrics.get("handoffs"),
        "n_actions": res.metrics.get("n_actions"),
        "fallback": res.stats.get("fallback_used"),
        "h_start": res.stats.get("h_start"),
        "expanded": res.stats.get("expanded"),
        "attempts": res.stats.get("fchs_attempts"),
    }


def key(job: dict) -> tuple:
    return (job["n"], job["seed"], job["planner"], job["budget"], job["rev"])


def run(workers: int) -> None:
    rev, done = runlog.stored(OUT, key)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    active = set(CELLS["planners"])
    with ProcessPoolExecutor(max_workers=workers) as pool, OUT.open("a") as fh:
        for n in CELLS["n"]:
            jobs = [
                {"n": n, "seed": s, "planner": p, "budget": BUDGET, "rev": rev}
                for p in sorted(active)
                for s in CELLS["seeds"]
            ]
            runlog.run_jobs(pool, run_one, [j for j in jobs if key(j) not in done], done, key, fh, f"n={n}", t0)
            for p in list(active):
                recs = [done[key(j)] for j in jobs if j["planner"] == p]
                if sum(r["status"] == "success" for r in recs) / len(recs) < 0.5:
                    active.discard(p)
        retry = [
            {"n": n, "seed": s, "planner": "fchs", "budget": RETRY_BUDGET, "rev": rev}
            for n in CELLS["n"]
            if n <= 10
            for s in CELLS["seeds"]
            if done.get(key({"n": n, "seed": s, "planner": "fchs", "budget": BUDGET, "rev": rev}), {}).get("status")
            != "success"
        ]
        runlog.run_jobs(
            pool, run_one, [j for j in retry if key(j) not in done], done, key, fh, "FCHS retries at 300 s", t0
        )


def report() -> str:
    from cdar.results import code_version

    rev, done = runlog.stored(OUT, key)
    lines = [
        f"Planning code `{rev}` (git `{code_version()[1]}`), {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, budget {BUDGET:g} s per run; rho = {CELLS['rho']}, "
        f"D = {CELLS['D']}, ordered goals, {len(CELLS['seeds'])} seeds per n.",
        "",
        "| n | planner | solved | median / p90 plan time (s) | mean FC makespan (s) | buffer moves (mean) "
        "| fall-back |",
        "|---|---|---|---|---|---|---|",
    ]
    for n in CELLS["n"]:
        for p in CELLS["planners"]:
            recs = [
                done.get(key({"n": n, "seed": s, "planner": p, "budget": BUDGET, "rev": rev})) for s in CELLS["seeds"]
            ]
            recs = [r for r in recs if r]
            if not recs:
                lines.append(f"| {n} | {p} | dropped | | | | |")
                continue
            ok = [r for r in recs if r["status"] == "success"]
            times = [r["plan_time"] for r in recs]
            lines.append(
                f"| {n} | {p} | {len(ok)}/{len(recs)} | {fmt(statistics.median(times), '.3f')} / "
                f"{fmt(pct(times, 0.9), '.3f')} | "
                f"{fmt(statistics.mean(r['fc_makespan'] for r in ok) if ok else None)} | "
                f"{fmt(statistics.mean(r['buffer_moves'] for r in ok) if ok else None)} | "
                f"{sum(1 for r in ok if r.get('fallback'))} |"
            )
    lines += [
        "",
        "FCHS against MCHS on the instances both solved (same seed): FC makespan ratio FCHS / MCHS and "
        "plan-time ratio.",
        "",
        "| n | both solved | of them without buffer moves | FCHS faster / equal / slower there "
        "| mean FC ratio there | mean FC ratio, all | median plan-time ratio |",
        "|---|---|---|---|---|---|---|",
    ]
    for n in CELLS["n"]:
        pairs = []
        for s in CELLS["seeds"]:
            a = done.get(key({"n": n, "seed": s, "planner": "fchs", "budget": BUDGET, "rev": rev}))
            b = done.get(key({"n": n, "seed": s, "planner": "mchs", "budget": BUDGET, "rev": rev}))
            if a and b and a["status"] == b["status"] == "success":
                pairs.append((a, b))
        if not pairs:
            lines.append(f"| {n} | 0 | | | | | |")
            continue
        free = [(a, b) for a, b in pairs if a["buffer_moves"] == 0 and b["buffer_moves"] == 0]
        tol = 1e-9
        win = sum(a["fc_makespan"] < b["fc_makespan"] - tol * b["fc_makespan"] for a, b in free)
        lose = sum(a["fc_makespan"] > b["fc_makespan"] + tol * b["fc_makespan"] for a, b in free)
        ratio_free = statistics.mean(a["fc_makespan"] / b["fc_makespan"] for a, b in free) if free else None
        ratio_all = statistics.mean(a["fc_makespan"] / b["fc_makespan"] for a, b in pairs)
        tratio = statistics.median(a["plan_time"] / max(b["plan_time"], 1e-4) for a, b in pairs)
        lines.append(
            f"| {n} | {len(pairs)} | {len(free)} | {win} / {len(free) - win - lose} / {lose} | "
            f"{fmt(ratio_free, '.3f')} | {ratio_all:.3f} | {tratio:.0f}x |"
        )
    retries = [r for r in done.values() if r["budget"] == RETRY_BUDGET]
    lines.append("")
    if retries:
        solved = sum(r["status"] == "success" for r in retries)
        lines.append(
            f"FCHS runs at n <= 10 that failed within {BUDGET:g} s, re-run with {RETRY_BUDGET:g} s: "
            f"{solved} of {len(retries)} solved ("
            + ", ".join(
                f"n={r['n']} seed {r['seed']}: {r['status']} in {r['plan_time']:.0f} s"
                for r in sorted(retries, key=lambda r: (r["n"], r["seed"]))
            )
            + ")."
        )
    else:
        lines.append(f"Every FCHS run at n <= 10 succeeded within {BUDGET:g} s (no 300 s re-runs needed).")
    return "\n".join(lines)


def main() -> None:
    runlog.main(__doc__, OUT, run, report)


if __name__ == "__main__":
    main()
