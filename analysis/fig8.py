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
# # Fig. 8: MCHS vs Single-MCHS-Split vs Greedy over density (rho = 0.5)
#
# Paper Sec. VI: MCHS saves up to 10% execution time against Split, and 35% against Greedy
# in 20-object instances at D = 0.4. One row of panels per density D.
# Run as a script: `python analysis/fig8.py RESULTS OUT_DIR [paper=true]` (paper: no title, a PDF too).

# %% tags=["parameters"]
# The quick-start sweep (python -m cdar.sweep experiment=fig8_small); the paper-size one is fig8.
RESULTS = "runs/sweeps/fig8_small/results.parquet"
OUT = "analysis/out"
PAPER = False  # paper=true: no title, and a PDF beside the PNG (IEEE column widths)

# %%
from cdar.sweeps import figures as F
from cdar.sweeps import stats as S

RESULTS, OUT = F.script_args(RESULTS, OUT)
PAPER = F.option("paper", PAPER)
df = F.load(RESULTS)
df, left_out = S.select(df[df.planner.isin(["mchs", "split", "greedy"])], overlap=0.5)  # the paper's rho
print(left_out or "all rows are of rho = 0.5")
df = df.assign(D=df["density"].round(2))
print(f"{len(df)} runs; D = {sorted(df.D.unique().tolist())}; planners {sorted(df.planner.unique())}")

# %%
time_metric, lacking = F.exec_or_fc(df)
fig, missing = F.line_figure(
    df,
    [time_metric, "mc_makespan", "buffer_moves", "plan_time"],
    panel="D",
    title="Fig. 8: algorithms over density, rho = 0.5",
    paper=PAPER,
)
missing = lacking + missing
if missing:
    print(
        "not in this table (run with an executor to get them):",
        ", ".join(missing),
        lacking and "(FC makespan drawn instead)",
    )
print("wrote", F.save(fig, OUT, "fig8.png", PAPER))
F.show(fig)

# %% [markdown]
# Savings of MCHS per (D, n): `1 - mean(MCHS) / mean(baseline)`, unpaired (each over its own finished
# runs, as the points above) and paired (over the instances both finished), with 95 % bootstrap
# intervals (`cdar.sweeps.stats`).

# %%
metric = time_metric
for base in ("split", "greedy"):
    s = S.compare(df, metric, "mchs", base, by=("D", "n"))
    print(f"MCHS vs {base} ({metric}; a = mchs, b = {base}):")
    print(s.round(3).to_string(index=False) if len(s) else "  no common points")
