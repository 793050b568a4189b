"""Statistics of sweep tables: means with confidence intervals, and two groups compared per cell.

A *cell* is one point of an experiment's grid (say D = 0.4, rho = 0.5, n = 20); its rows are the
instances (seeds) of that point, one per planner. Two groups of a cell (two planners, or two
overlap ratios) are compared by the ratio of their mean metric, ``mean(a) / mean(b)``, and its
*saving* ``1 - ratio`` (0.1: a is 10 % lower), in two ways:

* **unpaired**, as the paper plots its points: each group's mean over the runs it finished. Where
  one group fails on the hard instances its mean is over the easier ones, so this can flatter it.
* **paired**: both means over the instances *both* finished, matched on ``seed``.

Each comes with a 95 % percentile bootstrap interval (:data:`RESAMPLES` resamples, seeded with
:data:`SEED`, so a table always gives the same interval): the paired one resamples the pairs, the
unpaired one each group's runs on its own. A statistic over fewer than two values has no interval.

Cells are never pooled: the instance columns that are not the cell's keys, the compared column or
the seed (table size, goal kind) must be constant in a cell, or :class:`MixedCell` says which
column differs.

>>> import pandas as pd
>>> df = pd.DataFrame({"planner": ["a", "b"] * 3, "n": 10, "seed": [0, 0, 1, 1, 2, 2],
...     "status": ["success"] * 5 + ["failure"], "t": [8.0, 10.0, 9.0, 10.0, 5.0, None]})
>>> c = compare(df, "t", "a", "b", by=["n"]).iloc[0]
>>> int(c.pairs), round(float(c.paired_saving), 3), round(float(c.unpaired_saving), 3), int(c.ok_a), int(c.runs_a)
(2, 0.15, 0.267, 3, 3)
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np
import pandas as pd

from cdar.errors import CdarError
from cdar.planners.base import BEST_KEPT
from cdar.planners.fchs import INCUMBENT_RESERVE

#: Bootstrap resamples and the seed of their generator.
RESAMPLES = 10_000
SEED = 0
#: Coverage of every interval.
LEVEL = 0.95
#: Instance columns of a result row besides ``seed``: constant within a cell unless a key.
INSTANCE_COLUMNS = ("instance_kind", "n", "density", "overlap", "goal", "width", "height")
#: What the intervals are, for a figure's caption or a table's note.
CI_NOTE = f"{LEVEL:.0%} percentile bootstrap interval ({RESAMPLES} resamples, seed {SEED})"


class MixedCell(CdarError):
    """A cell of a comparison holds rows that differ in an instance column that is not a key."""


def _key_tuple(key: object) -> tuple:
    """A groupby key as a tuple of its values, each of its own type (``np.atleast_1d`` would turn
    ``("paper", 10)`` into strings)."""
    return key if isinstance(key, tuple) else (key,)


def _resampled_means(x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return x[rng.integers(0, len(x), size=(RESAMPLES, len(x)))].mean(axis=1)


def _interval(samples: np.ndarray) -> tuple[float, float]:
    if np.isnan(samples).all():  # every resample's ratio undefined (a mean of zero)
        return float("nan"), float("nan")
    tail = (1 - LEVEL) / 2 * 100
    lo, hi = np.nanpercentile(samples, [tail, 100 - tail])
    return float(lo), float(hi)


def mean_ci(values: Sequence[float]) -> tuple[float, float]:
    """The bootstrap interval of the mean of ``values`` (NaN, NaN with fewer than two).

    Every resampled mean lies between the smallest and the largest value, so the interval of a
    non-negative metric never goes below zero.

    >>> lo, hi = mean_ci([1.0, 2.0, 3.0, 4.0]); 1.0 <= lo < 2.5 < hi <= 4.0
    True
    >>> mean_ci([3.0])
    (nan, nan)
    """
    x = np.asarray(values, dtype=float)
    x = x[~np.isnan(x)]
    if len(x) < 2:
        return float("nan"), float("nan")
    return _interval(_resampled_means(x, np.random.default_rng(SEED)))


def ratio_ci(a: Sequence[float], b: Sequence[float], paired: bool) -> tuple[float, float]:
    """The bootstrap interval of ``mean(a) / mean(b)``: pairs resampled together when ``paired``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(a) < 2 or len(b) < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(SEED)
    if paired:
        idx = rng.integers(0, len(a), size=(RESAMPLES, len(a)))
        num, den = a[idx].mean(axis=1), b[idx].mean(axis=1)
    else:
        num, den = _resampled_means(a, rng), _resampled_means(b, rng)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _interval(np.where(den > 0, num / den, np.nan))


def settle_time(df: pd.DataFrame) -> pd.Series:
    """Each run's planning time from which its search counts as stopped by the budget (seconds).

    FCHS keeps its best plan when a share :data:`~cdar.planners.fchs.INCUMBENT_RESERVE` of the
    time limit is left, so a search that finished took less: a run with at least this planning
    time was stopped (a success all the same, with its proven factor; a search that finished just
    before, its buffers placed after, counts too). NaN where the row has no time limit.

    >>> settle_time(pd.DataFrame({"planner.time_limit": [60.0, 300.0]})).tolist()
    [54.0, 270.0]
    """
    if "planner.time_limit" not in df:
        return pd.Series(np.nan, index=df.index)
    return (1.0 - INCUMBENT_RESERVE) * pd.to_numeric(df["planner.time_limit"], errors="coerce")


def search_stopped(df: pd.DataFrame) -> pd.Series:
    """Whether each run's search was stopped (by the time limit, a node budget or the memory bound).

    A stopped search returns the best plan it holds, a success all the same. A row's ``stopped``
    column says so (:func:`cdar.results.search_was_stopped`), and a row is judged by it alone
    where it holds a value: a search that ended its proof after :func:`settle_time` finished.
    Where it is null or the table lacks it, the planner's message tells
    (:data:`~cdar.planners.base.BEST_KEPT`: the time limit, a node budget, the memory bound, or a
    search that returned its best schedule as the time limit neared,
    :data:`~cdar.planners.base.SETTLED`), and a run whose planning time reached
    :func:`settle_time` counts as stopped too (such a row may not say when its search settled).

    >>> df = pd.DataFrame({"planner.time_limit": [60.0] * 4, "plan_time": [3.0, 58.0, 20.0, 58.0],
    ...                    "message": ["", "", "best plan kept: memory bound of 10 stored states reached", ""],
    ...                    "stopped": [None, None, None, False]})
    >>> search_stopped(df).tolist()
    [False, True, True, False]
    """
    inferred = pd.to_numeric(df["plan_time"], errors="coerce") >= settle_time(df)
    if "message" in df:
        inferred = inferred | df["message"].fillna("").astype(str).str.startswith(BEST_KEPT)
    if "stopped" not in df:
        return inferred
    said = df["stopped"]
    return said.where(said.notna(), inferred).astype(bool)


def check_cells(df: pd.DataFrame, by: Sequence[str], column: Optional[str] = None) -> None:
    """Raise :class:`MixedCell` where a cell of ``by`` holds rows that differ in an instance column
    other than ``by``, ``column`` (the compared one) or ``seed``."""
    free = [c for c in INSTANCE_COLUMNS if c in df.columns and c not in by and c != column]
    if not free or not len(df):
        return
    groups = df.groupby(list(by), dropna=False) if by else [((), df)]
    for key, g in groups:
        for c in free:
            values = g[c].round(9) if pd.api.types.is_float_dtype(g[c]) else g[c]  # realised densities
            if values.nunique() > 1:  # a row without the column (a killed job) fits any cell
                where = ", ".join(
                    f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in zip(by, _key_tuple(key))
                )
                shown = ", ".join(map(str, sorted(values.dropna().unique().tolist())))
                raise MixedCell(f"the cell {where or '(all rows)'} holds rows of {c} = {shown}: one cell at a time")


def select(df: pd.DataFrame, **values: float) -> tuple[pd.DataFrame, str]:
    """The rows of ``df`` whose columns equal ``values`` (floats to 3 decimals), and a note of how
    many rows of other cells were left out ("" when none).

    >>> rows, note = select(pd.DataFrame({"overlap": [0.5, 0.5, 1.0]}), overlap=0.5)
    >>> len(rows), note
    (2, 'left out 1 row of other cells (overlap = 1)')
    """
    keep = pd.Series(True, index=df.index)
    for column, value in values.items():
        keep &= df[column].round(3) == round(value, 3)
    out = df[~keep]
    if not len(out):
        return df[keep], ""
    other = "; ".join(
        f"{c} = {', '.join(f'{v:g}' for v in sorted(out[c].round(3).unique()) if v != round(values[c], 3))}"
        for c in values
        if (out[c].round(3) != round(values[c], 3)).any()
    )
    return df[keep], f"left out {len(out)} row{'s' * (len(out) != 1)} of other cells ({other})"


def one_table(df: pd.DataFrame) -> tuple[pd.DataFrame, str]:
    """The rows on the table of the rho < 1 rows (the generators put rho = 1 on the 0.6 m square
    and rho < 1 on 0.9 x 0.6 m), and :func:`select`'s note of the rows left out."""
    partial = df[df["overlap"] < 1]
    if not len(partial):
        return df, ""
    return select(df, width=float(partial["width"].mode().iloc[0]), height=float(partial["height"].mode().iloc[0]))


def compare(
    df: pd.DataFrame, metric: str, a, b, by: Sequence[str], column: str = "planner", pair_on: str = "seed"
) -> pd.DataFrame:
    """Group ``a`` against group ``b`` of ``column`` in ``metric``, per cell of ``by``.

    One row per cell with both groups: ``runs_a``, ``ok_a`` (successful runs with a value),
    ``runs_b``, ``ok_b``, ``pairs`` (instances both finished), ``unpaired_saving`` with
    ``unpaired_lo`` / ``unpaired_hi``, and ``paired_saving`` with ``paired_lo`` / ``paired_hi``
    (savings: ``1 - mean(a) / mean(b)``, intervals of the saving).
    """
    by = list(by)
    check_cells(df, by, column)
    rows = []
    sub = df[df[column].isin([a, b])]
    for key, cell in sub.groupby(by, dropna=False, sort=True) if by else [((), sub)]:
        groups = {}
        for name in (a, b):
            g = cell[cell[column] == name]
            ok = g[(g["status"] == "success") & g[metric].notna()]
            if ok[pair_on].duplicated().any():
                raise MixedCell(f"two successful rows of {column} = {name} for one {pair_on} in one cell")
            groups[name] = (len(g), ok.set_index(pair_on)[metric].astype(float))
        (na, va), (nb, vb) = groups[a], groups[b]
        if not na or not nb:
            continue
        both = va.index.intersection(vb.index)
        pa, pb = va.loc[both].to_numpy(), vb.loc[both].to_numpy()
        row = dict(zip(by, _key_tuple(key)))
        row.update(runs_a=na, ok_a=len(va), runs_b=nb, ok_b=len(vb), pairs=len(both))
        for kind, xa, xb, paired in (("unpaired", va.to_numpy(), vb.to_numpy(), False), ("paired", pa, pb, True)):
            ratio = xa.mean() / xb.mean() if len(xa) and len(xb) and xb.mean() > 0 else np.nan
            lo, hi = ratio_ci(xa, xb, paired)
            row.update({f"{kind}_saving": 1 - ratio, f"{kind}_lo": 1 - hi, f"{kind}_hi": 1 - lo})
        rows.append(row)
    cols = [*by, "runs_a", "ok_a", "runs_b", "ok_b", "pairs"]
    cols += [f"{k}_{s}" for k in ("unpaired", "paired") for s in ("saving", "lo", "hi")]
    return pd.DataFrame(rows, columns=cols)
