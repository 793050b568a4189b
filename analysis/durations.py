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
# # How the execution-time comparisons depend on the FC durations
#
# The `fig11_durations` and `fig8_durations` experiments execute the same plans under four
# timings (row `tag`): `paper` (t_grasp = t_release = t_handoff = t_d at 0.5 m/s, the paper's
# metric), `ur5e` (measured on the PyBullet UR5e arms), `durations` (the UR5e durations at the
# paper's speed) and `speed` (the paper's durations at the UR5e speed); and `calibrated`, the UR5e
# timing with the kinematic executor's conflicts calibrated to PyBullet too
# (`executor=kinematic_ur5e`). Per timing and cell, this
# prints MCHS's saving against each other planner in execution time and in FC makespan (the same
# timing without the arms' conflicts), paired on the instances both planners solved and executed
# (`cdar.sweeps.stats.compare`, with its bootstrap interval), beside the step ratio and MCHS's
# yield share.
# Run as a script: `python analysis/durations.py RESULTS OUT_DIR` (one sweep table). Writes
# `durations.md` and `durations.csv`.

# %% tags=["parameters"]
RESULTS = "runs/sweeps/fig11_durations/results.parquet"
OUT = "analysis/out"

# %%
from pathlib import Path

import pandas as pd

from cdar.formats import atomic_write_bytes
from cdar.sweeps import figures as F
from cdar.sweeps import stats
from cdar.sweeps.claims import pct

RESULTS, OUT = F.script_args(RESULTS, OUT)
df = F.load(RESULTS)
EXPERIMENT = F.one_experiment(df, RESULTS)
TIMINGS = ["paper", "durations", "speed", "ur5e", "calibrated"]
unknown = sorted(set(df.tag.unique()) - set(TIMINGS))
if unknown:
    raise SystemExit(f"error: {RESULTS} has rows tagged {unknown}: not a durations experiment")
OURS = "mchs"
OTHERS = [p for p in ("single", "split", "greedy") if p in set(df.planner)]
# A cell: the generator's density (where the grid has several) and n.
CELL = ["density", "n"] if df["instance.density"].nunique() > 1 else ["n"]
df["density"] = df["instance.density"]
# Only executed runs count: their execution time, and the FC and MC makespans compared beside it.
METRICS = ("exec_time", "fc_makespan", "mc_makespan")
executed = df["exec_success"] == True  # noqa: E712 - a nullable column
for metric in METRICS:
    df[metric] = df[metric].where(executed)
print(f"{EXPERIMENT}: {len(df)} runs, timings {sorted(df.tag.unique())}, {OURS} against {OTHERS}, cells by {CELL}")


# %%
def durations_table(df: pd.DataFrame, other: str) -> pd.DataFrame:
    """One row per timing and cell: ``OURS`` against ``other``, paired on the instances both executed."""
    by = ["tag", *CELL]
    execution, fc, steps = (stats.compare(df, metric, OURS, other, by=by) for metric in METRICS)
    ours = df[(df.status == "success") & df.exec_time.notna() & (df.planner == OURS)]
    share = ((ours.exec_yield0 + ours.exec_yield1) / (2 * ours.exec_time)).groupby([ours[c] for c in by]).mean()
    rows = []
    for e, f, s in zip(execution.itertuples(), fc.itertuples(), steps.itertuples()):
        key = tuple(getattr(e, c) for c in by)
        rows.append(
            {
                "timing": key[0],
                **dict(zip(CELL, key[1:])),
                "vs": other,
                "paired": f"{e.pairs}/{e.runs_a}",
                "step ratio": round(1 - s.paired_saving, 3),
                "FC saving": pct(f.paired_saving, f.paired_lo, f.paired_hi),
                "execution saving": pct(e.paired_saving, e.paired_lo, e.paired_hi),
                f"{OURS} yield share": pct(share.get(key, float("nan"))),
            }
        )
    out = pd.DataFrame(rows)
    if len(out):
        out["timing"] = pd.Categorical(out.timing, TIMINGS, ordered=True)
        out = out.sort_values(["vs", *CELL[:-1], "timing", CELL[-1]]).reset_index(drop=True)
    return out


table = pd.concat([durations_table(df, other) for other in OTHERS], ignore_index=True)
print(F.markdown_table(table))

# %%
out = Path(OUT)
out.mkdir(parents=True, exist_ok=True)
head = (
    f"{EXPERIMENT}: {len(df)} runs; saving = 1 - mean({OURS}) / mean(other) over the paired instances "
    f"(both planners' plans valid and executed), with the {stats.CI_NOTE}; FC saving: the same timing "
    f"without conflicts (FC makespan); step ratio: {OURS}'s MC makespan over the other's (paired means); "
    f"yield share: {OURS}'s yielding time per arm over its execution time.\n\n"
)
atomic_write_bytes(out / "durations.md", (head + F.markdown_table(table) + "\n").encode())
atomic_write_bytes(out / "durations.csv", table.to_csv(index=False).encode())
print("wrote", out / "durations.md", "and", out / "durations.csv")
