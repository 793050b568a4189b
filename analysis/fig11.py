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
# # Fig. 11: full overlap (rho = 1): dual-arm MCHS vs single-arm MCHS
#
# Paper Sec. VI: MCHS saves 50% of the action steps, but each arm yields about 18% of the
# time, so execution is only about 10% faster than the single-arm plan.
# Run as a script: `python analysis/fig11.py RESULTS OUT_DIR [paper=true]` (paper: no title, a PDF too).

# %% tags=["parameters"]
# The quick-start sweep (python -m cdar.sweep experiment=fig11_small); the paper-size one is fig11.
RESULTS = "runs/sweeps/fig11_small/results.parquet"
OUT = "analysis/out"
PAPER = False  # paper=true: no title, and a PDF beside the PNG (IEEE column widths)

# %%
from cdar.sweeps import figures as F
from cdar.sweeps import stats as S

RESULTS, OUT = F.script_args(RESULTS, OUT)
PAPER = F.option("paper", PAPER)
df = F.load(RESULTS)
df, left_out = S.select(df[df.planner.isin(["mchs", "single"])], overlap=1.0)
print(left_out or "all rows are of rho = 1")
print(f"{len(df)} runs at rho = 1 of {sorted(df.planner.unique())}")

# %%
time_metric, lacking = F.exec_or_fc(df)
fig, missing = F.line_figure(
    df,
    [
        "mc_makespan",
        time_metric,
        "conflict_proportion",
        "plan_time",
    ],
    title="Fig. 11: rho = 1, dual-arm MCHS vs single-arm",
    paper=PAPER,
)
missing = lacking + missing
if missing:
    print(
        "not in this table (run with an executor to get them):",
        ", ".join(missing),
        lacking and "(FC makespan drawn instead)",
    )
print("wrote", F.save(fig, OUT, "fig11.png", PAPER))
F.show(fig)

# %%
for metric in ("mc_makespan", "exec_time", "fc_makespan"):
    if metric in missing:
        continue
    s = S.compare(df, metric, "mchs", "single", by=("n",))
    print(f"MCHS saving against single-arm in {metric} (a = mchs, b = single; 95 % bootstrap intervals):")
    print(s.round(3).to_string(index=False) if len(s) else "  no common points")
