# ---
# jupyter:
#   jupytext:
#     formats: py:percent,ipynb
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # FCHS's modes against MCHS (rho = 0.5, D = 0.3, ordered goals)
#
# Input: the folder of `python -m cdar.sweep experiment=bench_fchs` (run in parts, see
# `benchmarks/bench_fchs_parts.sh`; each part moves the other parts' rows to `stale.parquet`, so
# both tables are read, and of a job run by two versions of the code the latest run counts).
# Run as a script: `python analysis/bench_fchs.py RESULTS OUT_DIR` (RESULTS: the sweep's
# `results.parquet`; its folder's `stale.parquet` is read too).
#
# A mode is exact FCHS, `planner.weight=W` or `planner.anytime=true`. Per mode and n: runs,
# plans (status success: a validated plan within the budget), *finished* (the searches ended by
# themselves, not stopped by the budget or the memory bound: the row's `stopped`, read by
# `cdar.sweeps.stats.search_stopped`, which counts a run of older rows past 90% of the budget,
# where a search holding a plan settles, as stopped; for exact FCHS, its optimum in its model is
# proved), the FC gap `fc_makespan / fc_lower_bound` (the plan's FC makespan over the bound
# its searches proved on the optimum of FCHS's model, buffer travel charged to nominal
# poses: a real buffer pose nearer than the nominal one can make it below 1), how many plans are
# proved within 1.1 of that bound, where the plans came from (`incumbent_source`), and on how many
# instances the plan's FC makespan is below MCHS's on the same instance.

# %% tags=["parameters"]
RESULTS = "runs/sweeps/bench_fchs/results.parquet"
OUT = "analysis/out"

# %%
from pathlib import Path

import pandas as pd

from cdar.sweeps import figures as F
from cdar.sweeps.stats import search_stopped

RESULTS, OUT = F.script_args(RESULTS, OUT)
results = Path(RESULTS) / "results.parquet" if Path(RESULTS).is_dir() else Path(RESULTS)  # a sweep folder too
stale = results.with_name("stale.parquet")
tables = [F.load(results)] + ([F.load(stale)] if stale.exists() else [])
df = pd.concat(tables, ignore_index=True).drop_duplicates("job_key", keep="first")


df["mode"] = df.apply(F.planner_mode, axis=1)
# A job run again by other code has a row of each: the latest run of each (mode, n, seed) counts.
df = df.sort_values("created").drop_duplicates(["mode", "n", "seed"], keep="last")
limit = df["planner.time_limit"].max()
print(f"{len(df)} runs; time limit {limit:g} s; n = {sorted(df.n.unique().tolist())}")
for name, g in df.groupby("mode"):
    print(f"  {name}: code {', '.join(sorted(g.code_hash.unique()))}, git {', '.join(sorted(g.git_rev.unique()))}")

# %%
ok = df.status == "success"
mchs = df[(df["mode"] == "mchs") & ok].set_index(["n", "seed"])["fc_makespan"]


def cell(name: str, g: pd.DataFrame) -> dict:
    """The figures of one (mode, n) cell."""
    s = g[g.status == "success"]
    gap = s.fc_makespan / s.fc_lower_bound
    ref = mchs.reindex(list(zip(s.n, s.seed)))
    # Blank, not 0, where the table holds no MCHS run of these instances (a part run on its own).
    compared = name != "mchs" and bool(ref.notna().any())
    beats = int((s.fc_makespan.to_numpy() < ref.to_numpy() - 1e-9).sum()) if compared else None
    sources = s.incumbent_source.value_counts().to_dict()
    return dict(
        {
            "mode": name,
            "n": g.n.iloc[0],
            "runs": len(g),
            "plans": len(s),
            "finished": int((~search_stopped(g)).sum()),
            "mean gap": round(gap.mean(), 3) if len(gap.dropna()) else None,
            "max gap": round(gap.max(), 3) if len(gap.dropna()) else None,
            "gap <= 1.1": int((gap <= 1.1 + 1e-9).sum()) if len(gap.dropna()) else None,
            "mean FC (s)": round(s.fc_makespan.mean(), 2) if len(s) else None,
            "mean bound (s)": round(s.fc_lower_bound.mean(), 2) if s.fc_lower_bound.notna().any() else None,
            "median plan time (s)": round(g.plan_time.median(), 2),
            "median time to first (s)": round(s.time_to_first.median(), 3) if s.time_to_first.notna().any() else None,
            "from search / mchs_seed": f"{sources.get('search', 0)} / {sources.get('mchs_seed', 0)}",
            "FC below MCHS's": beats,
        }
    )


table = pd.DataFrame([cell(m, g) for (m, _), g in df.groupby(["mode", "n"])])
table = table.astype({"gap <= 1.1": "Int64", "FC below MCHS's": "Int64"})  # counts, blank where none
print(F.markdown_table(table.astype(object).where(table.notna(), "")))

# %% [markdown]
# Exact FCHS's runs that did not finish: how far their bound is from their plan (the part of the
# gap that more expansions would have to close), and the expansions they made.

# %%
exact = df[(df["mode"] == "fchs exact") & search_stopped(df)]
if len(exact):
    left = exact.assign(gap=exact.fc_makespan / exact.fc_lower_bound)[["n", "seed", "status", "gap", "nodes"]]
    print(F.markdown_table(left.sort_values(["n", "seed"]).round(3)))

# %%
fig, missing = F.line_figure(
    df,
    ["finished_rate", "fc_makespan", "fc_lower_bound", "plan_time"],  # solved and finished: two panels
    hue="mode",
    title=f"FCHS modes vs MCHS, rho = 0.5, D = 0.3, {limit:g} s per run",
)
print("wrote", F.save(fig, OUT, "bench_fchs.png"))
F.show(fig)
