"""Planners behind one interface (:class:`~cdar.planners.base.Planner`), found by name.

Adding a planner: one module here that defines a ``Planner`` subclass decorated
with :func:`~cdar.planners.base.register`, imported below, plus one
``cdar/conf/planner/<name>.yaml``.
"""

from cdar.planners import fchs, file, greedy, mchs, single, split  # noqa: F401  (importing registers each planner)
from cdar.planners.base import (
    FAILURE,
    SUCCESS,
    TIMEOUT,
    Budget,
    BudgetExceeded,
    NoPlanExists,
    Outcome,
    Planner,
    PlanResult,
    get_planner,
    planner_names,
    register,
)

__all__ = [
    "Budget",
    "BudgetExceeded",
    "NoPlanExists",
    "Outcome",
    "Planner",
    "PlanResult",
    "get_planner",
    "planner_names",
    "register",
    "SUCCESS",
    "TIMEOUT",
    "FAILURE",
]
