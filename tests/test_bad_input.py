"""Bad input and faults at the command line: one ``error: ...`` line naming the file or key, exit code 2
(``cdar.validate`` keeps 1 for an invalid plan), no traceback, no result files; Ctrl-C and ``verbose``."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from conftest import assert_clean_failure, default_sigint

from cdar.catalog import load_instance_file
from cdar.formats import save_instance, save_plan
from cdar.planners.mchs import MchsPlanner
from cdar.resources import INSTANCES_DIR
from cdar.validate import validate_plan

#: An instance file read as an unprivileged user reads a chmod 000 file, even when the suite runs as root:
#: the child process's open() of that one path raises PermissionError, as the kernel would.
_DENY_READ = """
import builtins, io, os, runpy, sys
denied = os.path.realpath(sys.argv.pop(1))
real_open = io.open
def deny(file, *args, **kwargs):
    if isinstance(file, (str, bytes, os.PathLike)) and os.path.realpath(file) == denied:
        raise PermissionError(13, "Permission denied", str(file))
    return real_open(file, *args, **kwargs)
io.open = builtins.open = deny
module = sys.argv.pop(1)
sys.argv[0] = module
runpy.run_module(module, run_name="__main__", alter_sys=True)
"""


def run_denied(denied: Path, module: str, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    """``python -m module args`` with ``denied`` chmod 000 and unreadable to the process (root included)."""
    denied.chmod(0)
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run(
        [sys.executable, "-c", _DENY_READ, str(denied), module, *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=120,
    )


def assert_one_error_line(proc: subprocess.CompletedProcess, *needles: str, code: int = 2) -> str:
    assert proc.returncode == code, (proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr + proc.stdout
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def _nested(tmp_path: Path, name: str = "deep.json") -> Path:
    path = tmp_path / name
    path.write_text("[" * 100_000 + "]" * 100_000)
    return path


@pytest.fixture
def files(tmp_path):
    """(instance.json, plan.json) of fig2_left and a valid plan."""
    inst = load_instance_file("fig2_left")
    inst_path, plan_path = tmp_path / "instance.json", tmp_path / "plan.json"
    save_instance(inst, inst_path)
    save_plan(MchsPlanner(time_limit=10).solve(inst).plan, plan_path)
    return inst_path, plan_path


# -- cdar.validate -------------------------------------------------------------------------------------
def test_validate_an_unreadable_plan_file(module_cli, files, tmp_path):
    inst, plan = files
    proc = run_denied(plan, "cdar.validate", str(inst), str(plan), cwd=tmp_path)
    assert_one_error_line(proc, str(plan), "cannot read the file (Permission denied)")


def test_validate_an_unreadable_instance_file(module_cli, files, tmp_path):
    inst, plan = files
    proc = run_denied(inst, "cdar.validate", str(inst), str(plan), cwd=tmp_path)
    assert_one_error_line(proc, str(inst), "Permission denied")


def test_validate_a_deeply_nested_plan_file(module_cli, files, tmp_path):
    inst, _ = files
    deep = _nested(tmp_path)
    proc = module_cli("cdar.validate", str(inst), str(deep), cwd=tmp_path)
    assert_one_error_line(proc, str(deep), "nested too deeply")


def test_validate_a_directory(module_cli, files, tmp_path):
    _, plan = files
    proc = module_cli("cdar.validate", str(tmp_path), str(plan), cwd=tmp_path)
    assert_one_error_line(proc, str(tmp_path), "is a directory")


def test_reach_message_shows_the_digits_that_differ(files):
    inst = load_instance_file("fig2_left")
    plan = MchsPlanner(time_limit=10).solve(inst).plan
    # arm 0 sets down at x = 0.56: its reach ends a hair (above the tolerance) before
    (lo, _), other = inst.reach
    inst = replace(inst, reach=((lo, 0.56 - 3e-9), other))
    report = validate_plan(inst, plan)
    reach = [v for v in report.violations if v.rule == "reach-to"]
    assert reach, report.violations
    text = str(reach[0])
    assert "sets down at (0.56, " in text and "reaches only x in [0, 0.559999997]" in text, text


# -- cdar.run ------------------------------------------------------------------------------------------
def test_plan_file_nested_too_deeply(cli, tmp_path):
    deep = _nested(tmp_path, "plan.json")
    proc, out = cli(tmp_path, "instance=file", "instance.path=fig2_left", "planner=file", f"plan.path={deep}")
    assert_clean_failure(proc, out, "nested too deeply")
    assert str(deep) in proc.stderr


def test_seed_too_large_for_the_table(cli, tmp_path):
    proc, out = cli(tmp_path, "instance.seed=1180591620717411303424")
    assert_clean_failure(proc, out, "seed=1180591620717411303424 must be an integer in [0, 2**63 - 1]")


@pytest.mark.parametrize(
    "override, needle",
    [
        ("planner=mchz", "unknown planner 'mchz' (planner options: fchs, file, greedy, mchs, single, split)"),
        ("executor=", "no executor given (executor options: kinematic, kinematic_ur5e, none, pybullet)"),
        ("planner.time_limt=5", "planner.time_limt: no such key in the config"),
        ("planner.time_limit=soon", "planner.time_limit=soon: Value 'soon' of type 'str' could not be converted"),
        ("planner=mchs,greedy", "Ambiguous value for argument 'planner=mchs,greedy': write KEY=[a,b] for a list"),
    ],
)
def test_a_config_hydra_cannot_compose_is_one_line(cli, tmp_path, override, needle):
    proc, out = cli(tmp_path, override)
    assert_clean_failure(proc, out, needle)


def test_hydra_full_error_still_gives_hydras_traceback(tmp_path):
    env = {**os.environ, "HYDRA_FULL_ERROR": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "cdar.run", "planner=mchz"], capture_output=True, text=True, cwd=tmp_path, env=env
    )
    assert proc.returncode == 1 and "Traceback" in proc.stderr and "Could not find 'planner/mchz'" in proc.stderr


def test_instance_file_without_a_path(cli, tmp_path):
    proc, out = cli(tmp_path, "instance=file")
    assert_clean_failure(proc, out, "instance.path is missing: add instance.path=VALUE")


def test_unreadable_instance_file(tmp_path):
    path = tmp_path / "mine.json"
    path.write_text((INSTANCES_DIR / "fig2_left.json").read_text())
    out = tmp_path / "out"
    proc = run_denied(path, "cdar.run", f"hydra.run.dir={out}", "instance=file", f"instance.path={path}", cwd=tmp_path)
    assert_clean_failure(proc, out, f"{path}: cannot read the file (Permission denied)")


def test_a_directory_as_instance_path(cli, tmp_path):
    folder = tmp_path / "folder"
    folder.mkdir()
    proc, out = cli(tmp_path, "instance=file", f"instance.path={folder}")
    assert_clean_failure(proc, out, f"{folder}: is a directory, not an instance file")


# -- a long search: heartbeat, verbose, Ctrl-C ----------------------------------------------------------
#: An instance whose MCHS search runs for minutes (README example), under a budget.
LONG_SEARCH = ("instance.goal=random", "instance.density=0.6", "instance.n=20")
HEARTBEAT = re.compile(r"\[cdar\.planners\]\[INFO\] - planning \d+\.\d s: expanded \d+, .* s left")


@pytest.mark.slow
@pytest.mark.parametrize("verbose", [True, False])
def test_heartbeat_in_run_log_and_on_stderr_with_verbose(cli, tmp_path, verbose):
    proc, out = cli(tmp_path, *LONG_SEARCH, "planner.time_limit=6", f"verbose={str(verbose).lower()}")
    assert proc.returncode == 0, proc.stderr
    assert ": timeout" in proc.stdout
    assert HEARTBEAT.search((out / "run.log").read_text()), (out / "run.log").read_text()
    assert bool(HEARTBEAT.search(proc.stderr)) is verbose, proc.stderr
    assert not HEARTBEAT.search(proc.stdout)


@pytest.mark.slow
def test_ctrl_c_on_a_run_writes_an_interrupted_row(tmp_path):
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "cdar.run", f"hydra.run.dir={out}", *LONG_SEARCH, "planner.time_limit=120"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        env=env,
        preexec_fn=default_sigint,
    )
    deadline = time.monotonic() + 60
    while not (out / "run.log").exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    time.sleep(3)  # planning by now
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, (stdout, stderr)
    assert "Traceback" not in stdout + stderr and "KeyboardInterrupt" not in stdout + stderr
    lines = [ln for ln in (stdout + stderr).splitlines() if ln.strip()]
    assert len(lines) == 1 and "mchs: interrupted" in lines[0], lines
    row = pq.read_table(out / "result.parquet").to_pylist()[0]
    assert row["status"] == "interrupted" and row["plan_time"] > 1
    assert json.loads((out / "instance.json").read_text())["format"] == "cdar-instance/1"
    assert not (out / "plan.json").exists()
