"""What the notebooks of ``analysis/`` compute: per-point means and spreads, line plots, claim checks.

A sweep table (:mod:`cdar.sweeps.store`) has one row per job. A point of a
paper figure is the mean over the instances (seeds) of one (planner, n, D, rho)
that finished, as in the paper ("each data point is the average of 20 test
cases except for unfinished trials", Sec. VI); the spread is their standard
deviation, and the success rate counts the unfinished ones.

Columns filled by an executor (``exec_time``, ``conflict_proportion``...) are
absent or null in sweeps run with ``executor=none``: :func:`available` tells
which metrics a table has, and every plot or claim that needs a missing one
says so instead of failing.

>>> import pandas as pd
>>> df = pd.DataFrame({"planner": ["mchs"] * 3 + ["greedy"] * 3, "n": [10, 10, 20] * 2,
...                    "status": ["success"] * 5 + ["timeout"], "mc_makespan": [6, 8, 12, 9, 9, None]})
>>> summarize(df, "mc_makespan", ["planner", "n"])[["planner", "n", "mean", "std", "count", "runs"]]
  planner   n  mean       std  count  runs
0  greedy  10   9.0  0.000000      2     2
1  greedy  20   NaN       NaN      0     1
2    mchs  10   7.0  1.414214      2     2
3    mchs  20  12.0       NaN      1     1
>>> available(df, ["mc_makespan", "exec_time"])
(['mc_makespan'], ['exec_time'])
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Iterable, Optional, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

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
    "success_rate": "success rate",
}

#: Display names of the planners (the paper's names).
PLANNER_NAMES = {
    "mchs": "MCHS",
    "fchs": "FCHS",
    "split": "Single-MCHS-Split",
    "greedy": "Greedy",
    "single": "Single-arm MCHS",
}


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
    argv = sys.argv[1:]
    # A running IPython shell, not merely an imported module (running a notebook imports ipykernel in the caller).
    ipython = sys.modules.get("IPython")
    in_kernel = ipython is not None and ipython.get_ipython() is not None
    if in_kernel or not argv:
        return list(defaults)
    return [*argv[: len(defaults)], *defaults[len(argv) :]]


def load(path: str | Path) -> pd.DataFrame:
    """A sweep table as a DataFrame (raises a one-line error for a path that is not one)."""
    from cdar.sweeps.store import read_results

    table = read_results(path)
    if table is None:
        raise FileNotFoundError(f"no results table at {path}")
    return table.to_pandas()


def available(df: pd.DataFrame, metrics: Iterable[str]) -> tuple[list[str], list[str]]:
    """(metrics the table has values of, metrics it lacks: no column, or all null)."""
    have, missing = [], []
    for m in metrics:
        ok = m == "success_rate" or (m in df.columns and df[m].notna().any())
        (have if ok else missing).append(m)
    return have, missing


def summarize(df: pd.DataFrame, metric: str, by: Sequence[str]) -> pd.DataFrame:
    """Mean, std and count of ``metric`` over the successful runs of each group; ``runs`` counts all.

    ``metric="success_rate"`` gives the share of runs with ``status == "success"`` instead.
    """
    by = list(by)
    ok = df["status"] == "success"
    runs = df.groupby(by, dropna=False).size().rename("runs")
    if metric == "success_rate":
        rate = ok.groupby([df[b] for b in by], dropna=False).mean().rename("mean")
        out = pd.concat([rate, runs], axis=1)
        out["std"], out["count"] = np.nan, out["runs"]
        return out.reset_index()
    vals = pd.to_numeric(df[metric], errors="coerce").where(ok)
    g = vals.groupby([df[b] for b in by], dropna=False)
    out = pd.concat([g.mean().rename("mean"), g.std().rename("std"), g.count().rename("count"), runs], axis=1)
    return out.reset_index()


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, (int, float, np.integer, np.floating)) else str(v)


def line_figure(
    df: pd.DataFrame,
    metrics: Sequence[str],
    hue: str = "planner",
    x: str = "n",
    panel: Optional[str] = None,
    title: str = "",
) -> tuple[Figure, list[str]]:
    """One column per metric (one row per value of ``panel``): the mean against ``x``, one line per
    ``hue`` value, with a band of one standard deviation. Returns (figure, metrics it had to leave out)."""
    have, missing = available(df, metrics)
    panels = sorted(df[panel].dropna().unique()) if panel else [None]
    ncols = max(1, len(have))
    fig = Figure(figsize=(3.6 * ncols, 2.9 * len(panels)), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(panels), ncols, squeeze=False))
    for i, p in enumerate(panels):
        sub = df if p is None else df[df[panel] == p]
        for j, m in enumerate(have):
            ax = axes[i, j]
            s = summarize(sub, m, [hue, x])
            for h, line in s.groupby(hue, sort=True):
                line = line.sort_values(x)
                label = PLANNER_NAMES.get(h, _fmt(h)) if hue == "planner" else f"{hue}={_fmt(h)}"
                ax.plot(line[x], line["mean"], marker="o", ms=3, label=label)
                if line["std"].notna().any():
                    ax.fill_between(
                        line[x], line["mean"] - line["std"].fillna(0), line["mean"] + line["std"].fillna(0), alpha=0.2
                    )
            ax.set_xlabel("number of objects" if x == "n" else x)
            ax.set_ylabel(LABELS.get(m, m))
            if p is not None:
                ax.set_title(f"{panel} = {_fmt(p)}", fontsize=9)
            ax.grid(alpha=0.3)
            if x == "n":
                ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if have:
            axes[i, 0].legend(fontsize=7)
    if not have:
        axes[0, 0].text(0.5, 0.5, "no metric of this figure in the table", ha="center", va="center")
        axes[0, 0].set_axis_off()
    note = f"   (missing: {', '.join(missing)})" if missing else ""
    fig.suptitle(f"{title}{note}", fontsize=10)
    return fig, missing


def relative_saving(df: pd.DataFrame, metric: str, ours: str, other: str, by: Sequence[str] = ("n",)) -> pd.DataFrame:
    """``1 - mean(ours) / mean(other)`` of ``metric`` per group (successful runs only): 0.1 = 10% less.

    >>> df = pd.DataFrame({"planner": ["mchs", "split"] * 2, "n": [10, 10, 20, 20], "status": "success",
    ...                    "exec_time": [90.0, 100.0, 150.0, 200.0]})
    >>> relative_saving(df, "exec_time", "mchs", "split")["saving"].round(3).tolist()
    [0.1, 0.25]
    """
    s = summarize(df[df.planner.isin([ours, other])], metric, ["planner", *by])
    wide = s.pivot_table(index=list(by), columns="planner", values="mean")
    if ours not in wide or other not in wide:
        return pd.DataFrame(columns=[*by, "saving"])
    wide["saving"] = 1 - wide[ours] / wide[other]
    return wide.reset_index()[[*by, "saving"]].dropna()


def show(fig: Figure):
    """In Jupyter, the figure as a PNG to display (a Figure made without pyplot has no picture of
    its own there); None elsewhere, so a script prints nothing."""
    if "ipykernel" not in sys.modules:
        return None
    from IPython.display import Image

    from cdar.viz import figure_png

    return Image(figure_png(fig))


def save(fig: Figure, out_dir: str | Path, name: str) -> Path:
    """Write ``fig`` as ``out_dir/name`` (PNG, atomically); the path."""
    from cdar.viz import save_figure

    path = Path(out_dir) / name
    save_figure(fig, path)
    return path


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
