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
# Run as a script: `python analysis/fig9.py RESULTS OUT_DIR [paper=true]` (paper: no title, a PDF too).

# %% tags=["parameters"]
# The quick-start sweep (python -m cdar.sweep experiment=fig9_small); the paper-size one is fig9.
RESULTS = "runs/sweeps/fig9_small/results.parquet"
OUT = "analysis/out"
PAPER = False  # paper=true: no title, and a PDF beside the PNG (IEEE column widths)

# %%
from cdar.sweeps import figures as F
from cdar.sweeps import stats as S

RESULTS, OUT = F.script_args(RESULTS, OUT)
PAPER = F.option("paper", PAPER)
df = F.load(RESULTS)
df = df[df.planner == "mchs"]
df, left_out = S.one_table(df)  # rho = 1 runs on the 0.6 m square, rho < 1 on 0.9 x 0.6 m
print(left_out or "all rows are on one table")
df = df.assign(rho=df["overlap"].round(2))
print(f"{len(df)} MCHS runs; rho = {sorted(df.rho.unique().tolist())}")

# %%
time_metric, lacking = F.exec_or_fc(df)
fig, missing = F.line_figure(
    df,
    [
        "mc_makespan",
        time_metric,
        "conflict_proportion",
        "handoffs",
    ],
    hue="rho",
    title="Fig. 9: MCHS over rho, D = 0.3",
    paper=PAPER,
)
missing = lacking + missing
if missing:
    print(
        "not in this table (run with an executor to get them):",
        ", ".join(missing),
        lacking and "(FC makespan drawn instead)",
    )
print("wrote", F.save(fig, OUT, "fig9.png", PAPER))
F.show(fig)

# %% [markdown]
# Execution time (or its FC estimate) against rho, one line per n (the instances of different n are
# not averaged together): the "U".

# %%
metric = time_metric
fig2, _ = F.line_figure(df, [metric], hue="n", x="rho", title=f"Fig. 9: MCHS {metric} over rho, D = 0.3", paper=PAPER)
print(F.summarize(df, metric, ["n", "rho"])[["n", "rho", "mean", "lo", "hi", "count", "runs"]].to_string(index=False))
print("wrote", F.save(fig2, OUT, "fig9_u.png", PAPER))
