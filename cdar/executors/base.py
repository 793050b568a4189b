"""The executor interface: carry out a validated plan and report how it went.

An executor is a class with a ``name`` and an :meth:`Executor.execute`
method that takes an instance and a plan and returns an
:class:`ExecutionResult`. Executors follow the plan's *timeline* (its
precedences and each arm's order, as :func:`cdar.timing.fc_timeline` reads
them), not its step barriers: every motion starts as soon as the plan allows.

``execute`` first validates the plan (:func:`cdar.validate.validate_plan`) and
raises :class:`PlanRefused` with the validator's summary if it is invalid;
what goes wrong *during* an execution (an unreachable target, a dropped
object, a stall) is not an exception but a result with ``success=False`` and
the reason in ``message``.

Executors are found by name (:func:`get_executor`, registered with
:func:`register`); :func:`result_columns` turns a result into the execution
columns of the run's result row (:data:`cdar.results.RESULT_SCHEMA`).

Example
-------
>>> res = ExecutionResult("kinematic", True, "", 10.0, (6.0, 4.0), (1.0, 0.0), (3.0, 6.0), 0.05, 1, 0,
...                       (0.0, 0.0), 0.01, {})
>>> cols = result_columns(res)
>>> cols["exec_time"], cols["conflict_proportion"], cols["max_pose_error"], cols["n_yields"]
(10.0, 0.05, 0.0, 1)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Optional

from cdar.errors import CdarError
from cdar.model import Instance
from cdar.plan import Plan
from cdar.registry import Registry


class PlanRefused(CdarError):
    """A plan that is invalid for its instance: refused before execution, with the validator's message."""


class ExecutorError(CdarError):
    """An executor asked for something it cannot do (unknown name, bad parameter)."""


@dataclass(frozen=True)
class ExecutionResult:
    """What one execution of a plan measured (times in simulated seconds)."""

    executor: str  # "kinematic" or "pybullet"
    success: bool  # every object at its goal within tolerance, none dropped/knocked over
    message: str  # "" on success, else the reason
    execution_time: float  # seconds (simulated) until both arms are back at rest
    busy: tuple[float, float]  # per arm: seconds moving, picking, placing, handing off
    yielding: tuple[float, float]  # per arm: seconds spent yielding to the other arm
    idle: tuple[float, float]  # per arm: execution_time - busy - yielding
    conflict_proportion: float  # sum(yielding) / (2 * execution_time)  (0 if execution_time == 0)
    n_yields: int
    n_detours: int
    pose_errors: tuple[float, ...]  # per object: final horizontal distance to its goal (m)
    wall_time: float  # seconds of real time the execution took
    meta: dict = field(default_factory=dict)  # executor-specific extras

    @property
    def max_pose_error(self) -> float:
        """The largest final pose error (0 for no objects)."""
        return max(self.pose_errors, default=0.0)


def conflict_proportion(yielding: tuple[float, float], execution_time: float) -> float:
    """Share of the two arms' execution time spent yielding: ``sum(yielding) / (2 T)`` (0 if T = 0).

    >>> conflict_proportion((1.0, 3.0), 10.0), conflict_proportion((0.0, 0.0), 0.0)
    (0.2, 0.0)
    """
    return float(sum(yielding)) / (2.0 * execution_time) if execution_time > 0 else 0.0


class Executor:
    """Base class of every executor: subclasses set ``name`` and implement :meth:`execute`."""

    name: str = ""
    #: Constructor parameters that the run configuration leaves out (see :func:`cdar.config.constructor_schema`).
    config_skip: tuple[str, ...] = ()

    def execute(self, instance: Instance, plan: Plan) -> ExecutionResult:  # pragma: no cover - interface
        raise NotImplementedError


def check_plan(instance: Instance, plan: Plan) -> None:
    """Raise :class:`PlanRefused` with the validator's one-line summary unless ``plan`` is valid.

    >>> from cdar.model import Instance, strip_reach
    >>> inst = Instance(1.0, 1.0, 0.1, strip_reach(1.0, 0.5), [[0.2, 0.5]], [[0.8, 0.5]])
    >>> check_plan(inst, Plan("steps", ()))
    Traceback (most recent call last):
    ...
    cdar.executors.base.PlanRefused: plan refused: rule final-goal (object 0, t=0): object 0 ends at (0.2, 0.5) but its goal is (0.8, 0.5) (0.6 away)
    """  # noqa: E501 - a doctest's expected output is one line
    from cdar.validate import validate_plan  # the validator is independent of the executors

    report = validate_plan(instance, plan)
    if not report.ok:
        raise PlanRefused(f"plan refused: {report.summary()}")


#: The executors by name (the built-in ones are the modules imported by :mod:`cdar.executors`).
EXECUTORS: Registry[type[Executor]] = Registry("executor", package="cdar.executors", error=ExecutorError)
register = EXECUTORS.register
get_executor = EXECUTORS.get
executor_names = EXECUTORS.names


#: The executor name of a run that stops at the validated plan (``executor=none``): no executor is built.
NO_EXECUTOR = "none"


def make_executor(name: str, **params: Any) -> Executor:
    """The executor registered under ``name``, built with ``params``.

    What an executor's config node builds (``_target_``): the node's ``name``
    chooses the class and labels the result rows, and is not a parameter of
    the executor.

    >>> make_executor("kinematic", dt=0.02).dt
    0.02
    """
    return get_executor(name)(**params)


#: The execution columns of the result row, in the order of :data:`cdar.results.RESULT_SCHEMA`:
#: name -> (pyarrow type alias, unit or None, the column's value for an :class:`ExecutionResult`).
#: The schema's execution fields are made from this table (null with executor=none or without a plan).
EXECUTION_COLUMNS: dict[str, tuple[str, Optional[str], Callable[[ExecutionResult], Any]]] = {
    "exec_success": ("bool", None, lambda r: bool(r.success)),
    "exec_message": ("string", None, lambda r: str(r.message)),
    "exec_time": ("double", "s", lambda r: float(r.execution_time)),  # simulated, until both arms are back at rest
    "exec_busy0": ("double", "s", lambda r: float(r.busy[0])),
    "exec_busy1": ("double", "s", lambda r: float(r.busy[1])),
    "exec_yield0": ("double", "s", lambda r: float(r.yielding[0])),
    "exec_yield1": ("double", "s", lambda r: float(r.yielding[1])),
    "exec_idle0": ("double", "s", lambda r: float(r.idle[0])),
    "exec_idle1": ("double", "s", lambda r: float(r.idle[1])),
    "conflict_proportion": ("double", None, lambda r: float(r.conflict_proportion)),  # sum of yielding / (2 exec_time)
    "max_pose_error": ("double", "m", lambda r: float(r.max_pose_error)),
    "exec_wall_time": ("double", "s", lambda r: float(r.wall_time)),  # wall clock
    "n_yields": ("int64", None, lambda r: int(r.n_yields)),
    "n_detours": ("int64", None, lambda r: int(r.n_detours)),
}

#: The names of the execution columns.
RESULT_COLUMNS = tuple(EXECUTION_COLUMNS)


def result_columns(res: ExecutionResult) -> dict[str, Any]:
    """The result-row columns of an execution (names in :data:`RESULT_COLUMNS`)."""
    return {name: value(res) for name, (_, _, value) in EXECUTION_COLUMNS.items()}
