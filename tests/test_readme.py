"""Every code block of the README runs as pasted, or the README says why not.

A fence's language says what it holds: ``python`` and ``bash`` blocks are code, ``text`` blocks
(printed output, a folder tree) are not. A code block that must not run (it installs cdar, needs a
cluster, or is a paper-size grid) is preceded in the README's source by ``<!-- not run: REASON -->``;
every other one runs here, and one that fails fails the suite.

Python blocks run in this process. Bash blocks run in bash (``-e -o pipefail``: any failing command
fails the block), each from a fresh temporary folder holding a copy of the checkout's ``analysis/``
(the README's commands are typed at a checkout's root, so their ``runs/`` outputs land in the
temporary folder), with this environment's ``python`` and console scripts first on the PATH, and
with :data:`BUDGET` added to every ``cdar.run`` / ``cdar.sweep`` command: a job's budget sets how
long it plans, not what the command shows.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import pytest

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"
FENCE = re.compile(
    r"(?:^[ ]*<!-- not run: (?P<why>[^\n]*?) -->\n)?"  # a skip and its reason, just before the fence
    r"^(?P<indent>[ ]*)```(?P<lang>[^\n]*)\n(?P<body>.*?)^(?P=indent)```$",
    flags=re.S | re.M,
)
#: The planner budget (s) of every job a README command runs here.
BUDGET = "planner.time_limit=1"
#: A command line that runs jobs (a Hydra option such as -sc or --cfg runs none).
RUNS_JOBS = re.compile(r"(python3? -m cdar\.(run|sweep)|cdar-(run|sweep))\b(?!.* (-sc|--cfg|--help|--info)\b)")


@dataclass(frozen=True)
class Block:
    line: int  # of the opening fence
    lang: str
    code: str
    not_run: Optional[str]  # the reason given in the README, None when the block runs


def blocks() -> list[Block]:
    text = README.read_text()
    found = []
    for m in FENCE.finditer(text):
        indent = len(m["indent"])
        code = "".join(ln[indent:] for ln in m["body"].splitlines(keepends=True))
        line = text.count("\n", 0, m.start("indent")) + 1
        found.append(Block(line, m["lang"].strip(), code, m["why"]))
    return found


BLOCKS = blocks()
PYTHON = [b for b in BLOCKS if b.lang == "python" and b.not_run is None]
BASH = [b for b in BLOCKS if b.lang == "bash" and b.not_run is None]


def with_budget(script: str) -> str:
    """``script`` with :data:`BUDGET` added to each command that runs jobs (before its comment, if any)."""
    out = []
    for line in script.replace("\\\n", " ").splitlines():
        if RUNS_JOBS.search(line):
            command, *comment = re.split(r"(\s+#\s)", line, maxsplit=1)
            line = f"{command.rstrip()} {BUDGET}{''.join(comment)}"
        out.append(line)
    return "\n".join(out) + "\n"


def test_every_fence_says_what_it_holds_and_every_skip_why():
    assert PYTHON and BASH
    for b in BLOCKS:
        assert b.lang in ("python", "bash", "text"), f"README line {b.line}: fence language {b.lang!r}"
        if b.not_run is not None:
            assert b.lang != "text" and b.not_run.strip(), (
                f"README line {b.line}: a skip needs a code block and a reason"
            )


def test_a_command_gets_the_budget_before_its_comment():
    script = (
        "python -m cdar.run planner=greedy   # a comment\n"
        "cdar-run -sc install=bash\n"
        "python -m cdar.sweep \\\n  n_jobs=2\n"
    )
    assert with_budget(script).splitlines() == [
        f"python -m cdar.run planner=greedy {BUDGET}   # a comment",
        "cdar-run -sc install=bash",
        f"python -m cdar.sweep    n_jobs=2 {BUDGET}",
    ]


@pytest.mark.parametrize("block", PYTHON, ids=[f"line{b.line}" for b in PYTHON])
def test_a_readme_python_block_runs_as_pasted(block, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(block.code, f"{README}:{block.line}", "exec"), {"__name__": "readme"})
    assert capsys.readouterr().out  # every example prints what it shows


@pytest.mark.slow
@pytest.mark.parametrize("block", BASH, ids=[f"line{b.line}" for b in BASH])
def test_a_readme_bash_block_runs_as_pasted(block, tmp_path):
    shutil.copytree(REPO / "analysis", tmp_path / "analysis", ignore=shutil.ignore_patterns("out", "*.ipynb"))
    bin_dir = tmp_path / ".bin"
    bin_dir.mkdir()
    for name in ("python", "python3"):  # the README says python (or python3): this environment's
        wrapper = bin_dir / name  # a script, not a symlink: a venv's python is found through its own path
        wrapper.write_text(f'#!/bin/sh\nexec "{sys.executable}" "$@"\n')
        wrapper.chmod(0o755)
    path = os.pathsep.join([str(bin_dir), str(Path(sys.executable).parent), os.environ["PATH"]])
    env = {**os.environ, "PATH": path, "MPLBACKEND": "Agg", "PYTHONWARNINGS": "ignore"}
    proc = subprocess.run(
        ["bash", "-e", "-o", "pipefail", "-c", with_budget(block.code)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    tail = f"README line {block.line}:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    assert proc.returncode == 0, tail
    assert "Traceback" not in proc.stderr, tail
