"""The console scripts (``cdar-run``, ``cdar-sweep``, ``cdar-view``): each imports its tool only when started.

A tool whose extra is not installed then stops with the one-line ``error:``
of every other bad input (exit 2), not with the traceback a console script
prints when importing its module fails.
"""

from __future__ import annotations

import importlib
import sys

from cdar.errors import MissingExtraError, report_error


def _launch(module: str, function: str) -> None:
    """Import ``module`` and call its ``function()``, exiting with what it returns (None: 0); a missing
    extra is reported in one line."""
    try:
        entry = getattr(importlib.import_module(module), function)
    except MissingExtraError as exc:
        sys.exit(report_error(exc))
    sys.exit(entry())


def run() -> None:
    """``cdar-run``: one job (:mod:`cdar.run`)."""
    _launch("cdar.run", "main")


def sweep() -> None:
    """``cdar-sweep``: a grid of jobs (:mod:`cdar.sweeps.cli`)."""
    _launch("cdar.sweeps.cli", "console")


def view() -> None:
    """``cdar-view``: replay pages in the browser (:mod:`cdar.view`)."""
    _launch("cdar.view", "main")
