"""Named instance files: the ``cdar/instances/`` folder shipped in the package.

``instance=file instance.path=fig2_left`` finds ``cdar/instances/fig2_left.json``;
any other path is read as a ``cdar-instance/1`` file relative to the working
directory. This is an edge module (it reads files); the core never imports it.

Example
-------
>>> sorted(p.stem for p in named_instances())[:3]
['fig2_left', 'fig2_right', 'fig5_top']
"""

from __future__ import annotations

import os
from pathlib import Path

from cdar.errors import FormatError
from cdar.formats import load_instance
from cdar.model import Instance
from cdar.resources import INSTANCES_DIR


def named_instances() -> list[Path]:
    """Every ``*.json`` instance file under ``cdar/instances/`` (recursively), sorted."""
    return sorted(INSTANCES_DIR.rglob("*.json")) if INSTANCES_DIR.is_dir() else []


def resolve_instance_path(path: str | os.PathLike) -> Path:
    """``path`` itself if it exists, else the named file ``cdar/instances/<path>[.json]``."""
    p = Path(path).expanduser()
    if p.is_file():
        return p
    if p.is_dir():
        raise FormatError(f"{path}: is a directory, not an instance file")
    for candidate in (INSTANCES_DIR / p, INSTANCES_DIR / f"{p}.json"):
        if candidate.is_file():
            return candidate
    known = ", ".join(q.relative_to(INSTANCES_DIR).with_suffix("").as_posix() for q in named_instances())
    raise FormatError(f"{path}: no such instance file (named instances: {known or 'none'})")


def load_instance_file(path: str) -> Instance:
    """Load a ``cdar-instance/1`` file or a named instance (schema and geometry checked)."""
    resolved = resolve_instance_path(path)
    inst = load_instance(resolved)
    meta = dict(inst.meta)
    meta.setdefault("source", str(resolved))
    return Instance(inst.width, inst.height, inst.radius, inst.reach, inst.start, inst.goal, meta)
