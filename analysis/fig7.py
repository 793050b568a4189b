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
# # Fig. 7: FCHS vs MCHS (rho = 0.5, D = 0.3)
#
# Paper Sec. VI: "While FCHS shows slight advantage in actual execution time, it incurs
# significantly more computation time and is more prone to planning failure."
# Input: a sweep table, e.g. of `python -m cdar.sweep experiment=fig7` (or `fig7_small`).
# Run as a script: `python analysis/fig7.py RESULTS OUT_DIR [paper=true]` (paper: no title, a PDF too).

# %% tags=["parameters"]
# The quick-start sweep (python -m cdar.sweep experiment=fig7_small); the paper-size one is fig7.
RESULTS = "runs/sweeps/fig7_small/results.parquet"
OUT = "analysis/out"
PAPER = False  # paper=true: no title, and a PDF beside the PNG (IEEE column widths)

# %%
from cdar.sweeps import figures as F
from cdar.sweeps import stats as S

RESULTS, OUT = F.script_args(RESULTS, OUT)
PAPER = F.option("paper", PAPER)
df = F.load(RESULTS)
df, left_out = S.select(df[df.planner.isin(["fchs", "mchs"])], overlap=0.5, density=0.3)  # the paper's cell
print(left_out or "all rows are of rho = 0.5, D = 0.3")
print(f"{len(df)} runs of {sorted(df.planner.unique())}, n = {sorted(df.n.dropna().unique().tolist())}")

# %% [markdown]
# Execution time needs an executor (`executor=kinematic` or `pybullet`); the FC makespan of
# `cdar.timing` is the planner-side estimate of it; `fc_lower_bound` is the bound FCHS proved on
# the FC optimum of its model (none for MCHS, whose bound counts steps). The panel after the
# success panel counts the runs whose search finished before the budget stopped it (a stopped
# FCHS search still returns its best plan, with its proven factor: a success).

# %%
fig, missing = F.line_figure(
    df,
    ["finished_rate", "exec_time", "fc_makespan", "fc_lower_bound", "mc_makespan", "plan_time"],
    title="Fig. 7: FCHS vs MCHS, rho = 0.5, D = 0.3",
    paper=PAPER,
)
if missing:
    print("not in this table (run with an executor to get them):", ", ".join(missing))
print("wrote", F.save(fig, OUT, "fig7.png", PAPER))
F.show(fig)
