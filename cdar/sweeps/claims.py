"""The paper's claims of Sec. VI checked against sweep tables, one experiment and one cell at a time.

Each claim belongs to one of the paper's figures and is read from one experiment of that figure
(an experiment is named after it: ``fig8``, ``fig8_small``, ``fig8_<anything>``): rows of two
experiments are never pooled, and two experiments of one figure in the input are refused
(:class:`PooledExperiments`), as are rows of one experiment made by different code. A claim is
checked per cell of the experiment's grid (each n, each density D, each overlap rho), never over
cells pooled together.

A comparison (MCHS against Greedy, say) is given paired (over the instances both planners solved)
and unpaired (each planner's mean over the runs it solved, as the figures plot them), each with
its 95 % bootstrap interval (:mod:`cdar.sweeps.stats`) and the success counts. Agreement is read
from the paired interval: a claimed value (or range) agrees when the interval holds (or overlaps)
it; a claimed direction agrees when the interval lies on its side of zero, and is *not resolved*
when the interval spans zero. The cause
column says why a cell does not agree, from the data (too few instances, an interval too wide,
one planner failing on the hard instances) and from the experiment's protocol against the paper's
(executor, planning budget, instances per point).

>>> figure_of("fig8_small"), figure_of("fig11"), figure_of("bench_fchs")
('fig8', 'fig11', None)
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import pandas as pd

from cdar.errors import CdarError
from cdar.sweeps.stats import compare, mean_ci, one_table, search_stopped

#: The paper's protocol (Sec. VI): PyBullet execution, 300 s per instance, 20 instances per point.
PAPER_EXECUTOR = "pybullet"
PAPER_BUDGET = 300.0
PAPER_INSTANCES = 20
FIGURES = ("fig7", "fig8", "fig9", "fig11")
#: Causes known from measurements outside the sweep tables, per claim id.
KNOWN_CAUSES = {
    "fig11-exec": "not the durations: the same plans save 26-37 % under the paper's t_g = t_r = t_h = t_d, "
    "the UR5e's durations and each change alone (fig11_durations, kinematic executor, 20 seeds per n), "
    "45-49 % without the arms' conflicts, and 23-26 % with the kinematic executor's conflicts calibrated to "
    "PyBullet (executor=kinematic_ur5e), as in PyBullet",
}


class PooledExperiments(CdarError):
    """The input would make one claim from rows of different experiments (or different code)."""


def figure_of(experiment: str) -> Optional[str]:
    """The paper figure an experiment reproduces, from its name (``fig9_small`` -> ``fig9``), or None."""
    m = re.fullmatch(r"(fig\d+)(_.*)?", str(experiment))
    return m.group(1) if m and m.group(1) in FIGURES else None


def experiments_by_figure(tables: dict[str, pd.DataFrame]) -> tuple[dict[str, tuple[str, pd.DataFrame]], list[str]]:
    """``{figure: (experiment, rows)}`` from ``{path: table}``, and notes on rows that no claim reads.

    Raises :class:`PooledExperiments` when two experiments (or two tables of one experiment) would
    answer one figure's claims, and when one experiment's rows come from more than one version of
    cdar's sources.
    """
    found: dict[str, tuple[str, str, pd.DataFrame]] = {}
    notes = []
    for path, df in tables.items():
        for experiment, rows in df.groupby("experiment", sort=True):
            fig = figure_of(experiment)
            if fig is None:
                notes.append(
                    f"{path}: experiment {experiment} reproduces none of {', '.join(FIGURES)}; no claim reads it"
                )
                continue
            if fig in found:
                other, other_path, _ = found[fig]
                raise PooledExperiments(
                    f"{other} ({other_path}) and {experiment} ({path}) are both {fig} experiments: "
                    "a claim is made from one experiment, never from rows of two; pass one table per figure"
                )
            hashes = rows["code_hash"].dropna().unique() if "code_hash" in rows else []
            if len(hashes) > 1:
                raise PooledExperiments(
                    f"{path}: experiment {experiment} holds rows of {len(hashes)} versions of the code "
                    f"({', '.join(sorted(hashes))}): run the sweep again so that one version made them all"
                )
            # the realised density differs from the grid's value in its last digits: cells by the grid value
            rows = rows.assign(density=rows["density"].round(3), overlap=rows["overlap"].round(3))
            _one_row_per_instance(path, str(experiment), rows)
            found[fig] = (str(experiment), path, rows)
    return {fig: (exp, rows) for fig, (exp, _, rows) in found.items()}, notes


#: The columns that name one planner's run on one instance of a figure's grid.
RUN_KEY = ("planner", "instance_kind", "n", "density", "overlap", "goal", "width", "height", "seed")


def _one_row_per_instance(path: str, experiment: str, rows: pd.DataFrame) -> None:
    """Raise :class:`PooledExperiments` where ``rows`` hold several runs of one planner on one instance
    (an experiment that varies something else too, e.g. the FC durations), naming what differs."""
    key = [c for c in RUN_KEY if c in rows]
    repeated = rows[rows.duplicated(key, keep=False)]
    if not len(repeated):
        return
    differ = [
        c
        for c in rows.columns
        if (c == "tag" or c.split(".")[0] in ("fc", "planner", "executor"))
        and repeated.groupby(key, dropna=False)[c].nunique(dropna=False).gt(1).any()
    ]
    raise PooledExperiments(
        f"{path}: experiment {experiment} runs each planner on each instance more than once "
        f"(the runs differ in {', '.join(differ) or 'their configuration'}): a claim reads one run per "
        "planner and instance; give it the figure's own experiment"
    )


def protocol(df: pd.DataFrame) -> dict[str, object]:
    """What of the paper's protocol an experiment's rows differ in: executor, budget, instances per cell."""
    executors = sorted(df["executor"].dropna().astype(str).unique()) if "executor" in df else []
    budgets = sorted(df["planner.time_limit"].dropna().unique()) if "planner.time_limit" in df else []
    cells = [c for c in ("planner", "n", "density", "overlap") if c in df]
    per_cell = int(df.groupby(cells).size().max()) if cells and len(df) else 0
    return {"executor": ", ".join(executors) or "none", "budget": budgets, "instances": per_cell}


def protocol_line(experiment: str, df: pd.DataFrame) -> str:
    """One sentence: the experiment's rows and how its protocol differs from the paper's."""
    p = protocol(df)
    ns = sorted(df["n"].dropna().astype(int).unique().tolist()) if "n" in df else []
    budget = ", ".join(f"{b:g}" for b in p["budget"]) or "?"
    return (
        f"{experiment}: {len(df)} runs, n = {ns}, {p['instances']} instances per point (paper: {PAPER_INSTANCES}), "
        f"executor {p['executor']} (paper: PyBullet), planning budget {budget} s (paper: {PAPER_BUDGET:g} s)"
    )


def _protocol_causes(df: pd.DataFrame) -> list[str]:
    p = protocol(df)
    out = []
    if p["instances"] < PAPER_INSTANCES:
        out.append(f"{p['instances']} instances per point (paper: {PAPER_INSTANCES})")
    if p["executor"] != PAPER_EXECUTOR:
        out.append(f"executor {p['executor']} (paper: PyBullet)")
    if p["budget"] and max(p["budget"]) < PAPER_BUDGET:
        out.append(f"budget {max(p['budget']):g} s (paper: {PAPER_BUDGET:g} s)")
    return out


# -- formatting ------------------------------------------------------------
def pct(v: float, lo: float = np.nan, hi: float = np.nan) -> str:
    """``"39.0% [27.1, 50.6]"`` (no interval where there is none), ``"n/a"`` for NaN.

    >>> pct(0.39, 0.271, 0.506), pct(0.5), pct(float("nan"))
    ('39.0% [27.1, 50.6]', '50.0%', 'n/a')
    """
    if v is None or not np.isfinite(v):
        return "n/a"
    text = f"{100 * v:.1f}%"
    return text + (f" [{100 * lo:.1f}, {100 * hi:.1f}]" if np.isfinite(lo) and np.isfinite(hi) else "")


def times(v: float, lo: float = np.nan, hi: float = np.nan) -> str:
    """``"x2.10 [1.50, 3.00]"``: a ratio, with its interval where there is one."""
    if v is None or not np.isfinite(v):
        return "n/a"
    return f"x{v:.2f}" + (f" [{lo:.2f}, {hi:.2f}]" if np.isfinite(lo) and np.isfinite(hi) else "")


def _cell_text(row: dict, keys: list[str]) -> str:
    names = {"density": "D", "overlap": "rho", "n": "n"}
    return ", ".join(f"{names.get(k, k)} = {float(row[k]):g}" for k in keys if k in row)


# -- verdicts --------------------------------------------------------------
def _side(lo: float, hi: float, sign: int) -> str:
    """Agreement with a claimed direction (sign +1: above zero) from an interval."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "not resolved (no interval)"
    if lo == hi == 0:
        return "no (equal on every instance)"
    if (lo > 0 and sign > 0) or (hi < 0 and sign < 0):
        return "yes"
    if (hi < 0 and sign > 0) or (lo > 0 and sign < 0):
        return "no"
    return "not resolved (interval spans 0)"


def _value(lo: float, hi: float, low: float, high: float) -> str:
    """Agreement with a claimed value, or range [low, high], from an interval."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "not resolved (no interval)"
    if hi < low:
        return "no (cdar lower)"
    if lo > high:
        return "no (cdar higher)"
    return "yes"


@dataclass
class Claim:
    """One claim of the paper: what is compared, in which metric, and what the paper says."""

    id: str
    figure: str
    text: str
    paper: str
    metric: str
    a: object  # the group the claim is about (a planner, or an overlap ratio)
    b: object  # the group it is compared with
    column: str = "planner"
    by: tuple = ("density", "overlap", "n")
    kind: str = "saving"  # "saving": 1 - mean(a) / mean(b); "ratio": mean(a) / mean(b)
    sign: int = 1  # the claimed direction of the saving (or of ratio - 1)
    value: Optional[tuple[float, float]] = None  # a claimed value (low, high) instead of a direction
    where: Optional[Callable[[pd.DataFrame], pd.DataFrame]] = None  # the cells the claim is about


def _exec_metric(df: pd.DataFrame) -> str:
    return "exec_time" if "exec_time" in df and df["exec_time"].notna().any() else "fc_makespan"


def _rho_ends(df: pd.DataFrame) -> tuple[float, float]:
    rhos = sorted(df["overlap"].round(3).unique()) if len(df) else [np.nan]
    return rhos[-1], rhos[0]


def claims_of(figure: str, df: pd.DataFrame) -> list[Claim]:
    """The claims of ``figure`` as they apply to the experiment ``df`` (execution time, or the FC
    makespan standing in for it when the table has no executor's times)."""
    t = _exec_metric(df)
    if figure == "fig7":
        return [
            Claim(
                "fig7-exec",
                figure,
                "FCHS plans execute slightly faster than MCHS plans",
                "FCHS slightly faster",
                t,
                "fchs",
                "mchs",
            ),
            Claim(
                "fig7-plan",
                figure,
                "FCHS takes much more planning time than MCHS",
                "FCHS much slower",
                "plan_time",
                "fchs",
                "mchs",
                kind="ratio",
                sign=1,
            ),
        ]
    if figure == "fig8":
        half = lambda d: d[d["overlap"].round(3) == 0.5]  # noqa: E731
        cell = lambda d: d[(d["overlap"].round(3) == 0.5) & (d["density"].round(3) == 0.4) & (d["n"] == 20)]  # noqa: E731
        return [
            Claim(
                "fig8-split",
                figure,
                "MCHS saves up to 10% execution time against Single-MCHS-Split",
                "up to 10% (read as 0-10%)",
                t,
                "mchs",
                "split",
                value=(0.0, 0.10),
                where=half,
            ),
            Claim(
                "fig8-greedy",
                figure,
                "MCHS plans execute faster than Greedy's",
                "MCHS faster",
                t,
                "mchs",
                "greedy",
                where=half,
            ),
            Claim(
                "fig8-greedy-20",
                figure,
                "n = 20, D = 0.4: MCHS plans execute 35% faster than Greedy's",
                "35%",
                t,
                "mchs",
                "greedy",
                value=(0.35, 0.35),
                where=cell,
            ),
            Claim(
                "fig8-buffers",
                figure,
                "Greedy makes more buffer moves than MCHS",
                "Greedy more",
                "buffer_moves",
                "mchs",
                "greedy",
                where=half,
            ),
        ]
    if figure == "fig9":
        hi, lo = _rho_ends(one_table(df[df["planner"] == "mchs"])[0])
        keep = lambda d: one_table(d[d["planner"] == "mchs"])[0]  # noqa: E731
        common = dict(column="overlap", by=("density", "n"), where=keep)
        return [
            Claim(
                "fig9-handoffs", figure, f"rho {lo:g} -> {hi:g}: fewer handoffs", "fewer", "handoffs", hi, lo, **common
            ),
            Claim(
                "fig9-steps",
                figure,
                f"rho {lo:g} -> {hi:g}: fewer action steps",
                "fewer",
                "mc_makespan",
                hi,
                lo,
                **common,
            ),
            Claim(
                "fig9-conflicts",
                figure,
                f"rho {lo:g} -> {hi:g}: larger conflict proportion",
                "larger",
                "conflict_proportion",
                hi,
                lo,
                kind="ratio",
                **common,
            ),
        ]
    if figure == "fig11":
        full = lambda d: d[d["overlap"].round(3) == 1.0]  # noqa: E731
        return [
            Claim(
                "fig11-steps",
                figure,
                "rho = 1: MCHS saves 50% of the single-arm plan's action steps",
                "50%",
                "mc_makespan",
                "mchs",
                "single",
                value=(0.5, 0.5),
                where=full,
            ),
            Claim(
                "fig11-exec",
                figure,
                "rho = 1: MCHS plans execute about 10% faster than single-arm plans",
                "about 10% (read as 8-12%)",
                t,
                "mchs",
                "single",
                value=(0.08, 0.12),
                where=full,
            ),
        ]
    return []


def _compare_rows(claim: Claim, experiment: str, df: pd.DataFrame) -> list[dict]:
    sub = claim.where(df) if claim.where else df
    base = dict(claim=claim.text, figure=claim.figure, experiment=experiment, metric=claim.metric, paper=claim.paper)
    if claim.metric not in df or not df[claim.metric].notna().any():
        return [dict(base, cell="", agreement="n/a", cause=f"needs {claim.metric} (run with an executor)")]
    if not len(sub):
        return [dict(base, cell="", agreement="n/a", cause=f"{experiment} has no cell this claim is about")]
    c = compare(sub, claim.metric, claim.a, claim.b, by=list(claim.by), column=claim.column)
    if not len(c):
        return [dict(base, cell="", agreement="n/a", cause=f"no cell with runs of both {claim.a} and {claim.b}")]
    rows = []
    protocol_causes = _protocol_causes(df)
    for r in c.to_dict("records"):
        ratio = claim.kind == "ratio"
        fmt = (lambda v, lo, hi: times(1 - v, 1 - hi, 1 - lo)) if ratio else pct
        paired = fmt(r["paired_saving"], r["paired_lo"], r["paired_hi"])
        unpaired = fmt(r["unpaired_saving"], r["unpaired_lo"], r["unpaired_hi"])
        # a ratio's claimed direction is ratio > 1, i.e. saving < 0
        lo, hi, sign = r["paired_lo"], r["paired_hi"], -claim.sign if ratio else claim.sign
        if claim.value:
            verdict = _value(lo, hi, *claim.value)
        else:
            verdict = _side(lo, hi, sign)
        causes = []
        if verdict != "yes":
            if r["pairs"] < 2:
                causes.append(f"{int(r['pairs'])} instance(s) solved by both")
            elif verdict.startswith("not resolved") and np.isfinite(hi - lo) and hi > lo:
                causes.append(f"interval {100 * (hi - lo):.0f} points wide over {int(r['pairs'])} pairs")
            if claim.metric == "fc_makespan":
                causes.append("FC makespan stands in for execution time (no executor ran)")
            if claim.id in KNOWN_CAUSES:
                causes.append(KNOWN_CAUSES[claim.id])
            causes += protocol_causes
        if r["ok_b"] < r["runs_b"] or r["ok_a"] < r["runs_a"]:
            failed = [
                f"{g} failed {int(r[f'runs_{k}'] - r[f'ok_{k}'])}"
                for g, k in ((claim.a, "a"), (claim.b, "b"))
                if r[f"ok_{k}"] < r[f"runs_{k}"]
            ]
            causes.append(f"{', '.join(map(str, failed))}: the unpaired means are over different instances")
        rows.append(
            dict(
                base,
                cell=_cell_text(r, list(claim.by)),
                compared=f"{claim.a} vs {claim.b}",
                solved=f"{int(r['ok_a'])}/{int(r['runs_a'])} vs {int(r['ok_b'])}/{int(r['runs_b'])}",
                pairs=int(r["pairs"]),
                paired=paired,
                unpaired=unpaired,
                agreement=verdict,
                cause="; ".join(causes),
                **{
                    k: r[k]
                    for k in (
                        "paired_saving",
                        "paired_lo",
                        "paired_hi",
                        "unpaired_saving",
                        "unpaired_lo",
                        "unpaired_hi",
                    )
                },
            )
        )
    return rows


def _failure_rows(experiment: str, df: pd.DataFrame) -> list[dict]:
    """Fig. 7: FCHS is more prone to planning failure: success counts per n (no interval: counts),
    and where FCHS planned as often as MCHS, how many of its searches the budget or the memory bound
    stopped (:func:`~cdar.sweeps.stats.search_stopped`)."""
    rows = []
    half = df[df["planner"].isin(["fchs", "mchs"])]
    for (d, rho, n), g in half.groupby(["density", "overlap", "n"]):
        k = {p: int((g[g.planner == p].status == "success").sum()) for p in ("fchs", "mchs")}
        total = {p: int((g.planner == p).sum()) for p in ("fchs", "mchs")}
        if not total["fchs"] or not total["mchs"]:
            continue
        verdict = "yes" if k["fchs"] / total["fchs"] < k["mchs"] / total["mchs"] else "no (FCHS fails no more)"
        causes = [] if verdict == "yes" else _protocol_causes(df)
        fchs = g[g.planner == "fchs"]
        stopped = int(search_stopped(fchs).sum())
        if verdict != "yes" and stopped:
            causes.append(
                f"FCHS keeps its best plan when its search is stopped: the budget or the memory bound stopped "
                f"{stopped} of its {total['fchs']} searches"
            )
        rows.append(
            dict(
                claim="FCHS fails to plan more often than MCHS",
                figure="fig7",
                experiment=experiment,
                metric="status",
                paper="FCHS more failures",
                cell=_cell_text({"density": d, "overlap": rho, "n": n}, ["density", "overlap", "n"]),
                compared="fchs vs mchs",
                solved=f"{k['fchs']}/{total['fchs']} vs {k['mchs']}/{total['mchs']}",
                agreement=verdict,
                cause="; ".join(causes),
            )
        )
    return rows


def _yield_rows(experiment: str, df: pd.DataFrame) -> list[dict]:
    """Fig. 11: each arm yields about 18% of the time: MCHS's conflict proportion per n."""
    base = dict(
        claim="rho = 1: each arm yields about 18% of the execution time",
        figure="fig11",
        experiment=experiment,
        metric="conflict_proportion",
        paper="about 18% (read as 16-20%)",
    )
    if "conflict_proportion" not in df or not df["conflict_proportion"].notna().any():
        return [dict(base, cell="", agreement="n/a", cause="needs conflict_proportion (run with an executor)")]
    rows = []
    ok = df[(df.planner == "mchs") & (df.overlap.round(3) == 1.0)]
    for (d, n), g in ok.groupby(["density", "n"]):
        vals = g[g.status == "success"]["conflict_proportion"].dropna()
        lo, hi = mean_ci(vals)
        verdict = _value(lo, hi, 0.16, 0.20)
        rows.append(
            dict(
                base,
                cell=_cell_text({"density": d, "n": n}, ["density", "n"]),
                compared="mchs",
                solved=f"{len(vals)}/{len(g)}",
                pairs=len(vals),
                paired=pct(vals.mean(), lo, hi),
                agreement=verdict,
                cause="" if verdict == "yes" else "; ".join(_protocol_causes(df)),
            )
        )
    return rows


def _u_rows(experiment: str, df: pd.DataFrame) -> list[dict]:
    """Fig. 9: a shallow U of execution time over rho, per n: the least mean inside the rho range,
    and both ends above it (paired on the seed)."""
    t = _exec_metric(df)
    m = one_table(df[df.planner == "mchs"])[0]
    base = dict(claim=f"a shallow U of {t} over rho", figure="fig9", experiment=experiment, metric=t, paper="shallow U")
    rows = []
    for (d, n), g in m.groupby(["density", "n"]):
        means = g[g.status == "success"].groupby("overlap")[t].mean().dropna()
        cell = _cell_text({"density": d, "n": n}, ["density", "n"])
        if len(means) < 3:
            rows.append(dict(base, cell=cell, agreement="n/a", cause="needs 3 or more rho values"))
            continue
        low = means.idxmin()
        ends = [means.index[0], means.index[-1]]
        if low in ends:
            rows.append(
                dict(
                    base,
                    cell=cell,
                    paired=f"least at rho = {low:g}",
                    agreement="no (least at an end)",
                    cause="; ".join(_protocol_causes(df)),
                )
            )
            continue
        parts, resolved = [], True
        for end in ends:
            c = compare(g, t, low, end, by=[], column="overlap").iloc[0]
            parts.append(f"rho = {end:g}: {pct(c.paired_saving, c.paired_lo, c.paired_hi)}")
            resolved &= bool(c.paired_lo > 0)
        verdict = "yes" if resolved else "not resolved (an end's interval spans 0)"
        rows.append(
            dict(
                base,
                cell=cell,
                paired=f"least at rho = {low:g}; saving there against " + ", ".join(parts),
                agreement=verdict,
                cause="" if resolved else "; ".join(_protocol_causes(df)),
            )
        )
    return rows


def _growth_rows(experiment: str, df: pd.DataFrame) -> list[dict]:
    """Fig. 8: MCHS's saving against Greedy grows with D, per n (the unpaired points of each D;
    different D are different instances): the largest D's interval above the smallest D's."""
    t = _exec_metric(df)
    c = compare(df[df.overlap.round(3) == 0.5], t, "mchs", "greedy", by=["density", "n"])
    out = []
    for n, g in c.groupby("n"):
        g = g.sort_values("density")
        if len(g) < 2:
            continue
        first, last = g.iloc[0], g.iloc[-1]
        rising = bool(np.all(np.diff(g.unpaired_saving.to_numpy()) > 0))
        apart = bool(last.unpaired_lo > first.unpaired_hi)
        verdict = "yes" if rising and apart else ("not resolved (intervals overlap)" if rising else "no")
        values = ", ".join(f"D = {d:g}: {pct(s)}" for d, s in zip(g.density, g.unpaired_saving))
        out.append(
            dict(
                claim="MCHS's saving against Greedy grows with D",
                figure="fig8",
                experiment=experiment,
                metric=t,
                paper="grows with D",
                cell=f"n = {n:g}",
                compared="mchs vs greedy",
                unpaired=values,
                agreement=verdict,
                cause="" if verdict == "yes" else "; ".join(_protocol_causes(df)),
            )
        )
    return out


def cell_table(by_figure: dict[str, tuple[str, pd.DataFrame]]) -> pd.DataFrame:
    """Every claim of every figure present, one row per cell."""
    rows: list[dict] = []
    for figure in FIGURES:
        if figure not in by_figure:
            continue
        experiment, df = by_figure[figure]
        for claim in claims_of(figure, df):
            rows += _compare_rows(claim, experiment, df)
        if figure == "fig7":
            rows += _failure_rows(experiment, df)
        if figure == "fig8":
            rows += _growth_rows(experiment, df)
        if figure == "fig9":
            rows += _u_rows(experiment, df)
        if figure == "fig11":
            rows += _yield_rows(experiment, df)
    columns = [
        "claim",
        "figure",
        "experiment",
        "cell",
        "metric",
        "paper",
        "compared",
        "solved",
        "pairs",
        "paired",
        "unpaired",
        "agreement",
        "cause",
    ]
    table = pd.DataFrame(rows)
    for c in columns:
        if c not in table:
            table[c] = ""
    extra = [c for c in table.columns if c not in columns]
    return table[columns + extra]


def _headline(g: pd.DataFrame, numbers: pd.DataFrame) -> str:
    """cdar's value of one claim: the cell's value, or the range of the paired values over its cells."""
    keep = g["cell"] != ""
    g, numbers = g[keep], numbers[keep]
    if not len(g):
        return "n/a"
    if len(g) == 1:
        r = g.iloc[0]
        return f"{r['cell']}: {r['paired'] or r['unpaired'] or r['solved']}"
    if "paired_saving" in numbers and numbers["paired_saving"].notna().any():
        v = numbers["paired_saving"].dropna().astype(float)
        ratio = str(g["paired"].iloc[0]).startswith("x")
        lo, hi = (times(1 - v.max()), times(1 - v.min())) if ratio else (pct(v.min()), pct(v.max()))
        return f"{lo} to {hi} (paired) over {len(g)} cells"
    return "; ".join(f"{r['cell']}: {r['paired'] or r['unpaired'] or r['solved']}" for _, r in g.iterrows())


def summary(cells: pd.DataFrame) -> pd.DataFrame:
    """One row per claim: the paper's value, cdar's (the range over the claim's cells), how many
    cells agree, and the causes named where they do not."""
    rows = []
    text = cells.astype(object).where(cells.notna(), "")
    for claim, g in text.groupby("claim", sort=False):
        agree = int((g["agreement"] == "yes").sum())
        judged = int((g["agreement"] != "n/a").sum())
        causes = list(dict.fromkeys(c for cause in g["cause"] if cause for c in str(cause).split("; ")))
        rows.append(
            dict(
                claim=claim,
                figure=g["figure"].iloc[0],
                experiment=g["experiment"].iloc[0],
                paper=g["paper"].iloc[0],
                cdar=_headline(g, cells.loc[g.index]),
                agreement=f"{agree} of {judged} cells" if judged else "n/a",
                cause="; ".join(causes),
            )
        )
    return pd.DataFrame(rows, columns=["claim", "figure", "experiment", "paper", "cdar", "agreement", "cause"])
