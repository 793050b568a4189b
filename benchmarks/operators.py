"""Partial-expansion successor selection: successors() + filter against selected_successors.

For each instance (``random_instance(n, D, rho, seed)``, ordered goal; by
default n = 20, 30, 40, D = 0.4, rho = 0.5, seeds 0..4) a plain partially
expanding A* (:func:`cdar.planners.search.astar`'s loop with Algorithm 1's h,
no cycle bound) runs for ``--expansions`` expansions and records every
expanded state with its g, counts and f. Both methods then do the work of
those expansions, keeping the children with ``g + 1 + h <= f`` and finding the
least f of the others:

* reference: every ``(step, next_state)`` of :func:`successors`, counts
  updated from the step (as ``astar`` does), then the test;
* selected: :meth:`cdar.planners.operators.OperatorTable.select` with the
  threshold f as ``keep`` (the table built once per instance, inside the
  timing).

The two results are checked equal. Per instance the fastest of ``--repeat``
timings of the whole batch is kept; the table gives per n the median over
seeds of reference / selected time, the mean time per expansion and the mean
children built / kept per expansion. Times are CPU-bound single-thread wall
times: the load average is printed before and after.

Usage::

    PYTHONPATH=. python benchmarks/operators.py [--n 20 30 40] [--seeds 5] [--expansions 300]
"""

from __future__ import annotations

import argparse
import heapq
import math
import os
import platform
import statistics
import subprocess
import time
from itertools import count

from cdar.generators import random_instance
from cdar.planners.actions import Problem, successors
from cdar.planners.heuristic import contribution_table, h_of_counts
from cdar.planners.operators import OperatorTable, filtered_successors


def popped_states(prob, table, limit):
    """``[(state, g, counts, f)]`` of the first ``limit`` expansions of a partially expanding A*."""
    start = prob.start_state()
    c = [0, 0, 0]
    for i, st in enumerate(start):
        for k in range(3):
            c[k] += table[i][st][k]
    c = tuple(c)
    tie = count()
    heap = [(h_of_counts(*c), 0, next(tie), start)]
    best_g, counts_of, goal, out = {start: 0}, {start: c}, prob.goal_state(), []
    while heap and len(out) < limit:
        f, neg_g, _, state = heapq.heappop(heap)
        g = -neg_g
        if g > best_g[state]:
            continue
        if state == goal:
            break
        c = counts_of[state]
        out.append((state, g, c, f))
        kept, later = reference(prob, table, state, g, c, f)
        for _step, nxt, c1 in kept:
            if best_g.get(nxt, math.inf) <= g + 1:
                continue
            best_g[nxt], counts_of[nxt] = g + 1, c1
            heapq.heappush(heap, (g + 1 + h_of_counts(*c1), -(g + 1), next(tie), nxt))
        if later < math.inf:
            heapq.heappush(heap, (later, neg_g, next(tie), state))
    return out


def reference(prob, table, state, g, counts, f):
    """What astar's plain inner loop does: build every successor, keep ``f1 <= f``, least other f1."""
    kept, later, _ = filtered_successors(
        prob, state, table, counts, f, lambda c0, c1, cs: g + 1 + h_of_counts(c0, c1, cs)
    )
    return kept, later


def run_reference(prob, table, states):
    return [reference(prob, table, s, g, c, f) for s, g, c, f in states]


def run_selected(prob, table, states):
    ops = OperatorTable(prob, table)
    out = []
    for s, g, c, f in states:
        g1 = g + 1

        def f_of(c0, c1, cs, g1=g1):
            return g1 + h_of_counts(c0, c1, cs)

        out.append(ops.select(s, c, f, f_of))  # keep = the number f: f_of(c) <= f
    return out


def best_time(fn, repeat):
    best, result = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t)
    return best, result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[20, 30, 40])
    ap.add_argument("--density", type=float, default=0.4)
    ap.add_argument("--overlap", type=float, default=0.5)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--expansions", type=int, default=300, help="A* expansions recorded per instance")
    ap.add_argument("--repeat", type=int, default=3, help="timings per batch; the fastest is kept")
    args = ap.parse_args(argv)
    try:
        rev = (
            subprocess.run(
                ["git", "rev-parse", "--short=12", "HEAD"],
                capture_output=True,
                text=True,
                cwd=os.path.dirname(os.path.abspath(__file__)),
            ).stdout.strip()
            or "?"
        )
    except OSError:
        rev = "?"
    print(
        f"git {rev}, {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"load average {os.getloadavg()[0]:.2f} at start"
    )
    print(
        f"D = {args.density}, rho = {args.overlap}, ordered goal, seeds 0..{args.seeds - 1}, "
        f"first {args.expansions} expansions of a plain partial-expansion A*, fastest of {args.repeat}\n"
    )
    print(
        "| n | expansions | children built / kept per expansion | reference (ms / exp.) "
        "| selected (ms / exp.) | speed-up: median (min-max) over seeds |"
    )
    print("|---|---|---|---|---|---|")
    for n in args.n:
        ups, n_exp, built, kept, t_ref, t_sel = [], 0, 0, 0, 0.0, 0.0
        for seed in range(args.seeds):
            prob = Problem.from_instance(random_instance(n, args.density, args.overlap, seed=seed))
            table = contribution_table(prob)
            states = popped_states(prob, table, args.expansions)
            tr, ref = best_time(
                lambda prob=prob, table=table, states=states: run_reference(prob, table, states), args.repeat
            )
            ts, sel = best_time(
                lambda prob=prob, table=table, states=states: run_selected(prob, table, states), args.repeat
            )
            assert sel == ref, f"selected_successors differs from the reference at n={n} seed={seed}"
            ups.append(tr / ts)
            n_exp += len(states)
            built += sum(1 for s, *_ in states for _ in successors(prob, s))
            kept += sum(len(k) for k, _ in ref)
            t_ref += tr
            t_sel += ts
        print(
            f"| {n} | {n_exp} | {built / n_exp:.0f} / {kept / n_exp:.1f} | {1e3 * t_ref / n_exp:.3f} "
            f"| {1e3 * t_sel / n_exp:.3f} | {statistics.median(ups):.1f}x ({min(ups):.1f}-{max(ups):.1f}) |",
            flush=True,
        )
    print(f"\nload average {os.getloadavg()[0]:.2f} at end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
