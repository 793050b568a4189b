"""pytest set-up for the docstring examples of ``cdar/`` (run with ``--doctest-modules``).

The examples that write files make their folders with :func:`tempfile.mkdtemp`,
as a reader would; under pytest those folders go into the example's own
``tmp_path``, which pytest removes with its old temporary folders, instead of
piling up in the system's temporary folder at every run.
"""

from __future__ import annotations

import tempfile

import pytest


@pytest.fixture(autouse=True)
def _examples_write_under_pytest_tmp(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    if type(request.node).__name__ == "DoctestItem":  # pytest's class for a docstring example
        monkeypatch.setattr(tempfile, "tempdir", str(request.getfixturevalue("tmp_path")))
