"""FCHS rows of two versions of the code paired on the same instances: before -> after per (mode, n).

    python benchmarks/fchs_paired.py AFTER BEFORE [BEFORE...]
    python benchmarks/fchs_paired.py --seeds AFTER BEFORE [BEFORE...]   # a row per seed instead

AFTER and each BEFORE are sweep tables (``results.parquet`` of a bench_fchs sweep, or any
parquet of its rows; a sweep folder reads its ``results.parquet`` and ``stale.parquet``). Rows
are keyed by (mode, n, seed), the latest row of a key counting (as in analysis/bench_fchs.py);
the BEFORE tables are read in the order given, a later one replacing an earlier one's row of the
same key. For each (mode, n) of AFTER, over the seeds both versions ran: how many of them have a
plan, on how many both have one, the mean gap (FC makespan over the proven bound), FC makespan
and bound over those, which version's plan is faster there, and how many plans came from the search
(``incumbent_source`` = ``search``). The code and git revisions of each side are printed first.
With ``--seeds``, one row per (mode, n, seed) instead: each side's budget, whether its search
finished (its search ended by itself, not stopped by the budget or the memory bound:
:func:`cdar.sweeps.stats.search_stopped`),
the bound it proved, its gap, expansions (``nodes``, all its searches) and planning CPU seconds, e.g. the same
instances at two time limits.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from cdar.sweeps.figures import markdown_table, planner_mode
from cdar.sweeps.stats import search_stopped


def rows(paths: list[str]) -> pd.DataFrame:
    """The latest row of each (mode, n, seed) in the tables at ``paths`` (later paths win)."""
    tables = []
    for order, p in enumerate(paths):
        path = Path(p)
        files = [path / "results.parquet", path / "stale.parquet"] if path.is_dir() else [path]
        for f in files:
            if f.exists():
                tables.append(pd.read_parquet(f).assign(_order=order))
    if not tables:
        raise SystemExit(f"no table at {', '.join(paths)}")
    df = pd.concat(tables, ignore_index=True)
    df["mode"] = df.apply(planner_mode, axis=1)
    return df.sort_values(["_order", "created"]).drop_duplicates(["mode", "n", "seed"], keep="last")


def per_seed(both: pd.DataFrame) -> pd.DataFrame:
    """One row per (mode, n, seed) of the paired rows ``both`` (suffixes ``_b`` before, ``_a`` after)."""
    out = []
    for side in ("b", "a"):
        sub = both[[c for c in both.columns if c.endswith(f"_{side}")]]
        both = both.assign(**{f"finished_{side}": ~search_stopped(sub.rename(columns=lambda c: c[:-2]))})
    for _, r in both.sort_values(["mode", "n", "seed"]).iterrows():
        row = {"mode": r["mode"], "n": r["n"], "seed": r["seed"]}
        for side, name in (("b", "before"), ("a", "after")):
            row[f"{name}: budget (s)"] = f"{r[f'planner.time_limit_{side}']:g}"
            row[f"{name}: finished"] = "yes" if r[f"finished_{side}"] else "no"
            row[f"{name}: bound (s)"] = f"{r[f'fc_lower_bound_{side}']:.2f}"
            row[f"{name}: gap"] = f"{r[f'fc_makespan_{side}'] / r[f'fc_lower_bound_{side}']:.4f}"
            row[f"{name}: expansions"] = f"{int(r[f'nodes_{side}']):,}"
            row[f"{name}: CPU (s)"] = f"{r[f'plan_cpu_{side}']:.1f}"
        out.append(row)
    return pd.DataFrame(out)


def main() -> None:
    args = sys.argv[1:]
    seeds = "--seeds" in args
    args = [a for a in args if a != "--seeds"]
    if len(args) < 2:
        raise SystemExit(__doc__.splitlines()[2].strip())
    after, before = rows([args[0]]), rows(args[1:])
    for name, df in (("after", after), ("before", before)):
        fchs = df[df.planner == "fchs"]
        print(
            f"{name}: code {', '.join(sorted(fchs.code_hash.unique()))}; git {', '.join(sorted(fchs.git_rev.unique()))}"
        )
    both = after.merge(before, on=["mode", "n", "seed"], suffixes=("_a", "_b"))
    both = both[both["mode"] != "mchs"]
    if seeds:
        print(markdown_table(per_seed(both)))
        return
    out = []
    for (m, n), g in both.groupby(["mode", "n"]):
        ok = g[(g.status_a == "success") & (g.status_b == "success")]
        gap_a, gap_b = ok.fc_makespan_a / ok.fc_lower_bound_a, ok.fc_makespan_b / ok.fc_lower_bound_b
        out.append(
            {
                "mode": m,
                "n": n,
                "seeds": f"{len(g)} ({g.seed.min()}-{g.seed.max()})",
                "plans before -> after": f"{(g.status_b == 'success').sum()} -> {(g.status_a == 'success').sum()}",
                "both planned": len(ok),
                "mean gap before -> after": f"{gap_b.mean():.3f} -> {gap_a.mean():.3f}",
                "mean FC (s)": f"{ok.fc_makespan_b.mean():.2f} -> {ok.fc_makespan_a.mean():.2f}",
                "mean bound (s)": f"{ok.fc_lower_bound_b.mean():.2f} -> {ok.fc_lower_bound_a.mean():.2f}",
                "after better / equal / worse": (
                    f"{(ok.fc_makespan_a < ok.fc_makespan_b - 1e-9).sum()} / "
                    f"{((ok.fc_makespan_a - ok.fc_makespan_b).abs() <= 1e-9).sum()} / "
                    f"{(ok.fc_makespan_a > ok.fc_makespan_b + 1e-9).sum()}"
                ),
                "from search before -> after": (
                    f"{(g.incumbent_source_b == 'search').sum()} -> {(g.incumbent_source_a == 'search').sum()}"
                ),
            }
        )
    print(markdown_table(pd.DataFrame(out)))


if __name__ == "__main__":
    main()
