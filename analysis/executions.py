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
# # How a sweep's plans were made and carried out
#
# Per point of one sweep table (planner, n, density, rho, table size): how many jobs ran, how many
# ended in a valid plan, a timeout or another status, how many of the valid plans the executor
# carried out (every object within its tolerance of the goal, none knocked over), the largest
# final pose error, and the wall time the jobs took. Then every valid plan whose execution failed,
# with the executor's message (for PyBullet: the object, the action, its displacement and what
# touched it), and every job that ended without a plan. `realtime` is the executor's speed:
# simulated seconds per wall second (median over the point's executions).
# Run as a script: `python analysis/executions.py RESULTS OUT_DIR`. Writes `<experiment>_executions.md`
# and `<experiment>_executions.csv`.

# %% tags=["parameters"]
RESULTS = "runs/sweeps/fig8_small/results.parquet"
OUT = "analysis/out"

# %%
from pathlib import Path

import pandas as pd

from cdar.formats import atomic_write_bytes
from cdar.sweeps import figures as F

RESULTS, OUT = F.script_args(RESULTS, OUT)
df = F.load(RESULTS)
EXPERIMENT = F.one_experiment(df, RESULTS)
executors = sorted(df.executor.dropna().unique())
revisions = sorted(df.git_rev.dropna().unique())
POINT = ["planner", "n", "density", "rho", "table"]
df = df.assign(
    density=df["instance.density"] if "instance.density" in df else df["density"],
    rho=df["overlap"].round(2),
    table=df["width"].map("{:g}".format) + " x " + df["height"].map("{:g}".format),
    planned=df.status == "success",
    executed=df["exec_success"] == True,  # noqa: E712 - a nullable column
)
df["exec_failed"] = df.planned & df["exec_success"].notna() & ~df.executed
df["speed"] = df.exec_time / df.exec_wall_time  # simulated seconds per wall second (null unless executed)
print(f"{EXPERIMENT}: {len(df)} jobs, executor {executors}, code {revisions}")


# %%
def count(s: pd.Series, value: str) -> int:
    return int((s == value).sum())


points = (
    df.groupby(POINT, sort=True)
    .agg(
        jobs=("status", "size"),
        valid=("planned", "sum"),
        timeout=("status", lambda s: count(s, "timeout")),
        other=("status", lambda s: int((~s.isin(["success", "timeout"])).sum())),
        executed=("executed", "sum"),
        exec_failed=("exec_failed", "sum"),
        max_error_mm=("max_pose_error", lambda s: round(1000 * s.max(), 2) if s.notna().any() else None),
        plan_wall_s=("plan_time", lambda s: round(s.sum(), 1)),
        exec_wall_s=("exec_wall_time", lambda s: round(s.sum(), 1)),
        realtime=("speed", lambda s: round(s.median(), 1) if s.notna().any() else None),
        job_wall_s=("wall_time", lambda s: round(s.sum(), 1)),
    )
    .reset_index()
)
valid = int(df.planned.sum())
executed = int(df.executed.sum())
share = executed / valid if valid else float("nan")
summary = (
    f"{EXPERIMENT}: {len(df)} jobs (executor {', '.join(executors) or 'none'}; code {', '.join(revisions)}); "
    f"{valid} valid plans, {executed} executed ({100 * share:.1f} %), "
    f"{int(df.exec_failed.sum())} executions failed; timeouts {count(df.status, 'timeout')}, "
    f"other statuses {int((~df.status.isin(['success', 'timeout'])).sum())}; "
    f"wall time of the jobs {df.wall_time.sum() / 3600:.2f} h (summed over jobs, not elapsed)."
)
print(summary)
print(F.markdown_table(points))

# %%
failed = df[df.exec_failed].sort_values([*POINT, "seed"])
failures = [
    f"- {r.planner}, n = {r.n}, D = {r.density:g}, rho = {r.rho:g}, seed {r.seed}: {r.exec_message}"
    for r in failed.itertuples()
]
unplanned = df[~df.planned].sort_values([*POINT, "seed"])
no_plan = [
    f"- {r.planner}, n = {r.n}, D = {r.density:g}, rho = {r.rho:g}, seed {r.seed}: {r.status}"
    + (f" ({str(r.message).splitlines()[0]})" if isinstance(r.message, str) and r.message else "")
    for r in unplanned.itertuples()
]
print("\n".join(failures) or "every valid plan was executed")

# %%
out = Path(OUT)
out.mkdir(parents=True, exist_ok=True)
text = "\n\n".join(
    [
        summary,
        "Per point: jobs; valid plans; timeouts; other statuses (failure, error, interrupted); valid plans "
        "executed; executions failed; largest final pose error of the executed plans (mm); wall time of "
        "planning, of execution and of the whole jobs, summed over the point's jobs (s); realtime: the "
        "executions' simulated time over their wall time (median, on the loaded machine).",
        F.markdown_table(points),
        "Executions that failed:\n\n" + ("\n".join(failures) or "none"),
        "Jobs without a plan:\n\n" + ("\n".join(no_plan) or "none"),
    ]
)
atomic_write_bytes(out / f"{EXPERIMENT}_executions.md", (text + "\n").encode())
atomic_write_bytes(out / f"{EXPERIMENT}_executions.csv", points.to_csv(index=False).encode())
print("wrote", out / f"{EXPERIMENT}_executions.md", "and", out / f"{EXPERIMENT}_executions.csv")
