"""A parallel sweep under faults: killed with SIGKILL it leaves no process behind; Ctrl-C ends it with one line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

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
