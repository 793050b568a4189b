"""Plans: timed actions on a ``steps`` or ``seconds`` clock, and their metrics.

An :class:`Action` moves one object: lifted from ``from_`` at ``start``, set
down at ``to`` at ``end``. ``arms == (k,)`` is a pick-n-place by arm ``k``;
``arms == (g, q)`` a handoff from giver ``g`` to receiver ``q``, optionally
with the ``exchange`` span in which both hold it. The rules a plan must obey
are in ``shared/formats.md`` and are enforced by :mod:`cdar.validate`.

Example
-------
>>> a = Action(object=0, arms=(0,), from_=(0.1, 0.1), to=(0.2, 0.1), start=0, end=1)
>>> h = Action(object=1, arms=(0, 1), from_=(0.1, 0.3), to=(0.8, 0.3), start=1, end=2)
>>> p = Plan(clock="steps", actions=(a, h))
>>> p.makespan, h.is_handoff, h.busy_interval(1)
(2, True, (1, 2))
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Optional, Sequence

import numpy as np

from cdar.model import Instance

CLOCKS = ("steps", "seconds")


@dataclass(frozen=True)
class Action:
    """One object moved by one arm (pick-n-place) or two arms (handoff)."""

    object: int
    arms: tuple[int, ...]
    from_: tuple[float, float]
    to: tuple[float, float]
    start: float
    end: float
    exchange: Optional[tuple[float, float]] = None

    @property
    def is_handoff(self) -> bool:
        """True for a two-arm action."""
        return len(self.arms) == 2

    def busy_interval(self, arm: int) -> tuple[float, float]:
        """Half-open ``[t0, t1)`` in which ``arm`` is busy with this action.

        Without ``exchange`` every arm of the action is busy for all of it; with
        it the giver is busy on ``[start, b)`` and the receiver on ``[a, end)``.
        """
        if self.exchange is None or not self.is_handoff:
            return (self.start, self.end)
        a, b = self.exchange
        return (self.start, b) if arm == self.arms[0] else (a, self.end)

    def with_times(self, start: float, end: float, exchange: Optional[tuple[float, float]] = None) -> "Action":
        """A copy of this action on new times."""
        return replace(self, start=start, end=end, exchange=exchange)


@dataclass(frozen=True)
class Plan:
    """An ordered tuple of actions on one clock, plus free-form ``meta``."""

    clock: str
    actions: tuple[Action, ...]
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def makespan(self) -> float:
        """Largest ``end`` (0 for an empty plan): the MC makespan of a step plan."""
        return max((a.end for a in self.actions), default=0)

    def sorted(self) -> "Plan":
        """The same plan with actions ordered by (start, end, object)."""
        return replace(self, actions=tuple(sorted(self.actions, key=lambda a: (a.start, a.end, a.object))))


@dataclass(frozen=True)
class PlanMetrics:
    """Counts that describe a plan on its instance."""

    mc_makespan: Optional[int]  # step plans only
    n_actions: int
    buffer_moves: int
    handoffs: int

    def as_dict(self) -> dict[str, Any]:
        return {
            "mc_makespan": self.mc_makespan,
            "n_actions": self.n_actions,
            "buffer_moves": self.buffer_moves,
            "handoffs": self.handoffs,
        }


def plan_metrics(instance: Instance, plan: Plan) -> PlanMetrics:
    """MC makespan (step plans), number of actions, buffer moves and handoffs.

    A buffer move is an action whose ``to`` is not its object's goal.

    >>> from cdar.model import Instance
    >>> inst = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)), [[0.2, 0.2]], [[0.8, 0.8]])
    >>> p = Plan("steps", (Action(0, (0,), (0.2, 0.2), (0.5, 0.5), 0, 1),
    ...                    Action(0, (1,), (0.5, 0.5), (0.8, 0.8), 1, 2)))
    >>> plan_metrics(inst, p)
    PlanMetrics(mc_makespan=2, n_actions=2, buffer_moves=1, handoffs=0)
    """
    tol = instance.tol
    buffer_moves = sum(
        1
        for a in plan.actions
        if not (0 <= a.object < instance.n)
        or float(np.hypot(a.to[0] - instance.goal[a.object][0], a.to[1] - instance.goal[a.object][1])) > tol
    )
    mc = int(plan.makespan) if plan.clock == "steps" else None
    return PlanMetrics(
        mc_makespan=mc,
        n_actions=len(plan.actions),
        buffer_moves=buffer_moves,
        handoffs=sum(1 for a in plan.actions if a.is_handoff),
    )


# -- plan algebra: shift, join, reverse ------------------------------------------------
def shifted(actions: Sequence[Action], offset: float) -> list[Action]:
    """The actions moved ``offset`` later (exchange spans too).

    >>> [(a.start, a.end) for a in shifted([Action(0, (0,), (0.1, 0.1), (0.2, 0.1), 0, 1)], 2)]
    [(2, 3)]
    """
    return [
        replace(
            a,
            start=a.start + offset,
            end=a.end + offset,
            exchange=None if a.exchange is None else (a.exchange[0] + offset, a.exchange[1] + offset),
        )
        for a in actions
    ]


def span(actions: Sequence[Action]) -> float:
    """The duration of a plan whose clock starts at 0: its largest ``end`` (0 when empty).

    >>> span([Action(0, (0,), (0.1, 0.1), (0.2, 0.1), 0, 1), Action(1, (1,), (0.8, 0.1), (0.7, 0.1), 1, 3)])
    3
    """
    return max((a.end for a in actions), default=0)


def reverse_actions(actions: Sequence[Action], duration: Optional[float] = None) -> list[Action]:
    """The plan ``actions`` played backwards over ``[0, duration]`` (default: its span).

    Each action ``(object, arms, from, to, start, end)`` becomes ``(object,
    reversed arms, to, from, T - end, T - start)``: a handoff's giver and
    receiver swap, and an ``exchange`` span ``[a, b]`` becomes ``[T - b, T - a]``.
    The result is ordered by ``(start, end, object)``.

    If ``actions`` is a valid plan from arrangement A to arrangement B, the
    result is a valid plan from B to A. Why, rule by rule (``formats.md``):

    * reach: a pick-n-place's arm reaches both poses; the reversed handoff's
      giver is the old receiver, which reaches the old ``to``, its new ``from``;
    * arms and objects: ``t -> T - t`` maps each half-open busy interval
      ``[x, y)`` to ``[T - y, T - x)`` (with an exchange, the old giver's
      ``[start, b)`` becomes the new receiver's ``[T - b, T - start)``, as its
      definition asks); disjoint intervals stay disjoint, and an object's
      chain of actions, reversed, still lifts each time where it last rested;
    * the table: let M(t) be the arrangement at instant t once the set-downs
      at t are done and before the lifts at t: every object not held across t,
      those lifted at t still at their ``from``, those set down at t already at
      their ``to``. Every set-down of the plan is checked against exactly
      M(t) (the discs resting then plus those set down at the same instant),
      and the plan is valid only if every M(t) is a feasible arrangement.
      Under reversal an action ending at t starts at T - t from the same pose
      and one starting at t ends at T - t at the same pose, so the reversed
      plan's M'(T - t) is M(t): the "set-downs before lifts" rule is symmetric
      in time because within a step both objects are lifted at its start and
      set down at its end, and across steps the discs set down and lifted at
      one instant are on the table together, hence disjoint, in both plans.
      Set-down poses of the reversed plan are poses of M, inside the table.

    >>> a = Action(0, (0, 1), (0.1, 0.5), (0.9, 0.5), 0, 1)
    >>> b = Action(1, (1,), (0.8, 0.2), (0.6, 0.2), 1, 2)
    >>> [(x.object, x.arms, x.from_, x.start, x.end) for x in reverse_actions([a, b])]
    [(1, (1,), (0.6, 0.2), 0, 1), (0, (1, 0), (0.9, 0.5), 1, 2)]
    """
    total = span(actions) if duration is None else duration
    if total < span(actions):
        raise ValueError(f"cannot reverse a plan of span {span(actions)} over a shorter duration {total}")
    out = [
        Action(
            object=a.object,
            arms=tuple(reversed(a.arms)),
            from_=a.to,
            to=a.from_,
            start=total - a.end,
            end=total - a.start,
            exchange=None if a.exchange is None else (total - a.exchange[1], total - a.exchange[0]),
        )
        for a in actions
    ]
    return sorted(out, key=lambda a: (a.start, a.end, a.object))


def join(segments: Sequence[Sequence[Action]]) -> list[Action]:
    """The plans ``segments`` (each timed from 0) played one after another.

    Each segment starts when the previous one's span ends; at that instant its
    lifts follow the previous set-downs, so if each segment is valid from the
    arrangement the previous one reaches, so is the whole.

    >>> a = [Action(0, (0,), (0.1, 0.1), (0.2, 0.1), 0, 1)]
    >>> [(x.start, x.end) for x in join([a, [], a, a])]
    [(0, 1), (1, 2), (2, 3)]
    """
    out: list[Action] = []
    offset: float = 0
    for seg in segments:
        out += shifted(seg, offset)
        offset += span(seg)
    return sorted(out, key=lambda a: (a.start, a.end, a.object))
