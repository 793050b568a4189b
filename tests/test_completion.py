"""Tab completion of the console scripts: Hydra's bash function, installed with ``eval "$(SCRIPT -sc install=bash)"``,
answers from the configs each script edits."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

BIN = Path(sys.executable).parent  # where pip put the console scripts of this environment


def complete(script: str, *lines: str) -> list[list[str]]:
    """What bash completes the last word of each of ``lines`` (command lines of ``script``) to, with the
    completion ``script`` installs."""
    shell = (
        f'eval "$({script} -sc install=bash)"; for COMP_LINE in "$@"; do COMP_POINT=${{#COMP_LINE}}; '
        "words=($COMP_LINE); COMP_CWORD=$(( ${#words[@]} - 1 )); COMPREPLY=(); hydra_bash_completion; "
        'echo "${COMPREPLY[@]}"; done'
    )
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}", "PYTHONWARNINGS": "ignore"}
    proc = subprocess.run(["bash", "-c", shell, "_", *lines], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    return [answer.split() for answer in proc.stdout.splitlines()]


def test_cdar_run_completes_its_groups_options_and_keys():
    assert complete("cdar-run", "cdar-run planner=gr", "cdar-run instance.n") == [["planner=greedy"], ["instance.n="]]


def test_cdar_sweep_completes_the_sweep_keys_and_those_of_every_job():
    lines = [
        "cdar-sweep experiment=fig8_sm",  # the sweep's own config
        "cdar-sweep n_j",
        "cdar-sweep experiment=fig9 planner=gr",  # a job's config, applied to every job
        "cdar-sweep experiment=fig9 n_jobs=2 instance.dens",
    ]
    assert complete("cdar-sweep", *lines) == [
        ["experiment=fig8_small"],
        ["n_jobs="],
        ["planner=greedy"],
        ["instance.density="],
    ]


def test_sweep_completion_takes_only_the_shells_it_knows(capsys):
    from cdar.sweeps import cli

    assert cli.main(["-sc", "install=tcsh"]) == 2
    assert capsys.readouterr().err.startswith("error: -sc takes install=SHELL")
