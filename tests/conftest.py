"""Fixtures shared by the test files: the package's Hydra config composed as the CLI composes it,
and the command-line tools run in a subprocess."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Callable, Optional

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

from cdar.config import register_configs
from cdar.resources import CONF_DIR


def compose_config(*overrides: str, config_name: str = "config") -> DictConfig:
    """``config_name`` of ``cdar/conf`` with ``overrides``, typed by :mod:`cdar.config` (as ``cdar-run`` does)."""
    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name=config_name, overrides=list(overrides))


def run_module(
    module: str, *args: str, cwd: Optional[Path] = None, timeout: float = 120
) -> subprocess.CompletedProcess:
    """``python -m module args...`` in a subprocess (output captured, warnings silenced)."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run(
        [sys.executable, "-m", module, *args], capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout
    )


def run_job_cli(
    tmp_path: Path, *overrides: str, cwd: Optional[Path] = None
) -> tuple[subprocess.CompletedProcess, Path]:
    """``python -m cdar.run`` from ``cwd`` (default ``tmp_path``) into ``tmp_path/out``: (process, out)."""
    out = tmp_path / "out"
    return run_module("cdar.run", f"hydra.run.dir={out}", *overrides, cwd=cwd or tmp_path), out


def assert_clean_failure(proc: subprocess.CompletedProcess, out: Path, needle: str) -> None:
    """A job refused as bad input: exit code 2, one ``error: ...`` line holding ``needle``, no traceback, and
    none of a job's result files in ``out``."""
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr + proc.stdout
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert needle in lines[0]
    written = {p.name for p in out.iterdir()} if out.exists() else set()
    assert not written & {"instance.json", "plan.json", "result.parquet", "instance.png", "plan.png"}


@pytest.fixture(scope="session")
def compose_cfg() -> Callable[..., DictConfig]:
    """:func:`compose_config`: ``compose_cfg("planner=greedy", "instance.n=6")``."""
    return compose_config


@pytest.fixture(scope="session")
def cli() -> Callable[..., tuple[subprocess.CompletedProcess[str], Path]]:
    """:func:`run_job_cli`: ``proc, out = cli(tmp_path, "planner=greedy")``."""
    return run_job_cli


@pytest.fixture(scope="session")
def module_cli() -> Callable[..., subprocess.CompletedProcess[str]]:
    """:func:`run_module`: ``module_cli("cdar.sweep", "experiment=fig8_small", cwd=tmp_path)``."""
    return run_module


@pytest.fixture(scope="session")
def view_folders(tmp_path_factory) -> dict[str, Path]:
    """Job folders for the viewer (:mod:`view_folders`): ``mchs`` (kinematic executor) and ``greedy`` of one
    instance, ``other`` (another instance), ``sweep`` (both as a sweep's jobs, plus a timed-out one)."""
    from view_folders import make_run, make_sweep

    root = tmp_path_factory.mktemp("view")
    runs = {
        "mchs": make_run(compose_config, root / "mchs", "executor=kinematic"),
        "greedy": make_run(compose_config, root / "greedy", "planner=greedy"),
        "other": make_run(compose_config, root / "other", "instance.seed=5"),
    }
    runs["sweep"] = make_sweep(root / "sweep", {"mchs": runs["mchs"], "greedy": runs["greedy"]})
    return runs


def default_sigint() -> None:
    """``preexec_fn`` of a child that a test sends Ctrl-C: SIGINT back at its default.

    A shell that starts the suite in the background leaves SIGINT ignored, children inherit
    that, and Python then installs no KeyboardInterrupt handler: the child would never see the Ctrl-C.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
