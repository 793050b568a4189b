"""A sweep under faults: killed with SIGKILL it leaves no process behind; Ctrl-C ends it with one line; its
tables, lost or damaged, are rebuilt from its job folders."""

from __future__ import annotations

import builtins
import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from conftest import default_sigint

from cdar.sweeps import cli as sweep

# Four FCHS jobs at n = 12, each many seconds long, two at a time: the sweep is busy when it is stopped.
BUSY = [
    "experiment=fig8_small",
    "executor=none",
    "progress=false",
    "experiment.grid.planner=[fchs]",
    "experiment.grid.instance.n=[12]",
    "experiment.grid.instance.density=[0.3]",
    "experiment.grid.instance.seed=[0,1,2,3]",
    "planner.time_limit=60",
    "n_jobs=2",
]


def session_pids(sid: int) -> set[int]:
    """The live processes of session ``sid`` (a sweep started in its own session, and all it started)."""
    pids = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if fields[0] != "Z" and int(fields[3]) == sid:  # fields after the name: state, ppid, pgrp, session
            pids.add(int(stat.parent.name))
    return pids


def start_busy_sweep(tmp_path: Path) -> subprocess.Popen:
    """The BUSY sweep in a new session, returned once its jobs run (workers and job processes started)."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "cdar.sweep", *BUSY, f"out={tmp_path / 's'}"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
        preexec_fn=default_sigint,
    )
    deadline = time.monotonic() + 60
    # the sweep, its two workers and their two job processes (and loky's resource tracker)
    while len(session_pids(proc.pid)) < 5 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.2)
    time.sleep(1.0)
    assert proc.poll() is None and len(session_pids(proc.pid)) >= 5, "the sweep's jobs did not start"
    return proc


def kill_session(sid: int) -> None:
    for pid in session_pids(sid):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


@pytest.mark.slow
def test_sigkill_of_a_parallel_sweep_leaves_no_process_alive(tmp_path):
    proc = start_busy_sweep(tmp_path)
    try:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        time.sleep(10)
        left = session_pids(proc.pid)
        assert not left, subprocess.run(
            ["ps", "-o", "pid,ppid,sid,stat,args", *map(str, left)], capture_output=True, text=True
        ).stdout
    finally:
        kill_session(proc.pid)


@pytest.mark.slow
def test_ctrl_c_on_a_parallel_sweep_prints_one_line(tmp_path):
    proc = start_busy_sweep(tmp_path)
    try:
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal does: the whole foreground group
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        kill_session(proc.pid)
    assert proc.returncode == 130, (stdout, stderr)
    assert "Traceback" not in stdout + stderr and "KeyboardInterrupt" not in stdout + stderr
    lines = [ln for ln in (stdout + stderr).splitlines() if ln.strip()]
    assert lines == ["interrupted: the finished jobs are in the table; run the same command to go on"], lines


# -- a store that heals ---------------------------------------------------------------------------------
# MCHS succeeds at n = 12 in a fraction of a second; FCHS runs past a 2 s watchdog: 2 rows of each.
HEALING = [
    "experiment=fig8_small",
    "executor=none",
    "progress=false",
    "experiment.grid.planner=[mchs,fchs]",
    "experiment.grid.instance.n=[6,12]",
    "experiment.grid.instance.density=[0.3]",
    "experiment.grid.instance.seed=[0,1,2,3,4]",
    "experiment.timeout=2.0",
    "n_jobs=2",
]


@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory):
    """A finished sweep folder of 20 jobs (FCHS at n = 12 runs into the watchdog) and its two tables as read."""
    out = tmp_path_factory.mktemp("healing") / "s"
    assert sweep.main([*HEALING, f"out={out}"]) == 0
    results, plans = pq.read_table(out / "results.parquet"), pq.read_table(out / "plans.parquet")
    statuses = results.column("status").to_pylist()
    assert len(statuses) == 20 and set(statuses) == {"success", "timeout"}
    assert all(
        m.startswith("watchdog:") for m, s in zip(results.column("message").to_pylist(), statuses) if s == "timeout"
    )
    return out, results, plans


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


DAMAGE = {
    "results deleted": ("results.parquet", Path.unlink, "results.parquet: missing; rebuilt from"),
    "results truncated": ("results.parquet", _truncate, "results.parquet: is not a parquet file"),
    "plans deleted": ("plans.parquet", Path.unlink, "plans.parquet: missing; rebuilt from"),
    "plans truncated": ("plans.parquet", _truncate, "plans.parquet: not a parquet file"),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(DAMAGE))
def test_a_lost_or_damaged_table_is_rebuilt_from_the_jobs(finished_sweep, tmp_path, capsys, case):
    original, results, plans = finished_sweep
    out = tmp_path / "s"
    shutil.copytree(original, out)
    name, damage, says = DAMAGE[case]
    damage(out / name)
    capsys.readouterr()
    assert sweep.main([*HEALING, f"out={out}"]) == 0
    captured = capsys.readouterr()
    assert "(0 run, 20 already done)" in captured.out  # no job ran again
    notes = [ln for ln in captured.err.splitlines() if ln.strip()]
    assert len(notes) == 1 and says in notes[0] and "Traceback" not in captured.err, notes
    assert pq.read_table(out / "results.parquet").equals(results)
    assert pq.read_table(out / "plans.parquet").equals(plans)


@pytest.mark.slow
def test_a_damaged_plan_file_runs_its_job_again(finished_sweep, tmp_path, capsys):
    original, results, plans = finished_sweep
    out = tmp_path / "s"
    shutil.copytree(original, out)
    key = plans.column("job_key")[0].as_py()
    (out / "jobs" / key / "plan.json").write_text("{")
    capsys.readouterr()
    assert sweep.main([*HEALING, f"out={out}"]) == 0
    captured = capsys.readouterr()
    assert "(1 run, 19 already done)" in captured.out
    assert "1 stored job has damaged files and will run again" in captured.err and "malformed JSON" in captured.err
    again = pq.read_table(out / "plans.parquet").to_pylist()
    assert {r["job_key"] for r in again} == set(plans.column("job_key").to_pylist())
    assert json.loads(next(r["plan"] for r in again if r["job_key"] == key))["format"] == "cdar-plan/1"


@pytest.mark.slow
def test_every_row_is_also_in_its_job_folder(finished_sweep):
    out, results, _ = finished_sweep
    for row in results.to_pylist():
        stored = pq.read_table(out / "jobs" / row["job_key"] / "result.parquet").to_pylist()
        assert stored == [row] and row["wall_time"] > 0


# -- a folder that stops taking writes mid-sweep ----------------------------------------------------------
FOUR_GREEDY = [
    "experiment=fig8_small",
    "executor=none",
    "progress=false",
    "n_jobs=1",
    "experiment.grid.planner=[greedy]",
    "experiment.grid.instance.n=[4,5]",
    "experiment.grid.instance.density=[0.3]",
    "experiment.grid.instance.seed=[0,1]",
    "planner.time_limit=5",
]
REFUSALS = {
    "disk full": OSError(errno.ENOSPC, "No space left on device"),
    "read-only": PermissionError(errno.EACCES, "Permission denied"),  # root too: the open call itself refuses
}


def stored_sweep_rows(out: Path) -> set[str]:
    """The job keys whose folder holds the sweep's row (a job's own cdar.run row has no job_key column)."""
    keys = set()
    for f in out.glob("jobs/*/result.parquet"):
        if "job_key" in pq.read_schema(f).names:
            keys.add(f.parent.name)
    return keys


@pytest.mark.parametrize("refusal", sorted(REFUSALS))
@pytest.mark.parametrize("where", ["every file", "the results table"])
def test_a_folder_that_stops_taking_writes_ends_the_sweep_with_one_line(tmp_path, monkeypatch, capfd, refusal, where):
    out = tmp_path / "s"
    real_open = builtins.open

    def refusing_open(file, mode="r", *args, **kwargs):
        # Full or read-only once the second job has made its folder: its own process (forked, so it inherits
        # this) cannot write its files, and then the sweep cannot write the job's row.
        path = Path(os.fsdecode(file)) if isinstance(file, (str, bytes, os.PathLike)) else None
        writes = any(c in mode for c in "wax+")
        if path is not None and writes and out in path.parents and len(list(out.glob("jobs/*/"))) >= 2:
            if where == "every file" or path.name.startswith(".results.parquet."):
                exc = REFUSALS[refusal]
                raise type(exc)(exc.errno, exc.strerror, str(path))
        return real_open(file, mode, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", refusing_open)
    flush = ["flush_every=0"] if where == "the results table" else []  # the table rewritten after every row
    assert sweep.main([*FOUR_GREEDY, *flush, f"out={out}"]) == 2
    err = capfd.readouterr().err  # the job processes' stderr too
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"error: cannot write to the sweep folder {out}: {REFUSALS[refusal].strerror} (")
    assert "run the same command to go on" in err
    assert not list(out.rglob("*.tmp"))  # nothing half-written
    if (out / "results.parquet").exists():  # a whole table, of rows stored in the job folders
        assert set(pq.read_table(out / "results.parquet").column("job_key").to_pylist()) <= stored_sweep_rows(out)

    # Space freed: the same command keeps the rows stored so far and runs only the other jobs.
    kept = stored_sweep_rows(out)
    assert kept
    monkeypatch.setattr(builtins, "open", real_open)
    assert sweep.main([*FOUR_GREEDY, f"out={out}"]) == 0
    assert f"4 jobs ({4 - len(kept)} run, {len(kept)} already done)" in capfd.readouterr().out
    table = pq.read_table(out / "results.parquet")
    assert table.num_rows == 4 and len(set(table.column("job_key").to_pylist())) == 4
