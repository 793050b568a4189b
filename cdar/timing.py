"""The FC (full cost) model: a plan's earliest-start timeline in seconds.

This is cdar's definition of the FC makespan (the paper names its four
parameters, Sec. III, and defers the details to its extended version); each
quantity is a field of :class:`FCParams`.

Motion
    Each arm's end-effector moves in the horizontal plane, on straight lines at
    speed ``s``, between its rest point (``m = rest_margin`` outside the table
    in front of the arm's base, :func:`cdar.model.rest_points`: with the arms
    beside the left and right edges, arm 0 at ``(-m, H/2)`` and arm 1 at
    ``(W + m, H/2)``), the poses it picks and places at,
    and the handoff point (default: centre of the shared strip at ``y = H/2``;
    for rho = 0 the dividing line ``x = reach[0][1]``). Both arms start at rest.

Pick-n-place by arm k, p -> q
    travel to p, pick (``t_grasp``; the object leaves the table at its end, the
    action's ``start``), carry p -> q, place (``t_release``; the object rests
    at its end, the action's ``end``).

Handoff g -> q
    the giver travels to p, picks and carries the object to the handoff point;
    the receiver travels there as well; once both are there the exchange takes
    ``t_handoff`` with both holding (the action's ``exchange`` span); then the
    giver is free, and the receiver carries the object to q and places it.

Order
    The timeline keeps three orders of the input plan: each arm's actions
    (by the arm's busy interval, then index), each object's actions, and, for
    every pair of overlapping poses, which object occupies it first. The last
    is the one rule that ties the arms together: a place starts only after
    every object that the input lifted, before that place's set-down, from a
    pose overlapping the target, has left the table (see :func:`fc_timeline`).

Waits (the only places where time is spent other than moving, picking,
placing and exchanging)
    * an arm reaches a pick pose before the object has arrived there: it waits
      empty above the pose (``"wait"``);
    * an arm holding an object reaches its target before every overlapping
      object has been lifted: it waits holding the object above the target
      (``"hold"``);
    * at the handoff point the first to arrive waits for the other: the giver
      holding the object (``"hold"``), the receiver empty (``"wait"``).

An arm starts travelling to its next pick (or handoff point) the moment it is
free, and returns to rest after its last action. The FC makespan is the time
when both arms are back at rest (0 for an empty plan).

Defaults as in the paper's experiments (Sec. VI): ``t_grasp = t_release =
t_handoff = t_d``, the time to cross the table's diagonal at speed ``s``.

Example
-------
>>> from cdar.model import Instance, strip_reach
>>> from cdar.plan import Action, Plan
>>> inst = Instance(0.9, 0.6, 0.05, strip_reach(0.9, 0.5), [[0.2, 0.3]], [[0.6, 0.3]])
>>> step = Plan("steps", (Action(0, (0,), (0.2, 0.3), (0.6, 0.3), 0, 1),))
>>> timed, makespan = fc_schedule(inst, step, FCParams(speed=1.0, t_grasp=1.0, t_release=1.0, t_handoff=1.0))
>>> a = timed.actions[0]
>>> timed.clock, round(a.start, 9), round(a.end, 9), round(makespan, 9)
('seconds', 1.3, 2.7, 3.4)
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from cdar.errors import CdarError
from cdar.model import DEFAULT_REST_MARGIN, Instance, Point, default_handoff_point, rest_points
from cdar.plan import Action, Plan

#: Default end-effector speed, m/s: half of the UR5e's typical TCP speed of
#: 1 m/s (Universal Robots, UR5e technical specifications, e-Series). Half,
#: because the FC model charges straight-line travel at constant speed with
#: no acceleration phase, and table-top moves are short (under 1.1 m on the
#: 0.9 x 0.6 m table), so the arm rarely reaches its top speed.
DEFAULT_SPEED = 0.5

#: Segment kinds of a :class:`Timeline`.
SEGMENT_KINDS = ("travel", "wait", "pick", "carry", "hold", "handoff", "place", "return")


class TimingError(CdarError):
    """FC parameters that make no sense, or a plan that cannot be timed."""


# -- parameters ----------------------------------------------------------------------
def diagonal_time(instance: Instance, speed: float) -> float:
    """``t_d``: the time to cross the table's diagonal at ``speed``.

    >>> from cdar.model import Instance, strip_reach
    >>> diagonal_time(Instance(0.8, 0.6, 0.05, strip_reach(0.8, 0.5), [[0.1, 0.1]], [[0.2, 0.1]]), 0.5)
    2.0
    """
    return math.hypot(instance.width, instance.height) / speed


def _positive(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TimingError(f"FC parameter {name} = {value!r} is not a number") from None
    if not (math.isfinite(v) and v > 0):
        raise TimingError(f"FC parameter {name} = {value!r} must be a finite number > 0")
    return v


def _point(name: str, value: Any) -> Point:
    try:
        x, y = (float(c) for c in value)
    except (TypeError, ValueError):
        raise TimingError(f"FC parameter {name} = {value!r} is not an (x, y) point") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise TimingError(f"FC parameter {name} = {value!r} must have finite coordinates")
    return (x, y)


@dataclass(frozen=True)
class FCParams:
    """The FC model's configuration; ``None`` means the paper's default.

    ``speed`` in m/s (instance units per second); ``t_grasp``, ``t_release``,
    ``t_handoff`` in seconds (``None``: ``t_d``, the diagonal time);
    ``rest_margin`` in metres; ``rest_points`` as two ``(x, y)`` points
    (``None``: :func:`cdar.model.rest_points`, ``rest_margin`` outside the
    table in front of each arm's base where :func:`cdar.model.arm_mounts`
    stands it, the placement the executors use); ``handoff_point`` as
    ``(x, y)`` (``None``: :func:`cdar.model.default_handoff_point`). Instance-free checks run here, the rest
    in :meth:`resolve`; both raise :class:`TimingError`.

    >>> FCParams(speed=0)
    Traceback (most recent call last):
    ...
    cdar.timing.TimingError: FC parameter speed = 0 must be a finite number > 0
    """

    speed: float = DEFAULT_SPEED
    t_grasp: Optional[float] = None
    t_release: Optional[float] = None
    t_handoff: Optional[float] = None
    rest_margin: float = DEFAULT_REST_MARGIN
    handoff_point: Optional[tuple[float, float]] = None
    rest_points: Optional[tuple[Point, Point]] = None

    def __post_init__(self) -> None:
        _positive("speed", self.speed)
        for name in ("t_grasp", "t_release", "t_handoff"):
            if getattr(self, name) is not None:
                _positive(name, getattr(self, name))
        try:
            margin = float(self.rest_margin)
        except (TypeError, ValueError):
            margin = math.nan
        if not (math.isfinite(margin) and margin >= 0):
            raise TimingError(f"FC parameter rest_margin = {self.rest_margin!r} must be a finite number >= 0")
        if self.handoff_point is not None:
            _point("handoff_point", self.handoff_point)
        if self.rest_points is not None:
            rests = self.rest_points
            if not isinstance(rests, (list, tuple)) or len(rests) != 2:
                raise TimingError(f"FC parameter rest_points = {rests!r} must be two (x, y) points")
            object.__setattr__(self, "rest_points", tuple(_point(f"rest_points[{k}]", p) for k, p in enumerate(rests)))

    def resolve(self, instance: Instance) -> "ResolvedFC":
        """The concrete numbers on ``instance``: durations, rest points, handoff point.

        Raises :class:`TimingError` when the handoff point is not reached by
        both arms or does not lie inside the table (as an object pose: the
        disc held there is over the table).

        >>> from cdar.model import Instance, strip_reach
        >>> inst = Instance(0.8, 0.6, 0.05, strip_reach(0.8, 0.5), [[0.1, 0.1]], [[0.2, 0.1]])
        >>> fc = FCParams(speed=0.5).resolve(inst)
        >>> fc.t_grasp, fc.handoff_point, fc.rest_points
        (2.0, (0.4, 0.3), ((-0.1, 0.3), (0.9, 0.3)))
        >>> FCParams(handoff_point=(0.1, 0.3)).resolve(inst)
        Traceback (most recent call last):
        ...
        cdar.timing.TimingError: handoff point (0.1, 0.3) is not reached by arm 1 (x in [0.2, 0.8])
        """
        speed = float(self.speed)
        t_d = diagonal_time(instance, speed)
        hand = (
            default_handoff_point(instance)
            if self.handoff_point is None
            else _point("handoff_point", self.handoff_point)
        )
        for k in (0, 1):
            if not instance.reaches(k, hand):
                a, b = instance.reach[k]
                raise TimingError(
                    f"handoff point ({hand[0]:g}, {hand[1]:g}) is not reached by arm {k} (x in [{a:g}, {b:g}])"
                )
        if not instance.inside_table(hand):
            raise TimingError(
                f"handoff point ({hand[0]:g}, {hand[1]:g}) is not inside the "
                f"{instance.width:g} x {instance.height:g} table (radius {instance.radius:g})"
            )
        t_grasp, t_release, t_handoff = (
            t_d if v is None else float(v) for v in (self.t_grasp, self.t_release, self.t_handoff)
        )
        rests = rest_points(instance, self.rest_margin) if self.rest_points is None else self.rest_points
        return ResolvedFC(speed, t_grasp, t_release, t_handoff, rests, hand)


@dataclass(frozen=True)
class ResolvedFC:
    """Concrete FC numbers on one instance: what ``meta.fc`` of a timed plan records."""

    speed: float
    t_grasp: float
    t_release: float
    t_handoff: float
    rest_points: tuple[Point, Point]
    handoff_point: Point

    def __post_init__(self) -> None:
        for name in ("speed", "t_grasp", "t_release", "t_handoff"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        rests = self.rest_points
        if not isinstance(rests, (list, tuple)) or len(rests) != 2:
            raise TimingError(f"FC parameter rest_points = {rests!r} must be two (x, y) points")
        object.__setattr__(self, "rest_points", tuple(_point(f"rest_points[{k}]", p) for k, p in enumerate(rests)))
        object.__setattr__(self, "handoff_point", _point("handoff_point", self.handoff_point))

    def travel(self, p: Sequence[float], q: Sequence[float]) -> float:
        """Seconds to move the end-effector from ``p`` to ``q`` on a straight line."""
        return math.hypot(q[0] - p[0], q[1] - p[1]) / self.speed

    def as_meta(self) -> dict[str, Any]:
        """The JSON-ready dict stored as the plan's ``meta.fc`` (see :meth:`from_meta`).

        >>> ResolvedFC(0.5, 2.0, 2.0, 2.0, ((-0.1, 0.3), (0.9, 0.3)), (0.4, 0.3)).as_meta()["rest_points"]
        [[-0.1, 0.3], [0.9, 0.3]]
        """
        return {
            "speed": self.speed,
            "t_grasp": self.t_grasp,
            "t_release": self.t_release,
            "t_handoff": self.t_handoff,
            "rest_points": [list(p) for p in self.rest_points],
            "handoff_point": list(self.handoff_point),
        }

    @classmethod
    def from_meta(cls, meta: Any) -> "ResolvedFC":
        """Read a ``meta.fc`` dict back (extra keys such as ``makespan`` are ignored)."""
        if not isinstance(meta, Mapping):
            raise TimingError(f"meta.fc must be a dict of FC parameters, got {type(meta).__name__}")
        keys = ("speed", "t_grasp", "t_release", "t_handoff", "rest_points", "handoff_point")
        missing = [k for k in keys if k not in meta]
        if missing:
            raise TimingError(f"meta.fc lacks {', '.join(missing)}")
        return cls(*(meta[k] for k in keys))


# -- the timeline --------------------------------------------------------------------
@dataclass(frozen=True)
class Segment:
    """One stretch of an arm's time: ``kind`` (:data:`SEGMENT_KINDS`) on ``[t0, t1]`` from ``p0`` to ``p1``.

    ``action`` is the index in the plan's actions (``None`` for ``return``).
    ``travel`` and ``wait`` are empty-handed, ``carry`` and ``hold`` hold the
    action's object; ``pick``, ``place`` and ``handoff`` stay at one point.
    """

    arm: int
    kind: str
    t0: float
    t1: float
    p0: Point
    p1: Point
    action: Optional[int] = None
    object: Optional[int] = None


@dataclass(frozen=True)
class Timeline:
    """The FC timeline of a plan: the timed plan, its makespan, each arm's contiguous segments."""

    plan: Plan
    makespan: float
    segments: tuple[tuple[Segment, ...], tuple[Segment, ...]]
    fc: ResolvedFC

    def finish(self, arm: int) -> float:
        """When ``arm`` is back at rest for good (0 if it never moves)."""
        segs = self.segments[arm]
        return segs[-1].t1 if segs else 0.0


def fc_timeline(instance: Instance, plan: Plan, params: FCParams = FCParams()) -> Timeline:
    """The earliest-start FC timeline of a valid ``plan`` (either clock).

    The input's times are read only for three orders, which the timeline keeps:

    (a) each arm's actions, by the arm's busy interval (:meth:`Action.busy_interval`:
        ``start`` for most actions, the exchange start for a receiver), then index;
    (b) each object's actions, by ``(start, end, index)``: a pick starts only
        once the object's previous place has ended;
    (c) for every pair of actions D, C (D != C) whose input has ``D.start <
        C.end`` and ``C.to`` overlapping ``D.from``: C's place starts no earlier
        than D's lift (D's output ``start``), so C's set-down, ``t_release``
        later, is strictly after it.

    (c) is exactly "keep the order of occupying and vacating every pair of
    overlapping poses": two discs resting at overlapping poses in a valid plan
    rest in disjoint time spans, and the earlier span ends with a lift D that
    the input puts before the set-down C starting the later one (strictly,
    since at one instant set-downs come first). The reverse kind, a lift that
    must wait for an overlapping set-down, adds nothing: an object lifted from
    a pose overlapping where another was set down earlier must itself have
    arrived there later, after the other left, which (b) and (c) already order.
    Every event then has its earliest time allowed by its arm(s), its object
    and (c); the orders point forward in the input's time, so they have no cycle.

    Raises :class:`TimingError` if the plan is not valid on the instance (the
    model presumes it) or if the parameters are bad.
    """
    from cdar.validate import validate_plan  # the validator is independent of timing; import where used

    fc = params.resolve(instance)
    report = validate_plan(instance, plan)
    if not report.ok:
        raise TimingError(f"cannot time an invalid plan: {report.summary()}")
    acts = plan.actions
    orders = plan_orders(instance, acts)
    tm = _event_times(acts, orders, fc)
    timed = tuple(
        a.with_times(tm.lift[i], tm.end[i], (tm.ex0[i], tm.ex1[i]) if a.is_handoff else None)
        for i, a in enumerate(acts)
    )
    segments = tuple(_segments(acts, orders.arm_seq[k], k, tm, fc) for k in (0, 1))
    makespan = max((s[-1].t1 for s in segments if s), default=0.0)
    meta = {**plan.meta, "fc": {**fc.as_meta(), "makespan": makespan}}
    return Timeline(Plan("seconds", timed, meta), makespan, (segments[0], segments[1]), fc)


@dataclass(frozen=True)
class PlanOrders:
    """The orders of a plan that every execution keeps (see :func:`fc_timeline`, rules (a)-(c)).

    The FC timeline and the executors all carry a plan out in these orders, so
    they agree on what may happen before what.
    """

    arm_seq: tuple[list[int], list[int]]  # (a) each arm's actions in order
    prev_on_arm: dict[tuple[int, int], int]  # (action, arm) -> the arm's previous action
    prev_obj: dict[int, int]  # (b) action -> its object's previous action
    vacates: list[list[int]]  # (c) action -> the actions whose lift its place waits for


def plan_orders(instance: Instance, acts: Sequence[Action]) -> PlanOrders:
    """The orders (a)-(c) of :func:`fc_timeline` for the actions ``acts`` of a valid plan on ``instance``.

    >>> from cdar.catalog import load_instance_file
    >>> from cdar.planners.mchs import MchsPlanner
    >>> inst = load_instance_file("fig2_left")
    >>> acts = MchsPlanner(time_limit=10).solve(inst).plan.actions
    >>> orders = plan_orders(inst, acts)
    >>> handoffs = {i for i, a in enumerate(acts) if len(a.arms) == 2}
    >>> bool(handoffs) and set(orders.arm_seq[0]) & set(orders.arm_seq[1]) == handoffs  # in both arms' orders
    True
    """
    arm_seq: tuple[list[int], list[int]] = ([], [])
    for i, a in enumerate(acts):
        for k in a.arms:
            arm_seq[k].append(i)
    prev_on_arm: dict[tuple[int, int], int] = {}
    for k in (0, 1):
        arm_seq[k].sort(key=lambda i: (*map(float, acts[i].busy_interval(k)), i))
        for before, after in zip(arm_seq[k], arm_seq[k][1:]):
            prev_on_arm[(after, k)] = before
    prev_obj: dict[int, int] = {}
    last_of: dict[int, int] = {}
    for i in sorted(range(len(acts)), key=lambda i: (float(acts[i].start), float(acts[i].end), i)):
        if acts[i].object in last_of:
            prev_obj[i] = last_of[acts[i].object]
        last_of[acts[i].object] = i
    return PlanOrders(arm_seq, prev_on_arm, prev_obj, _vacated_before(instance, acts))


@dataclass(frozen=True)
class _Times:
    """Per action: the instants of its timeline (NaN where they do not apply)."""

    arrive: list[float]  # at the pick pose
    pick0: list[float]  # pick begins
    lift: list[float]  # pick ends: the object leaves the table
    at_h_giver: list[float]  # handoffs: giver at the handoff point
    at_h_recv: list[float]  # handoffs: receiver at the handoff point
    ex0: list[float]  # handoffs: exchange begins
    ex1: list[float]  # handoffs: exchange ends, the giver is free
    at_target: list[float]  # the placing arm above the target
    place0: list[float]  # place begins
    end: list[float]  # place ends: the object rests


def _gives(a: Action, k: int) -> bool:
    return a.is_handoff and a.arms[0] == k


def _event_times(acts: Sequence[Action], orders: PlanOrders, fc: ResolvedFC) -> _Times:
    """Earliest times of every event, in a topological order of the constraint graph.

    Events are 3i (lift), 3i + 1 (exchange, handoffs only) and 3i + 2 (set-down).
    """
    m = len(acts)
    prev_on_arm, prev_obj, vacates = orders.prev_on_arm, orders.prev_obj, orders.vacates
    hand, rest = fc.handoff_point, fc.rest_points

    def release_event(i: int, k: int) -> int:
        return 3 * i + 1 if _gives(acts[i], k) else 3 * i + 2

    succ: list[list[int]] = [[] for _ in range(3 * m)]
    indeg = [0] * (3 * m)

    def edge(u: int, v: int) -> None:
        succ[u].append(v)
        indeg[v] += 1

    for i, a in enumerate(acts):
        if (i, a.arms[0]) in prev_on_arm:
            edge(release_event(prev_on_arm[(i, a.arms[0])], a.arms[0]), 3 * i)
        if i in prev_obj:
            edge(3 * prev_obj[i] + 2, 3 * i)
        if a.is_handoff:
            edge(3 * i, 3 * i + 1)
            if (i, a.arms[1]) in prev_on_arm:
                edge(release_event(prev_on_arm[(i, a.arms[1])], a.arms[1]), 3 * i + 1)
            edge(3 * i + 1, 3 * i + 2)
        else:
            edge(3 * i, 3 * i + 2)
        for d in vacates[i]:
            edge(3 * d, 3 * i + 2)

    tm = _Times(*([math.nan] * m for _ in range(10)))

    def free(i: int, k: int) -> tuple[float, Sequence[float]]:
        """When and where arm ``k`` becomes free before action ``i``."""
        p = prev_on_arm.get((i, k))
        if p is None:
            return 0.0, rest[k]
        return (tm.ex1[p], hand) if _gives(acts[p], k) else (tm.end[p], acts[p].to)

    events = [e for e in range(3 * m) if e % 3 != 1 or acts[e // 3].is_handoff]
    ready = deque(e for e in events if indeg[e] == 0)
    done = 0
    while ready:
        e = ready.popleft()
        done += 1
        i, kind = divmod(e, 3)
        a = acts[i]
        if kind == 0:
            t, pos = free(i, a.arms[0])
            tm.arrive[i] = t + fc.travel(pos, a.from_)
            tm.pick0[i] = max(tm.arrive[i], tm.end[prev_obj[i]] if i in prev_obj else 0.0)
            tm.lift[i] = tm.pick0[i] + fc.t_grasp
        elif kind == 1:
            tm.at_h_giver[i] = tm.lift[i] + fc.travel(a.from_, hand)
            t, pos = free(i, a.arms[1])
            tm.at_h_recv[i] = t + fc.travel(pos, hand)
            tm.ex0[i] = max(tm.at_h_giver[i], tm.at_h_recv[i])
            tm.ex1[i] = tm.ex0[i] + fc.t_handoff
        else:
            tm.at_target[i] = (
                (tm.ex1[i] + fc.travel(hand, a.to)) if a.is_handoff else (tm.lift[i] + fc.travel(a.from_, a.to))
            )
            tm.place0[i] = max([tm.at_target[i]] + [tm.lift[d] for d in vacates[i]])
            tm.end[i] = tm.place0[i] + fc.t_release
        for v in succ[e]:
            indeg[v] -= 1
            if indeg[v] == 0:
                ready.append(v)
    if done != len(events):
        # Unreachable for a valid plan (the orders point forward in time); kept as a guard.
        raise TimingError("the plan's arm, object and pose orders form a cycle: it cannot be timed")
    return tm


def _segments(acts: Sequence[Action], seq: list[int], k: int, tm: _Times, fc: ResolvedFC) -> tuple[Segment, ...]:
    """Arm ``k``'s contiguous segments from rest, through its actions ``seq``, back to rest."""
    hand, home = fc.handoff_point, fc.rest_points[k]
    segs: list[Segment] = []

    def add(kind: str, t0: float, t1: float, p0: Sequence[float], p1: Sequence[float], i: Optional[int]) -> None:
        if t1 > t0 or kind in ("pick", "place", "handoff"):  # no empty travels and waits
            segs.append(Segment(k, kind, t0, t1, tuple(p0), tuple(p1), i, None if i is None else acts[i].object))

    t, pos = 0.0, home
    for i in seq:
        a = acts[i]
        if a.is_handoff and a.arms[1] == k:
            add("travel", t, tm.at_h_recv[i], pos, hand, i)
            add("wait", tm.at_h_recv[i], tm.ex0[i], hand, hand, i)
            add("handoff", tm.ex0[i], tm.ex1[i], hand, hand, i)
            add("carry", tm.ex1[i], tm.at_target[i], hand, a.to, i)
        else:
            add("travel", t, tm.arrive[i], pos, a.from_, i)
            add("wait", tm.arrive[i], tm.pick0[i], a.from_, a.from_, i)
            add("pick", tm.pick0[i], tm.lift[i], a.from_, a.from_, i)
            if a.is_handoff:  # this arm gives
                add("carry", tm.lift[i], tm.at_h_giver[i], a.from_, hand, i)
                add("hold", tm.at_h_giver[i], tm.ex0[i], hand, hand, i)
                add("handoff", tm.ex0[i], tm.ex1[i], hand, hand, i)
                t, pos = tm.ex1[i], hand
                continue
            add("carry", tm.lift[i], tm.at_target[i], a.from_, a.to, i)
        add("hold", tm.at_target[i], tm.place0[i], a.to, a.to, i)
        add("place", tm.place0[i], tm.end[i], a.to, a.to, i)
        t, pos = tm.end[i], a.to
    if seq:
        add("return", t, t + fc.travel(pos, home), pos, home, None)
    return tuple(segs)


def _vacated_before(instance: Instance, acts: Sequence[Action]) -> list[list[int]]:
    """For each action C, the actions D != C with ``D.start < C.end`` whose ``from`` overlaps ``C.to``."""
    m = len(acts)
    if m == 0:
        return []
    to = np.array([a.to for a in acts], dtype=float)
    frm = np.array([a.from_ for a in acts], dtype=float)
    start = np.array([float(a.start) for a in acts])
    end = np.array([float(a.end) for a in acts])
    dist = np.hypot(to[:, None, 0] - frm[None, :, 0], to[:, None, 1] - frm[None, :, 1])
    hit = (dist < 2.0 * instance.radius - instance.eps) & (start[None, :] < end[:, None])
    np.fill_diagonal(hit, False)
    return [np.flatnonzero(row).tolist() for row in hit]


def fc_schedule(instance: Instance, plan: Plan, params: FCParams = FCParams()) -> tuple[Plan, float]:
    """The FC timeline of ``plan`` as a ``clock="seconds"`` plan, and its FC makespan.

    Same actions in the same order (so each arm's order is kept); ``start`` is
    the end of the pick, ``end`` the end of the place, a handoff's
    ``exchange`` the ``t_handoff`` span; ``meta`` is the input's plus
    ``meta.fc`` (:meth:`ResolvedFC.as_meta` and ``makespan``). See
    :func:`fc_timeline` for the rules.
    """
    tl = fc_timeline(instance, plan, params)
    return tl.plan, tl.makespan


def fc_makespan(instance: Instance, plan: Plan, params: FCParams = FCParams()) -> float:
    """The FC makespan of ``plan``: when both arms are back at rest in its FC timeline."""
    return fc_timeline(instance, plan, params).makespan


def fc_makespan_from_meta(instance: Instance, plan: Plan) -> float:
    """Recompute the FC makespan of a timed (``seconds``) plan from its times and ``meta.fc``.

    Each arm is free at the end of its last busy interval (a giver at the end
    of the exchange, at the handoff point; otherwise at the set-down, at
    ``to``) and then travels straight back to rest; the makespan is the later
    arrival (0 for an empty plan). ``instance`` is taken for symmetry with the
    other functions; the two files hold everything needed.
    """
    if plan.clock != "seconds":
        raise TimingError(f"the FC makespan is recomputed from a 'seconds' plan, not a {plan.clock!r} one")
    fc = ResolvedFC.from_meta(plan.meta.get("fc"))
    finish = 0.0
    for k in (0, 1):
        last: Optional[tuple[float, Point]] = None
        for a in plan.actions:
            if k not in a.arms:
                continue
            t = float(a.busy_interval(k)[1])
            pos = fc.handoff_point if (a.is_handoff and a.arms[0] == k) else tuple(a.to)
            if last is None or t > last[0]:
                last = (t, pos)
        if last is not None:
            finish = max(finish, last[0] + fc.travel(last[1], fc.rest_points[k]))
    return finish
