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
# # The paper's claims (Sec. VI) beside cdar's figures
#
# One table: each claim, the paper's figure, cdar's figure from the given sweep tables, and
# what is missing where a claim cannot be checked (e.g. execution time before an executor ran).
# Run as a script: `python analysis/claims.py RESULTS OUT_DIR` (RESULTS: one sweep table, or
# several joined with commas, e.g. fig8 + fig9 + fig11). Writes `claims.md` and `claims.csv`.

# %% tags=["parameters"]
# The quick-start sweeps (python -m cdar.sweep experiment=fig8_small, fig9_small, fig11_small).
RESULTS = (
    "runs/sweeps/fig8_small/results.parquet,runs/sweeps/fig9_small/results.parquet,"
    "runs/sweeps/fig11_small/results.parquet"
)
OUT = "analysis/out"

# %%
from pathlib import Path

import pandas as pd

from cdar.formats import atomic_write_bytes
from cdar.sweeps import figures as F

RESULTS, OUT = F.script_args(RESULTS, OUT)
paths = [p for p in RESULTS.split(",") if p]
for p in paths:
    if not Path(p).exists():
        print(f"no table at {p}: its claims stay n/a")
tables = [F.load(p) for p in paths if Path(p).exists()]
df = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=["planner", "status", "n"])
df = df.drop_duplicates("job_key") if "job_key" in df else df
print(f"{len(df)} runs from {len(tables)} table(s)")
have = set(F.available(df, ["exec_time", "conflict_proportion", "mc_makespan", "fc_makespan"])[0])


# %%
def pct(x):
    return "n/a" if x is None or pd.isna(x) else f"{100 * x:.0f}%"


def saving(sub, metric, ours, other):
    if metric not in have or not len(sub):
        return None, f"needs {metric}"
    s = F.relative_saving(sub, metric, ours, other, by=("n",))
    return (s.saving.max(), f"max over n = {s.n.tolist()}") if len(s) else (None, f"no {ours} and {other} runs")


half = df[(df.overlap.round(2) == 0.5)] if len(df) else df
full = df[(df.overlap.round(3) == 1.0)] if len(df) else df
rows = []

v, note = saving(half, "exec_time", "mchs", "split")
rows.append(("MCHS vs Split, rho = 0.5: less execution time", "up to 10%", pct(v), note))
v2, note2 = saving(half, "fc_makespan", "mchs", "split")
rows.append(("MCHS vs Split, rho = 0.5: less FC makespan (the stand-in)", "up to 10%", pct(v2), note2))

d04 = half[(half.density.round(2) == 0.4) & (half.n == 20)] if len(half) else half
for metric in ("exec_time", "fc_makespan"):
    s = F.relative_saving(d04, metric, "mchs", "greedy") if metric in have and len(d04) else pd.DataFrame()
    rows.append(
        (
            f"MCHS vs Greedy, n = 20, D = 0.4: less {metric}",
            "35%",
            pct(s.saving.iloc[0]) if len(s) else "n/a",
            "" if len(s) else (f"needs {metric}" if metric not in have else "no n = 20, D = 0.4 runs of both"),
        )
    )

for metric, claim, paper in (
    ("mc_makespan", "fewer action steps", "50%"),
    ("exec_time", "faster execution", "about 10%"),
    ("fc_makespan", "faster by FC makespan (the stand-in)", "about 10%"),
):
    if metric in have and len(full):
        s = F.relative_saving(full, metric, "mchs", "single")
        val, note = (s.saving.mean(), f"mean over n = {s.n.tolist()}") if len(s) else (None, "no mchs and single runs")
    else:
        val, note = None, f"needs {metric}" if metric not in have else "no rho = 1 runs"
    rows.append((f"rho = 1, MCHS vs single-arm: {claim}", paper, pct(val), note))

ok = full[(full.planner == "mchs") & (full.status == "success")] if len(full) else full
if "conflict_proportion" in have and len(ok) and ok.conflict_proportion.notna().any():
    rows.append(("rho = 1, MCHS: share of time an arm yields", "about 18%", pct(ok.conflict_proportion.mean()), ""))
else:
    rows.append(("rho = 1, MCHS: share of time an arm yields", "about 18%", "n/a", "needs conflict_proportion"))

# the rho = 1 runs (Fig. 11) are on the 0.6 m square, not Fig. 9's 0.9 x 0.6 m table: left out
mchs = df[(df.planner == "mchs") & (df.density.round(2) == 0.3) & (df.overlap < 0.999)] if len(df) else df
metric = "exec_time" if "exec_time" in have else "fc_makespan"
u = (
    F.summarize(mchs.assign(rho=mchs.overlap.round(2)), metric, ["rho"]).dropna(subset=["mean"])
    if len(mchs)
    else pd.DataFrame()
)
if len(u) >= 3:
    low = u.loc[u["mean"].idxmin(), "rho"]
    shape = "U (minimum inside)" if u.rho.min() < low < u.rho.max() else f"no U (minimum at rho = {low:g})"
    rows.append((f"D = 0.3: {metric} over rho", "shallow U", shape, f"rho = {u.rho.tolist()} (rho < 1)"))
else:
    rows.append((f"D = 0.3: {metric} over rho", "shallow U", "n/a", "needs 3 or more rho values"))

claims = pd.DataFrame(rows, columns=["claim", "paper", "cdar", "note"])
text = F.markdown_table(claims)
print(text)

# %%
out = Path(OUT)
atomic_write_bytes(out / "claims.md", (text + "\n").encode())
atomic_write_bytes(out / "claims.csv", claims.to_csv(index=False).encode())
print("wrote", out / "claims.md", "and", out / "claims.csv")
