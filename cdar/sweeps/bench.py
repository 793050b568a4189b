"""What the benchmark report (``analysis/bench.py``) computes from the tables of the ``bench_*`` sweeps.

A benchmark table is a sweep table (:mod:`cdar.sweeps.store`) of one ``bench_*`` experiment.
The report reads the certificate columns of each row (``mc_lower_bound``, ``model_lower_bound``,
``bound_factor``, ``fallback_used``, ``repairs``...), the planning clocks (``plan_time`` wall,
``plan_cpu`` CPU), and two things the rows do not hold:

* the *root bound* (:func:`root_bound`): Algorithm 1 plus one buffer move per cyclic component
  that needs one, at the start; computed from each successful job's ``jobs/<key>/instance.json``;
* which code made the rows (:func:`code_revisions`): the table must come from one version of
  cdar's sources (``code_hash``), and the report says whether that is the code of this checkout.

>>> import pandas as pd
>>> df = pd.DataFrame({"code_hash": ["a1", "a1"], "git_rev": ["c0ffee", "c0ffee+dirty"]})
>>> print(code_revisions(df, current="a1")[0])
rows from code `a1` (git c0ffee: 1 rows, c0ffee+dirty: 1 rows), the code of this checkout
"""

from __future__ import annotations

import json
import statistics
from pathlib import Path
from typing import Any, Iterable, Optional, Sequence

import pandas as pd

from cdar.errors import CdarError

#: The config columns naming a case of the TRLB grid and of the random grid.
TRLB_KEY = ("instance.density", "instance.n", "instance.k")
CASE_KEY = ("instance.n", "instance.density", "instance.overlap", "instance.goal", "instance.seed")


class MixedRevisions(CdarError):
    """A benchmark table whose rows come from more than one version of cdar's sources."""


def root_bound(instance: Any, single: bool = False) -> int:
    """Algorithm 1 plus one buffer move per cyclic component that needs one, at the start.

    For two arms this is :func:`~cdar.planners.heuristic.h_of_counts` of the start's counts with
    the :class:`~cdar.planners.heuristic.BufferBound` as extra actions; for one arm (``single``)
    the number of actions it must take: every object's moves plus the buffer moves.

    >>> from cdar.catalog import load_instance_file
    >>> inst = load_instance_file("fig2_right")
    >>> root_bound(inst), root_bound(inst, single=True)
    (3, 7)
    """
    from cdar.planners.actions import Problem
    from cdar.planners.heuristic import BufferBound, cost_counts, h_of_counts

    prob = Problem.from_instance(instance, arms=(0,) if single else (0, 1))
    counts = cost_counts(prob, prob.start_state())
    extra = BufferBound(prob)(prob.start_state())
    return sum(counts) + extra if single else h_of_counts(*counts, extra=extra)


def with_root_bounds(df: pd.DataFrame, jobs: Path) -> pd.DataFrame:
    """``df`` with a ``root_bound`` column: :func:`root_bound` of each successful job's stored instance.

    ``jobs`` is the sweep folder's ``jobs/``; rows without a plan (or without their folder) get NaN.
    """
    from cdar.formats import load_instance

    bounds = []
    for key, planner, status in zip(df["job_key"], df["planner"], df["status"]):
        path = jobs / str(key) / "instance.json"
        ok = status == "success" and path.is_file()
        bounds.append(root_bound(load_instance(path), single=planner == "single") if ok else float("nan"))
    return df.assign(root_bound=bounds)


def geometry_free_steps(instance: Any, time_limit: float) -> Optional[int]:
    """The optimal MC makespan with no buffer room (buffers anywhere, free of geometry), or None when the
    exact search does not finish within ``time_limit`` seconds.

    This is the optimum of the plain action model, the schedule an exact search without buffer
    room returns: a plan that must place its buffers can be longer, never shorter.

    >>> from cdar.catalog import load_instance_file
    >>> geometry_free_steps(load_instance_file("fig2_right"), time_limit=10)
    3
    """
    from cdar.planners.base import Budget, BudgetExceeded
    from cdar.planners.mchs import StepScheduler

    try:
        return StepScheduler()(instance, Budget(time_limit)).length
    except BudgetExceeded:
        return None


def with_geometry_free(df: pd.DataFrame, jobs: Path, time_limit: float) -> pd.DataFrame:
    """``df`` with a ``geometry_free`` column: :func:`geometry_free_steps` of each successful two-arm job's
    stored instance (NaN for other rows and where the search did not finish in ``time_limit`` s)."""
    from cdar.formats import load_instance

    steps = []
    for key, planner, status in zip(df["job_key"], df["planner"], df["status"]):
        path = jobs / str(key) / "instance.json"
        found = None
        if status == "success" and planner != "single" and path.is_file():
            found = geometry_free_steps(load_instance(path), time_limit)
        steps.append(float("nan") if found is None else found)
    return df.assign(geometry_free=steps)


def code_revisions(df: pd.DataFrame, current: Optional[str] = None) -> tuple[str, bool]:
    """(a line naming the code its rows came from, whether that is one version of the sources).

    ``code_hash`` is the fingerprint of cdar's sources that ran a job (it keys the sweep's
    resume, so one sweep folder holds one); ``git_rev`` the commit, ``+dirty`` for local edits.
    ``current``: this checkout's fingerprint, to say whether the rows are of the code at hand.

    >>> df = pd.DataFrame({"code_hash": ["a1", "b2"], "git_rev": ["c0ffee", "deadbe"]})
    >>> code_revisions(df, current="b2")
    ('rows from 2 versions of the code: `a1` (git c0ffee, 1 rows), `b2` (git deadbe, 1 rows)', False)
    """
    hashes = df["code_hash"].fillna("?")
    revs = df["git_rev"].fillna("no git")
    if hashes.nunique() > 1:
        parts = [
            f"`{h}` (git {', '.join(sorted(set(revs[hashes == h])))}, {int((hashes == h).sum())} rows)"
            for h in sorted(hashes.unique())
        ]
        return f"rows from {hashes.nunique()} versions of the code: {', '.join(parts)}", False
    h = hashes.iloc[0] if len(hashes) else "?"
    counts = ", ".join(f"{r}: {n} rows" for r, n in sorted(revs.value_counts().items()))
    if current is None:
        where = ""
    elif current == h:
        where = ", the code of this checkout"
    else:
        where = f", NOT the code of this checkout (`{current}`): re-run the sweep to bring it up to date"
    return f"rows from code `{h}` (git {counts}){where}", True


def _mean(values: Iterable[float]) -> Optional[float]:
    xs = [float(x) for x in values if x is not None and x == x]
    return statistics.mean(xs) if xs else None


def fmt(x: Any, spec: str = ".3f") -> str:
    """A table cell: ``x`` formatted, or a dash for None and NaN.

    >>> fmt(1.23456), fmt(None), fmt(float("nan")), fmt(3, "d")
    ('1.235', '—', '—', '3')
    """
    return "—" if x is None or x != x else format(x, spec)


def metric_of(planner: str) -> str:
    """The plan length a planner minimises: actions for the single-arm planner, MC steps otherwise."""
    return "n_actions" if planner == "single" else "mc_makespan"


def _ratio(ok: pd.DataFrame, metric: str, bound: str) -> Optional[float]:
    have = ok[ok[bound].notna() & (ok[bound] > 0)]
    return _mean(have[metric] / have[bound])


def cell_table(df: pd.DataFrame) -> str:
    """Markdown: one row per (planner, D, n) cell of ``df`` (its ``root_bound`` column filled).

    Columns: solved; the fall-back's and the repairs' use; the mean of the plan length (actions
    for ``single``, MC steps otherwise) over the root bound, ``model_lower_bound`` and
    ``mc_lower_bound`` (over the solved runs); how many were proved optimal in the planner's model
    and the largest ``bound_factor``; median and max ``plan_time`` (wall), median ``plan_cpu``.
    With a ``geometry_free`` column (:func:`with_geometry_free`): the mean steps above the
    geometry-free optimum over the solved runs where it was found, and how many those were.
    """
    free = "geometry_free" in df.columns
    head = [
        "| planner | D | n | solved | fall-back | repairs (mean) | length / root bound | length / model bound "
        "| length / mc_lower_bound | model-optimal | bound_factor (max) | median / max plan time (s) "
        "| median CPU (s) |" + (" steps above geometry-free optimum (mean, of) |" if free else ""),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if free else ""),
    ]
    lines = []
    for (planner, D, n), cell in df.groupby(["planner", "instance.density", "instance.n"], sort=True):
        ok = cell[cell.status == "success"]
        metric = metric_of(str(planner))
        lines.append(
            f"| {planner} | {D:g} | {n} | {len(ok)}/{len(cell)} | {int(ok.fallback_used.fillna(False).sum())} | "
            f"{fmt(_mean(ok.repairs), '.2f')} | {fmt(_ratio(ok, metric, 'root_bound'))} | "
            f"{fmt(_ratio(ok, metric, 'model_lower_bound'))} | {fmt(_ratio(ok, metric, 'mc_lower_bound'))} | "
            f"{int(ok.model_optimal.fillna(False).sum())} | {fmt(ok.bound_factor.max())} | "
            f"{fmt(cell.plan_time.median(), '.2f')} / {fmt(cell.plan_time.max(), '.1f')} | "
            f"{fmt(cell.plan_cpu.median(), '.2f')} |" + (f" {_above(ok, metric)} |" if free else "")
        )
    return "\n".join(head + lines)


def _above(ok: pd.DataFrame, metric: str) -> str:
    have = ok[ok.geometry_free.notna()]
    return f"{fmt(_mean(have[metric] - have.geometry_free), '.2f')} ({len(have)})"


def configuration(df: pd.DataFrame) -> tuple[str, bool]:
    """(the planner configuration of the rows as overrides, whether there is exactly one).

    >>> df = pd.DataFrame({"planner": ["single"] * 2, "planner.anytime": [True, True], "planner.seed": [0, 0]})
    >>> configuration(df)
    ('planner=single planner.anytime=True planner.seed=0', True)
    """
    cols = ["planner", *sorted(c for c in df.columns if c.startswith("planner.") and c != "planner._target_")]
    texts: dict[str, None] = {}
    for row in df[cols].itertuples(index=False):
        texts[" ".join(f"{c}={_value(v)}" for c, v in zip(cols, row) if not _missing(v))] = None
    return "; ".join(texts), len(texts) == 1


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and v != v)


def _value(v: Any) -> str:
    """A config value as written in an override (a float column's whole numbers without ``.0``)."""
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e15:
        return str(int(v))
    return str(v)


def trlb_lines(df: pd.DataFrame, reference: dict) -> list[str]:
    """Instance by instance against TRLB's own runs on the same instances (``reference``, the JSON of
    ``benchmarks/trlb_reference.json``: ``source`` and ``runs`` of ``D``, ``n``, ``k``, ``solved``,
    ``actions``): solved counts, fewer / equal / more actions, and every instance with more, with
    its ``bound_factor``."""
    theirs = {(r["D"], r["n"], r["k"]): r for r in reference["runs"]}
    both, fewer, equal, more = 0, 0, 0, []
    records = df.to_dict("records")
    for r in records:
        t = theirs.get(_trlb_key(r))
        if r["status"] != "success" or not t or not t["solved"]:
            continue
        both += 1
        if r["n_actions"] < t["actions"]:
            fewer += 1
        elif r["n_actions"] == t["actions"]:
            equal += 1
        else:
            more.append((r, t))
    solved = sum(r["status"] == "success" for r in records)
    config, _ = configuration(df)
    lines = [
        f"Against TRLB ({reference['source']}, its own runs on the same {len(theirs)} instances, "
        f"{sum(bool(t['solved']) for t in theirs.values())} solved): cdar `{config}` solved "
        f"{solved}/{len(records)}; on the {both} both solve, fewer actions on {fewer}, equal on {equal}, "
        f"more on {len(more)} ({(fewer + equal) / both:.1%} at most TRLB's)."
        if both
        else f"Against TRLB: no instance solved by both (cdar solved {solved}/{len(records)})."
    ]
    for r, t in more:
        lines.append(
            f"- D = {r['instance.density']:g}, n = {r['instance.n']}, k = {r['instance.k']}: {r['n_actions']} "
            f"actions vs TRLB {t['actions']}; bound_factor {fmt(r['bound_factor'])}, fall-back "
            f"{r['fallback_used']}, model lower bound {r['model_lower_bound']}"
        )
    return lines


def case_text(r: dict) -> str:
    """A random case by its parameters, e.g. ``n=8, D=0.495, rho=0.2, random, seed 2657``."""
    return (
        f"n={r['instance.n']}, D={r['instance.density']:g}, rho={r['instance.overlap']:g}, "
        f"{r['instance.goal']}, seed {r['instance.seed']}"
    )


def longer_cases(
    df: pd.DataFrame, ours: str = "mchs", others: Sequence[str] = ("greedy", "split")
) -> tuple[dict[tuple, dict[str, dict]], list[tuple[str, dict, dict]], int]:
    """(the rows by case and planner, the (other, ours' row, other's row) where an ``ours`` success is longer
    in MC steps than another planner's success on the same case, the number of pairs both solved).

    >>> df = pd.DataFrame({"instance.n": [4] * 3, "instance.density": 0.2, "instance.overlap": 0.5,
    ...                    "instance.goal": "ordered", "instance.seed": 1, "planner": ["mchs", "greedy", "split"],
    ...                    "status": "success", "mc_makespan": [5, 4, 5]})
    >>> _, longer, pairs = longer_cases(df)
    >>> [(other, m["mc_makespan"], o["mc_makespan"]) for other, m, o in longer], pairs
    ([('greedy', 5, 4)], 2)
    """
    by_case: dict[tuple, dict[str, dict]] = {}
    for r in df.to_dict("records"):
        by_case.setdefault(tuple(r[k] for k in CASE_KEY), {})[r["planner"]] = r
    longer, pairs = [], 0
    for runs in by_case.values():
        m = runs.get(ours)
        if not m or m["status"] != "success":
            continue
        for other in others:
            o = runs.get(other)
            if o and o["status"] == "success":
                pairs += 1
                if m["mc_makespan"] > o["mc_makespan"]:
                    longer.append((other, m, o))
    return by_case, longer, pairs


def random_lines(df: pd.DataFrame, ours: str = "mchs", others: Sequence[str] = ("greedy", "split")) -> list[str]:
    """The random grid: solved per planner; the cases where an ``ours`` success is longer (MC steps) than
    another planner's success on the same instance (:func:`longer_cases`), each with its cause (fall-back,
    repairs, first schedule); and whether ``mc_lower_bound`` is at most every valid makespan."""
    by_case, longer, pairs = longer_cases(df, ours, others)
    solved = {p: sum(runs.get(p, {}).get("status") == "success" for runs in by_case.values()) for p in (ours, *others)}
    ok = df[(df.status == "success") & df.mc_lower_bound.notna()]
    lb_ok = bool((ok.mc_makespan >= ok.mc_lower_bound).all())
    cases = len({case_text(m) for _, m, _ in longer})
    lines = [
        f"Solved: {', '.join(f'{p} {k}' for p, k in solved.items())} of {len(by_case)} instances. "
        f"Paired comparisons where both succeed: {pairs}.",
        f"Instances where an {ours} success is longer than {' or '.join(others)}'s: {cases} of {len(by_case)} "
        f"({cases / max(1, len(by_case)):.1%}).",
        f"mc_lower_bound at most every valid makespan: {lb_ok}.",
    ]
    for other, m, o in longer:
        lines.append(
            f"- {case_text(m)}: {ours} {m['mc_makespan']} vs {other} {o['mc_makespan']}; {ours} fall-back "
            f"{m['fallback_used']}, repairs {m['repairs']}, schedule {m['schedule_steps']}"
        )
    return lines


def plan_time_line(df: pd.DataFrame) -> str:
    """One cell's plan time: solved, fall-backs, median wall and CPU time, the longest wall time."""
    ok = df[df.status == "success"]
    return (
        f"solved {len(ok)}/{len(df)} ({int(ok.fallback_used.fillna(False).sum())} with the fall-back); plan time "
        f"median wall {fmt(df.plan_time.median())} s, median CPU {fmt(df.plan_cpu.median())} s; "
        f"max wall {fmt(df.plan_time.max())} s"
    )


def load_reference(path: str | Path) -> dict:
    """TRLB's own runs (``benchmarks/trlb_reference.json``)."""
    return json.loads(Path(path).read_text())


def _verdict(ok: bool, text: str) -> str:
    return f"- {'met' if ok else 'MISSED'}: {text}"


def targets(experiment: str, df: pd.DataFrame, reference: Optional[dict] = None) -> list[str]:
    """The targets of a ``bench_mchs_*`` grid, each ``met`` or ``MISSED`` with its figure (none for other grids).

    ``df`` holds the grid's rows, ``root_bound`` filled where a grid's target divides by it.
    """
    ok = df[df.status == "success"]
    out: list[str] = []
    if experiment == "bench_mchs_ordered":
        out.append(_verdict(len(ok) == len(df), f"exact mchs solves 100 % ({len(ok)}/{len(df)})"))
        for n, cell in ok[ok["instance.density"].round(3) == 0.4].groupby("instance.n"):
            limit = 1.15 if n == 10 else 1.12
            r = _ratio(cell, "mc_makespan", "root_bound")
            out.append(
                _verdict(r is not None and r <= limit, f"D = 0.4, n = {n}: makespan / root bound {fmt(r)} <= {limit}")
            )
        worst = df.groupby(["instance.density", "instance.n"]).fallback_used.apply(lambda s: int(s.fillna(False).sum()))
        out.append(
            _verdict(bool((worst <= 2).all()), f"fall-back in at most 2 runs of each cell (most: {worst.max()})")
        )
    elif experiment == "bench_mchs_large":
        for n, cell in df.groupby("instance.n"):
            good = cell[cell.status == "success"]
            r = _ratio(good, "mc_makespan", "root_bound")
            share = len(good) / len(cell)
            out.append(_verdict(share >= 0.95, f"n = {n}: solved {len(good)}/{len(cell)} >= 95 %"))
            out.append(_verdict(r is not None and r <= 1.2, f"n = {n}: makespan / root bound {fmt(r)} <= 1.2"))
    elif experiment == "bench_mchs_cell":
        cpu = df.plan_cpu.median()
        out.append(_verdict(bool(cpu <= 0.2), f"median CPU time {fmt(cpu)} s <= 0.2 s (one run at a time)"))
    elif experiment == "bench_mchs_trlb":
        out.append(_verdict(len(ok) >= 74, f"solved {len(ok)}/{len(df)} >= 74/75"))
        if reference is not None:
            theirs = {(r["D"], r["n"], r["k"]): r for r in reference["runs"] if r["solved"]}
            pairs = [
                (r["n_actions"], theirs[k]["actions"]) for r in ok.to_dict("records") if (k := _trlb_key(r)) in theirs
            ]
            share = sum(a <= b for a, b in pairs) / len(pairs) if pairs else float("nan")
            out.append(
                _verdict(
                    share >= 0.95,
                    f"actions <= TRLB's on {fmt(100 * share, '.1f')} % of the {len(pairs)} both solve >= 95 %",
                )
            )
    elif experiment == "bench_mchs_random300":
        by_case, longer, _ = longer_cases(df)
        cases = len({case_text(m) for _, m, _ in longer})
        out.append(
            _verdict(
                cases <= 0.01 * len(by_case), f"mchs longer than greedy or split on {cases} of {len(by_case)} <= 1 %"
            )
        )
    return out


def _trlb_key(r: dict) -> tuple:
    return tuple(r[k] for k in TRLB_KEY)


#: TRLB (arc-l/TRLB, running-buffer minimisation, not action-optimal) on the instances of the
#: ``bench_planners_trlb`` grid (k = 0, 2, ..., 18 per cell), measured once side by side on the
#: 2-core machine: (D, n) -> (median plan time in s, mean actions per object).
TRLB_CELLS = {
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

#: The order of the planners in a table.
PLANNER_ORDER = ("single", "mchs", "split", "greedy", "fchs")

#: The config columns naming one instance of a planner-comparison grid (its ``k`` for TRLB's).
INSTANCE_KEY = ("instance.density", "instance.overlap", "instance.n", "instance.seed", "instance.k")


def _versus(cell: pd.DataFrame, other: str) -> str:
    """MCHS against ``other`` on the instances both solve: the mean makespan ratio and how many MCHS
    plans made without the fall-back are longer (``0.916 (0 worse w/o fall-back)``)."""
    keys = [k for k in INSTANCE_KEY if k in cell.columns]
    ok = cell[cell.status == "success"]
    pairs = ok[ok.planner == "mchs"].merge(ok[ok.planner == other], on=keys, suffixes=("", "_o"))
    if not len(pairs):
        return ""
    ratio = (pairs.mc_makespan / pairs.mc_makespan_o).mean()
    worse = int(((pairs.mc_makespan > pairs.mc_makespan_o) & ~pairs.fallback_used.fillna(False).astype(bool)).sum())
    return f"{ratio:.3f} ({worse} worse w/o fall-back)"


def planner_tables(df: pd.DataFrame, trlb_cells: Optional[dict] = None) -> list[str]:
    """Markdown: one table per (D, rho) of a planner-comparison grid, one row per (n, planner).

    Columns: solved; median / 90th-percentile plan time (wall); the mean plan length (actions for
    ``single``, MC steps otherwise) and its mean over the root bound (``df.root_bound``); MCHS
    against Greedy and Split (:func:`_versus`); fall-backs; for ``single`` on TRLB's instances, the
    actions per object beside TRLB's (``trlb_cells``, e.g. :data:`TRLB_CELLS`).
    """
    lines: list[str] = []
    for (D, rho), block in df.groupby(["instance.density", "instance.overlap"], sort=True):
        lines += [
            f"#### D = {D:g}, rho = {rho:g}",
            "",
            "| n | planner | solved | median / p90 plan time (s) | mean length | length / root bound "
            "| MCHS vs Greedy | MCHS vs Split | fall-back | note |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for n, cell in block.groupby("instance.n", sort=True):
            present = set(cell.planner)
            for planner in [p for p in PLANNER_ORDER if p in present] + sorted(present - set(PLANNER_ORDER)):
                runs = cell[cell.planner == planner]
                ok = runs[runs.status == "success"]
                metric = metric_of(planner)
                vs = {o: _versus(cell, o) for o in ("greedy", "split")} if planner == "mchs" else {}
                note = ""
                if planner == "single" and trlb_cells and (D, n) in trlb_cells:
                    t_time, t_actions = trlb_cells[(D, n)]
                    note = f"actions/object {fmt(_mean(ok.n_actions / n), '.2f')} vs TRLB {t_actions:.2f}; "
                    note += f"TRLB median {t_time:g} s"
                fallback = "" if planner == "greedy" else str(int(ok.fallback_used.fillna(False).sum()))
                lines.append(
                    f"| {n} | {planner} | {len(ok)}/{len(runs)} | {fmt(runs.plan_time.median())} / "
                    f"{fmt(runs.plan_time.quantile(0.9))} | {fmt(_mean(ok[metric]), '.2f')} | "
                    f"{fmt(_ratio(ok, metric, 'root_bound'))} | {vs.get('greedy', '')} | {vs.get('split', '')} | "
                    f"{fallback} | {note} |"
                )
        lines.append("")
    return lines


def halving_line(df: pd.DataFrame) -> Optional[str]:
    """MCHS's MC makespan over the single-arm planner's actions at rho = 1, on the instances both solve."""
    keys = [k for k in INSTANCE_KEY if k in df.columns]
    ok = df[(df.status == "success") & (df["instance.overlap"] == 1.0)]
    pairs = ok[ok.planner == "mchs"].merge(ok[ok.planner == "single"], on=keys, suffixes=("", "_s"))
    if not len(pairs):
        return None
    ratio = pairs.mc_makespan / pairs.n_actions_s
    return (
        f"MCHS MC makespan / single-arm actions at rho = 1 ({len(pairs)} instances solved by both): "
        f"median {ratio.median():.3f}, max {ratio.max():.3f}."
    )
