"""The lazy pipeline: schedule -> place buffers -> repair -> fall back, and the planners built on it.

One pipeline wraps every scheduler (MCHS, single-arm MCHS, FCHS): a
*scheduler* (:class:`Scheduler`) only orders primitive moves between two
arrangements; this module turns its schedule into concrete actions:

1. **place**: the stays of the schedule's buffers get grid poses all at once
   (:func:`~cdar.planners.room.place_stays`), checked and turned into actions
   by :func:`~cdar.planners.buffers.allocate_buffers`; when the joint grid
   placement fails, the random-then-grid sampler of lazy allocation tries;
2. **repair**: when both fail, the failing stay's ``(object, buffer class)``
   is forbidden and the scheduler searches again (a repairable scheduler
   knows buffer room while it searches, :mod:`cdar.planners.room`, so the
   usual failure left is two buffers competing for one pocket);
3. **fall back**: after ``max_repairs`` repairs, the first schedule's valid
   prefix is kept and the rest is planned from the arrangement it reaches
   (with repairs), then if that fails too the bi-directional search
   (:func:`~cdar.planners.bidirectional.connect`) connects it to the goal,
   calling the scheduler's bounded-suboptimal variant (:meth:`Scheduler.fast`).

Keeping this here (and not in the schedulers) is what lets the fall-back
call a scheduler without the two importing each other.

:class:`LazyPlanner` is the base class of the planners that run in this
pipeline: it holds their shared options once and fills the certificate of
every outcome (``model_lower_bound``, ``model_optimal``, ``bound_factor``,
``schedule_steps``, ``fallback_used``, ``repairs``, ``generated``,
``time_to_first``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional, Protocol

import numpy as np

from cdar.errors import PlannerError
from cdar.model import Instance
from cdar.plan import Plan, join
from cdar.planners.base import (
    BEST_KEPT,
    FAILURE,
    SETTLED,
    SUCCESS,
    Budget,
    BudgetExceeded,
    IncumbentProved,
    NoPlanExists,
    Outcome,
    Planner,
)
from cdar.planners.buffers import Allocation, TimedMove, allocate_buffers
from cdar.planners.room import BufferRoom, RoomGrid, place_stays, schedule_stays
from cdar.planners.search import SearchCapReached

#: Re-searches with a forbidden (object, buffer class) before the fall-back.
MAX_REPAIRS = 6
#: A repair search may take up as many queue entries as the first search did (at least REPAIR_MIN_CAP):
#: forbidding a stay can lengthen the optimum by several levels, each costing more than the last.
#: A repair that reaches its cap is retried by the scheduler's bounded-suboptimal variant.
REPAIR_MIN_CAP = 200
#: The weight of the bounded-suboptimal search that the fall-back calls.
FALLBACK_WEIGHT = 1.25
#: The weight of a repair retried after its cap.
REPAIR_WEIGHT = 1.25
#: The weight of the exact mode's first search, whose plan bounds the exact search.
INCUMBENT_WEIGHT = 1.25
#: The exact mode's second search, for a better incumbent within a cap of queue entries (at n = 40,
#: D = 0.4 it shortens the first plan by a step or two in a few seconds; the cap leaves the exact
#: search the rest of the budget to prove a bound).
IMPROVE_WEIGHT = 1.1
IMPROVE_CAP = 20_000
#: Weights of the anytime mode's successive searches (from the planner's weight down to exact).
ANYTIME_WEIGHTS = (2.0, 1.5, 1.25, 1.1, 1.0)


@dataclass
class Schedule:
    """A scheduler's answer: timed primitive moves and what the search knows of its quality.

    ``lower_bound``: a proven lower bound on the optimum of the scheduler's
    own model (action steps for the step schedulers; None when unknown);
    ``length``: the schedule's length in the same unit.
    """

    moves: list[TimedMove]
    length: float
    lower_bound: Optional[float] = None
    stats: dict[str, Any] = field(default_factory=dict)  # the search's statistics, of mixed types


class Scheduler(Protocol):
    """Orders primitive moves from ``instance.start`` to ``instance.goal``.

    ``room`` is the buffer room of that (sub-)instance (None: schedule without
    buffer room, the geometry-free model); ``forbid`` holds
    ``(object, buffer class)`` pairs whose buffer moves the schedule must not
    use; ``below`` asks for a schedule shorter than that many steps; ``cap``
    bounds the queue entries the search takes up (:class:`~cdar.planners.search.SearchCapReached`).
    A scheduler raises :class:`~cdar.planners.base.NoPlanExists` when its
    model has no such schedule. ``repairable``: whether it honours ``forbid``
    (else the pipeline does not repair); a scheduler may ignore ``room``. ``arms``: the arms
    its schedules use (the fall-back's perturbations keep to them).
    """

    @property
    def repairable(self) -> bool: ...

    @property
    def arms(self) -> tuple[int, ...]: ...

    def __call__(
        self,
        instance: Instance,
        budget: Budget,
        room: Optional[BufferRoom],
        forbid: frozenset[tuple[int, int]] = frozenset(),
        below: Optional[int] = None,
        cap: Optional[int] = None,
    ) -> Schedule: ...

    def fast(self, weight: float = FALLBACK_WEIGHT) -> "Scheduler":
        """A bounded-suboptimal variant of at least ``weight`` (fewer expansions), for repairs and the fall-back."""
        ...


def sub_instance(instance: Instance, start: np.ndarray, goal: np.ndarray) -> Instance:
    """The same table, radius, reach and gap with another start and goal arrangement."""
    return Instance(
        instance.width, instance.height, instance.radius, instance.reach, start, goal, min_gap=instance.min_gap
    )


@dataclass
class Attempt:
    """What planning between two arrangements gave: the allocation and the search's account."""

    alloc: Allocation
    first: Schedule  # the first schedule (before any repair)
    repairs: int = 0
    generated: int = 0


def place(
    instance: Instance,
    room: BufferRoom,
    moves: list[TimedMove],
    rng: np.random.Generator,
    samples: int = 400,
    budget: Optional[Budget] = None,
) -> tuple[Allocation, Optional[tuple[int, int]]]:
    """Concrete actions of ``moves``: ``(allocation, failing stay as (object, class) or None)``.

    Joint grid placement first; when it fails, lazy allocation's sampler.
    """
    if budget is not None:
        budget.check_time()
    stays = schedule_stays(instance, room, moves)
    if not stays:
        return allocate_buffers(instance, moves, rng, samples=samples), None
    placement = place_stays(room, stays, check=None if budget is None else budget.check_time)
    if placement.failed is None:
        alloc = allocate_buffers(instance, moves, rng, samples=samples, preset=placement)
        if alloc.complete:
            return alloc, None
    alloc = allocate_buffers(instance, moves, rng, samples=samples)
    if alloc.complete:
        return alloc, None
    failed = placement.failed
    if failed is not None:
        return alloc, (failed.object, failed.cls)
    assert alloc.failed is not None  # an incomplete allocation names the move that failed
    return alloc, (alloc.failed.object, alloc.failed.dst)


def plan_between(
    instance: Instance,
    scheduler: Scheduler,
    budget: Budget,
    rng: np.random.Generator,
    start: np.ndarray,
    goal: np.ndarray,
    samples: int = 400,
    max_repairs: int = MAX_REPAIRS,
    below: Optional[int] = None,
    cap: Optional[int] = None,
    grid: Optional[RoomGrid] = None,
) -> Attempt:
    """Schedule from ``start`` to ``goal``, place its buffers, and repair up to ``max_repairs`` times.

    The allocation returned is complete when some schedule was placed; else
    it is the *first* schedule's valid prefix (the fall-back continues from it).
    ``cap`` bounds the queue entries of the first search
    (:class:`~cdar.planners.search.SearchCapReached`). ``grid``: the room
    grid of ``instance``'s table, if built already (its caches are shared).
    """
    sub = sub_instance(instance, start, goal)
    room = BufferRoom(sub, grid)
    try:
        first = scheduler(sub, budget, room, frozenset(), below, cap)
    except NoPlanExists:
        if below is not None:
            raise
        # No schedule of the model places its buffers on the grid: take the geometry-free schedule,
        # whose feasible prefix the fall-back continues from.
        first = scheduler(sub, budget, None, frozenset(), below)
        first.stats["room_infeasible"] = True
        return Attempt(
            place(sub, room, first.moves, rng, samples, budget)[0], first, 0, first.stats.get("generated", 0)
        )
    try:
        return _repaired(sub, scheduler, budget, rng, room, first, samples, max_repairs, below)
    except BudgetExceeded as exc:  # the first schedule's bound holds; a repair's holds only with its forbidden stays
        exc.stats["model_lower_bound"] = first.lower_bound
        raise


def _repaired(
    sub: Instance,
    scheduler: Scheduler,
    budget: Budget,
    rng: np.random.Generator,
    room: BufferRoom,
    first: Schedule,
    samples: int,
    max_repairs: int,
    below: Optional[int],
) -> Attempt:
    """Place ``first``'s buffers, repairing up to ``max_repairs`` times (:func:`plan_between`)."""
    generated = first.stats.get("generated", 0)
    alloc, failed = place(sub, room, first.moves, rng, samples, budget)
    if alloc.complete or not scheduler.repairable:
        return Attempt(alloc, first, 0, generated)
    forbid: set[tuple[int, int]] = set()
    repairs = 0
    cap = max(REPAIR_MIN_CAP, first.stats.get("pops", 0))
    # A repair that reaches its cap is retried with the same forbidden stays by a faster search,
    # which the later repairs keep.
    repairers = [scheduler, scheduler.fast(REPAIR_WEIGHT)]
    while failed is not None and repairs < max_repairs and failed not in forbid and repairers:
        forbid.add(failed)
        repairs += 1
        sched = None
        while repairers and sched is None:
            try:
                sched = repairers[0](sub, budget, room, frozenset(forbid), below, cap)
            except NoPlanExists:
                repairers = []  # forbidding these stays leaves no schedule: fall back from the first
            except SearchCapReached:
                repairers = repairers[1:]
        if sched is None:
            break
        generated += sched.stats.get("generated", 0)
        fixed, failed = place(sub, room, sched.moves, rng, samples, budget)
        if fixed.complete:
            return Attempt(fixed, first, repairs, generated)
    return Attempt(alloc, first, repairs, generated)


def plan_lazily(
    instance: Instance,
    scheduler: Scheduler,
    budget: Budget,
    rng: np.random.Generator,
    samples: int = 400,
    fallback: bool = True,
    below: Optional[int] = None,
    cap: Optional[int] = None,
    grid: Optional[RoomGrid] = None,
) -> Outcome:
    """A concrete step plan for ``instance``: the scheduler's, with buffers placed (and repaired) lazily.

    ``grid``: the room grid of ``instance``'s table (:class:`~cdar.planners.room.RoomGrid`),
    to share its caches with other calls on the same table; built here if None.

    ``stats`` reports the first schedule's search statistics (``expanded``,
    ``h_start``...), ``schedule_steps`` (its length), ``model_lower_bound``
    (its proven bound on the model's optimum), ``repairs``, ``generated``
    (successors generated by every search of the pipeline) and
    ``fallback_used``.
    """
    grid = RoomGrid(instance) if grid is None else grid
    try:
        att = plan_between(
            instance, scheduler, budget, rng, instance.start, instance.goal, samples, below=below, cap=cap, grid=grid
        )
    except BudgetExceeded as exc:  # the first search's own proven bound, if it stopped before a schedule
        exc.stats.setdefault("model_lower_bound", exc.stats.get("lower_bound"))
        raise
    generated = att.generated
    stats = {
        **att.first.stats,
        "schedule_steps": att.first.length,
        "model_lower_bound": att.first.lower_bound,
        "repairs": att.repairs,
        "fallback_used": False,
    }
    if att.alloc.complete:
        return Outcome(Plan("steps", tuple(att.alloc.actions)), SUCCESS, "", {**stats, "generated": generated})
    prefix = att.alloc
    if not fallback:
        assert prefix.failed is not None  # an incomplete allocation names the move that failed
        return Outcome(
            None,
            FAILURE,
            f"buffer allocation failed at t={prefix.failed.start} "
            f"(object {prefix.failed.object}) after {att.repairs} repairs and the "
            f"fall-back is off",
            {**stats, "generated": generated},
        )
    from cdar.planners.bidirectional import connect

    fast = scheduler.fast()
    stats["fallback_used"] = True
    counter = {"generated": generated}

    def between(start: np.ndarray, goal: np.ndarray) -> Allocation:
        a = plan_between(instance, fast, budget, rng, start, goal, samples, max_repairs=2, grid=grid)
        counter["generated"] += a.generated
        return a.alloc

    try:
        # The first schedule's feasible prefix, then a repaired plan from where it ends.
        if prefix.actions:
            rest = between(prefix.positions, instance.goal)
            if rest.complete:
                actions = join([prefix.actions, rest.actions])
                return Outcome(
                    Plan("steps", tuple(actions)),
                    SUCCESS,
                    "",
                    {**stats, "fallback_kind": "prefix", "generated": counter["generated"]},
                )
        actions, bstats = connect(instance, prefix, between, budget, rng, arms=scheduler.arms)
    except (BudgetExceeded, NoPlanExists) as exc:  # keep the first schedule's statistics in the result row
        # (the sub-searches' bounds are of their sub-instances, not of this one)
        exc.stats = {
            **stats,
            "generated": counter["generated"],
            **exc.stats,
            "model_lower_bound": stats["model_lower_bound"],
        }
        raise
    stats.update(fallback_kind="bidirectional", **{f"bidir_{k}": v for k, v in bstats.items()})
    return Outcome(Plan("steps", tuple(actions)), SUCCESS, "", {**stats, "generated": counter["generated"]})


def certify(outcome: Outcome) -> Outcome:
    """Add ``model_optimal`` and ``bound_factor`` to a step plan's outcome (see :class:`LazyPlanner`)."""
    st = outcome.stats
    lb = st.get("model_lower_bound")
    if outcome.plan is None or lb is None:
        st.setdefault("model_optimal", None)
        st.setdefault("bound_factor", None)
        return outcome
    length = outcome.plan.makespan
    # A plan is in the model unless the fall-back made it or the model had no placeable schedule.
    in_model = not st.get("fallback_used") and not st.get("room_infeasible")
    st["model_optimal"] = bool(in_model and length <= lb)
    st["bound_factor"] = (float(length) / lb if lb > 0 else 1.0) if in_model else None
    return outcome


def _larger(a: Optional[float], b: Optional[float]) -> Optional[float]:
    """The larger of two lower bounds, either of which may be unknown (None)."""
    return a if b is None else b if a is None else max(a, b)


class LazyPlanner(Planner):
    """A planner whose scheduler runs in the lazy pipeline; the options they share, defined once.

    ``max_states``: memory bound on stored search states; ``buffer_samples``:
    random candidates per buffer before the grid sweep; ``seed``: the
    random generator of buffer sampling and the fall-back; ``fallback``:
    whether the bi-directional search may complete a plan whose buffers find
    no pose; ``weight`` (>= 1): search priority ``g + weight * h``, a plan at
    most ``weight`` times the model's optimum; ``anytime``: searches with
    decreasing weights until the time limit, each asked for a shorter plan
    than the best so far, and returns the best. The exact mode (``weight = 1``)
    runs an incumbent search first (:meth:`rounds`), so it returns a plan
    with its proven factor when the time limit stops the proof.

    Every outcome carries its certificate: ``model_lower_bound`` (steps, a
    proven lower bound on the optimum of the scheduler's model: the action
    repertoire with buffer poses on the room grid, :mod:`cdar.planners.room`),
    ``model_optimal`` (the plan's length equals that bound, and the plan is
    in the model: no fall-back), ``bound_factor`` (length / bound, the factor
    within which the plan is guaranteed optimal in the model; None after the
    fall-back), ``time_to_first`` (seconds until the first plan),
    ``incumbent_source`` (``search``: the plan is a round's; a subclass that
    seeds the rounds with another planner's plan, :meth:`_seed`, names it).
    """

    def __init__(
        self,
        time_limit: float = 300.0,
        max_nodes: Optional[int] = None,
        max_states: int = 2_000_000,
        buffer_samples: int = 400,
        seed: int = 0,
        fallback: bool = True,
        weight: float = 1.0,
        anytime: bool = False,
    ):
        super().__init__(time_limit, max_nodes)
        if int(max_states) < 1:
            raise PlannerError(f"max_states={max_states} must be >= 1")
        if int(buffer_samples) < 0:
            raise PlannerError(f"buffer_samples={buffer_samples} must be >= 0")
        if not float(weight) >= 1.0 or math.isinf(float(weight)):
            raise PlannerError(f"weight={weight} must be a finite number >= 1")
        self.max_states = int(max_states)
        self.buffer_samples = int(buffer_samples)
        self.seed = int(seed)
        self.fallback = bool(fallback)
        self.weight = float(weight)
        self.anytime = bool(anytime)
        # What the rounds of the solve under way share (its room grid, the schedulers' search set-ups)
        self._memo: Optional[dict[str, Any]] = None

    def scheduler(self, weight: float) -> Scheduler:  # pragma: no cover - interface
        raise NotImplementedError

    def rounds(self) -> list[tuple[float, Optional[int]]]:
        """``(weight, cap)`` of the searches this planner runs in turn, each asked for a shorter plan than the best.

        Exact (``weight = 1``): a bounded-suboptimal search for an incumbent
        (:data:`INCUMBENT_WEIGHT`), one to improve it within
        :data:`IMPROVE_CAP` queue entries, then the exact search below the
        best, which proves it optimal or finds the optimum; at the time limit
        (or the node budget, or the memory bound ``max_states``) the best plan
        is returned with the bound the exact search had proved.
        ``weight > 1``: that search alone. ``anytime``: decreasing weights
        from ``weight`` (or :data:`ANYTIME_WEIGHTS`' first) down to exact,
        uncapped. ``cap`` None: no cap but the budget.

        >>> MchsLike = type("P", (LazyPlanner,), {})
        >>> MchsLike().rounds()
        [(1.25, None), (1.1, 20000), (1.0, None)]
        >>> MchsLike(weight=1.5).rounds(), [w for w, _ in MchsLike(anytime=True).rounds()]
        ([(1.5, None)], [2.0, 1.5, 1.25, 1.1, 1.0])
        """
        if self.anytime:
            top = self.weight if self.weight > 1 else ANYTIME_WEIGHTS[0]
            return [(w, None) for w in [top] + [w for w in ANYTIME_WEIGHTS if w < top]]
        if self.weight == 1:
            return [(INCUMBENT_WEIGHT, None), (IMPROVE_WEIGHT, IMPROVE_CAP), (1.0, None)]
        return [(self.weight, None)]

    def _round(
        self,
        instance: Instance,
        budget: Budget,
        rng: np.random.Generator,
        weight: float,
        cap: Optional[int],
        below: Optional[float],
        fallback: bool,
    ) -> Outcome:
        """One round of :meth:`rounds`: the pipeline with the scheduler of ``weight``, for a plan below ``below``."""
        return plan_lazily(
            instance,
            self.scheduler(weight),
            budget,
            rng,
            samples=self.buffer_samples,
            fallback=fallback,
            below=None if below is None else int(below),
            cap=cap,
            grid=self._room_grid(instance),
        )

    def _room_grid(self, instance: Instance) -> RoomGrid:
        """The room grid of ``instance``, built once for all the rounds of one solve."""
        memo = {} if self._memo is None else self._memo
        held = memo.get("grid")
        if held is None or held[0] is not instance:
            held = memo["grid"] = (instance, RoomGrid(instance))
        return held[1]

    @property
    def setups(self) -> Optional[dict[Any, Any]]:
        """Search set-ups the schedulers of one solve share, by their own keys (None outside a solve)."""
        return None if self._memo is None else self._memo.setdefault("setups", {})

    def _cost(self, outcome: Outcome) -> float:
        """What the rounds minimise and the lower bound bounds: the plan's length in steps."""
        assert outcome.plan is not None
        return outcome.plan.makespan

    def _seed(self, instance: Instance, budget: Budget, rng: np.random.Generator) -> Optional[Outcome]:
        """A first incumbent before the rounds, or None: none here.

        Its ``stats["incumbent_source"]`` names where it came from; ``stats["found_at"]``,
        if given, is when it was first held (seconds into the budget), else the seed's end.
        """
        return None

    def _skip(self, weight: float, best: float, lower: Optional[float]) -> bool:
        """Whether to leave out the round of ``weight``, given the best plan's cost and the proven bound: never here."""
        return False

    def _certify(self, outcome: Outcome) -> Outcome:
        """The outcome with its certificate (:func:`certify`)."""
        return certify(outcome)

    def _plan(self, instance: Instance, budget: Budget) -> Outcome:
        self._memo = {}
        try:
            return self._rounds_of(instance, budget)
        finally:
            self._memo = None  # its caches are of this instance only

    def _rounds_of(self, instance: Instance, budget: Budget) -> Outcome:
        """The best outcome of :meth:`rounds` on ``instance``, certified (``_plan``'s body)."""
        rng = np.random.default_rng(self.seed)
        best: Optional[Outcome] = self._seed(instance, budget, rng)
        # A seed found by a search of this planner's own model may carry that search's proven bound.
        lower: Optional[float] = None if best is None else best.stats.get("model_lower_bound")
        first_time: Optional[float] = None
        if best is not None:
            found = best.stats.pop("found_at", None)
            first_time = budget.elapsed if found is None else float(found)
        rounds = 0
        generated = 0 if best is None else best.stats.get("generated") or 0  # by every search of the rounds
        for w, cap in self.rounds():
            if best is not None and self._skip(w, self._cost(best), lower):
                continue
            below = None if best is None else self._cost(best)
            budget.progress["incumbent"] = below
            if lower is not None:
                budget.progress["lower_bound"] = max(lower, budget.progress.get("lower_bound") or 0)
            try:
                out = self._round(instance, budget, rng, w, cap, below, self.fallback and best is None)
            except SearchCapReached as exc:
                generated += exc.stats.get("generated") or 0
                continue  # a capped round gave up: the next one tries
            except NoPlanExists as exc:
                generated += exc.stats.get("generated") or 0
                if best is None:
                    raise
                lower = self._cost(best)  # nothing shorter exists in the model: the incumbent is optimal
                break
            except IncumbentProved as exc:  # the incumbent is within the planner's factor of the proved bound
                generated += exc.stats.get("generated") or 0
                lower = _larger(lower, exc.stats.get("model_lower_bound"))
                break
            except BudgetExceeded as exc:  # time, node budget or memory bound: keep the best plan, if any
                generated += exc.stats.get("generated") or 0
                if best is None:
                    exc.stats["generated"] = generated
                    raise
                lower = _larger(lower, exc.stats.get("model_lower_bound"))  # what the stopped search had proved
                best.message = BEST_KEPT + str(exc)  # the row says the search did not end by itself
                break
            rounds += 1
            generated += out.stats.get("generated") or 0
            lower = _larger(lower, out.stats.get("model_lower_bound"))
            if out.plan is not None and (best is None or self._cost(out) < self._cost(best)):
                best = out
                best.stats["incumbent_source"] = "search"
                first_time = first_time if first_time is not None else budget.elapsed
            if out.stats.get("settled") and best is not None:  # kept its incumbent as the time limit neared
                best.message = BEST_KEPT + SETTLED
                break
            if best is not None and lower is not None and self._cost(best) <= lower:
                break
        if best is None:
            out.stats["time_to_first"] = None
            return self._certify(out)
        best.stats.update(model_lower_bound=lower, time_to_first=first_time, search_rounds=rounds, generated=generated)
        return self._certify(best)
