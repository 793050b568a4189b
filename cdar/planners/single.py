"""The single-arm optimum: one arm, fewest actions (the baseline of the paper's Fig. 11).

:func:`single_scheduler` runs the same A* as MCHS with one arm in use (arm 0):
every step is one action, g counts actions and h counts the objects not at
their goals plus one buffer move per dependency cycle that needs one
(:class:`~cdar.planners.heuristic.BufferBound`; with one arm no cycle is free).
The result is action-optimal within the repertoire of
:mod:`cdar.planners.actions`, and passes through the same lazy pipeline.

It needs an instance where arm 0 reaches the whole table (rho = 1);
Single-MCHS-Split (:mod:`cdar.planners.split`) runs it on a full-reach copy.

Example
-------
>>> from cdar.catalog import load_instance_file
>>> r = SinglePlanner(time_limit=10).solve(load_instance_file("fig2_right"))
>>> r.status, r.metrics["n_actions"], r.metrics["buffer_moves"]   # one buffer per cycle: 5 + 2
('success', 7, 2)
"""

from __future__ import annotations

from typing import Any, Optional

from cdar.errors import PlannerError
from cdar.model import Instance
from cdar.planners.base import Budget, Outcome, register
from cdar.planners.lazy import LazyPlanner
from cdar.planners.mchs import StepScheduler


def _single_arm_h(c0: int, c1: int, shared: int, extra: int = 0) -> int:
    """One action per object not at its goal, plus the buffer moves its cycles force."""
    return c0 + c1 + shared + extra


def covers_table(instance: Instance, arm: int = 0) -> bool:
    """Whether ``arm`` reaches every centre of ``[r, W - r]``."""
    a, b = instance.reach[arm]
    return a <= instance.radius + instance.eps and b >= instance.width - instance.radius - instance.eps


def full_reach_copy(instance: Instance) -> Instance:
    """The same instance with both arms reaching the whole table."""
    full = ((0.0, instance.width), (0.0, instance.width))
    return Instance(
        instance.width, instance.height, instance.radius, full, instance.start, instance.goal, dict(instance.meta)
    )


def single_scheduler(
    weight: float = 1.0, max_states: int = 2_000_000, setups: Optional[dict[Any, Any]] = None
) -> StepScheduler:
    """The action-optimal one-arm scheduler (arm 0 alone), bounded-suboptimal for ``weight`` > 1."""
    return StepScheduler(arms=(0,), h_counts=_single_arm_h, weight=weight, max_states=max_states, setups=setups)


@register
class SinglePlanner(LazyPlanner):
    """Single-arm MCHS: arm 0 does everything, minimizing the number of actions.

    Every path uses arm 0 alone, the fall-back's perturbations included.
    """

    name = "single"

    def scheduler(self, weight: float) -> StepScheduler:
        return single_scheduler(weight, self.max_states, self.setups)

    def _plan(self, instance: Instance, budget: Budget) -> Outcome:
        if not covers_table(instance, 0):
            raise PlannerError(
                f"planner 'single' needs an instance where one arm reaches the whole table "
                f"(rho = 1); this one has rho = {instance.overlap:g}"
            )
        return super()._plan(instance, budget)
