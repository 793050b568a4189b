"""Sweep jobs on a SLURM cluster through submitit (the ``slurm`` extra): ``backend=submitit``.

Each job runs :func:`cdar.sweeps.runner.execute` inside its own cluster job,
so the watchdog, the failure rows and the row format are the ones of the
local backends; the sweep's table, resume and code-hash keys are unchanged
(the caller stores the rows as they arrive). ``cluster`` is submitit's:
``None`` picks SLURM when ``sbatch`` is there, ``"local"`` runs the jobs as
local processes (what the tests use), ``"debug"`` in this process.
``parameters`` go to ``executor.update_parameters`` (e.g. ``slurm_partition``,
``timeout_min``, ``slurm_array_parallelism``).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Optional

from cdar.errors import CdarError, MissingExtraError, first_line
from cdar.sweeps.runner import Job, JobFn, _finish, execute, failure_row

#: Seconds between two polls of the cluster's job states.
POLL_EVERY = 1.0


def run_jobs(
    job_fn: JobFn,
    jobs: list[Job],
    folder: Path,
    cluster: Optional[str] = None,
    parameters: Optional[Mapping[str, Any]] = None,
    progress: Optional[Callable[[dict], None]] = None,
) -> Iterator[dict[str, Any]]:
    """Yield the rows of ``jobs`` as their cluster jobs finish; submitit's logs go to ``folder``."""
    if not jobs:
        return
    try:
        import submitit
        from submitit.helpers import as_completed
    except ModuleNotFoundError as exc:
        raise MissingExtraError(exc.name or "submitit", "slurm") from None
    try:
        executor = submitit.AutoExecutor(folder=str(folder), cluster=cluster)
        executor.update_parameters(name="cdar-sweep", **dict(parameters or {}))
    except (ValueError, RuntimeError, TypeError, NameError) as exc:  # submitit's NameError: an unknown parameter
        raise CdarError(f"backend=submitit: {first_line(exc)}") from None
    started = time.perf_counter()
    with executor.batch():
        submitted = [(executor.submit(execute, job_fn, job), job) for job in jobs]
    by_id = {id(s): job for s, job in submitted}
    for done in as_completed([s for s, _ in submitted], poll_frequency=POLL_EVERY):
        job = by_id[id(done)]
        try:
            row = done.result()
        except Exception as exc:  # the cluster job itself failed (killed, node lost): a row, not a crash
            why = (str(exc).strip().splitlines() or [type(exc).__name__])[-1]
            row = _finish(
                job,
                failure_row(job, "error", f"cluster job {done.job_id} failed: {why}"),
                time.perf_counter() - started,
            )
        if progress:
            progress(row)
        yield row
