"""Run folders and a sweep folder for the viewer's tests (the ``view_folders`` fixture of conftest.py).

One instance (12 objects, D = 0.3, rho = 0.5, seed 4) planned twice: by MCHS with the kinematic
executor (``mchs``) and by Greedy without one (``greedy``), written as ``cdar.run`` writes a job's
folder; ``other`` is a plan of another instance. The sweep folder holds both jobs as a sweep does.
"""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from cdar.run import run_job

JOB = ("instance.n=12", "instance.density=0.3", "instance.seed=4")


def make_run(compose_cfg, out: Path, *overrides: str) -> Path:
    """A job's folder written by :func:`cdar.run.run_job` (in-process: no subprocess per folder)."""
    out.mkdir(parents=True, exist_ok=True)
    run_job(compose_cfg(*JOB, *overrides), out)
    return out


def make_sweep(folder: Path, runs: dict[str, Path]) -> Path:
    """A sweep folder with the runs as its jobs (``results.parquet``, ``jobs/<key>/``) and one failed job."""
    rows = []
    for key, run in runs.items():
        job = folder / "jobs" / key
        job.mkdir(parents=True)
        for name in ("instance.json", "plan.json", "result.parquet"):
            if (run / name).exists():
                (job / name).write_bytes((run / name).read_bytes())
        rows.append({**pq.read_table(run / "result.parquet").to_pylist()[0], "job_key": key})
    failed = {**rows[0], "job_key": "failed", "status": "timeout", "message": "time limit", "planner": "fchs"}
    (folder / "jobs" / "failed").mkdir()
    (folder / "jobs" / "failed" / "instance.json").write_bytes(
        (next(iter(runs.values())) / "instance.json").read_bytes()
    )
    rows.append(failed)
    for r in rows:
        r.update(experiment="views", code_hash="test")
    pq.write_table(pa.Table.from_pylist(rows), folder / "results.parquet")
    return folder
