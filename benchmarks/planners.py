"""Planner benchmark: success, plan time and makespan on two instance suites.

    python benchmarks/planners.py                 # run (resumes), then print the report
    python benchmarks/planners.py --report        # only print the report from the stored runs
    python benchmarks/planners.py --fresh         # forget stored runs first

Suites:

* ``ordered``: random start, ordered goal, rho = 0.5, D in {0.2, 0.3, 0.4},
  n in {10, 20, 30, 40}, 20 seeds per cell; planners MCHS, Split, Greedy.
* ``trlb``: the vendored TRLB cells D in {0.3, 0.4, 0.5}, n in {10, ..., 50},
  10 instances per cell (start file k, goal file k + 1, k = 0, 2, ..., 18) on
  the 0.6 m square; Single and MCHS at rho = 1, MCHS and Greedy at rho = 0.5.

Each run has a 60 s budget. Cells of a row (same suite, D, rho) run in order
of n; a planner whose success rate in a cell is below 50% is dropped from the
row's larger cells. Runs are appended to ``benchmarks/out/planners.jsonl`` as
they finish, keyed by suite, cell, instance, planner and a fingerprint of the
planning code (:func:`runlog.planning_revision`), so a killed run resumes where
it stopped and runs of other planning code are recomputed, not reused. The
report is markdown; its latest output is committed in ``benchmarks/README.md``.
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
OUT = HERE / "out" / "planners.jsonl"
BUDGET = 60.0

ORDERED = {
    "D": (0.2, 0.3, 0.4),
    "n": (10, 20, 30, 40),
    "seeds": range(20),
    "rho": 0.5,
    "planners": ("mchs", "split", "greedy"),
}
TRLB = {
    "D": (0.3, 0.4, 0.5),
    "n": (10, 20, 30, 40, 50),
    "ks": range(0, 19, 2),
    "rows": ((1.0, ("single", "mchs")), (0.5, ("mchs", "greedy"))),
}

# TRLB (arc-l/TRLB, running-buffer minimisation, not action-optimal) on exactly these instances,
# 2-core machine, measured once side by side: (median plan time s, mean actions per object).
TRLB_REFERENCE = {
    (0.3, 10): (0.001, 1.04),
    (0.3, 20): (0.001, 1.08),
    (0.3, 30): (0.001, 1.05),
    (0.3, 40): (0.002, 1.02),
    (0.3, 50): (0.003, 1.06),
    (0.4, 10): (0.001, 1.15),
    (0.4, 20): (0.001, 1.08),
    (0.4, 30): (0.005, 1.13),
    (0.4, 40): (0.011, 1.17),
    (0.4, 50): (0.074, 1.19),
    (0.5, 10): (0.024, 1.63),
    (0.5, 20): (0.017, 1.43),
    (0.5, 30): (0.110, 1.52),
    (0.5, 40): (0.510, 1.35),
    (0.5, 50): (3.3, 1.42),
}


def make_instance(suite: str, D: float, n: int, rho: float, idx: int):
    from cdar.generators import random_instance, trlb_instance

    if suite == "ordered":
        return random_instance(n=n, density=D, overlap=rho, seed=idx)
    return trlb_instance(density=D, n=n, k=idx, overlap=rho)


def lower_bound(instance, single: bool) -> int:
    """Algorithm 1 plus the cycle bound at the start (one arm: objects plus cycle buffers)."""
    from cdar.planners.actions import Problem
    from cdar.planners.heuristic import BufferBound, cost_counts, h_of_counts

    prob = Problem.from_instance(instance, arms=(0,) if single else (0, 1))
    counts = cost_counts(prob, prob.start_state())
    extra = BufferBound(prob)(prob.start_state())
    return sum(counts) + extra if single else h_of_counts(*counts, extra=extra)


def run_one(job: dict) -> dict:
    """Plan one job in a worker process and return its record."""
    from cdar.planners import get_planner

    inst = make_instance(job["suite"], job["D"], job["n"], job["rho"], job["idx"])
    planner = get_planner(job["planner"])(time_limit=BUDGET)
    res = planner.solve(inst)
    rec = {
        **job,
        "status": res.status,
        "message": res.message[:200],
        "plan_time": res.plan_time,
        "lower_bound": lower_bound(inst, job["planner"] == "single"),
        **{k: res.metrics.get(k) for k in ("mc_makespan", "n_actions", "buffer_moves", "handoffs")},
        "fallback": res.stats.get("fallback_used"),
        "h_start": res.stats.get("h_start"),
    }
    return rec


def key(job: dict) -> tuple:
    return (job["suite"], job["D"], job["n"], job["rho"], job["idx"], job["planner"], job["rev"])


def rows():
    """(suite, D, rho, planners, ns, idxs) of every row of cells."""
    for D in ORDERED["D"]:
        yield "ordered", D, ORDERED["rho"], ORDERED["planners"], ORDERED["n"], list(ORDERED["seeds"])
    for rho, planners in TRLB["rows"]:
        for D in TRLB["D"]:
            yield "trlb", D, rho, planners, TRLB["n"], list(TRLB["ks"])


def run(workers: int) -> None:
    rev, done = runlog.stored(OUT, key)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers) as pool, OUT.open("a") as fh:
        # Rows run side by side; within a row the cells go in order of n so drops can apply.
        active = {(suite, D, rho): set(planners) for suite, D, rho, planners, _, _ in rows()}
        for step in range(max(len(ORDERED["n"]), len(TRLB["n"]))):
            jobs = []
            for suite, D, rho, _planners, ns, idxs in rows():
                if step >= len(ns):
                    continue
                n = ns[step]
                for p in sorted(active[(suite, D, rho)]):
                    for idx in idxs:
                        job = {"suite": suite, "D": D, "n": n, "rho": rho, "idx": idx, "planner": p, "rev": rev}
                        if key(job) not in done:
                            jobs.append(job)
            runlog.run_jobs(pool, run_one, jobs, done, key, fh, f"n-step {step + 1}", t0)
            for suite, D, rho, _planners, ns, idxs in rows():
                if step >= len(ns):
                    continue
                for p in list(active[(suite, D, rho)]):
                    recs = [
                        done.get(
                            key({"suite": suite, "D": D, "n": ns[step], "rho": rho, "idx": i, "planner": p, "rev": rev})
                        )
                        for i in idxs
                    ]
                    recs = [r for r in recs if r]
                    if recs and sum(r["status"] == "success" for r in recs) / len(recs) < 0.5:
                        active[(suite, D, rho)].discard(p)


def report() -> str:
    rev, done = runlog.stored(OUT, key)
    from cdar.results import code_version

    lines = [
        f"Sources `{rev}` (git `{code_version()[1]}`), {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, "
        f"budget {BUDGET:g} s per run.",
        "",
    ]
    for suite, D, rho, planners, ns, idxs in rows():
        lines += [
            f"### {suite}: D = {D}, rho = {rho}",
            "",
            "| n | planner | solved | median / p90 plan time (s) | mean makespan | makespan / lower bound "
            "| MCHS vs Greedy | MCHS vs Split | fall-back | note |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for n in ns:
            cell = {
                p: [
                    done.get(key({"suite": suite, "D": D, "n": n, "rho": rho, "idx": i, "planner": p, "rev": rev}))
                    for i in idxs
                ]
                for p in planners
            }
            for p in planners:
                recs = [r for r in cell[p] if r]
                if not recs:
                    lines.append(f"| {n} | {p} | dropped | | | | | | | |")
                    continue
                ok = [r for r in recs if r["status"] == "success"]
                times = [r["plan_time"] for r in recs]
                metric = "n_actions" if p == "single" else "mc_makespan"
                mk = [r[metric] for r in ok]
                ratio = [r[metric] / r["lower_bound"] for r in ok if r["lower_bound"]]
                vs = {}
                if p == "mchs":
                    for other in ("greedy", "split"):
                        pairs = [
                            (a, b)
                            for a, b in zip(cell["mchs"], cell.get(other, [None] * len(idxs)))
                            if a and b and a["status"] == b["status"] == "success"
                        ]
                        if pairs:
                            rel = statistics.mean(a["mc_makespan"] / b["mc_makespan"] for a, b in pairs)
                            worse = sum(a["mc_makespan"] > b["mc_makespan"] and not a["fallback"] for a, b in pairs)
                            vs[other] = f"{rel:.3f} ({worse} worse w/o fall-back)"
                fb = sum(1 for r in ok if r.get("fallback"))
                note = ""
                if suite == "trlb" and p == "single":
                    ref = TRLB_REFERENCE.get((D, n))
                    mine = statistics.mean(r["n_actions"] / n for r in ok) if ok else float("nan")
                    note = f"actions/object {mine:.2f} vs TRLB {ref[1]:.2f}; TRLB median {ref[0]:g} s" if ref else ""
                    if len(ok) < len(recs):
                        note += f"; solved {len(ok)} of {len(recs)}"
                lines.append(
                    f"| {n} | {p} | {len(ok)}/{len(recs)} | {fmt(statistics.median(times), '.3f')} / "
                    f"{fmt(pct(times, 0.9), '.3f')} | {fmt(statistics.mean(mk) if mk else None)} | "
                    f"{fmt(statistics.mean(ratio) if ratio else None, '.3f')} | {vs.get('greedy', '')} | "
                    f"{vs.get('split', '')} | {fb if p != 'greedy' else ''} | {note} |"
                )
        lines.append("")
    # MCHS at rho = 1 against the single-arm optimum on the same TRLB instances.
    ratios = []
    for D in TRLB["D"]:
        for n in TRLB["n"]:
            for k in TRLB["ks"]:
                m = done.get(
                    key({"suite": "trlb", "D": D, "n": n, "rho": 1.0, "idx": k, "planner": "mchs", "rev": rev})
                )
                s = done.get(
                    key({"suite": "trlb", "D": D, "n": n, "rho": 1.0, "idx": k, "planner": "single", "rev": rev})
                )
                if m and s and m["status"] == s["status"] == "success":
                    ratios.append(m["mc_makespan"] / s["n_actions"])
    if ratios:
        lines.append(
            f"MCHS MC makespan / single-arm actions at rho = 1 (TRLB, {len(ratios)} instances solved by both): "
            f"median {statistics.median(ratios):.3f}, max {max(ratios):.3f}."
        )
    return "\n".join(lines)


def main() -> None:
    runlog.main(__doc__, OUT, run, report)


if __name__ == "__main__":
    main()
