"""Grid axes -> job points, config columns and job keys (pure, no Hydra).

An experiment's grid is a nested mapping whose leaves are the axes: a list of
values, or a string ``"range(start, stop[, step])"`` (Hydra's sweep syntax).
Nested keys join with dots, so ``{"instance": {"n": [10, 20]}}`` and
``{"instance.n": [10, 20]}`` are the same axis. The jobs are the cartesian
product of the axes, in the order the axes are written (the last varies fastest).

>>> axes = grid_axes({"planner": ["mchs", "greedy"], "instance": {"n": [10, 20], "seed": "range(0, 2)"}})
>>> axes
{'planner': ['mchs', 'greedy'], 'instance.n': [10, 20], 'instance.seed': [0, 1]}
>>> points = expand(axes)
>>> len(points), points[0], points[-1]
(8, {'planner': 'mchs', 'instance.n': 10, 'instance.seed': 0}, {'planner': 'greedy', 'instance.n': 20, 'instance.seed': 1})

An axis of *points* is a list of mappings: each mapping is one point (several keys set
together, e.g. drawn cases that are no product of axes), crossed with the other axes. Its
own key only names the axis; the points' keys are relative to the mapping that holds it,
so ``{"instance": {"cases": [{"n": 4, "seed": 1}]}}`` sets ``instance.n`` and
``instance.seed`` (at the top level of the grid, write full dotted keys).

>>> axes = grid_axes({"planner": ["mchs", "split"],
...                   "instance": {"cases": [{"n": 4, "seed": 1}, {"n": 9, "seed": 5}]}})
>>> axes["instance.cases"]
[{'instance.n': 4, 'instance.seed': 1}, {'instance.n': 9, 'instance.seed': 5}]
>>> [(p["planner"], p["instance.n"], p["instance.seed"]) for p in expand(axes)]
[('mchs', 4, 1), ('mchs', 9, 5), ('split', 4, 1), ('split', 9, 5)]
>>> axis_keys(axes)
['planner', 'instance.n', 'instance.seed']
"""  # noqa: E501 - a doctest's expected output is one line

from __future__ import annotations

import hashlib
import itertools
import json
import re
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Mapping

from cdar.errors import CdarError


class GridError(CdarError):
    """An experiment grid that cannot be expanded (bad axis, empty axis, bad override)."""


_RANGE = re.compile(r"^\s*range\(\s*(-?\d+)\s*(?:,\s*(-?\d+)\s*)?(?:,\s*(-?\d+)\s*)?\)\s*$")


def axis_values(key: str, spec: Any) -> list:
    """The values of one axis: a list as it is, a ``range(...)`` string expanded, a scalar as one value.

    >>> axis_values("instance.seed", "range(3)"), axis_values("instance.seed", "range(2, 8, 3)")
    ([0, 1, 2], [2, 5])
    >>> axis_values("planner", "mchs")
    ['mchs']
    """
    if isinstance(spec, (list, tuple)):
        values = list(spec)
    elif isinstance(spec, str) and spec.strip().startswith("range("):
        m = _RANGE.match(spec)
        if not m:
            raise GridError(f"grid axis {key!r}: cannot read {spec!r} (write range(start, stop[, step]) with integers)")
        a, b, c = (int(g) if g is not None else None for g in m.groups())
        values = list(range(a) if b is None else range(a, b, c if c is not None else 1))
    else:
        values = [spec]
    if not values:
        raise GridError(f"grid axis {key!r} has no values")
    return values


def is_points(spec: Any) -> bool:
    """Whether a grid value is an axis of points (a non-empty list of mappings), not a list of values.

    >>> is_points([{"n": 4}]), is_points([4, 5]), is_points([[0.4, 0.3]]), is_points([])
    (True, False, False, False)
    """
    return isinstance(spec, (list, tuple)) and bool(spec) and all(isinstance(p, Mapping) for p in spec)


def _points(key: str, prefix: str, spec: list) -> list[dict[str, Any]]:
    """The points of a points axis, their keys flattened and put under ``prefix``."""
    out = []
    for i, point in enumerate(spec):
        flat = flatten(point, prefix)
        if not flat:
            raise GridError(f"grid axis {key!r}: point {i} sets no key")
        out.append(flat)
    return out


def grid_axes(grid: Mapping[str, Any], prefix: str = "") -> dict[str, list]:
    """The axes of a nested grid mapping, keyed by dotted path, in written order.

    A points axis (:func:`is_points`) keeps its points as mappings of full dotted keys.
    """
    axes: dict[str, list] = {}
    for k, v in grid.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            if not v:
                raise GridError(f"grid axis {key!r} has no values")
            axes.update(grid_axes(v, key + "."))
        elif is_points(v):
            axes[key] = _points(key, prefix, v)
        else:
            if isinstance(v, (list, tuple)) and any(isinstance(p, Mapping) for p in v):
                raise GridError(f"grid axis {key!r} mixes points (mappings) with plain values")
            axes[key] = axis_values(key, v)
    return axes


def axis_keys(axes: Mapping[str, list]) -> list[str]:
    """The config keys the axes set, in order: an axis's own key, or the keys of its points."""
    keys: dict[str, None] = {}
    for k, values in axes.items():
        if values and isinstance(values[0], Mapping):
            for point in values:
                keys.update(dict.fromkeys(point))
        else:
            keys[k] = None
    return list(keys)


def expand(axes: Mapping[str, list]) -> list[dict[str, Any]]:
    """The cartesian product of the axes: one dict (config key -> value) per job.

    A point of a points axis contributes all its keys; a key set by two axes is an error.
    """
    keys = list(axes)
    jobs = []
    for combo in itertools.product(*(axes[k] for k in keys)):
        job: dict[str, Any] = {}
        for k, value in zip(keys, combo):
            items = value.items() if isinstance(value, Mapping) else [(k, value)]
            for key, v in items:
                if key in job:
                    raise GridError(f"grid key {key!r} is set by two axes")
                job[key] = v
        jobs.append(job)
    return jobs


def override_key(override: str) -> str:
    """The key a Hydra override sets (``planner.time_limit=5`` -> ``planner.time_limit``; ``+x=1`` -> ``x``).

    >>> override_key("planner.time_limit=5"), override_key("+tag=a"), override_key("executor=none")
    ('planner.time_limit', 'tag', 'executor')
    """
    if "=" not in override:
        raise GridError(f"override {override!r} is not of the form key=value")
    return override.split("=", 1)[0].lstrip("+~")


def merge_overrides(*lists: Iterable[str]) -> list[str]:
    """Override lists joined in order; a later override of the same key replaces the earlier one.

    >>> merge_overrides(["executor=kinematic", "planner.time_limit=60"], ["executor=none"])
    ['planner.time_limit=60', 'executor=none']
    """
    merged: dict[str, str] = {}
    for lst in lists:
        for o in lst:
            key = override_key(o)
            merged.pop(key, None)
            merged[key] = o
    return list(merged.values())


def flatten(cfg: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested (plain, resolved) config as dotted leaf keys; lists stay values.

    >>> flatten({"instance": {"n": 10, "width": None}, "fc": {"handoff_point": [0.4, 0.3]}, "tag": ""})
    {'instance.n': 10, 'instance.width': None, 'fc.handoff_point': [0.4, 0.3], 'tag': ''}
    """
    out: dict[str, Any] = {}
    for k, v in cfg.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping) and v:
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def job_key(config: Mapping[str, Any], code_hash: str) -> str:
    """A job's identity: a hash of its resolved config and of the code that runs it.

    >>> k = job_key({"instance": {"n": 10}}, "abc")
    >>> len(k), k == job_key({"instance": {"n": 10}}, "abc"), k == job_key({"instance": {"n": 10}}, "abd")
    (16, True, False)
    """
    text = json.dumps(config, sort_keys=True, default=str) + "\n" + code_hash
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@lru_cache(maxsize=None)
def code_fingerprint(root: str | None = None) -> str:
    """A hash of the cdar sources (every ``*.py`` and JSON schema under the package), 12 hex digits.

    Unlike the git revision it also changes with uncommitted edits, and it does not
    change with edits outside the package (tests, notebooks, docs), so a re-run of a
    sweep recomputes exactly the jobs whose code may have changed.

    >>> len(code_fingerprint()) == 12 and code_fingerprint() == code_fingerprint()
    True
    """
    base = Path(root) if root else Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for p in sorted(list(base.rglob("*.py")) + list(base.glob("schemas/*.json"))):
        if "__pycache__" in p.parts:
            continue
        h.update(str(p.relative_to(base)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:12]
