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
# # Fig. 9: MCHS as the overlap ratio rho varies (D = 0.3)
#
# Paper Sec. VI: as rho grows, fewer handoffs and action steps but more path conflicts
# (conflict proportion: the share of execution time an arm yields to the other), hence a
# shallow "U" of execution time over rho. One line per rho.
# Run as a script: `python analysis/fig9.py RESULTS OUT_DIR`.

# %% tags=["parameters"]
# The quick-start sweep (python -m cdar.sweep experiment=fig9_small); the paper-size one is fig9.
RESULTS = "runs/sweeps/fig9_small/results.parquet"
OUT = "analysis/out"

# %%
from cdar.sweeps import figures as F

RESULTS, OUT = F.script_args(RESULTS, OUT)
df = F.load(RESULTS)
df = df[df.planner == "mchs"].copy()
df["rho"] = df["overlap"].round(2)
print(f"{len(df)} MCHS runs; rho = {sorted(df.rho.unique().tolist())}")

# %%
fig, missing = F.line_figure(
    df,
    ["mc_makespan", "exec_time", "conflict_proportion", "handoffs", "fc_makespan"],
    hue="rho",
    title="Fig. 9: MCHS over rho, D = 0.3",
)
if missing:
    print("not in this table (run with an executor to get them):", ", ".join(missing))
print("wrote", F.save(fig, OUT, "fig9.png"))
F.show(fig)

# %% [markdown]
# Execution time (or its FC estimate) against rho, averaged over n: the "U".

# %%
metric = "exec_time" if "exec_time" not in missing else "fc_makespan"
fig2, _ = F.line_figure(df.assign(all="all n"), [metric], hue="all", x="rho", title=f"{metric} over rho")
print(F.summarize(df, metric, ["rho"])[["rho", "mean", "std", "count"]].to_string(index=False))
print("wrote", F.save(fig2, OUT, "fig9_u.png"))
