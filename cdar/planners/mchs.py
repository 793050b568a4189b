"""MCHS: the MC-makespan-optimal dual-arm scheduler of the paper (Sec. IV-A), made concrete lazily.

:class:`StepScheduler` runs A* (:func:`cdar.planners.search.astar`) over
arrangement states with g = action steps so far and h = Algorithm 1
(:mod:`cdar.planners.heuristic`) plus the buffer moves that dependency
cycles force, over the repertoire of :mod:`cdar.planners.actions`, knowing
buffer room while it searches (:mod:`cdar.planners.room`).

What "optimal" means: with ``weight = 1`` the schedule has the fewest action
steps among the schedules of the repertoire that pass the room tests of
:mod:`cdar.planners.room`: every buffer stay keeps a free pose on the room
grid (pitch ``max(r/4, sqrt(W H / 6000))``) for its whole stay, away from
every start and goal occupied meanwhile, and the buffers resting at once
admit poses apart. Those tests are necessary, not sufficient, for placing
every buffer, so a path to the goal is returned only if joint placement
(:func:`~cdar.planners.room.place_stays`) finds poses for all its stays;
a refused path is a dead end and the search goes on (the returned schedule
may then be longer than the model's optimum, which stays the bound). If
every path is refused the first is repaired (:mod:`cdar.planners.lazy`),
which may lengthen the plan; every row says by how much it is guaranteed optimal
(``bound_factor``, ``model_optimal``). The exact planner searches for an
incumbent first (:meth:`~cdar.planners.lazy.LazyPlanner.rounds`), so a
proof that the time limit cuts short still leaves a plan with its factor.

:class:`MchsPlanner` passes the scheduler through the lazy pipeline.

Example
-------
>>> from cdar.catalog import load_instance_file
>>> result = MchsPlanner(time_limit=10).solve(load_instance_file("fig2_left"))
>>> result.status, result.metrics["mc_makespan"], result.stats["h_start"], result.stats["model_optimal"]
('success', 2, 2, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Optional

from cdar.model import Instance
from cdar.planners.actions import Problem, Step
from cdar.planners.base import Budget, register
from cdar.planners.buffers import steps_to_timed
from cdar.planners.heuristic import HeuristicOfCounts, h_of_counts
from cdar.planners.lazy import FALLBACK_WEIGHT, LazyPlanner, Schedule
from cdar.planners.room import BufferRoom, place_stays, schedule_stays
from cdar.planners.search import SearchSetup, astar


@dataclass(frozen=True)
class StepScheduler:
    """A* over arrangement states for the fewest action steps with the arms ``arms``.

    ``h_counts`` turns Algorithm 1's counts into the heuristic (the two-arm
    formula by default; the single-arm planner sums them). ``weight`` > 1
    makes the search bounded-suboptimal (at most ``weight`` times optimal).

    >>> from cdar.catalog import load_instance_file
    >>> from cdar.planners.base import Budget
    >>> inst = load_instance_file("fig2_right")
    >>> sched = StepScheduler()(inst, Budget(10), BufferRoom(inst))
    >>> sched.length, sched.lower_bound
    (3, 3)
    """

    arms: tuple[int, ...] = (0, 1)
    h_counts: HeuristicOfCounts = h_of_counts
    weight: float = 1.0
    max_states: int = 2_000_000
    repairable: bool = True
    #: Set-ups of earlier searches (problem, operator table, cycle bound), by arms and arrangements:
    #: the rounds and repairs of one solve search the same (sub-)instances again.
    setups: Optional[dict[Any, SearchSetup]] = field(default=None, compare=False, repr=False)

    def __call__(
        self,
        instance: Instance,
        budget: Budget,
        room: Optional[BufferRoom] = None,
        forbid: frozenset[tuple[int, int]] = frozenset(),
        below: Optional[int] = None,
        cap: Optional[int] = None,
    ) -> Schedule:
        key = (self.arms, instance.start.tobytes(), instance.goal.tobytes())
        setup = None if self.setups is None else self.setups.get(key)
        if setup is None:
            setup = SearchSetup.of(Problem.from_instance(instance, arms=self.arms))
            if self.setups is not None:
                self.setups[key] = setup
        prob = setup.prob

        def placeable(steps: list[Step]) -> bool:
            assert room is not None  # passed to the search only with a room
            stays = schedule_stays(instance, room, steps_to_timed(steps))
            return not stays or place_stays(room, stays, check=budget.check_time).failed is None

        steps, stats = astar(
            prob,
            budget,
            h_counts=self.h_counts,
            max_states=self.max_states,
            cycle_bound=setup.cycle_bound,
            ops=setup.ops,
            room=room,
            forbid=forbid,
            weight=self.weight,
            below=below,
            max_pops=cap,
            accept=None if room is None else placeable,
        )
        return Schedule(steps_to_timed(steps), len(steps), stats["lower_bound"], stats)

    def fast(self, weight: float = FALLBACK_WEIGHT) -> "StepScheduler":
        return replace(self, weight=max(self.weight, weight))


@register
class MchsPlanner(LazyPlanner):
    """MCHS with buffer room in the search, lazy buffer placement, repair and the bi-directional fall-back."""

    name = "mchs"

    def scheduler(self, weight: float) -> StepScheduler:
        return StepScheduler(arms=(0, 1), weight=weight, max_states=self.max_states, setups=self.setups)
