"""What the notebooks of ``analysis/`` draw and compute: per-point means with intervals, line figures.

A sweep table (:mod:`cdar.sweeps.store`) has one row per job. A point of a paper figure is the
mean over the instances (seeds) of one (planner, n, D, rho) that finished, as in the paper ("each
data point is the average of 20 test cases except for unfinished trials", Sec. VI). Its band is
the 95 % bootstrap interval of that mean (:mod:`cdar.sweeps.stats`): it lies between the smallest
and the largest value, so it never goes below zero for a metric that cannot. Every figure has a
success panel (runs solved over runs, per point, the count written beside each point that missed
some), and a point whose mean is over fewer than all its runs is drawn hollow.

Every line takes its planner's colour and marker (:mod:`cdar.viz.style`); planning time is drawn
on a log axis. Figures are laid out at IEEE column widths with fonts of 7 pt or more; the paper
preset (``paper=true`` on a notebook's command line, ``PAPER = True`` in Jupyter) leaves out the
title (a paper's caption says it) and writes a PDF beside the PNG.

Columns filled by an executor (``exec_time``, ``conflict_proportion``...) are absent or null in
sweeps run with ``executor=none``: :func:`available` tells which metrics a table has, and every
plot or claim that needs a missing one says so instead of failing.

>>> import pandas as pd
>>> df = pd.DataFrame({"planner": ["mchs"] * 3 + ["greedy"] * 3, "n": [10, 10, 20] * 2,
...                    "status": ["success"] * 5 + ["timeout"], "mc_makespan": [6, 8, 12, 9, 9, None]})
>>> summarize(df, "mc_makespan", ["planner", "n"])[["planner", "n", "mean", "lo", "hi", "count", "runs"]]
  planner   n  mean   lo   hi  count  runs
0  greedy  10   9.0  9.0  9.0      2     2
1  greedy  20   NaN  NaN  NaN      0     1
2    mchs  10   7.0  6.0  8.0      2     2
3    mchs  20  12.0  NaN  NaN      1     1
>>> available(df, ["mc_makespan", "exec_time"])
(['mc_makespan'], ['exec_time'])
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, Iterable, NoReturn, Optional, Sequence

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import FormatStrFormatter, LogLocator, MaxNLocator, NullFormatter

from cdar.errors import CdarError
from cdar.sweeps.stats import check_cells, mean_ci, search_stopped
from cdar.viz.style import DOUBLE_COLUMN, RC, SCREEN_DPI, SINGLE_COLUMN, hue_styles

#: Metric column -> axis label. exec_* and conflict_proportion come from an executor (cdar.executors).
LABELS = {
    "mc_makespan": "MC makespan (action steps)",
    "fc_makespan": "FC makespan (s, cdar.timing)",
    "exec_time": "execution time (s)",
    "conflict_proportion": "conflict proportion",
    "plan_time": "planning time (s)",
    "buffer_moves": "buffer moves",
    "handoffs": "handoffs",
    "n_actions": "actions",
    "success_rate": "solved / runs",
    "finished_rate": "finished in budget / runs",
    "fc_lower_bound": "proven FC lower bound (s)",
}
#: Share-of-runs metrics: per rate, the columns it reads besides ``status`` and which runs it
#: counts (their panels write the count beside a point that misses some). ``finished_rate``:
#: solved with the planner's search ended by itself, not stopped by the budget or the memory
#: bound (:func:`~cdar.sweeps.stats.search_stopped`; a stopped run still returns its best plan,
#: a success that ``success_rate`` counts).
RATES = {
    "success_rate": ((), lambda df: df["status"] == "success"),
    "finished_rate": (
        ("plan_time", "planner.time_limit"),
        lambda df: (df["status"] == "success") & ~search_stopped(df),
    ),
}
#: x column -> axis label.
X_LABELS = {"n": "number of objects n", "rho": "overlap ratio rho", "D": "density D"}
#: Metrics drawn on a log axis: they span orders of magnitude between planners.
LOG_METRICS = ("plan_time",)
#: The command-line options of the notebooks (``NAME=true``), beside their positional parameters.
OPTIONS = ("paper",)
#: Panels per row of a figure without ``panel`` (a page-wide figure of three panels a row).
PANELS_PER_ROW = 3


def _is_option(arg: str) -> bool:
    return arg.partition("=")[0] in OPTIONS and "=" in arg


def script_args(*defaults: str) -> list[str]:
    """The notebook parameters: the defaults, or the command-line arguments when run as a script.

    ``python analysis/fig8.py RESULTS OUT`` sets both (paths as given, from the current
    folder); in Jupyter (or with no arguments) the values of the parameters cell stay,
    relative paths (each of a comma-separated list) taken from the current folder, or from the
    folder above when that is ``analysis/`` (Jupyter runs a notebook in its own folder, and in a
    checkout the sweeps' ``runs/`` sits beside ``analysis/``). Parameters that papermill injects
    (``papermill NB.ipynb OUT.ipynb -p RESULTS PATH``) are such values.

    >>> import sys; argv, sys.argv = sys.argv, ["fig8.py", "r.parquet"]
    >>> script_args("runs/x.parquet", "/tmp/out")
    ['r.parquet', '/tmp/out']
    >>> sys.argv = argv
    """
    root = Path.cwd()
    if root.name == "analysis":
        root = root.parent

    def rooted(value: str) -> str:  # each path of a comma-separated list (the claims notebook reads several)
        return ",".join(p if Path(p).is_absolute() else str(root / p) for p in value.split(","))

    defaults = tuple(rooted(d) for d in defaults)
    argv = [a for a in sys.argv[1:] if not _is_option(a)]
    # A running IPython shell, not merely an imported module (running a notebook imports ipykernel in the caller).
    ipython = sys.modules.get("IPython")
    in_kernel = ipython is not None and ipython.get_ipython() is not None
    if in_kernel or not argv:
        return list(defaults)
    return [*argv[: len(defaults)], *defaults[len(argv) :]]


#: Execution columns that say how a plan was carried out, not how far its execution got: kept for a
#: failed execution (its message and the pose errors name the failure).
EXECUTION_EVIDENCE = ("exec_success", "exec_message", "max_pose_error", "exec_wall_time")


def executed_only(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with the execution metrics (execution time, busy, yielding and idle time, conflict
    proportion, yields, detours) of every failed execution set to null: an execution that stalled or
    left an object off its goal has no execution time to average.

    >>> df = pd.DataFrame({"exec_success": [True, False], "exec_time": [20.0, 152.2], "max_pose_error": [0.0, 0.007]})
    >>> executed_only(df)[["exec_time", "max_pose_error"]].to_dict("list")
    {'exec_time': [20.0, nan], 'max_pose_error': [0.0, 0.007]}
    """
    from cdar.executors.base import RESULT_COLUMNS

    if "exec_success" not in df:
        return df
    failed = df["exec_success"].notna() & (df["exec_success"] != True)  # noqa: E712 - a nullable column
    if not failed.any():
        return df
    df = df.copy()
    for name in RESULT_COLUMNS:
        if name in df and name not in EXECUTION_EVIDENCE:
            df[name] = df[name].where(~failed)
    return df


def stop(message: str) -> NoReturn:
    """End a notebook run on bad input: ``error: message`` on stderr, exit code 2 (``SystemExit``), no traceback."""
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(2)


def load(path: str | Path) -> pd.DataFrame:
    """A sweep table as a DataFrame, the metrics of failed executions null (:func:`executed_only`);
    :func:`stop` for a path that is not one (missing, not a sweep table, damaged)."""
    from cdar.sweeps.store import read_results

    try:
        table = read_results(path)
    except CdarError as exc:
        stop(str(exc))
    if table is None:
        stop(f"no results table at {path}")
    return executed_only(table.to_pandas())


def one_experiment(df: pd.DataFrame, source: str | Path) -> str:
    """The name of the one experiment whose rows ``df`` (read from ``source``) holds; a notebook that
    reads one experiment stops (:func:`stop`) on a table of several.

    >>> one_experiment(pd.DataFrame({"experiment": ["fig9", "fig9"]}), "t.parquet")
    'fig9'
    """
    experiments = sorted(df.experiment.dropna().unique())
    if len(experiments) != 1:
        stop(f"{source} holds rows of {len(experiments)} experiments {experiments}; give one")
    return experiments[0]


def planner_mode(row: Any) -> str:
    """A result row's planner, with FCHS named by its mode: ``fchs exact``, ``fchs W=1.1``, ``fchs anytime``.

    >>> planner_mode({"planner": "fchs", "planner.anytime": False, "planner.weight": 1.1})
    'fchs W=1.1'
    >>> planner_mode({"planner": "mchs", "planner.anytime": True, "planner.weight": 1.0})
    'mchs'
    """
    if row["planner"] != "fchs":
        return str(row["planner"])
    if row["planner.anytime"]:
        return "fchs anytime"
    w = row["planner.weight"]
    return "fchs exact" if w == 1 else f"fchs W={w:g}"


def available(df: pd.DataFrame, metrics: Iterable[str]) -> tuple[list[str], list[str]]:
    """(metrics the table has values of, metrics it lacks: no column, or all null)."""
    have, missing = [], []
    for m in metrics:
        if m in RATES:
            ok = set(RATES[m][0]) <= set(df.columns)
        else:
            ok = m in df.columns and df[m].notna().any()
        (have if ok else missing).append(m)
    return have, missing


def option(name: str, default: bool) -> bool:
    """The notebook option ``name``: ``NAME=true`` / ``NAME=false`` on a script's command line,
    else ``default`` (the parameters cell's value, which papermill may have set).

    >>> import sys; argv, sys.argv = sys.argv, ["fig8.py", "r.parquet", "out", "paper=true"]
    >>> option("paper", False), script_args("x", "y")[:2]
    (True, ['r.parquet', 'out'])
    >>> sys.argv = argv
    """
    for arg in sys.argv[1:]:
        key, _, value = arg.partition("=")
        if key == name and _is_option(arg):
            if value.lower() not in ("true", "false"):
                stop(f"{arg}: {name} must be true or false")
            return value.lower() == "true"
    return bool(default)


def exec_or_fc(df: pd.DataFrame) -> tuple[str, list[str]]:
    """The time metric a figure draws: ``exec_time`` where an executor ran, else the FC makespan
    standing in for it; and ``["exec_time"]`` in the second case (what the table lacks), else ``[]``.

    >>> exec_or_fc(pd.DataFrame({"exec_time": [None], "fc_makespan": [3.0]}))
    ('fc_makespan', ['exec_time'])
    """
    return ("exec_time", []) if available(df, ["exec_time"])[0] else ("fc_makespan", ["exec_time"])


def summarize(df: pd.DataFrame, metric: str, by: Sequence[str]) -> pd.DataFrame:
    """Mean, std, the bootstrap interval of the mean (``lo``, ``hi``) and ``count`` of ``metric``
    over the successful runs of each group; ``runs`` counts all.

    A metric of :data:`RATES` (``success_rate``: runs with ``status == "success"``;
    ``finished_rate``: those whose search ended by itself: :func:`~cdar.sweeps.stats.search_stopped`) gives the share of
    runs it counts as ``mean`` and those runs as ``count`` (no interval).

    >>> df = pd.DataFrame({"n": [10, 10], "status": ["success"] * 2, "plan_time": [3.0, 58.0],
    ...                    "planner.time_limit": [60.0, 60.0]})
    >>> summarize(df, "finished_rate", ["n"])[["n", "mean", "count", "runs"]].to_dict("records")
    [{'n': 10, 'mean': 0.5, 'count': 1, 'runs': 2}]
    """
    by = list(by)
    ok = df["status"] == "success"
    keys = [df[b] for b in by]
    runs = df.groupby(by, dropna=False).size().rename("runs")
    if metric in RATES:
        counted = RATES[metric][1](df)
        out = pd.concat([counted.groupby(keys, dropna=False).mean().rename("mean"), runs], axis=1)
        out["std"], out["lo"], out["hi"] = np.nan, np.nan, np.nan
        out["count"] = counted.groupby(keys, dropna=False).sum().astype(int)
        return out.reset_index()
    vals = pd.to_numeric(df[metric], errors="coerce").where(ok)
    g = vals.groupby(keys, dropna=False)
    ci = g.agg(lambda v: mean_ci(v.dropna()))
    out = pd.concat([g.mean().rename("mean"), g.std().rename("std"), g.count().rename("count"), runs], axis=1)
    out["lo"] = [c[0] for c in ci]
    out["hi"] = [c[1] for c in ci]
    return out.reset_index()


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, (int, float, np.integer, np.floating)) else str(v)


def _layout(n_metrics: int, n_panels: int, panel: Optional[str]) -> tuple[int, int, float, float]:
    """(rows, columns, width, height) in inches: rows of metrics by panel values, or wrapped metrics."""
    if panel:
        rows, cols = n_metrics, n_panels
    else:
        cols = min(PANELS_PER_ROW, n_metrics)
        rows = -(-n_metrics // cols)
    width = SINGLE_COLUMN if cols == 1 else DOUBLE_COLUMN
    height = 0.55 + rows * min(0.8 * width / cols, 1.5 if panel else 1.9)
    return rows, cols, width, height


def _log_axis(ax, summary: pd.DataFrame) -> None:
    """A log y axis labelled at 1, 2 and 5 times the powers of ten where its values span less than
    two decades (else at the powers of ten), so that every panel has labels."""
    ax.set_yscale("log")
    values = summary[["mean", "lo", "hi"]].to_numpy(dtype=float) if len(summary) else np.array([])
    values = values[np.isfinite(values) & (values > 0)]
    if len(values) and values.max() / values.min() < 100:
        ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax.yaxis.set_minor_formatter(NullFormatter())


def _draw_point_set(ax, line: pd.DataFrame, x: str, style: dict, metric: str, gid: str) -> None:
    """One line: the means, hollow where over fewer than all runs, and the interval as a band."""
    line = line.dropna(subset=["mean"]).sort_values(x)
    if not len(line):
        return
    common = dict(color=style["color"], marker=style["marker"], linestyle=style["linestyle"])
    ax.plot(line[x], line["mean"], markerfacecolor=style["color"], gid=f"line-{gid}", **common)
    short = line[line["count"] < line["runs"]]
    if metric not in RATES and len(short):
        ax.plot(
            short[x],
            short["mean"],
            linestyle="",
            marker=style["marker"],
            color=style["color"],
            markerfacecolor="white",
            zorder=3,
            gid=f"partial-{gid}",
        )
    if metric in RATES:
        for _, p in short.iterrows():
            low = p["mean"] < 0.2  # near the axis: the count above the point, clear of the tick labels
            last = p[x] == line[x].max()  # at the right edge: the count to the left, inside the panel
            ax.annotate(
                f"{int(p['count'])}/{int(p['runs'])}",
                (p[x], p["mean"]),
                xytext=(2 if last else 0 if low else 3, 4 if low else -3),
                textcoords="offset points",
                fontsize=RC["legend.fontsize"],
                color=style["color"],
                ha="right" if last else "center" if low else "left",
                va="bottom" if low else "top",
                gid=f"count-{gid}",
            )
        return
    lo, hi = line["lo"].fillna(line["mean"]), line["hi"].fillna(line["mean"])
    ax.fill_between(line[x], lo, hi, color=style["color"], alpha=0.18, linewidth=0, gid=f"band-{gid}")


def line_figure(
    df: pd.DataFrame,
    metrics: Sequence[str],
    hue: str = "planner",
    x: str = "n",
    panel: Optional[str] = None,
    title: str = "",
    paper: bool = False,
) -> tuple[Figure, list[str]]:
    """The means of ``metrics`` against ``x``, one line per ``hue`` value (its fixed style), with
    their 95 % bootstrap bands, a success panel first. Without ``panel`` the metrics wrap three to
    a row; with it, one row per metric and one column per value of ``panel``. ``paper`` leaves
    the title out. Rows of one point that differ in another instance column (two densities, two
    table sizes) raise :class:`~cdar.sweeps.stats.MixedCell`: select the cell first
    (:func:`~cdar.sweeps.stats.select`). Returns (figure, metrics it had to leave out).
    """
    check_cells(df, [hue, x, *([panel] if panel else [])])  # a point is one cell's instances, never several
    have, missing = available(df, metrics)
    have = ["success_rate", *[m for m in have if m != "success_rate"]]
    panels = sorted(df[panel].dropna().unique()) if panel else [None]
    rows, cols, width, height = _layout(len(have), len(panels), panel)
    styles = hue_styles(hue, df[hue].dropna().unique().tolist() if hue in df else [])
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(width, height), layout="constrained")
        axes = np.atleast_2d(fig.subplots(rows, cols, squeeze=False))
        cells = (
            [(i, j, m, p) for i, m in enumerate(have) for j, p in enumerate(panels)]
            if panel
            else [(k // cols, k % cols, m, None) for k, m in enumerate(have)]
        )
        for i, j, m, p in cells:
            ax = axes[i, j]
            sub = df if p is None else df[df[panel] == p]
            s = summarize(sub, m, [hue, x]) if len(sub) else pd.DataFrame(columns=[hue, x, "mean"])
            for h, line in s.groupby(hue, sort=True):
                _draw_point_set(ax, line, x, styles[h], m, str(h))
            if m in LOG_METRICS:
                _log_axis(ax, s)
            if m in RATES:
                ax.set_ylim(-0.05, 1.08)
            if (i + 1) * cols + j >= len(cells):  # the lowest panel of its column
                ax.set_xlabel(X_LABELS.get(x, x))
            ax.set_ylabel(LABELS.get(m, m) if j == 0 or not panel else "")
            if p is not None and i == 0:
                ax.set_title(f"{panel} = {_fmt(p)}")
            ax.grid(alpha=0.3)
            if x == "n":
                ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        for k in range(len(cells), rows * cols):
            axes[k // cols, k % cols].set_axis_off()
        handles = [
            Line2D([], [], color=st["color"], marker=st["marker"], linestyle=st["linestyle"], label=st["label"])
            for st in styles.values()
        ]
        handles += [
            Line2D(
                [],
                [],
                color="#555555",
                marker="o",
                markerfacecolor="white",
                linestyle="",
                label="mean of fewer than all runs",
            ),
            Patch(color="#555555", alpha=0.18, label="95% CI of the mean"),
        ]
        fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), frameon=False)
        if not paper:
            note = f"   (missing: {', '.join(missing)})" if missing else ""
            fig.suptitle(f"{title}{note}")
    return fig, missing


def show(fig: Figure):
    """In Jupyter, the figure as a PNG to display (a Figure made without pyplot has no picture of
    its own there); None elsewhere, so a script prints nothing."""
    if "ipykernel" not in sys.modules:
        return None
    from IPython.display import Image

    from cdar.viz import figure_png

    return Image(figure_png(fig))


def save(fig: Figure, out_dir: str | Path, name: str, paper: bool = False) -> str:
    """Write ``fig`` as ``out_dir/name`` (PNG at :data:`~cdar.viz.style.SCREEN_DPI`, atomically), and
    with ``paper`` as a PDF of the same stem too; the paths written, joined with " and "."""
    from cdar.viz import save_figure

    path = Path(out_dir) / name
    written = [path]
    with matplotlib.rc_context(RC):
        save_figure(fig, path, dpi=SCREEN_DPI)
        if paper:
            written.append(path.with_suffix(".pdf"))
            save_figure(fig, written[-1], fmt="pdf")
    return " and ".join(map(str, written))


def markdown_table(df: pd.DataFrame) -> str:
    """``df`` as a markdown table (without pandas' optional ``tabulate``).

    >>> print(markdown_table(pd.DataFrame({"claim": ["a"], "cdar": ["9%"]})))
    | claim | cdar |
    |---|---|
    | a | 9% |
    """
    lines = ["| " + " | ".join(map(str, df.columns)) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(str(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)
