"""Executors behind one interface (:class:`~cdar.executors.base.Executor`), found by name.

``kinematic``: a fast top-view model of the two arms (:mod:`cdar.executors.kinematic`);
``pybullet``: two UR5e arms in a PyBullet physics simulation (:mod:`cdar.executors.pybullet_exec`).

Adding an executor: one module here that defines an ``Executor`` subclass
decorated with :func:`~cdar.executors.base.register`, imported below, plus one
``cdar/conf/executor/<name>.yaml``.
"""

from cdar.executors import kinematic, pybullet_exec  # noqa: F401  (importing registers each executor)
from cdar.executors.base import (
    ExecutionResult,
    Executor,
    ExecutorError,
    PlanRefused,
    check_plan,
    executor_names,
    get_executor,
    register,
    result_columns,
)

__all__ = [
    "ExecutionResult",
    "Executor",
    "ExecutorError",
    "PlanRefused",
    "check_plan",
    "executor_names",
    "get_executor",
    "register",
    "result_columns",
]
