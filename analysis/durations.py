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
# paper's speed) and `speed` (the paper's durations at the UR5e speed). Per timing and cell, on
# the instances that every compared planner solved and executed (paired), this prints the
# saving of the first planner against each other one in execution time and in FC makespan (the
# same timing without the arms' conflicts), with a 95 % bootstrap interval over the paired
# instances, beside the step ratio and the first planner's yield share.
# Run as a script: `python analysis/durations.py RESULTS OUT_DIR` (one sweep table). Writes
# `durations.md` and `durations.csv`.

# %% tags=["parameters"]
RESULTS = "runs/sweeps/fig11_durations/results.parquet"
OUT = "analysis/out"

# %%
from pathlib import Path

import numpy as np
import pandas as pd

from cdar.formats import atomic_write_bytes
from cdar.sweeps import figures as F

RESULTS, OUT = F.script_args(RESULTS, OUT)
df = F.load(RESULTS)
experiments = sorted(df.experiment.dropna().unique())
if len(experiments) != 1:
    raise SystemExit(f"error: {RESULTS} holds rows of {len(experiments)} experiments {experiments}; give one")
EXPERIMENT = experiments[0]
TIMINGS = ["paper", "durations", "speed", "ur5e"]
unknown = sorted(set(df.tag.unique()) - set(TIMINGS))
if unknown:
    raise SystemExit(f"error: {RESULTS} has rows tagged {unknown}: not a durations experiment")
OURS = "mchs"
OTHERS = [p for p in ("single", "split", "greedy") if p in set(df.planner)]
# Cells by the generator's settings (the realised density of an instance differs in the last digits).
CELL = [c for c in ("instance.density", "instance.n") if df[c].nunique() > 1] or ["instance.n"]
print(f"{EXPERIMENT}: {len(df)} runs, timings {sorted(df.tag.unique())}, {OURS} against {OTHERS}, cells by {CELL}")


# %%
def bootstrap_ci(ours: np.ndarray, other: np.ndarray, reps: int = 2000, seed: int = 0) -> tuple[float, float]:
    """95 % percentile interval of ``1 - sum(ours) / sum(other)`` over resampled paired instances."""
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(ours), size=(reps, len(ours)))
    savings = 1 - ours[idx].sum(axis=1) / other[idx].sum(axis=1)
    lo, hi = np.percentile(savings, [2.5, 97.5])
    return float(lo), float(hi)


def paired(df: pd.DataFrame, other: str) -> pd.DataFrame:
    """One row per timing and cell: ``OURS`` against ``other`` on the instances both executed."""
    done = df[(df.status == "success") & (df.exec_success == True)]  # noqa: E712 - a nullable column
    key = ["tag", *CELL, "instance.seed"]
    both = done[done.planner == OURS].merge(done[done.planner == other], on=key, suffixes=("_a", "_b"))
    runs = df[df.planner == OURS].groupby(["tag", *CELL]).size()
    rows = []
    for (tag, *cell), g in both.groupby(["tag", *CELL]):
        ex_a, ex_b = g.exec_time_a.to_numpy(float), g.exec_time_b.to_numpy(float)
        fc_a, fc_b = g.fc_makespan_a.to_numpy(float), g.fc_makespan_b.to_numpy(float)
        lo, hi = bootstrap_ci(ex_a, ex_b)
        yield_share = ((g.exec_yield0_a + g.exec_yield1_a) / (2 * g.exec_time_a)).mean()
        rows.append(
            {
                "timing": tag,
                **{c.removeprefix("instance."): v for c, v in zip(CELL, cell)},
                "vs": other,
                "paired": f"{len(g)}/{runs.get((tag, *cell), 0)}",
                "step ratio": round(float((g.mc_makespan_a / g.mc_makespan_b).mean()), 3),
                "FC saving": f"{1 - fc_a.sum() / fc_b.sum():.1%}",
                "execution saving": f"{1 - ex_a.sum() / ex_b.sum():.1%}",
                "95% CI": f"[{lo:.1%}, {hi:.1%}]",
                f"{OURS} yield share": f"{yield_share:.1%}",
            }
        )
    out = pd.DataFrame(rows)
    if len(out):
        out["timing"] = pd.Categorical(out.timing, TIMINGS, ordered=True)
        cells = [c.removeprefix("instance.") for c in CELL]
        out = out.sort_values(["vs", *cells[:-1], "timing", cells[-1]]).reset_index(drop=True)
    return out


table = pd.concat([paired(df, other) for other in OTHERS], ignore_index=True)
print(F.markdown_table(table))

# %%
out = Path(OUT)
out.mkdir(parents=True, exist_ok=True)
head = (
    f"{EXPERIMENT}: {len(df)} runs; saving = 1 - sum({OURS}) / sum(other) over the paired instances "
    "(both planners' plans valid and executed); 95% CI: percentile bootstrap over those instances "
    "(2000 resamples, seed 0); FC saving: the same timing without conflicts (FC makespan); yield share: "
    f"{OURS}'s yielding time per arm / execution time.\n\n"
)
atomic_write_bytes(out / "durations.md", (head + F.markdown_table(table) + "\n").encode())
atomic_write_bytes(out / "durations.csv", table.to_csv(index=False).encode())
print("wrote", out / "durations.md", "and", out / "durations.csv")
