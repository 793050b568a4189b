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
# # Benchmarks: the tables of the `bench_*` grids
#
# Input: the table of one `bench_*` sweep (or several joined with commas), e.g.
# `python -m cdar.sweep experiment=bench_mchs_ordered out=benchmarks/out/bench_mchs_ordered n_jobs=2`.
# Run as a script: `python analysis/bench.py RESULTS OUT_DIR`. Prints, and writes as
# `OUT_DIR/<experiment>.md`, per grid: the code its rows came from, the planner configuration,
# the table per cell, the grid's own comparison (TRLB's runs, the random cases' pairs, the
# plan-time cell, MCHS against the single-arm planner) and the grid's targets, met or missed.
#
# A table whose rows come from more than one version of cdar's sources is refused
# (`ALLOW_MIXED = True` reports it anyway, flagged), and rows made by other code than this
# checkout's are labelled so: a figure is only as current as the code that made it.

# %% tags=["parameters"]
RESULTS = "benchmarks/out/bench_mchs_ordered/results.parquet"
OUT = "analysis/out"
TRLB_REFERENCE = "benchmarks/trlb_reference.json"
ALLOW_MIXED = False
# Seconds per instance for the geometry-free optimum of bench_mchs_ordered's plans (0: leave it out).
GEOMETRY_FREE_LIMIT = 10.0

# %%
from pathlib import Path

from cdar.formats import atomic_write_bytes
from cdar.sweeps import bench as B
from cdar.sweeps import figures as F
from cdar.sweeps.grid import code_fingerprint

RESULTS, OUT, TRLB_REFERENCE = F.script_args(RESULTS, OUT, TRLB_REFERENCE)
current = code_fingerprint()
reports = {}
for path in [p for p in RESULTS.split(",") if p]:
    df = F.load(path)
    jobs = Path(path).parent / "jobs"
    for experiment, rows in df.groupby("experiment", sort=True):
        revision, single = B.code_revisions(rows, current)
        if not single and not ALLOW_MIXED:
            raise B.MixedRevisions(f"{path}, {experiment}: {revision}; run the sweep again (or ALLOW_MIXED = True)")
        lines = [f"## {experiment}", "", f"{len(rows)} rows of {path}; {revision}."]
        if not single:
            lines.append("**Mixed code: the figures below do not describe one version of the planners.**")
        config, one = B.configuration(rows)
        lines += [f"Planner configuration{'' if one else 's'}: `{config}`.", ""]
        if experiment != "bench_mchs_random300":
            rows = B.with_root_bounds(rows, jobs)
        if experiment == "bench_mchs_ordered" and GEOMETRY_FREE_LIMIT:
            rows = B.with_geometry_free(rows, jobs, float(GEOMETRY_FREE_LIMIT))
        if str(experiment).startswith("bench_planners"):
            lines += B.planner_tables(rows, B.TRLB_CELLS if experiment == "bench_planners_trlb" else None)
            halving = B.halving_line(rows)
            lines += [halving, ""] if halving else []
        elif experiment != "bench_mchs_random300":
            lines += [B.cell_table(rows), ""]
        reference = None
        if experiment == "bench_mchs_trlb":
            reference = B.load_reference(TRLB_REFERENCE)
            lines += [*B.trlb_lines(rows, reference), ""]
        elif experiment == "bench_mchs_random300":
            lines += [*B.random_lines(rows), ""]
        elif experiment == "bench_mchs_cell":
            lines += [B.plan_time_line(rows), ""]
        checks = B.targets(str(experiment), rows, reference)
        if checks:
            lines += ["Targets:", *checks, ""]
        reports[experiment] = "\n".join(lines)

# %%
for experiment, text in reports.items():
    print(text)
    atomic_write_bytes(Path(OUT) / f"{experiment}.md", text.encode())
