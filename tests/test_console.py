"""The console scripts: a tool whose extra is missing stops with one line and exit 2."""

import builtins
import subprocess
import sys

import pytest

from cdar import console
from cdar.errors import BAD_INPUT


@pytest.mark.parametrize("script", ["run", "sweep"])
def test_a_missing_extra_is_one_line_and_exit_2(script, monkeypatch, capsys):
    real_import = builtins.__import__

    def without_hydra(name, *args, **kwargs):
        if name == "hydra" or name.startswith("hydra."):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return real_import(name, *args, **kwargs)

    for mod in ("cdar.run", "cdar.sweeps.cli"):
        monkeypatch.delitem(sys.modules, mod, raising=False)
    monkeypatch.setattr(builtins, "__import__", without_hydra)
    with pytest.raises(SystemExit) as stop:
        getattr(console, script)()
    assert stop.value.code == BAD_INPUT
    assert capsys.readouterr().err == "error: hydra is not installed: it comes with pip install 'cdar[cli]'\n"


def test_the_scripts_start_their_tools():
    out = subprocess.run(
        [sys.executable, "-c", "import sys; sys.argv = ['cdar-sweep', '--help']; import cdar.console as c; c.sweep()"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0 and "experiment" in out.stdout, out.stderr


def test_cdar_view_without_pyarrow_is_one_line_and_exit_2(monkeypatch, capsys):
    real_import = builtins.__import__

    def without_pyarrow(name, *args, **kwargs):
        if name == "pyarrow" or name.startswith("pyarrow."):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return real_import(name, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "cdar.view", raising=False)
    monkeypatch.setattr(builtins, "__import__", without_pyarrow)
    with pytest.raises(SystemExit) as stop:
        console.view()
    assert stop.value.code == BAD_INPUT
    assert capsys.readouterr().err == "error: pyarrow is not installed: it comes with pip install 'cdar[cli]'\n"


def test_cdar_view_exits_with_its_status(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["cdar-view", str(tmp_path / "missing")])
    with pytest.raises(SystemExit) as stop:
        console.view()
    assert stop.value.code == BAD_INPUT
    assert capsys.readouterr().err.startswith("error: ")
