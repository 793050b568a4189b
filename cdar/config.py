"""Typed schemas of the run configuration, registered in Hydra's ConfigStore.

Each swappable part has a config group under ``conf/`` whose YAML options
extend one of these dataclasses (``defaults: [base_<name>]``), so a misspelt
key or a wrongly typed value fails at start with Hydra's own message. Every
node names the object it builds with ``_target_``; the core functions behind
them know nothing of Hydra.

The schemas of the instances, planners, executors and the FC model are made
from the constructors (or functions) that build them (:func:`constructor_schema`),
so each default is written once, in the code, and a YAML option holds only what
differs; the run's own keys and the sweep's are the dataclasses below.

Groups:

* ``instance``: ``generated`` (random start, ordered or random goal), ``trlb``
  (the vendored TRLB arrangements), ``file`` (a ``cdar-instance/1`` file or a
  named file of ``instances/``);
* ``planner``: one option per registered planner (``mchs``, ``fchs``,
  ``single``, ``split``, ``greedy``, ``file``), its schema made from the
  planner's constructor (:func:`constructor_schema`): defaults live there only;
* ``executor``: ``none`` (stop at the validated plan), ``kinematic`` (the
  top-view model of :mod:`cdar.executors.kinematic`), ``pybullet`` (two UR5e
  arms in PyBullet), schemas made from the constructors too, plus ``name``;
  ``kinematic_ur5e`` is the kinematic executor calibrated to the PyBullet arms (with ``fc=ur5e``);
* ``fc``: the FC time model's parameters, ``default`` (the paper's) or
  ``ur5e`` (measured on the PyBullet arms by ``benchmarks/calibrate_executors.py``).
* ``experiment`` (of ``conf/sweep.yaml``, for :mod:`cdar.sweep`): grids of jobs, e.g. the paper's figures.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import functools
import inspect
import re
import typing
from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from cdar.errors import first_line
from cdar.executors.base import NO_EXECUTOR
from cdar.resources import CONF_DIR
from cdar.timing import FCParams

#: The constructor types that a config node keeps as they are (any other becomes ``Any``).
_PLAIN_TYPES = (bool, int, float, str)


def _conf_type(hint: Any) -> Any:
    """The structured-config type of a constructor annotation: plain types kept, sequences as lists, else Any.

    >>> _conf_type(float), _conf_type(Optional[int]), _conf_type(tuple), _conf_type(Optional[tuple])
    (<class 'float'>, typing.Optional[int], <class 'list'>, typing.Optional[list])
    >>> from cdar.timing import FCParams
    >>> _conf_type(Optional[FCParams])
    typing.Any
    """
    if hint in _PLAIN_TYPES:
        return hint
    if hint in (list, tuple) or typing.get_origin(hint) in (list, tuple, collections.abc.Sequence):
        return list
    args = typing.get_args(hint)
    if typing.get_origin(hint) is typing.Union and len(args) == 2 and type(None) in args:
        inner = _conf_type(next(a for a in args if a is not type(None)))
        return Any if inner is Any else Optional[inner]
    return Any


def _parameters(cls: Any) -> list[tuple[inspect.Parameter, Any]]:
    """The parameters of ``cls``'s constructor (or of a function) with their annotations, those it passes on included.

    A constructor that takes ``**options`` hands them to the next constructor
    up the class's bases: that one's parameters come first, then its own.
    """
    if not isinstance(cls, type):  # a function that makes the object
        hints = typing.get_type_hints(cls)
        return [(p, hints.get(p.name, Any)) for p in inspect.signature(cls).parameters.values()]
    owner = next(c for c in cls.__mro__ if "__init__" in vars(c))
    # A dataclass's constructor is generated from its fields, whose annotations the class holds.
    hints = typing.get_type_hints(owner if dataclasses.is_dataclass(owner) else owner.__init__)
    params = list(inspect.signature(owner.__init__).parameters.values())[1:]
    own = [(p, hints.get(p.name, Any)) for p in params if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    if not any(p.kind is p.VAR_KEYWORD for p in params):
        return own
    names = {p.name for p, _ in own}
    parent = cls.__mro__[cls.__mro__.index(owner) + 1]
    return [(p, h) for p, h in _parameters(parent) if p.name not in names] + own


@functools.lru_cache(maxsize=None)
def constructor_schema(cls: Any, factory: Optional[str] = None, skip: tuple[str, ...] = ()) -> type:
    """The structured config of ``cls``'s constructor (or of a function): ``_target_`` and one field per parameter.

    Each field has the parameter's default (a tuple becomes a list) and a type
    from its annotation (:func:`_conf_type`); a constructor's ``**options``
    stand for the parameters of its base class's constructor. So the YAML
    option of a planner or an executor holds only what differs from the
    constructor. Parameters named in ``skip`` or ``cls.config_skip`` are left
    out (arguments for Python callers only); one without a default is a
    required key (``???``). ``factory``: the ``_target_`` instead of the
    class, a function that takes the class's registered ``name`` (a first
    field) and the parameters.

    >>> from cdar.planners.greedy import GreedyPlanner
    >>> schema = constructor_schema(GreedyPlanner)
    >>> [f.name for f in dataclasses.fields(schema)][:4], schema().time_limit, schema()._target_
    (['_target_', 'time_limit', 'max_nodes', 'max_steps'], 300.0, 'cdar.planners.greedy.GreedyPlanner')
    """
    skip = set(skip) | set(getattr(cls, "config_skip", ()))
    target = factory or f"{cls.__module__}.{cls.__qualname__}"
    fields: list[tuple[str, Any, Any]] = [("_target_", str, field(default=target))]
    if factory is not None:
        fields.append(("name", str, field(default=cls.name)))
    for p, hint in _parameters(cls):
        if p.name in skip:
            continue
        default = p.default
        if default is p.empty:
            spec = field(default=MISSING)
        elif isinstance(default, (list, tuple)):
            spec = field(default_factory=functools.partial(list, default))
        else:
            spec = field(default=default)
        fields.append((p.name, _conf_type(hint), spec))
    return dataclasses.make_dataclass(f"{cls.__name__}_conf", fields)


@dataclass
class PlanSourceConf:
    """``plan.path``: the plan file that ``planner=file`` executes."""

    path: Optional[str] = None


@dataclass
class NoExecutorConf:
    """``executor=none``: no execution, the run stops at the validated plan (``none`` in the rows)."""

    name: str = NO_EXECUTOR


#: The FC (full cost) time model's node: :class:`cdar.timing.FCParams` (durations None = t_d).
FCConf = constructor_schema(FCParams)


@dataclass
class RunConf:
    """One job of ``python -m cdar.run``."""

    instance: Any = MISSING
    planner: Any = MISSING
    executor: Any = MISSING
    fc: FCConf = field(default_factory=FCConf)
    plan: PlanSourceConf = field(default_factory=PlanSourceConf)  # planner=file reads plan.path
    # true: instance.png and plan.png beside the plan; html: replay.html (cdar.view); all: both
    viz: Any = False
    tag: str = ""  # free text copied into the result row
    verbose: bool = False  # the cdar loggers' INFO lines (the planners' heartbeat) on stderr too, not only in run.log


@dataclass
class ExperimentConf:
    """A grid of ``cdar.run`` jobs, run by ``python -m cdar.sweep experiment=NAME`` (:mod:`cdar.sweep`)."""

    name: str = MISSING
    description: str = ""
    # Hydra overrides of every job (e.g. executor=kinematic, planner.time_limit=60).
    overrides: list = field(default_factory=list)
    # Axes: nested keys of the job config (or a group name) -> a list or "range(a, b)".
    grid: dict = field(default_factory=dict)
    # Watchdog seconds per job; None: planner.time_limit + the sweep's `grace`.
    timeout: Optional[float] = None


@dataclass
class SweepConf:
    """``python -m cdar.sweep``: how to run an experiment's jobs and where their table goes."""

    experiment: Any = MISSING
    n_jobs: int = -1  # joblib: -1 = all cores
    backend: str = "loky"  # a joblib backend: loky, threading, dask
    scheduler: Optional[str] = None  # dask scheduler (backend=dask): an address, e.g. tcp://host:8786, or local
    scheduler_timeout: float = 10.0  # seconds to wait for the scheduler to answer
    out: Optional[str] = None  # the sweep folder; None: runs/sweeps/<experiment name>
    retry_failed: bool = False  # re-run jobs whose stored row says error or timeout
    progress: bool = True  # a progress bar on stderr
    grace: float = 60.0  # seconds a job may run past planner.time_limit (instance, execution, files)
    flush_every: float = 1.0  # seconds between rewrites of results.parquet (a kill loses at most this much)
    dry_run: bool = False  # print the job count, how many are already done, and the grid; run nothing
    cluster: Optional[str] = None  # backend=submitit: submitit's cluster (None: SLURM if there, local, debug)
    slurm: dict = field(default_factory=dict)  # backend=submitit: executor parameters (slurm_partition, timeout_min...)


def register_configs() -> None:
    """Register the schemas (idempotent; called by the Hydra edges before composing).

    Every registered planner and executor gets ``base_<name>`` in its group,
    made from its constructor (:func:`constructor_schema`), and so do the
    instance options, from the functions that make them (the TRLB data folder
    ``root`` is left out: the vendored one).
    """
    from cdar.catalog import load_instance_file
    from cdar.executors import executor_names, get_executor
    from cdar.generators import random_instance, trlb_instance
    from cdar.planners import get_planner, planner_names

    cs = ConfigStore.instance()
    cs.store(name="base_run", node=RunConf)
    cs.store(group="instance", name="base_generated", node=constructor_schema(random_instance))
    cs.store(group="instance", name="base_trlb", node=constructor_schema(trlb_instance, skip=("root",)))
    cs.store(group="instance", name="base_file", node=constructor_schema(load_instance_file))
    for name in planner_names():
        cs.store(group="planner", name=f"base_{name}", node=constructor_schema(get_planner(name)))
    # An executor node builds through make_executor, so its `name` (the rows' executor column, and
    # `none` for no executor) is not an argument every executor must take.
    for name in executor_names():
        schema = constructor_schema(get_executor(name), factory="cdar.executors.base.make_executor")
        cs.store(group="executor", name=f"base_{name}", node=schema)
    cs.store(group="executor", name="base_none", node=NoExecutorConf)
    cs.store(name="base_sweep", node=SweepConf)
    cs.store(group="experiment", name="base_experiment", node=ExperimentConf)


def config_options(group: str) -> list[str]:
    """The options a user picks from in config group ``group`` (its YAML files, schemas left out).

    >>> config_options("executor")
    ['kinematic', 'kinematic_ur5e', 'none', 'pybullet']
    """
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml") if not p.stem.startswith("base_"))


def composition_problem(exc: BaseException) -> str:
    r"""One line saying why Hydra could not compose a config from command-line overrides.

    Hydra's messages run over several lines (an unknown option comes with the
    search path, a bad value with its reason on the second line); the command
    lines report one line (:func:`cdar.errors.report_error`), so this keeps
    what names the problem: an unknown option with the options there are, a
    key the config does not have, a value with the reason it does not fit.

    >>> composition_problem(Exception("In 'config': Could not find 'planner/mchz'\n\nAvailable options..."))
    "unknown planner 'mchz' (planner options: fchs, file, greedy, mchs, single, split)"
    >>> composition_problem(Exception("Error merging override n=a\nValue 'a' could not be converted to Integer"))
    "Error merging override n=a: Value 'a' could not be converted to Integer"
    """
    lines = [line.strip() for line in str(exc).strip().splitlines() if line.strip()]
    first = first_line(exc)
    # An option of a group that is not there, or none given (the name is then empty).
    option = re.search(r"Could not find '([^']*)/([^']*)'", first) or re.match(r"You must specify '([^']+)'()", first)
    if option and (CONF_DIR / option[1]).is_dir():
        group, name = option[1], option[2]
        what = f"unknown {group} {name!r}" if name else f"no {group} given"
        return f"{what} ({group} options: {', '.join(config_options(group))})"
    key = re.match(r"Could not override '([^']+)'", first)
    if key:
        return f"{key[1]}: no such key in the config (a new key is added with +{key[1]}=VALUE, where its schema allows)"
    if first.startswith("Ambiguous value"):
        return f"{first}: write KEY=[a,b] for a list, KEY='a,b' for a string, or add --multirun to sweep over it"
    if first.startswith("Error merging override"):
        # The reason is the next line, or the first of the exception that caused it.
        cause = lines[1:2] or ([first_line(exc.__cause__)] if exc.__cause__ is not None else [])
        return f"{first}: {cause[0]}" if cause else first
    return first
