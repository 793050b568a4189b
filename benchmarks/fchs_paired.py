"""FCHS rows of two versions of the code paired on the same instances: before -> after per (mode, n).

    python benchmarks/fchs_paired.py AFTER BEFORE [BEFORE...]

AFTER and each BEFORE are sweep tables (``results.parquet`` of a bench_fchs sweep, or any
parquet of its rows; a sweep folder reads its ``results.parquet`` and ``stale.parquet``). Rows
are keyed by (mode, n, seed), the latest row of a key counting (as in analysis/bench_fchs.py);
the BEFORE tables are read in the order given, a later one replacing an earlier one's row of the
same key. For each (mode, n) of AFTER, over the seeds both versions ran: how many of them have a
plan, on how many both have one, the mean gap (FC makespan over the proven bound), FC makespan
and bound over those, which version's plan is faster there, and how many plans came from the search
(``incumbent_source`` = ``search``). The code and git revisions of each side are printed first.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from cdar.sweeps.figures import planner_mode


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


def main() -> None:
    if len(sys.argv) < 3:
        raise SystemExit(__doc__.splitlines()[2].strip())
    after, before = rows([sys.argv[1]]), rows(sys.argv[2:])
    for name, df in (("after", after), ("before", before)):
        fchs = df[df.planner == "fchs"]
        print(
            f"{name}: code {', '.join(sorted(fchs.code_hash.unique()))}; git {', '.join(sorted(fchs.git_rev.unique()))}"
        )
    both = after.merge(before, on=["mode", "n", "seed"], suffixes=("_a", "_b"))
    both = both[both["mode"] != "mchs"]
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
    table = pd.DataFrame(out)
    cols = list(table.columns)
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for _, r in table.iterrows():
        print("| " + " | ".join(str(r[c]) for c in cols) + " |")


if __name__ == "__main__":
    main()
