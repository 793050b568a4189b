"""Reading and writing the ``cdar-instance/1`` and ``cdar-plan/1`` JSON formats.

The formats are a public contract (``shared/formats.md``); the JSON Schemas
shipped in ``cdar/schemas/`` are checked on every load, then the instance's
geometry is checked by :func:`cdar.model.instance_problems`. Every failure is a
:class:`~cdar.errors.FormatError` or :class:`~cdar.errors.InstanceError` with a
one-line message. Writes are atomic (temporary file, then rename), so a crash
never leaves a half-written file.

Example
-------
>>> from cdar.model import Instance
>>> inst = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.2]], [[0.8, 0.8]])
>>> d = instance_to_dict(inst)
>>> d["format"], instance_from_dict(d).goal.tolist()
('cdar-instance/1', [[0.8, 0.8]])
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from contextlib import contextmanager
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Iterator, Union

import jsonschema

from cdar.errors import FormatError
from cdar.model import Instance
from cdar.plan import Action, Plan

INSTANCE_FORMAT = "cdar-instance/1"
PLAN_FORMAT = "cdar-plan/1"

PathLike = Union[str, os.PathLike]


def _is_json_integer(checker: Any, value: Any) -> bool:
    """An integer literal of the JSON text (``2``), which Python's json reads as an ``int``."""
    return isinstance(value, int) and not isinstance(value, bool)


# JSON Schema (draft 6 on) counts 2.0 as an integer. The formats' indices (object,
# arms) are integers, and a float there would be refused by cdar.validate anyway:
# refusing it here, with the place named, keeps the schema and the validator agreeing.
_Validator = jsonschema.validators.extend(
    jsonschema.Draft202012Validator,
    type_checker=jsonschema.Draft202012Validator.TYPE_CHECKER.redefine("integer", _is_json_integer),
)


@lru_cache(maxsize=None)
def schema(fmt: str) -> dict:
    """The packaged JSON Schema of ``fmt`` (``"cdar-instance/1"`` or ``"cdar-plan/1"``)."""
    name = fmt.replace("/", "-") + ".schema.json"
    return json.loads(resources.files("cdar").joinpath("schemas", name).read_text())


def check_schema(doc: Any, fmt: str, source: str = "document") -> None:
    """Raise :class:`FormatError` naming the first place where ``doc`` breaks ``fmt``'s schema.

    The schema's ``integer`` admits only integer literals: ``2.0`` is refused.
    """
    validator = _Validator(schema(fmt))
    errors = sorted(validator.iter_errors(doc), key=lambda e: (len(e.path), list(map(str, e.path))))
    if errors:
        err = errors[0]
        where = "/".join(str(p) for p in err.absolute_path) or "(top level)"
        raise FormatError(f"{source} is not a valid {fmt} file: at {where}: {err.message}")
    # The schema's "number" admits neither NaN nor inf in JSON text, but Python's json does.
    _reject_non_finite(doc, source, fmt)


def _reject_non_finite(doc: Any, source: str, fmt: str, where: str = "") -> None:
    if isinstance(doc, float) and not math.isfinite(doc):
        raise FormatError(
            f"{source} is not a valid {fmt} file: at {where or '(top level)'}: {doc} is not a finite number"
        )
    if isinstance(doc, dict):
        for k, v in doc.items():
            if k != "meta":
                _reject_non_finite(v, source, fmt, f"{where}/{k}".lstrip("/"))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            _reject_non_finite(v, source, fmt, f"{where}/{i}".lstrip("/"))


# -- instances ------------------------------------------------------------------
def instance_to_dict(instance: Instance) -> dict:
    """The ``cdar-instance/1`` document of ``instance``."""
    return {
        "format": INSTANCE_FORMAT,
        "workspace": {"width": instance.width, "height": instance.height},
        "radius": instance.radius,
        "reach": [list(iv) for iv in instance.reach],
        "start": instance.start.tolist(),
        "goal": instance.goal.tolist(),
        "meta": _jsonable(instance.meta),
    }


def instance_from_dict(doc: Any, source: str = "instance", check: bool = True) -> Instance:
    """Build an :class:`Instance` from a ``cdar-instance/1`` document.

    The schema is checked first; with ``check`` (the default) so is the
    geometry: feasible start and goal, reach covering the table.
    """
    check_schema(doc, INSTANCE_FORMAT, source)
    ws = doc["workspace"]
    inst = Instance(
        width=ws["width"],
        height=ws["height"],
        radius=doc["radius"],
        reach=tuple(tuple(iv) for iv in doc["reach"]),
        start=doc["start"],
        goal=doc["goal"],
        meta=dict(doc.get("meta", {})),
    )
    if check:
        from cdar.errors import InstanceError
        from cdar.model import instance_problems

        problems = instance_problems(inst)
        if problems:
            more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
            raise InstanceError(f"{source}: {problems[0]}{more}")
    return inst


def load_instance(path: PathLike, check: bool = True) -> Instance:
    """Read a ``cdar-instance/1`` file (schema and geometry checked)."""
    return instance_from_dict(read_json(path), source=str(path), check=check)


def save_instance(instance: Instance, path: PathLike) -> None:
    """Write ``instance`` as a ``cdar-instance/1`` file, atomically."""
    write_json(path, instance_to_dict(instance))


# -- plans ----------------------------------------------------------------------
def action_to_dict(action: Action) -> dict:
    """The JSON object of one action (``exchange`` only when set)."""
    d = {
        "object": int(action.object),
        "arms": [int(k) for k in action.arms],
        "from": [float(v) for v in action.from_],
        "to": [float(v) for v in action.to],
        "start": _num(action.start),
        "end": _num(action.end),
    }
    if action.exchange is not None:
        d["exchange"] = [_num(action.exchange[0]), _num(action.exchange[1])]
    return d


def plan_to_dict(plan: Plan) -> dict:
    """The ``cdar-plan/1`` document of ``plan``."""
    doc = {"format": PLAN_FORMAT, "clock": plan.clock, "actions": [action_to_dict(a) for a in plan.actions]}
    if plan.meta:
        doc["meta"] = _jsonable(plan.meta)
    return doc


def plan_from_dict(doc: Any, source: str = "plan") -> Plan:
    """Build a :class:`Plan` from a ``cdar-plan/1`` document (schema checked; rules are for the validator)."""
    check_schema(doc, PLAN_FORMAT, source)
    actions = tuple(
        Action(
            object=a["object"],
            arms=tuple(a["arms"]),
            from_=tuple(a["from"]),
            to=tuple(a["to"]),
            start=a["start"],
            end=a["end"],
            exchange=tuple(a["exchange"]) if "exchange" in a else None,
        )
        for a in doc["actions"]
    )
    return Plan(clock=doc["clock"], actions=actions, meta=dict(doc.get("meta", {})))


def load_plan(path: PathLike) -> Plan:
    """Read a ``cdar-plan/1`` file (schema checked)."""
    return plan_from_dict(read_json(path), source=str(path))


def save_plan(plan: Plan, path: PathLike) -> None:
    """Write ``plan`` as a ``cdar-plan/1`` file, atomically."""
    write_json(path, plan_to_dict(plan))


# -- files ----------------------------------------------------------------------
def read_json(path: PathLike) -> Any:
    """Parse a JSON file; a missing file or malformed JSON is a one-line :class:`FormatError`."""
    p = Path(path)
    if p.is_dir():
        raise FormatError(f"{p}: is a directory, not a JSON file")
    if not p.is_file():
        raise FormatError(f"{p}: no such file")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise FormatError(f"{p}: not a UTF-8 text file ({exc.reason})") from None
    except OSError as exc:  # unreadable (permissions, I/O error): the reason, not a traceback
        raise FormatError(f"{p}: cannot read the file ({exc.strerror or exc})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise FormatError(f"{p}: malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}") from None
    except RecursionError:  # no cdar format nests deeper than a few levels
        raise FormatError(f"{p}: JSON nested too deeply to be a cdar file") from None


def json_bytes(doc: Any) -> bytes:
    """``doc`` as indented UTF-8 JSON (NaN and infinity refused)."""
    return (json.dumps(doc, indent=1, allow_nan=False) + "\n").encode("utf-8")


def write_json(path: PathLike, doc: Any) -> None:
    """Write ``doc`` as indented JSON, atomically."""
    atomic_write_bytes(path, json_bytes(doc))


@contextmanager
def atomic_path(path: PathLike, suffix: str = ".tmp") -> Iterator[str]:
    """A temporary path beside ``path`` to write to; renamed onto ``path`` only if the block succeeds.

    For writers that want a file name (matplotlib's animation writers, say)
    rather than bytes. The file gets the permissions a plain ``open()`` would
    give it; on an exception it is removed and ``path`` is left as it was.

    >>> import tempfile, pathlib
    >>> folder = tempfile.TemporaryDirectory()
    >>> target = pathlib.Path(folder.name) / "out.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = pathlib.Path(tmp).write_text("done")
    >>> target.read_text()
    'done'
    >>> folder.cleanup()
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=suffix)
    os.close(fd)
    try:
        yield tmp
        # mkstemp makes the file 0600; give it the permissions a plain open() would have.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())


def _num(v: float) -> Union[int, float]:
    """Integral times as JSON integers (step clocks), others as floats."""
    f = float(v)
    return int(f) if f.is_integer() and abs(f) < 2**53 else f


def _jsonable(obj: Any) -> Any:
    """``obj`` with numpy scalars/arrays and tuples turned into JSON types."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj
