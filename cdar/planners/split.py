"""Single-MCHS-Split: the single-arm optimum shared between two arms (the paper's baseline 1, Sec. VI).

1. Plan the action-optimal single-arm sequence on a *full-reach copy* of the
   instance (:func:`cdar.planners.single.single_scheduler` through the lazy
   pipeline), which fixes every buffer pose.
2. Assign each action, in sequence order, to an arm "as evenly as reach
   allows": an arm that reaches both its ``from`` and ``to`` may take it; of
   two such arms the one with fewer actions so far (ties: arm 0); when no arm
   reaches both, a handoff from an arm reaching ``from`` to one reaching ``to``.
3. Compact into steps. Each arm works through its own actions in sequence
   order; an action (a handoff needs both arms) starts at the first step its
   arm(s) and its object are free, and sets down at the first step boundary
   after every earlier action whose ``from`` overlaps its ``to`` has lifted.
   So, as the paper describes, an arm may idle waiting for a handoff partner
   or hold an object for several steps waiting for its target to clear (step
   plans allow actions that span several steps).

Why the compaction is valid: two actions of the sequence can only interfere
through the same object (kept in order) or when the later one sets down where
the earlier one lifted (kept in order: the set-down comes at a later instant
than the lift). Every other pair touches disjoint poses, so their relative
timing does not matter. Arms take their actions in sequence order, and an
action only waits for earlier ones, so the compaction cannot deadlock.

Example
-------
>>> from cdar.catalog import load_instance_file
>>> r = SplitPlanner(time_limit=10).solve(load_instance_file("fig2_left"))
>>> r.status, r.metrics["n_actions"] >= 3
('success', True)
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from cdar.model import Instance
from cdar.plan import Action, Plan
from cdar.planners.base import SUCCESS, Budget, Outcome, register
from cdar.planners.lazy import LazyPlanner
from cdar.planners.mchs import StepScheduler
from cdar.planners.single import full_reach_copy, single_scheduler


def assign_arms(instance: Instance, actions: Sequence[Action]) -> list[tuple[int, ...]]:
    """The arm tuple of each single-arm action: ``(k,)`` or a handoff ``(giver, receiver)``."""
    load = [0, 0]
    out: list[tuple[int, ...]] = []
    for a in actions:
        able = [k for k in (0, 1) if instance.reaches(k, a.from_) and instance.reaches(k, a.to)]
        if able:
            k = min(able, key=lambda arm: (load[arm], arm))
            load[k] += 1
            out.append((k,))
        else:
            giver = 0 if instance.reaches(0, a.from_) else 1
            load[0] += 1
            load[1] += 1
            out.append((giver, 1 - giver))
    return out


def compact(instance: Instance, actions: Sequence[Action], arms: Sequence[tuple[int, ...]]) -> list[Action]:
    """Step times for the sequence ``actions`` done by ``arms`` (see the module docstring)."""
    r2 = 2.0 * instance.radius - instance.eps
    free = [0, 0]  # first step each arm is free
    obj_free: dict[int, int] = {}  # first step each object may be lifted again
    lifted_at: list[tuple[tuple[float, float], int]] = []  # (from pose, lift time) of the actions placed so far
    out: list[Action] = []
    for a, who in zip(actions, arms):
        start = max([free[k] for k in who] + [obj_free.get(a.object, 0)])
        end = start + 1
        for p, t in lifted_at:
            if np.hypot(a.to[0] - p[0], a.to[1] - p[1]) < r2:
                end = max(end, t + 1)  # set down strictly after that lift
        out.append(Action(a.object, who, a.from_, a.to, start, end))
        for k in who:
            free[k] = end
        obj_free[a.object] = end
        lifted_at.append((a.from_, start))
    return out


@register
class SplitPlanner(LazyPlanner):
    """Single-MCHS-Split: single-arm optimal sequence, split between the arms and compacted.

    Its plan is not the schedule's (the compaction re-times it), so it claims
    no optimality: ``model_optimal`` is False and ``bound_factor`` None.
    """

    name = "split"

    def scheduler(self, weight: float) -> StepScheduler:
        return single_scheduler(weight, self.max_states, self.setups)

    def _plan(self, instance: Instance, budget: Budget) -> Outcome:
        single = super()._plan(full_reach_copy(instance), budget)
        if single.status != SUCCESS or single.plan is None:
            return single
        seq = sorted(single.plan.actions, key=lambda a: (a.start, a.object))
        actions = compact(instance, seq, assign_arms(instance, seq))
        stats = {**single.stats, "single_actions": len(seq), "model_optimal": False, "bound_factor": None}
        return Outcome(Plan("steps", tuple(actions)), SUCCESS, "", stats)
