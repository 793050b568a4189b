"""Run jobs: each under a watchdog, many in parallel through joblib (no Hydra).

A job is a plain config mapping and an output folder; the job function (by
default :func:`cdar.sweeps.cli.sweep_job`, i.e. :func:`cdar.run.run_job`) turns it
into a result row. :func:`execute` never raises and never hangs: the job runs
in a forked child with a deadline, and

* a row from the child is the job's row (``status`` as the planner reported it);
* an exception in the child becomes a ``status="error"`` row with its message;
* a child still running at the deadline is killed: a ``status="timeout"`` row;
* a child that dies without a word (a segfault, the OOM killer): an error row.

joblib has no per-task timeout, hence the child: a planner ignoring its budget
(or stuck in C code) cannot stall the sweep. Where ``os.fork`` is missing, or
with ``timeout=None``, the job runs in the calling process without a watchdog.

>>> job = Job(index=0, key="k0", config={"x": 2}, out_dir="/tmp/unused", columns={"job_key": "k0"})
>>> row = execute(_double_x, job, timeout=10)
>>> row["status"], row["n"], row["job_key"], row["wall_time"] >= 0
('success', 4, 'k0', True)
>>> execute(_raise, job, timeout=10)["message"]
'ValueError: no x here'
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import sys
import time
import traceback
from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import Any, Callable, Iterable, Iterator, Mapping, Optional

from cdar import results
from cdar.errors import CdarError, first_line

#: Config keys copied into the descriptive columns of a row the job never produced (timeout, crash).
_CONFIG_COLUMNS = {
    "n": "instance.n",
    "density": "instance.density",
    "overlap": "instance.overlap",
    "seed": "instance.seed",
    "goal": "instance.goal",
    "tag": "tag",
}


@dataclass
class Job:
    """One job of a sweep: its config (plain, resolved), where it writes, and its fixed columns."""

    index: int
    key: str
    config: dict
    out_dir: str
    columns: dict = field(default_factory=dict)  # sweep columns merged into its row (key, config values...)
    choices: dict = field(default_factory=dict)  # config group options (planner, executor) for failure rows
    timeout: Optional[float] = None  # seconds; None: no watchdog


JobFn = Callable[[dict, str], Mapping[str, Any]]


def failure_row(job: Job, status: str, message: str) -> dict[str, Any]:
    """The row of a job that produced none: what the config says, the status and the message."""
    return config_row(job.config, job.choices, job.out_dir, status, message, flat=job.columns)


def config_row(
    config: Mapping[str, Any],
    choices: Mapping[str, Any],
    out_dir: str,
    status: str,
    message: str,
    flat: Optional[Mapping[str, Any]] = None,
) -> dict[str, Any]:
    """A result row from a job's config alone (no instance, no plan): for jobs that failed before a row.

    >>> r = config_row({"instance": {"n": 5, "seed": 2}, "tag": ""}, {"planner": "mchs"}, "/tmp/x", "error", "boom")
    >>> r["planner"], r["n"], r["seed"], r["status"], r["valid"]
    ('mchs', 5, 2, 'error', False)
    """
    from cdar.sweeps.grid import flatten

    version, rev = results.code_version()
    row = results.empty_row()
    row.update(
        created=datetime.now(timezone.utc).isoformat(timespec="seconds"),
        cdar_version=version,
        git_rev=rev,
        run_dir=str(out_dir),
        status=status,
        message=message,
        valid=False,
        planner=choices.get("planner"),
        executor=choices.get("executor"),
        config=results.config_json(config),
    )
    flat = flatten(config) if flat is None else flat
    for col, key in _CONFIG_COLUMNS.items():
        if flat.get(key) is not None and col in row:
            row[col] = flat[key]
    if row["tag"] is None:
        row["tag"] = ""
    return row


def _finish(job: Job, row: Mapping[str, Any], wall: float) -> dict[str, Any]:
    out = dict(row)
    out.update(job.columns)
    out["wall_time"] = wall
    return out


def _message(exc: BaseException) -> str:
    return first_line(f"{type(exc).__name__}: {exc}")


def execute(
    job_fn: JobFn, job: Job, timeout: Optional[float] = None, sweep_pid: Optional[int] = None
) -> dict[str, Any]:
    """Run one job and return its row (never raises); ``timeout`` overrides ``job.timeout``.

    ``sweep_pid``: the sweep's main process, when this runs in one of its worker processes (see
    :func:`_serve_sweep`).
    """
    timeout = job.timeout if timeout is None else timeout
    if sweep_pid is not None:
        _serve_sweep(sweep_pid)
    _warm(job_fn)
    started = time.perf_counter()
    if timeout is None or not hasattr(os, "fork"):
        try:
            row = dict(job_fn(job.config, job.out_dir))
        except Exception as exc:  # a crashed job is a row, not a crashed sweep
            row = failure_row(job, "error", _message(exc))
        return _finish(job, row, time.perf_counter() - started)

    r, w = os.pipe()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: run, send one pickled (kind, payload), leave without cleanup
        code = 0
        try:
            os.close(r)
            # Ctrl-C reaches the whole process group: the sweep (the parent) answers it and kills this job.
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            _die_with_parent(parent)
            try:
                payload = ("row", dict(job_fn(job.config, job.out_dir)))
            except BaseException as exc:  # noqa: BLE001 - everything is reported to the parent
                if not isinstance(exc, CdarError):  # bad input has its one-line message; a bug its traceback
                    traceback.print_exc(file=sys.stderr)
                payload = ("error", _message(exc))
            data = pickle.dumps(payload)
            view = memoryview(data)
            while view:
                view = view[os.write(w, view) :]
        except BaseException:  # noqa: BLE001
            code = 1
        finally:
            os._exit(code)  # no atexit handlers of the parent (pytest, loky, dask) in the child

    os.close(w)
    buf = bytearray()
    deadline = started + timeout
    timed_out = done = False
    try:
        while True:
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                timed_out = True
                break
            ready, _, _ = select.select([r], [], [], remaining)
            if ready:
                chunk = os.read(r, 1 << 16)
                if not chunk:
                    break  # the child closed the pipe: done (or dead)
                buf += chunk
        done = True
    finally:
        os.close(r)
        if timed_out or not done:  # past its deadline, or the sweep itself is stopping (Ctrl-C)
            _kill(pid)
        _, status = os.waitpid(pid, 0)
    wall = time.perf_counter() - started
    if timed_out:
        return _finish(
            job, failure_row(job, "timeout", f"watchdog: job ran past its {timeout:g} s budget and was killed"), wall
        )
    try:
        kind, payload = pickle.loads(bytes(buf))
    except Exception:  # nothing (or half a message) arrived: the child died
        how = f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status) else f"exit code {os.WEXITSTATUS(status)}"
        return _finish(job, failure_row(job, "error", f"job process died ({how}) without a result"), wall)
    if kind == "error":
        return _finish(job, failure_row(job, "error", payload), wall)
    return _finish(job, payload, wall)


_WARMED: set = set()


def _warm(job_fn: JobFn) -> None:
    """Run ``job_fn.warm_up()`` (if it has one) once in this process, so forked children start warm."""
    warm = getattr(job_fn, "warm_up", None)
    name = f"{getattr(job_fn, '__module__', '')}.{getattr(job_fn, '__qualname__', id(job_fn))}"
    if warm is not None and name not in _WARMED:
        warm()
        _WARMED.add(name)


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def _die_with_parent(parent: int) -> None:
    """Linux: have the kernel kill this child when its parent dies (a killed sweep leaves no orphans)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the parent died before the prctl: nobody is waiting for this job
        os._exit(1)


_SERVING: list[int] = []


def _serve_sweep(sweep_pid: int) -> None:
    """Once per worker process that the sweep's process started: leave Ctrl-C to the sweep, and end when
    the sweep's process ends.

    The sweep's main process answers Ctrl-C (one line, the executor shut down), so its workers ignore
    SIGINT rather than print tracebacks. Killed (SIGKILL included), the sweep cannot shut its executor
    down, so each worker watches its parent and exits by itself within a second (at once if the sweep
    died before the worker's first job), and the kernel then kills the job it had forked
    (:func:`_die_with_parent`).
    """
    if _SERVING or os.getpid() == sweep_pid:
        return
    _SERVING.append(sweep_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if os.getppid() != sweep_pid:  # reparented already: the jobs still queued have nobody to report to
        os._exit(1)
    import threading

    def watch() -> None:
        while os.getppid() == sweep_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="cdar-sweep-watch", daemon=True).start()


def run_jobs(
    job_fn: JobFn,
    jobs: list[Job],
    n_jobs: int = -1,
    backend: str = "loky",
    progress: Optional[Callable[[dict], None]] = None,
) -> Iterator[dict[str, Any]]:
    """Yield the rows of ``jobs`` as they finish (any order), running them with joblib.

    ``backend`` is a joblib backend name (``loky``, ``threading``, ``dask`` - the last needs a
    ``dask.distributed.Client`` made by the caller); each row is also passed to ``progress``.

    >>> rows = list(run_jobs(_double_x, [Job(i, f"k{i}", {"x": i}, "/tmp/unused") for i in range(3)],
    ...                      n_jobs=1, backend="threading"))
    >>> sorted(r["n"] for r in rows)
    [0, 2, 4]
    """
    if not jobs:
        return
    from joblib import Parallel, delayed, parallel_config

    if n_jobs == 1 and backend == "loky":
        gen: Iterable[dict] = (execute(job_fn, job) for job in jobs)  # no worker process needed
        for row in gen:
            if progress:
                progress(row)
            yield row
        return
    with parallel_config(backend=backend, n_jobs=n_jobs):
        par = Parallel(return_as="generator_unordered", batch_size=1, pre_dispatch="2*n_jobs")
        # Workers of these backends are the sweep's own children (not dask's, on other hosts perhaps).
        sweep_pid = os.getpid() if backend in ("loky", "multiprocessing") else None
        # The workers start within this call: started while SIGINT is ignored, they ignore it from their
        # first instruction (the disposition survives fork and exec), not only from their first job on.
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if sweep_pid is not None else None
        try:
            rows = par(delayed(execute)(job_fn, job, sweep_pid=sweep_pid) for job in jobs)
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)
        for row in rows:
            if progress:
                progress(row)
            yield row


class Progress:
    """A progress bar of jobs done, timeouts, other failures and time left (tqdm), or nothing when disabled.

    Timeouts are counted apart: in a grid of hard instances they are expected, a failure or an error is not.

    >>> p = Progress(3, enabled=False)
    >>> for status in ("success", "timeout", "error"):
    ...     p({"status": status})
    >>> p.postfix()
    'timeout 1, failed 1'
    """

    def __init__(self, total: int, enabled: bool = True, desc: str = "sweep"):
        self.timeouts = 0
        self.failures = 0
        self.bar = None
        if enabled and total:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=desc, unit="job", file=sys.stderr, dynamic_ncols=True)

    def postfix(self) -> str:
        return f"timeout {self.timeouts}, failed {self.failures}"

    def __call__(self, row: Mapping[str, Any]) -> None:
        status = row.get("status")
        if status == "timeout":
            self.timeouts += 1
        elif status != "success":
            self.failures += 1
        if self.bar is not None:
            self.bar.set_postfix_str(self.postfix(), refresh=False)
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# -- doctest helpers (module level, so a forked child and joblib workers can find them) --------------
def _double_x(config: dict, out_dir: str) -> dict:
    row = results.empty_row()
    row.update(status="success", n=2 * config["x"])
    return row


def _raise(config: dict, out_dir: str) -> dict:
    raise ValueError("no x here")
