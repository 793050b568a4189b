"""FCHS: best-first search for the FC (full cost) makespan over the primitive repertoire.

The schedulers of :mod:`cdar.planners.actions` order *primitive moves*; MCHS
counts action steps. FCHS searches the same repertoire, but the cost of a
schedule is its FC makespan under :mod:`cdar.timing` (travel, pick, place,
handoff, waits and the return to rest), so actions of different lengths
overlap. The paper (Sec. III, VI) names the FC metric and an "interval state
space heuristic search" for it, deferring both to its extended version; this
module is cdar's definition.

The repertoire, as *commits*
    A schedule is a sequence of commits, each one of: a single pick-n-place
    of one arm (:func:`~cdar.planners.actions.arm_options`), a coordinated
    pick-n-place (:func:`~cdar.planners.actions.coordinated`, both arms), or a
    handoff (:func:`~cdar.planners.actions.handoffs`, both arms), each legal
    in the arrangement that the earlier commits reach. A commit appends its
    moves to its arms' queues; every event then has its earliest time under
    the rules of :func:`cdar.timing.fc_timeline`, as each arm starts its next
    action the moment it is free. MCHS's step pairs of two individual moves
    are two commits (legal in either order, same times), so every MCHS plan
    is a commit sequence with the FC timeline that ``fc_schedule`` gives it,
    and FCHS's optimum is never longer.

Search state (:class:`FcState`)
    the arrangement (statuses, and where each buffered object is: which
    *buffer region*, see below), for each arm when it becomes free and where
    its end-effector is then, when each buffered object is set down (its next
    pick waits for it) and when each object that blocks a pending goal left
    its start (a place onto that goal waits for it). Times that can no longer
    delay anything (at most the earlier arm's free time) are dropped, so that
    equal futures have equal keys. Committing computes exact FC times from the
    state alone: a place onto a goal waits only for lifts that are already
    committed (a single move to a goal needs every blocker lifted; the
    coordinated pair commits the blocker's lift with it), so no time is ever
    revised.

Expansion: who decides
    The arm that frees first (arm 0 on a tie) is the *decider*; it commits a
    single move, or a coordinated pair or handoff (both arms). It may instead
    *wait for the other arm's next event*: the other arm commits one single
    move, timed from its own free time, and the decider keeps its free time
    (it still starts as soon as it is free: only the decision is deferred, as
    ``fc_timeline`` starts every action at its arm's free time). After a wait,
    the decider may not commit a single move it could already commit before
    the wait: that order is the no-wait branch (same two moves, same times).
    Completeness: take any legal commit sequence; its items form a DAG (arm
    orders, each object's moves, blockers lifted before places), every
    topological order of which is legal with the same times (legality is
    static or follows those edges). Replay it: if the decider's next item can
    be committed, commit it; else its missing predecessor belongs to the other
    arm, whose next item is then a committable single (a macro would be the
    decider's next item too): wait, and commit that. The replay never commits
    a single that the last wait excluded, since it waits only when its item is
    not committable. So every schedule of the repertoire is reachable.

Buffers (charged at a nominal pose)
    Buffer poses are unknown during the search. A buffer move is charged as
    travel to the object's *nominal* buffer pose (:func:`nominal_buffer`): the
    point of the region :func:`~cdar.planners.buffers.allocate_buffers`
    samples in (the reach of the arm that sets it down, or the shared strip
    for a relay ``BS`` whose goal only the other arm reaches) with the least
    detour between the object's start and goal, which is where the allocator,
    preferring the least detour among free poses, lands when that spot is
    free. So g is the FC makespan with buffers at their nominal poses, and h
    bounds it in the same model: an object's own buffer visit is charged at
    its nominal pose, and only the travel after a buffer set-down of an
    object not yet known is bounded from the region (which holds every
    nominal pose of it). After the search the schedule is relabelled to
    integer *rank* times, buffers are allocated lazily (:func:`~cdar.planners.lazy.plan_lazily`)
    and the concrete plan is re-timed with :func:`cdar.timing.fc_schedule`.
    Without buffer moves the schedule's FC makespan is exactly
    ``fc_schedule``'s.

    A buffer must avoid every pose occupied while it is, so a long stay is
    hard to place: the search's priority adds ``stay_weight`` times the total
    buffer occupancy (seconds; :meth:`FcModel.priority`). FCHS's first
    attempt ranks by the FC makespan alone (weight 0: the order in which the
    exact search proves its bound with the fewest expansions, since it must
    take every node of f below the optimum and a stay term makes it take
    others before them); the later attempts weight the stays more. The
    searches take only schedules whose buffers the lazy pipeline places
    (:func:`fchs_schedule`'s ``room``: a goal is tested before it becomes
    the incumbent, and beam search also drops nodes whose stays so far find
    no pose). When the buffers of a schedule still find no pose, the lazy
    pipeline repairs it (the search runs again without the stay that
    failed, ``forbid``); when the repairs fail too, FCHS searches again with
    the next weight of :data:`STAY_WEIGHTS`; the last attempt hands over to
    the bi-directional fall-back.

Ranks
    All event instants of the schedule (lifts, exchange starts and ends, and
    the *start* of each place) are sorted by (time, kind: lift < exchange
    start < exchange end < place) and numbered; an action spans
    ``[rank(lift), rank(place start)]``. Using the place *start* as the
    set-down instant makes ``fc_timeline``'s pose order (a place waits for the
    lift of every object lifted, before its set-down, from an overlapping pose)
    select exactly the lifts that the schedule already waited for, and makes
    the buffer allocator keep every buffer clear of a goal whose place starts
    while the buffer is occupied. So the re-timed plan has the schedule's
    times, except for the true buffer travel.

h (see :meth:`FcModel.lower_bound`) is admissible; the proof is there.

Search, modes and certificates
    :func:`fchs_search` is exact best-first search (``weight = 1``) or focal
    search within ``weight`` of the least open f; both return a schedule with
    ``lower_bound``, the least f of the open nodes (a proven lower bound on
    the FC optimum of the repertoire, buffer travel to nominal poses), and
    stop only once the schedule is within ``weight`` of it. The planner
    (:class:`FchsPlanner`) runs the lazy planners' rounds
    (:meth:`~cdar.planners.lazy.LazyPlanner.rounds`): exact, ``weight=W``,
    or ``anytime`` (seeded with the MCHS plan timed by ``fc_schedule``),
    each round asked for a plan of FC makespan below the best so far, the
    first one given by beam searches (:mod:`cdar.planners.beam`); its
    result carries ``fc_lower_bound`` (the largest bound a round proved),
    ``bound_factor`` and ``incumbent_source``. The bound speaks of the
    search's model: a plan whose buffers land nearer than their nominal
    poses can be faster than it.

Buffer parts
    A buffer move costs a pick and a place more than the object's direct
    way, and the bound can charge only the buffer moves that every schedule
    needs (one per dependency cycle), yet an optimum often makes more: a
    buffer that lets both arms keep working can beat waiting for a lift.
    So the searches split the schedules by their number of buffer moves
    (:meth:`FcModel.roots`): exactly m, m + 1, ..., m + ``parts`` - 1, and
    more, m the number the cycles force; one queue holds the parts side by
    side, each from its own root, and each part's bound charges the buffer
    moves it asks for beyond the cycles' (the cheapest such visits). A
    schedule with more buffer moves is then bounded from above the single
    root's bound by their cost, and a part that allows none makes no buffer
    move. Every schedule lies in one part, so the least open f over all
    parts is still a bound on the optimum.

Per-node cost
    The bound is cached per object (:meth:`FcModel._object_term`): an
    object's term depends only on its status and pose, the filled goals
    that can change its entry bounds, and the two arm poses, which key the
    cache; a state's bound recomputes only the terms whose key is new (an
    object the commit moved, or an arm pose pair not met before with that
    object), and sums the others. All of the bound but the arms' free
    times depends on the arrangement, the arm poses and the buffer part
    (the dominance front's key, which many states share), so those sums
    are cached by that key too; the moves of an arrangement, with what
    committing each one reads, are cached by it (:meth:`FcModel.options`).
    Dominance compares a node only with the stored nodes of its
    arrangement and arm poses (:class:`_Front`, a dict of flat lists).
    The searches (best-first and beam) run with the cyclic garbage
    collector paused (their nodes form no cycles;
    :func:`~cdar.planners.bestfirst.collector_paused`) and free their nodes
    and empty the model's caches (:meth:`FcModel.caches`) before they return.

Example
-------
>>> from cdar.catalog import load_instance_file
>>> result = FchsPlanner(time_limit=30).solve(load_instance_file("fig2_left"))
>>> result.status, result.plan.clock, result.stats["fc_makespan"] >= result.stats["h_start"]
('success', 'seconds', True)
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, replace
from itertools import count
from typing import Any, Callable, NamedTuple, Optional

import numpy as np

from cdar.errors import PlannerError
from cdar.model import DEFAULT_REST_MARGIN, Instance
from cdar.planners.actions import (
    ARM_BIT,
    B0,
    BS,
    BUFFER_OF_ARM,
    G,
    Move,
    Problem,
    S,
    arm_options,
    coordinated,
    handoffs,
)
from cdar.planners.base import (
    FAILURE,
    SUCCESS,
    TIMEOUT,
    Budget,
    BudgetExceeded,
    IncumbentProved,
    NoPlanExists,
    Outcome,
    register,
)
from cdar.planners.beam import beam_search
from cdar.planners.bestfirst import (
    EXHAUSTED,
    MAX_UNPLACED,
    collector_paused,
    free_search,
    memory_bound_reached,
    path_to,
    reserve_teardown,
)
from cdar.planners.buffers import TimedMove
from cdar.planners.heuristic import CyclePackingBound
from cdar.planners.lazy import (
    FALLBACK_WEIGHT,
    IMPROVE_CAP,
    IMPROVE_WEIGHT,
    INCUMBENT_WEIGHT,
    LazyPlanner,
    Schedule,
    place,
    plan_lazily,
)
from cdar.planners.room import BufferRoom, schedule_stays
from cdar.planners.search import SearchCapReached
from cdar.timing import DEFAULT_SPEED, FCParams, ResolvedFC, fc_schedule

#: Relative tolerance of the dominance test between two search states' times:
#: float sums of the same durations in another order differ in the last bits.
DOMINANCE_TOL = 1e-9

#: Stay weights of FCHS's successive attempts, the weight of the total buffer occupancy (seconds of
#: stay per second of makespan) in the searches' priority: the first ranks by the FC makespan alone;
#: when a schedule's buffers find no poses, the search runs again with buffer stays weighted more
#: (shorter stays are easier to place), and only the last attempt hands over to the bi-directional
#: fall-back. See the module docstring, "Buffers". Measured with the exact search below 49.97 s on
#: one fig7 instance (n = 15, seed 16, rho = 0.5, D = 0.3): weight 0 proved the optimum (48.62 s)
#: in 119,001 expansions (37 s of CPU), weight 0.01 had not after 166,116 (60 s).
STAY_WEIGHTS = (0.0, 0.01, 0.1, 1.0)

#: Keep the incumbent when this share of the time limit is spent: a search that holds a schedule
#: returns it then (with its proven factor) and leaves the rest to placing its buffers.
INCUMBENT_RESERVE = 0.1

#: Entries of :class:`FcModel`'s cache of per-object bound terms before it is emptied (a few hundred
#: bytes each): enough for every distinct term of a search of minutes at n = 15.
TERM_CACHE = 1_000_000

#: Arrangements whose moves :meth:`FcModel.options` keeps before it empties its cache: an entry
#: holds every move with what committing it reads, about 5 KB at n = 15 and 20 KB at n = 40
#: (measured with tracemalloc on fig7 instances), so at most some 100-400 MB; the exact search at
#: n = 15 meets about 8,000 arrangements in 200,000 expansions (seed 1).
OPTIONS_CACHE = 20_000

#: Buffer parts of the exact and focal searches (:meth:`FcModel.roots`): exactly m, m + 1 and
#: m + 2 buffer moves, and more, m the least number the dependency cycles force.
BUFFER_PARTS = 3

#: Event kinds of a committed move, in the order that breaks ties between equal instants.
LIFT, EX0, EX1, PLACE = 0, 1, 2, 3


class FcState(NamedTuple):
    """A node of the FCHS search (see the module docstring).

    ``statuses``: one of ``S, G, B0, B1, BS`` per object; ``where``: the pose
    id of each object (its start, its goal or a buffer region); ``t``: when
    each arm is free; ``pos``: the pose id of each arm's end-effector then;
    ``avail``: when each buffered object is set down (0 once irrelevant);
    ``lift``: when each object blocking a pending goal left its start (0 once
    irrelevant); ``wait``: ``None``, or ``(k, moves)`` after arm ``k`` waited:
    it may not commit those single moves next; ``stay``: the buffer occupancy
    so far, as the sum of the lift times of the picks from buffers minus the
    place-start times of the set-downs into them (an ongoing stay counts its
    set-down only). ``need`` and ``exact``: the search's *buffer part* (see
    :meth:`FcModel.roots`): the completion makes exactly (``exact``) or at
    least ``need`` more buffer moves; ``(0, False)`` leaves them free.
    """

    statuses: tuple[Any, ...]
    where: tuple[Any, ...]
    t: tuple[Any, ...]
    pos: tuple[Any, ...]
    avail: tuple[Any, ...]
    lift: tuple[Any, ...]
    wait: Optional[tuple[Any, ...]] = None
    stay: float = 0.0
    need: int = 0
    exact: bool = False


class Commit(NamedTuple):
    """One committed item: its moves (a step of :mod:`cdar.planners.actions`) and their event times.

    ``events[j] = (lift, ex0, ex1, place0, end)`` for ``moves[j]`` (``ex0``,
    ``ex1`` are NaN for a pick-n-place): the pick ends, the exchange begins and
    ends, the place begins and ends.
    """

    moves: tuple[Any, ...]
    events: tuple[Any, ...]


def nominal_buffer(p: Any, g: Any, xlo: float, xhi: float, ylo: float, yhi: float) -> tuple[float, float]:
    """The buffer pose FCHS charges: in the box ``[xlo, xhi] x [ylo, yhi]``, least detour from ``p`` to ``g``.

    If the segment ``p -> g`` crosses the box, the middle of the part inside it
    (every point of that part has no detour at all; the allocator, which
    prefers the least detour among free poses, lands near it); otherwise the
    point of the nearer vertical edge that minimises ``|p - b| + |b - g|``
    (reflect ``g`` across the edge), clamped to the box.

    >>> nominal_buffer((0.1, 0.3), (0.9, 0.3), 0.4, 0.6, 0.05, 0.55)
    (0.5, 0.3)
    >>> nominal_buffer((0.1, 0.1), (0.2, 0.5), 0.4, 0.6, 0.05, 0.55)
    (0.4, 0.34)
    """
    (px, py), (gx, gy) = (float(p[0]), float(p[1])), (float(g[0]), float(g[1]))
    lo, hi = 0.0, 1.0
    dx, dy = gx - px, gy - py
    for a, d, blo, bhi in ((px, dx, xlo, xhi), (py, dy, ylo, yhi)):
        if abs(d) < 1e-15:
            if not blo <= a <= bhi:
                lo, hi = 1.0, 0.0
        else:
            s0, s1 = sorted(((blo - a) / d, (bhi - a) / d))
            lo, hi = max(lo, s0), min(hi, s1)
    if lo <= hi:
        s = (lo + hi) / 2.0
        return (round(px + s * dx, 12), round(py + s * dy, 12))
    edge = xlo if max(px, gx) < xlo else xhi
    gx_ref = 2.0 * edge - gx
    s = (edge - px) / (gx_ref - px) if gx_ref != px else 0.0
    y = min(max(py + s * (gy - py), ylo), yhi)
    return (round(edge, 12), round(y, 12))


def _rect_gap(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """Euclidean distance between two axis-aligned rectangles ``(xlo, xhi, ylo, yhi)`` (0 if they meet)."""
    dx = max(a[0] - b[1], b[0] - a[1], 0.0)
    dy = max(a[2] - b[3], b[2] - a[3], 0.0)
    return math.hypot(dx, dy)


def _no_check() -> None:
    """What :class:`FcModel` calls between rows of its set-up when it has no budget: nothing."""


class FcModel:
    """The FC search model of one instance: pose geometry, commits with exact times, and the bound h.

    Pose ids: ``i`` is object i's start, ``n + i`` its goal, ``2n`` the
    handoff point, ``2n + 1 + k`` arm k's rest point, ``2n + 3 + k`` the buffer
    region of arm k (its reach on the table) and ``2n + 5`` the shared strip.
    With a ``budget``, the set-up checks its time between rows of its tables
    and raises :class:`~cdar.planners.base.BudgetExceeded` when it runs out.
    ``forbid``: ``(object, buffer class)`` pairs whose buffer moves no commit
    makes (the lazy pipeline's repairs); the bound ignores it, which keeps it
    admissible (fewer schedules can only be slower).

    >>> from cdar.catalog import load_instance_file
    >>> inst = load_instance_file("fig2_left")
    >>> model = FcModel(inst, FCParams().resolve(inst))
    >>> root = model.root()
    >>> 0 < model.lower_bound(root) <= 60.0
    True
    """

    def __init__(
        self,
        instance: Instance,
        fc: ResolvedFC,
        prob: Optional[Problem] = None,
        stay_weight: float = 0.0,
        budget: Optional[Budget] = None,
        forbid: frozenset[tuple[int, int]] = frozenset(),
    ):
        # The travel table has (6n + 6)^2 entries, about 2 s of Python at n = 300: longer than a
        # short time limit on its own, so the budget's time is checked before every row.
        check = budget.check_time if budget is not None else _no_check
        self.instance = instance
        self.fc = fc
        self.stay_weight = float(stay_weight)
        self.forbid = frozenset(forbid)
        self.prob = prob if prob is not None else Problem.from_instance(instance)
        if len(self.prob.arms) != 2:
            raise ValueError("FCHS plans for two arms")
        n = self.n = instance.n
        self.tg, self.tr, self.th = fc.t_grasp, fc.t_release, fc.t_handoff
        self.HAND, self.REST, self.RB, self.RS = 2 * n, (2 * n + 1, 2 * n + 2), (2 * n + 3, 2 * n + 4), 2 * n + 5
        r, W, H = instance.radius, instance.width, instance.height
        (a0, b0), (a1, b1) = instance.reach
        ylo, yhi = r, H - r

        def pt(p: Any) -> tuple[float, float, float, float]:
            return (float(p[0]), float(p[0]), float(p[1]), float(p[1]))

        rects = [pt(p) for p in instance.start] + [pt(p) for p in instance.goal] + [pt(fc.handoff_point)]
        rects += [pt(p) for p in fc.rest_points]
        rects += [(max(a, r), min(b, W - r), ylo, yhi) for a, b in ((a0, b0), (a1, b1))]
        rects.append((max(a0, a1, r), min(b0, b1, W - r), ylo, yhi))
        # Nominal buffer poses: for each object and (arm setting it down, class), the point of the
        # class's region (B_k: arm k's reach, BS: the shared strip) nearest the object's straight path
        # from its start to its goal (see nominal_buffer). Pose id 2n + 6 + 4 i + slot.
        self.NOMINAL0 = 2 * n + 6
        for i in range(n):
            for k in (0, 1):
                for cls in (BUFFER_OF_ARM[k], BS):
                    box = rects[self.RS if cls == BS else self.RB[k]]
                    p = nominal_buffer(instance.start[i], instance.goal[i], box[0], box[1], ylo, yhi)
                    rects.append(pt(p))
        self.rects = rects
        speed = fc.speed
        self.D: list[list[float]] = []
        for rect in rects:
            check()
            self.D.append([_rect_gap(rect, q) / speed for q in rects])
        self.blockers = self.prob.blockers
        self.blocking = self.prob.blocking
        self.crossing = tuple(not (self.prob.start_mask[i] & self.prob.goal_mask[i]) for i in range(n))
        self.any_crossing = any(self.crossing)
        self._paths: dict[tuple[int, int, int], tuple[Any, ...]] = {}
        self._relevant: dict[Any, Any] = {}
        self._resolved: dict[tuple[int, int, int, int], tuple[Any, ...]] = {}
        self._terms: dict[Any, Any] = {}
        self._cycles: dict[Any, Any] = {}  # by the objects at their starts
        self._cycles_of: dict[Any, tuple[Any, ...]] = {}  # by the whole arrangement: no key to build per state
        self._options: dict[tuple[Any, ...], tuple[Any, ...]] = {}
        self._aggregates: dict[tuple[Any, ...], tuple[Any, ...]] = {}
        self._packing = CyclePackingBound(self.prob, crossing_free=False)
        self._init_entries(check)

    def caches(self) -> tuple[dict[Any, Any], ...]:
        """The model's memo tables, which its searches fill and empty when they end (``free_search``).

        They hold a few entries per arrangement, object and arm poses met, far
        more objects than the search's nodes at n = 40 and all made while the
        search paused the collector, whose first collection after the search
        would traverse every one (2.5 s after a minute of anytime FCHS at
        n = 40). Emptied, the model refills them as it is used again.
        """
        return (
            self._terms,
            self._aggregates,
            self._options,
            self._resolved,
            self._cycles_of,
            self._cycles,
            self._relevant,
            self._paths,
        )

    # -- poses -----------------------------------------------------------------------
    def nominal(self, o: int, arm: int, dst: int) -> int:
        """The pose id of the nominal buffer pose of ``o`` set down by ``arm`` into class ``dst``."""
        return self.NOMINAL0 + 4 * o + 2 * arm + (1 if dst == BS else 0)

    def target(self, m: Move) -> int:
        """The pose id where move ``m`` sets its object down (a goal, or a nominal buffer pose)."""
        if m.dst == G:
            return self.n + m.object
        return self.nominal(m.object, m.arms[-1], m.dst)

    # -- states and commits ------------------------------------------------------------
    def root(self) -> FcState:
        """Both arms free at rest at time 0, every object where the instance starts it."""
        statuses = self.prob.start_state()
        where = tuple(self.n + i if st == G else i for i, st in enumerate(statuses))
        zeros = (0.0,) * self.n
        return FcState(statuses, where, (0.0, 0.0), self.REST, zeros, zeros)

    def roots(self, parts: int = 0) -> list[FcState]:
        """The root split into *buffer parts*: exactly m, m + 1, ... m + parts - 1 buffer moves, or more.

        ``m`` is the number of disjoint sets that each send an object
        through a buffer (:meth:`_cycles_needing_buffers`), so every schedule
        makes at least m buffer moves and lies in exactly one part. A part's
        bound charges the buffer moves it asks for (:meth:`lower_bound`):
        with the parts searched side by side, the schedules that make more
        buffer moves than the dependency cycles need start from a bound
        higher by one buffer visit's cost each, where the single root's bound
        assumes the fewest. ``parts = 0``: the root alone.

        >>> from cdar.catalog import load_instance_file
        >>> inst = load_instance_file("fig2_left")
        >>> model = FcModel(inst, FCParams().resolve(inst))
        >>> [(r.need, r.exact) for r in model.roots(2)], model.roots(0) == [model.root()]
        ([(0, True), (1, True), (2, False)], True)
        >>> [round(model.lower_bound(r), 2) for r in model.roots(2)], round(model.lower_bound(model.root()), 2)
        ([11.6, 11.6, 13.65], 11.6)
        """
        root = self.root()
        if parts <= 0:
            return [root]
        m = len(self._cycles_needing_buffers(root.statuses))
        out = [root._replace(need=m + j, exact=True) for j in range(parts)]
        return out + [root._replace(need=m + parts, exact=False)]

    def is_goal(self, state: FcState) -> bool:
        return all(st == G for st in state.statuses)

    def makespan(self, state: FcState) -> float:
        """When both arms are back at rest if nothing more is committed (the FC makespan at a goal state)."""
        return float(max(state.t[k] + self.D[state.pos[k]][self.REST[k]] for k in (0, 1)))

    def signature(self, state: FcState) -> tuple[Any, ...]:
        """What two states must share to be compared by their times: arrangement, arm poses, wait restriction."""
        return (state.statuses, state.where, state.pos, state.wait)

    def decider(self, state: FcState) -> int:
        """The arm that decides next: the one that waited, else the one free first (arm 0 on a tie)."""
        if state.wait is not None:
            return int(state.wait[0])
        return 0 if state.t[0] <= state.t[1] else 1

    def commit(self, state: FcState, moves: tuple[Any, ...], wait: Optional[tuple[Any, ...]] = None) -> tuple[Any, ...]:
        """``(next_state, Commit)``: the moves of one item appended to their arms, with their FC times.

        The rules are those of :func:`cdar.timing.fc_timeline`: an arm travels
        from where it became free, waits for the object to be set down, picks
        (``t_grasp``); a giver carries to the handoff point, where the exchange
        (``t_handoff``) starts when both arms are there; the placing arm carries
        to the target and starts the place (``t_release``) once every object
        blocking a goal target has been lifted (the lifts of this item first).
        """
        return self._commit(state, tuple(moves), tuple(self._spec(m) for m in moves), wait)

    def _spec(self, m: Move) -> tuple[Any, ...]:
        """What :meth:`_commit` reads of move ``m``: ``(object, giver, placer, handoff, target, src, dst, blockers)``.

        ``blockers``: the objects whose lifts a place onto the goal waits for
        (none for a buffer set-down).
        """
        o = m.object
        blockers = self.blockers[o] if m.dst == G else ()
        return (o, m.arms[0], m.arms[-1], len(m.arms) == 2, self.target(m), m.src, m.dst, blockers)

    def _commit(
        self, state: FcState, moves: tuple[Any, ...], specs: tuple[Any, ...], wait: Optional[tuple[Any, ...]]
    ) -> tuple[Any, ...]:
        """:meth:`commit` with each move's :meth:`_spec` given (:meth:`options` keeps them with the moves)."""
        t, pos, D, tg, HAND = state.t, state.pos, self.D, self.tg, self.HAND
        statuses, where = list(state.statuses), list(state.where)
        avail, lift = list(state.avail), list(state.lift)
        new_t, new_pos = list(t), list(pos)
        stay, need = state.stay, state.need
        picks = []
        for o, giver, _, _, _, src, _, _ in specs:  # every pick of the item before its places
            p = where[o]
            arrive = t[giver] + D[pos[giver]][p]
            down = avail[o]
            lifted = (arrive if arrive >= down else down) + tg
            picks.append((p, lifted))
            if src == S:
                lift[o] = lifted
            elif src >= B0:
                stay += lifted
        events = []
        for (o, giver, placer, handoff, q, _, dst, blockers), (p, lifted) in zip(specs, picks):
            if handoff:
                ex0 = lifted + D[p][HAND]
                met = t[placer] + D[pos[placer]][HAND]
                if met > ex0:
                    ex0 = met
                ex1 = ex0 + self.th
                place0 = ex1 + D[HAND][q]
                new_t[giver], new_pos[giver] = ex1, HAND
            else:
                ex0 = ex1 = math.nan
                place0 = lifted + D[p][q]
            for b in blockers:
                if lift[b] > place0:
                    place0 = lift[b]
            end = place0 + self.tr
            new_t[placer], new_pos[placer] = end, q
            statuses[o], where[o], avail[o] = dst, q, end
            if dst >= B0:
                stay -= place0
                need -= 1
            events.append((lifted, ex0, ex1, place0, end))
        if not state.exact and need < 0:
            need = 0
        nxt = self._canonical(statuses, where, new_t, new_pos, avail, lift, wait, stay, need, state.exact)
        return nxt, Commit(moves, tuple(events))

    def _canonical(
        self,
        statuses: list[int],
        where: list[int],
        t: list[float],
        pos: list[int],
        avail: list[float],
        lift: list[float],
        wait: Optional[tuple[Any, ...]],
        stay: float,
        need: int = 0,
        exact: bool = False,
    ) -> FcState:
        """Drop the times that can no longer delay an event, so equal futures get equal states.

        A pick by arm k starts no earlier than ``t[k]``, so a set-down time at
        most ``min(t)`` delays nothing; a lift of a blocker delays only places
        onto goals still pending, which come at least ``t_grasp`` after an
        arm's free time.
        """
        tmin = t[0] if t[0] <= t[1] else t[1]
        for o, v in enumerate(avail):
            if v and (v <= tmin or statuses[o] < B0):
                avail[o] = 0.0
        bar, blocking = tmin + self.tg, self.blocking
        for o, v in enumerate(lift):
            if v:
                if v <= bar:
                    lift[o] = 0.0
                    continue
                for i in blocking[o]:
                    if statuses[i] != G:
                        break
                else:
                    lift[o] = 0.0
        return FcState(
            tuple(statuses), tuple(where), tuple(t), tuple(pos), tuple(avail), tuple(lift), wait, stay, need, exact
        )

    def items(self, state: FcState) -> list[Any]:
        """Every commit of the repertoire in ``state``, for either arm (the unrestricted model)."""
        st = state.statuses
        out: list[tuple[Move, ...]] = [(m,) for k in (0, 1) for m in arm_options(self.prob, st, k)]
        out += [tuple(pair) for pair in coordinated(self.prob, st)]
        out += [(m,) for m in handoffs(self.prob, st)]
        return out

    def successors(self, state: FcState) -> list[Any]:
        """The FCHS expansions of ``state``: ``(next_state, Commit)`` pairs (see "who decides")."""
        mine, macros, theirs, wait = self.options(state.statuses, self.decider(state), state.exact and state.need <= 0)
        excluded = state.wait[1] if state.wait is not None else ()
        commit = self._commit
        out = [commit(state, moves, specs, None) for m, moves, specs in mine if m not in excluded]
        out += [commit(state, moves, specs, None) for moves, specs in macros]
        out += [commit(state, moves, specs, wait) for moves, specs in theirs]
        return out

    def options(self, statuses: tuple[Any, ...], k: int, no_buffer: bool) -> tuple[Any, ...]:
        """The items that :meth:`successors` commits in arrangement ``statuses`` with decider ``k``.

        ``(mine, macros, theirs, wait)``: arm k's single moves ``(move,
        moves, specs)``, the coordinated pairs and then the handoffs ``(moves,
        specs)``, the other arm's single moves ``(moves, specs)`` (each
        committed after a wait) and the wait restriction they carry (None when
        arm k has no single move); ``specs`` are the moves' :meth:`_spec`.
        Without the buffer moves that ``forbid`` names, or without any
        (``no_buffer``: a buffer part with none left). They depend on the
        arrangement alone, which many states of a search share, so they are
        cached by it (emptied past :data:`OPTIONS_CACHE` entries).
        """
        key = (statuses, k, no_buffer)
        hit = self._options.get(key)
        if hit is not None:
            return hit
        if len(self._options) > OPTIONS_CACHE:
            self._options.clear()
        prob, spec = self.prob, self._spec
        mine = self._allowed(arm_options(prob, statuses, k), no_buffer)
        pairs = [tuple(pair) for pair in coordinated(prob, statuses)]
        if self.forbid or no_buffer:
            pairs = [pair for pair in pairs if len(self._allowed(pair, no_buffer)) == len(pair)]
        hands = [(m,) for m in self._allowed(handoffs(prob, statuses), no_buffer)]
        theirs = self._allowed(arm_options(prob, statuses, 1 - k), no_buffer)
        wait = (k, frozenset(mine)) if mine and theirs else None
        hit = self._options[key] = (
            tuple((m, (m,), (spec(m),)) for m in mine),
            tuple((moves, tuple(spec(m) for m in moves)) for moves in pairs + hands),
            tuple(((m,), (spec(m),)) for m in theirs),
            wait,
        )
        return hit

    def _allowed(self, moves: Any, no_buffer: bool = False) -> Any:
        """``moves`` without the buffer moves that ``forbid`` names, or without any buffer move (``no_buffer``).

        ``moves`` itself when nothing is left out.
        """
        if no_buffer:
            return [m for m in moves if m.dst < B0]
        if not self.forbid:
            return moves
        return [m for m in moves if m.dst < B0 or (m.object, m.dst) not in self.forbid]

    # -- the bound -------------------------------------------------------------------
    def _init_entries(self, check: Callable[[], None] = _no_check) -> None:
        """Candidates for the least empty travel to each pick target from where a *future* action leaves an arm.

        A future action leaves its arm at the goal of another object not yet
        at its goal, at the handoff point (a giver), or in a buffer (a nominal
        pose, inside a region of that arm). For each (arm, object, target):
        the goals and the handoff point sorted by distance (``-1`` for the
        handoff point) and a floor for the buffers: travel after a buffer
        set-down is charged ``lend`` more than the distance from its region,
        and each buffer set-down is counted with ``lend`` less (see
        :meth:`lower_bound`); ``lend`` is the largest travel from a goal or
        the handoff point, so a buffer set-down rarely lowers the bound on the
        travel after it. ``check`` is called once per arm and object (a budget's
        time check).

        The goals of :meth:`barred` are left out of the candidates.
        """
        n, D, gmask = self.n, self.D, self.prob.goal_mask
        targets = [self.HAND, self.RB[0], self.RB[1], self.RS]  # the regions: for a coarser visit()
        cands = {}
        lend = 0.0
        for arm in (0, 1):
            goals = [j for j in range(n) if gmask[j] & ARM_BIT[arm]]
            for o in range(n):
                check()
                for tgt in targets + [o] + [self.NOMINAL0 + 4 * o + slot for slot in range(4)]:
                    near = [(D[n + j][tgt], j) for j in goals if j != o]
                    if self.any_crossing:
                        near.append((D[self.HAND][tgt], -1))
                    near.sort()
                    if near:
                        lend = max(lend, near[0][0])  # over every goal: barring one raises entries, not lend
                    barred = self.barred(o, tgt)
                    cands[(arm, o, tgt)] = tuple((d, j) for d, j in near if j not in barred)
        self.lend = lend
        regions = (self.RB[0], self.RS), (self.RB[1], self.RS)
        self._entry = {
            (arm, o, tgt): (min(D[r][tgt] + self.lend for r in regions[arm]), near)
            for (arm, o, tgt), near in cands.items()
        }

    def barred(self, o: int, tgt: int) -> tuple[int, ...]:
        """The goals where an arm cannot be just before it travels to pose ``tgt`` to pick object ``o``.

        For ``o``'s start (``tgt == o``, o's first pick) the goals that o's
        start blocks: a place onto such a goal j starts after o's lift
        (:meth:`commit` waits for it), so the action that leaves an arm at j
        ends after o's pick has begun and cannot be the one before it; none
        for the other targets. With ordered goals a start often overlaps the
        goal it blocks (closer than ``2 r``), the next goal a grid step away.

        >>> from cdar.catalog import load_instance_file
        >>> inst = load_instance_file("fig2_left")
        >>> model = FcModel(inst, FCParams().resolve(inst))
        >>> model.barred(0, 0) == model.prob.blocking[0], model.barred(0, model.HAND)
        (True, ())
        """
        return self.prob.blocking[o] if tgt == o else ()

    def visit(self, o: int, arm: int, dst: int) -> int:
        """The pose id where the bound charges a future buffer visit of ``o`` set down by ``arm`` into ``dst``.

        The nominal pose, where :meth:`commit` sets the object down: the
        bound is a bound of the search's model (see the module docstring,
        "Buffers"). A buffer region's pose id (``RB[k]``, ``RS``) holding
        that pose would give a weaker bound, also admissible.
        """
        return self.nominal(o, arm, dst)

    def _object_paths(self, o: int, st: int, w: int) -> tuple[Any, ...]:
        """The ways object ``o`` (status ``st`` at pose ``w``) can still reach its goal in the repertoire.

        Each path is a tuple of *parts* ``(arm, work, entry_target, entry, ret, buffer)``:
        one arm's share of one move, ``work`` its fixed durations plus the
        carry time (to or from a future buffer: its nominal pose, where
        :meth:`commit` sets it down; minus ``lend`` for a buffer set-down),
        ``entry_target`` the pose its empty travel goes to, ``entry`` the least such travel from
        where a future action may leave the arm, ``ret``
        the time back to that arm's rest from where the part leaves the arm
        (plus ``lend`` after a buffer set-down), ``buffer`` whether the part
        sets the object into a buffer. At most one buffer visit: only objects
        at their start go to a buffer, and never from one buffer to another.
        The buffer moves follow :func:`~cdar.planners.actions.arm_options` and
        :func:`~cdar.planners.actions.handoffs` (a start that blocks a goal
        may go to the arm's class, a crossing object may relay through ``BS``
        or be handed into the receiver's buffer), a superset where they depend
        on the state.
        """
        key = (o, st, w)
        hit = self._paths.get(key)
        if hit is not None:
            return hit
        prob, D, n = self.prob, self.D, self.n
        tg, tr, th, HAND, goal = self.tg, self.tr, self.th, self.HAND, n + o

        def part(arm: int, work: float, entry: int, end: int, buffer: bool) -> tuple[Any, ...]:
            return (
                arm,
                work - (self.lend if buffer else 0.0),
                entry,
                self._entry[(arm, o, entry)],
                D[end][self.REST[arm]] + (self.lend if buffer else 0.0),
                buffer,
            )

        def finals(status: int, p: int) -> list[tuple[Any, ...]]:
            smask, gmask = prob.status_mask(o, status), prob.goal_mask[o]
            out: list[tuple[Any, ...]] = []
            for j in (0, 1):
                if smask & gmask & ARM_BIT[j]:
                    out.append((part(j, tg + D[p][goal] + tr, p, goal, False),))
            if not smask & gmask:
                giver = 0 if smask & ARM_BIT[0] else 1
                out.append(
                    (
                        part(giver, tg + D[p][HAND] + th, p, HAND, False),
                        part(1 - giver, th + D[HAND][goal] + tr, HAND, goal, False),
                    )
                )
            return out

        paths = finals(st, w)
        if st == S:
            smask = prob.start_mask[o]
            crossing = self.crossing[o]
            for k in (0, 1):
                if not smask & ARM_BIT[k]:
                    continue
                if self.blocking[o]:
                    cls = prob.buffer_class(o, k)
                elif crossing and prob.shared:
                    cls = BS
                else:
                    continue
                reg = self.visit(o, k, cls)
                first = part(k, tg + D[w][reg] + tr, w, reg, True)
                paths += [(first,) + f for f in finals(cls, reg)]
            if crossing:
                giver = 0 if smask & ARM_BIT[0] else 1
                recv = 1 - giver
                reg = self.visit(o, recv, BUFFER_OF_ARM[recv])
                first = (
                    part(giver, tg + D[w][HAND] + th, w, HAND, False),
                    part(recv, th + D[HAND][reg] + tr, HAND, reg, True),
                )
                paths += [first + f for f in finals(BUFFER_OF_ARM[recv], reg)]
        self._paths[key] = result = tuple(paths)
        return result

    def _relevant_goals(self, o: int, st: int, w: int) -> int:
        """The bit mask of the goals whose filling can change an entry bound of ``o``'s paths (cached)."""
        rel = 0
        for path in self._object_paths(o, st, w):
            for part in path:
                s, near = part[3]
                for d, j in near:
                    if d >= s:
                        break
                    if j >= 0:
                        rel |= 1 << j
        self._relevant[(o, st, w)] = rel
        return rel

    def _resolved_paths(self, o: int, st: int, w: int, filled: int) -> tuple[Any, ...]:
        """:meth:`_object_paths` with each part's entry bound resolved for the goals ``filled`` (a bit mask).

        A part's entry ``(s, near)`` bounds the travel to it from where a
        future action may leave the arm: a buffer (``s``), or the goal of an
        object not yet at it, or the handoff point (the sorted ``near``); so
        its bound is the least of ``s`` and the first ``near`` entry that is
        not a filled goal. Only the goals nearer than ``s`` matter (the
        *relevant* mask of ``(o, st, w)``), so the resolution is cached by
        ``filled`` restricted to them: a commit changes the bounds of the
        objects whose relevant goals it fills, and no others.
        """
        rel = self._relevant.get((o, st, w))
        if rel is None:
            rel = self._relevant_goals(o, st, w)
        rkey = (o, st, w, filled & rel)
        hit = self._resolved.get(rkey)
        if hit is not None:
            return hit
        out = []
        for path in self._object_paths(o, st, w):
            parts = []
            for arm, work, tgt, (s, near), back, buffer in path:
                for d, j in near:  # the nearest goal still to be filled (or the handoff point)
                    if d >= s:
                        break
                    if j < 0 or not filled >> j & 1:
                        s = d
                        break
                parts.append((arm, work, tgt, s, back, buffer))
            out.append(tuple(parts))
        hit = self._resolved[rkey] = tuple(out)
        return hit

    def _object_term(self, o: int, st: int, w: int, filled: int, rows: tuple[Any, ...]) -> tuple[Any, ...]:
        """Object ``o``'s share of :meth:`lower_bound` with the arms' current travel rows ``rows``.

        ``(ex0, ex1, W - ex0 - ex1, V - W, least, first0, first1, ret0, ret1)``
        in the notation of :meth:`lower_bound`: the least part of each arm
        over o's paths, the rest of its least total, the slack of its best
        path through a buffer, the least larger share, and this object's
        contribution to each arm's ``first`` (how much the travel from the
        arm's pose exceeds its entry bound, 0 if some part starts no farther
        than the bound, inf without a part of that arm) and ``ret``. It
        depends on the arrangement only through o's status and pose, the
        relevant filled goals (:meth:`_resolved_paths`) and the arms' poses,
        which key its cache in :meth:`lower_bound`.
        """
        first = [math.inf, math.inf]
        ret = [math.inf, math.inf]
        best0 = best1 = best_total = best_via = least = math.inf
        for path in self._resolved_paths(o, st, w, filled):
            share0 = share1 = 0.0
            used0 = used1 = via = False
            for arm, work, tgt, s, back, buffer in path:
                e = rows[arm][tgt]
                if e <= s:
                    v = work + e
                    first[arm] = 0.0
                else:
                    v = work + s
                    if e - s < first[arm]:
                        first[arm] = e - s
                if buffer:
                    via = True
                if arm:
                    share1 += v
                    used1 = True
                else:
                    share0 += v
                    used0 = True
                if back < ret[arm]:
                    ret[arm] = back
            if not used0:
                best0 = 0.0
            elif share0 < best0:
                best0 = share0
            if not used1:
                best1 = 0.0
            elif share1 < best1:
                best1 = share1
            both = share0 + share1
            if both < best_total:
                best_total = both
            if via and both < best_via:
                best_via = both
            bigger = share0 if share0 > share1 else share1
            if bigger < least:
                least = bigger
        return (best0, best1, best_total - best0 - best1, best_via - best_total, least, *first, *ret)

    def _cycles_needing_buffers(self, statuses: tuple[Any, ...]) -> tuple[Any, ...]:
        """Disjoint sets of objects at their starts, each of which sends one of its objects through a buffer.

        The packing of :class:`~cdar.planners.heuristic.CyclePackingBound`
        with crossing objects included (``crossing_free=False``): costly
        dependency cycles (length >= 3, or a 2-cycle that no coordinated swap
        breaks), vertex-disjoint, then the costly strongly connected
        components of what the packing leaves
        (:func:`~cdar.planners.heuristic.buffer_components`' rule). Each set S
        costs a buffer path: the first object o of S to leave its start
        either goes to a buffer (or relays through one), or goes to its goal,
        which needs its blocker b in S lifted before, or with it in a
        coordinated pair; b is still at its start (o is S's first), so it is
        lifted with o, and its own goal waits for its predecessor in S,
        still at its start (a cycle of length >= 3 or a component: not o;
        a 2-cycle: no coordinated swap), so b goes to a buffer. A handoff
        from a start goes to the goal (blockers lifted before) or into a
        buffer. The sets are disjoint, so their buffer paths are paths of
        distinct objects, and :meth:`lower_bound` may add the least slack of
        every set. Crossing objects count: their relay is a path through a
        buffer, whose cost the slack ``V[o] - W[o]`` measures. Cached per
        set of objects at their starts, and per arrangement.
        """
        hit = self._cycles_of.get(statuses)
        if hit is not None:
            return hit
        if len(self._cycles_of) > TERM_CACHE:
            self._cycles_of.clear()
        key = tuple(i for i, st in enumerate(statuses) if st == S)
        hit = self._cycles.get(key)
        if hit is None:
            hit = self._cycles[key] = tuple(self._packing.packing(statuses))
        self._cycles_of[statuses] = hit
        return hit

    def lower_bound(self, state: FcState, key: Optional[tuple[Any, ...]] = None) -> float:
        """f: a lower bound on the FC makespan of every completion of ``state`` (elapsed time plus h).

        For every object not at its goal, its *paths* (:meth:`_object_paths`)
        list the moves it can still make, split into each arm's part: fixed
        durations, the carry at speed ``s`` and the empty travel before the
        part, at least the distance to its pick pose (or the handoff point)
        from the arm's current pose or from where another future action could
        leave the arm (:meth:`_init_entries`). Per object: ``ex[o][k]``, the
        least part of arm k over o's paths (0 if a path leaves k out),
        ``W[o]`` the least total, ``V[o]`` the least total of a path through a
        buffer. Per arm: ``ret[k]`` the least return to rest from where its
        last action can leave it (its current pose if it has no forced part),
        ``first[k]`` how much the travel from its current pose to its next
        pick exceeds the bound used for that part, and ``A_k = t_k + sum_o
        ex[o][k] + first[k] + ret[k]``. Then f is the largest of

        * ``A_0`` and ``A_1``;
        * ``(A_0 + A_1 + sum_o (W[o] - ex[o][0] - ex[o][1]) + C) / 2``, where
          ``C`` adds, for each of the disjoint sets that need a buffer
          (:meth:`_cycles_needing_buffers`: a packing of dependency cycles,
          then the components it leaves), ``min_{o in set} (V[o] - W[o])``;
        * ``min_j max(A_0 + U_j, A_1 + U_{m-j})`` over the m objects no arm is
          forced to touch, ``U_j`` the sum of the j least of ``min over paths
          of the larger arm share``.

        Admissible, i.e. at most the FC makespan T (buffer poses at their
        nominal points, as :meth:`commit` times them) of every completion:
        after ``t_k`` arm k works through its actions, each an empty travel,
        fixed durations, a carry and waits (>= 0), then returns to rest, so
        ``T >= t_k + busy_k + return_k``. Every object follows one of its paths,
        whose parts bound its actions' durations and carries from below
        (straight lines at speed s are the fastest moves; a buffer visit goes
        to the object's nominal pose, which lies in its region). The travel
        before an action starts where the arm's previous action ended: the arm's current pose (counted exactly,
        ``first``), a goal, the handoff point, or a buffer set-down U, after
        which the travel is at least the part's entry bound minus ``lend``;
        U's own part is counted with ``lend`` subtracted, and U is followed by
        one travel or by the return, so each ``lend`` is paid once. Summing
        the parts of the paths taken: ``busy_k >= sum_o ex[o][k] + first[k]``
        for an arm with forced parts, ``busy_0 + busy_1 >= sum_o W[o] + C +
        first[0] + first[1]`` (the sets are disjoint, and some object of
        each takes a buffer path), and an arm that touches j of the m unforced
        objects does at least the j least of their largest shares (each of
        them has an arm doing at least that share). At a goal state f is the
        makespan itself. (Tested against exhaustive search in the tests.)

        The state's buffer part (:meth:`roots`) adds to ``C``: the completion
        makes ``need`` more buffer moves (exactly, or at least), at most one
        per object, each by an object at its start whose path goes through a
        buffer (cost at least ``V[o] = W[o] + (V[o] - W[o])``). Each of the
        disjoint sets sends one of them, so beyond the sets' ``s`` of them
        ``need - s`` others are distinct objects at their starts, whose slacks
        add at least the ``need - s`` least slacks: ``C`` grows by those. An
        exact part whose sets need more buffer moves than it has left has no
        completion (f is inf), nor has a goal state that still needs some.

        Every term but the arms' free times ``t_k`` depends on the state's
        arrangement, arm poses and buffer part alone (the key of the search's
        dominance front, which many states share), so those terms are cached
        by it (:meth:`_terms_of`) and a state adds its free times to them.
        ``key``: the state's :func:`_front_key`, when the caller has it.
        """
        if key is None:
            key = _front_key(state)
        agg = self._aggregates.get(key)
        if agg is None:
            if len(self._aggregates) > TERM_CACHE:
                self._aggregates.clear()
            agg = self._aggregates[key] = self._terms_of(state)
        ex0, first0, ret0, ex1, first1, ret1, total, prefix = agg
        t = state.t
        a0 = t[0] + ex0 + first0 + ret0
        a1 = t[1] + ex1 + first1 + ret1
        f = max(a0, a1, (a0 + a1 + total) / 2.0)
        if prefix:
            # min over j of max(a0 + prefix[j], a1 + prefix[m - j]): the first term rises with j and
            # the second falls, so the least is at or just before the first j where they cross.
            m = len(prefix) - 1
            split = math.inf
            for j in range(m + 1):
                x, y = a0 + prefix[j], a1 + prefix[m - j]
                v = x if x >= y else y
                if v < split:
                    split = v
                if x >= y:
                    break
            if split > f:
                f = split
        return float(f)

    def _terms_of(self, state: FcState) -> tuple[Any, ...]:  # noqa: C901 - inlined: called for every new key
        """:meth:`lower_bound` without the free times: ``(ex0, first0, ret0, ex1, first1, ret1, total, prefix)``.

        ``prefix``: the sums of the j least larger shares of the objects no arm
        is forced to touch, j = 0 .. m (empty when there are none). A state
        without completion gets infinite terms.
        """
        pos, D = state.pos, self.D
        rows = (D[pos[0]], D[pos[1]])
        ex = [0.0, 0.0]
        forced = [False, False]
        ret = [math.inf, math.inf]
        first = [math.inf, math.inf]
        total = 0.0
        free_parts = []
        slack = {}
        statuses = state.statuses
        filled = 0
        for o, st in enumerate(statuses):
            if st == G:
                filled |= 1 << o
        p0, p1 = pos
        where, relevant, terms = state.where, self._relevant, self._terms
        if len(terms) > TERM_CACHE:
            terms.clear()
        for o, st in enumerate(statuses):
            if st == G:
                continue
            w = where[o]
            rel = relevant.get((o, st, w))
            if rel is None:
                rel = self._relevant_goals(o, st, w)
            key = (o, st, w, filled & rel, p0, p1)
            term = terms.get(key)
            if term is None:
                term = terms[key] = self._object_term(o, st, w, filled, rows)
            best0, best1, rest, gap, least, f0, f1, r0, r1 = term
            if best0 > 0.0 or best1 > 0.0:
                ex[0] += best0
                ex[1] += best1
                forced[0] = forced[0] or best0 > 0.0
                forced[1] = forced[1] or best1 > 0.0
            else:
                free_parts.append(least)
            total += rest
            if st == S:
                slack[o] = gap
            if f0 < first[0]:
                first[0] = f0
            if f1 < first[1]:
                first[1] = f1
            if r0 < ret[0]:
                ret[0] = r0
            if r1 < ret[1]:
                ret[1] = r1
        sets = 0
        for comp in self._cycles_needing_buffers(state.statuses):
            extra = min(slack[o] for o in comp)
            if extra < math.inf:
                total += extra
                sets += 1
        more = state.need - sets  # buffer moves the part asks for beyond one per set
        if more > 0 or (state.exact and more < 0):
            none = (math.inf,) * 7 + ((),)
            if more < 0:  # the sets need more buffer moves than the part has left
                return none
            least = sorted(v for v in slack.values() if v < math.inf)
            if len(least) < more:
                return none
            total += sum(least[:more])
        for k in (0, 1):
            if not forced[k]:  # arm k may do nothing more: it may return from where it is now
                ret[k] = min(ret[k], D[pos[k]][self.REST[k]])
                first[k] = 0.0
            elif first[k] == math.inf:
                first[k] = 0.0
        prefix = [0.0] if free_parts else []
        for v in sorted(free_parts):
            prefix.append(prefix[-1] + v)
        return (ex[0], first[0], ret[0], ex[1], first[1], ret[1], total, tuple(prefix))

    def priority(self, state: FcState) -> float:
        """The search's p: :meth:`lower_bound` plus :meth:`stay_term`."""
        return self.lower_bound(state) + self.stay_term(state)

    def stay_term(self, state: FcState) -> float:
        """``stay_weight`` times a lower bound on the total buffer occupancy of every completion of ``state``.

        A stay still open ends no earlier than a pick after both its set-down
        and the earlier arm's free time.
        """
        if not self.stay_weight:
            return 0.0
        stay, tmin, tg = state.stay, min(state.t), self.tg
        for o, st in enumerate(state.statuses):
            if st >= B0:
                stay += max(tmin, state.avail[o]) + tg
        return self.stay_weight * stay


# -- the search ----------------------------------------------------------------------
def _front_key(state: FcState) -> tuple[Any, ...]:
    """What dominance groups states by: arrangement, arm poses and buffer part (their times are compared)."""
    return (state.statuses, state.where, state.pos, state.need, state.exact)


def _times_key(state: FcState) -> tuple[Any, ...]:
    """What dominance compares: both free times, the buffer occupancy so far and the non-zero pending times."""
    n = len(state.avail)
    pend = {i: v for i, v in enumerate(state.avail) if v}
    for i, v in enumerate(state.lift):
        if v:
            pend[n + i] = v
    return state.t[0], state.t[1], state.stay, pend


def _dominates(a: tuple[Any, ...], b: tuple[Any, ...], tol: float) -> bool:
    """Whether every time of ``a`` is at most the matching time of ``b`` (within ``tol``; a dropped time is 0)."""
    if a[0] > b[0] + tol or a[1] > b[1] + tol or a[2] > b[2] + tol:
        return False
    pb = b[3]
    for i, v in a[3].items():
        if v > pb.get(i, 0.0) + tol:
            return False
    return True


class _Front:
    """The stored nodes of each (arrangement, arm poses, buffer part) key, for dominance (see :func:`fchs_search`).

    The keys are hashed (a dict of lists of ``(t0, t1, stay, pending,
    wait, node)``); a look-up compares the new node with the entries of its
    key only, the three scalar times first (most comparisons end there) and
    inline, without a call per entry.
    """

    def __init__(self, tol: float):
        self.tol = tol
        self.lists: dict[tuple[Any, ...], list[tuple[Any, ...]]] = {}

    def dominated(self, key: tuple[Any, ...], vec: tuple[Any, ...], wait: Optional[tuple[Any, ...]]) -> bool:
        """Whether a stored node dominates a new one (times no later; unrestricted, or the same restriction)."""
        entries = self.lists.get(key)
        if not entries:
            return False
        tol = self.tol
        t0, t1, stay, pb = vec[0] + tol, vec[1] + tol, vec[2] + tol, vec[3]
        for a0, a1, a2, pa, w, _ in entries:
            if a0 > t0 or a1 > t1 or a2 > stay or (w is not None and w != wait):
                continue
            for i, x in pa.items():
                if x > pb.get(i, 0.0) + tol:
                    break
            else:
                return True
        return False

    def clear(self) -> None:
        """Drop every stored entry (the search frees its nodes before it returns)."""
        self.lists.clear()

    def add(
        self, key: tuple[Any, ...], vec: tuple[Any, ...], wait: Optional[tuple[Any, ...]], node: int, dead: list[bool]
    ) -> None:
        """Store a node that no stored node dominates; mark the stored nodes it dominates ``dead``."""
        tol = self.tol
        b0, b1, b2, pb = vec[0] - tol, vec[1] - tol, vec[2] - tol, vec[3]
        entries = self.lists.get(key)
        if entries is None:
            self.lists[key] = [(vec[0], vec[1], vec[2], pb, wait, node)]
            return
        removed = False
        for a0, a1, a2, pa, w, idx in entries:
            if a0 < b0 or a1 < b1 or a2 < b2 or (wait is not None and w != wait):
                continue
            # every time of the new node at most the entry's (a time the entry dropped is 0)
            for i, v in pb.items():
                if v > pa.get(i, 0.0) + tol:
                    break
            else:
                dead[idx] = removed = True
        if removed:
            entries[:] = [e for e in entries if not dead[e[5]]]
        entries.append((vec[0], vec[1], vec[2], pb, wait, node))


def _take_focal(
    heap: list[Any], waiting: list[Any], queued: list[Any], opened: tuple[Any, ...], w: float, tol: float
) -> Optional[int]:
    """The next node of focal search: the first of ``heap`` whose f is at most ``w`` times the least open f.

    ``opened`` is ``(fheap, fval, closed, dead)`` (:func:`_open_lower_bound`).
    The least open f never falls (pathmax), so a node above the bar waits in
    ``waiting`` until the bar reaches it, then goes back to ``heap`` with its
    key ``queued[node]``. None when no open node is left.
    """
    fheap, fval, closed, dead = opened
    while heap or waiting:
        bar = w * _open_lower_bound(fheap, fval, closed, dead) + tol
        while waiting and waiting[0][0] <= bar:
            node = heapq.heappop(waiting)[1]
            if not (dead[node] or closed[node]):
                heapq.heappush(heap, (*queued[node], node))
        if not heap:
            return None
        node = heapq.heappop(heap)[-1]
        if dead[node] or closed[node]:
            continue
        if fval[node] > bar:
            heapq.heappush(waiting, (fval[node], node))
            continue
        return int(node)
    return None


class _Settle(Exception):
    """Raised inside :func:`fchs_search` to return its incumbent before the time limit."""


def _open_lower_bound(fheap: list[tuple[float, int]], fval: list[float], closed: list[bool], dead: list[bool]) -> float:
    """The least f of the open nodes (``inf`` if none): every optimal completion passes through one of them.

    ``fheap`` holds ``(f, node)`` entries pushed when a node's f was set; an
    entry is stale when its node was expanded, dominated, or its f raised
    since, and stale entries are dropped from the top.
    """
    while fheap:
        f, node = fheap[0]
        if closed[node] or dead[node] or f != fval[node]:
            heapq.heappop(fheap)
            continue
        return f
    return math.inf


@collector_paused()
def fchs_search(  # noqa: C901 - one queue loop, kept whole: its bound's invariants read in one place
    model: FcModel,
    budget: Budget,
    max_states: int = 2_000_000,
    weight: float = 1.0,
    below: Optional[float] = None,
    cap: Optional[int] = None,
    accept: Optional[float] = None,
    placeable: Optional[Callable[[list[Any]], bool]] = None,
    parts: int = BUFFER_PARTS,
) -> tuple[Any, ...]:
    """Best-first search for a schedule of least FC makespan (at most ``weight`` times it): ``(commits, stats)``.

    f is :meth:`FcModel.lower_bound` (admissible; children get at least
    their parent's f, *pathmax*: a child's completions are its parent's).
    ``weight = 1``: nodes are taken in order of their priority ``p`` (f plus
    :meth:`FcModel.stay_term`), ties toward more commits (deeper), then fewer
    objects in buffers. ``weight > 1``: *focal search* (Pearl and Kim, "Studies
    in Semi-Admissible Heuristics", 1982): of the open nodes whose f is at
    most ``weight`` times the least open f, the one of least ``p + (weight -
    1) * (2 h_start / n) * (objects not at their goals)`` is taken, which
    dives toward a goal instead of widening the many nodes of nearly equal f
    that continuous costs give.

    A goal taken becomes the incumbent (the best so far), and the search
    returns it once its makespan ``C`` is at most ``weight`` times the least
    f of the open nodes, the search's proven lower bound ``L`` on the model's
    optimum (the repertoire, buffer travel to nominal poses): some open node
    lies on an optimal schedule (the root does; expanding a node puts its
    successor on that schedule in the open list, or a node dominating it,
    whose completions are no slower), and f is admissible, so ``L <=
    optimum``. Until then it keeps searching. With the stay weight 0 the
    first goal taken already passes (exact: its key is at least ``C``, and
    the key of every open node at most its f; focal: a node is taken only
    when its f is at most ``weight`` times the least); the stay term only
    orders the search, so ``weight = 1`` is exact in the FC makespan. Successors
    whose f is no less than the incumbent's makespan are not stored.

    ``stats["lower_bound"]`` is ``min(C, L)`` at the return, so ``C /
    lower_bound <= weight`` is the schedule's proven factor. When the search
    holds an incumbent that it has not proved within ``weight`` and less
    than :data:`INCUMBENT_RESERVE` of the time limit is left, it returns the
    incumbent with ``stats["settled"]`` True; its factor ``C / lower_bound``
    is then what was proved, possibly above ``weight``.

    ``below``: only schedules of makespan below it are sought (successors
    with ``f >= below`` are not stored); when none exists the search raises
    :class:`~cdar.planners.base.NoPlanExists` (the model's optimum is at
    least ``below``), as it does when the model's ``forbid`` leaves no
    schedule. ``accept``: with ``below`` (an incumbent's makespan), the
    search raises :class:`~cdar.planners.base.IncumbentProved` as soon as
    ``below <= accept * L``: the incumbent is then proved within ``accept``
    of the optimum (not with ``forbid``, whose bound is of a smaller model).
    ``cap``: at most that many nodes taken from the queue, else
    :class:`~cdar.planners.search.SearchCapReached`. ``placeable``: a test
    of a goal's commits (whether its buffers find poses); a goal it refuses
    is not an incumbent and the search goes on, and the least makespan of
    the refused goals (``unplaced`` counts them) caps the proven bound, so
    that the bound stays one on the whole model. After
    :data:`~cdar.planners.bestfirst.MAX_UNPLACED` refusals goals are taken untested, and when the
    queue empties with every goal refused the least of them is returned
    (the pipeline repairs a schedule whose buffers find no poses).

    ``parts``: the buffer parts searched side by side (:meth:`FcModel.roots`,
    see the module docstring; 0: the single root). ``stats["h_start"]`` is
    the least f of their roots.

    A node is dropped when a node of the same buffer part with the same
    arrangement, arm poses and wait restriction (or none) has every time no later (*dominance*: FC
    times are max-plus functions of the state's times, so the dominated
    node's completions are no faster); a node that waited is only dropped by
    an unrestricted one or its exact equal (:class:`_Front`). One budget tick
    per expansion; more than ``max_states`` stored nodes raise
    :class:`BudgetExceeded` (FAILURE); the time is also checked before each
    successor is evaluated, with the time that freeing the stored nodes and
    the model's caches (:meth:`FcModel.caches`) will take held back from the
    limit (:func:`~cdar.planners.bestfirst.reserve_teardown`).
    A :class:`BudgetExceeded` carries the counts and ``lower_bound``, what the
    search had proved when it stopped.
    """
    w = float(weight)
    if w < 1:
        raise PlannerError(f"search weight {weight} must be >= 1")
    roots = [(model.lower_bound(r), r) for r in model.roots(parts)]
    roots = [(f, r) for f, r in roots if f < math.inf] or roots[:1]
    h_start = min(f for f, _ in roots)
    tol = DOMINANCE_TOL * max(1.0, h_start)
    limit = math.inf if below is None else below - tol  # successors must have f < limit
    states = [r for _, r in roots]
    parent: list[Any] = [None] * len(roots)  # node -> (parent node, commit), None at a root
    dead = [False] * len(roots)
    closed = [False] * len(roots)
    fval = [f for f, _ in roots]
    depth = [0] * len(roots)
    caches = model.caches()
    tie = count()

    def key_of(state: FcState, f: float, d: int, nbuf: int) -> tuple[Any, ...]:
        p = f + model.stay_term(state)
        if w == 1.0:
            return (p, -d, nbuf, next(tie))
        left = sum(1 for st in state.statuses if st != G)
        return (p + greed * left, -d, nbuf, next(tie))

    # Focal's order: p plus (weight - 1) times a mean arm-share of one object (2 h / n) per object not
    # at its goal. It dives (a commit that places an object is worth its bound's rise up to that
    # much), more greedily the more the weight allows; with the objects left alone as the key
    # the dives found schedules 40% above the bound at n = 20, and with p alone none in 20 s.
    greed = (w - 1.0) * 2.0 * h_start / max(1, model.n)
    heap = [(*key_of(r, f, 0, 0), i) for i, (f, r) in enumerate(roots)]  # exact: by p; focal: objects left, p
    heapq.heapify(heap)
    fheap = [(f, i) for i, (f, _) in enumerate(roots)]
    heapq.heapify(fheap)
    queued: list[Any] = [e[:-1] for e in sorted(heap, key=lambda e: e[-1])] if w != 1.0 else []  # focal: keys
    waiting: list[Any] = []  # focal: (f, node) of the open nodes above weight * (least f) when last looked at
    front = _Front(tol)
    for i, (_, r) in enumerate(roots):
        front.add(_front_key(r), _times_key(r), None, i, dead)
    expanded = generated = pruned = cut_off = taken = unplaced = 0
    incumbent: Optional[int] = None
    best = math.inf  # the incumbent's makespan
    refused = math.inf  # the least makespan of a goal that ``placeable`` refused, and its node
    refused_node: Optional[int] = None

    def counts() -> dict[str, Any]:
        return {
            "expanded": expanded,
            "generated": generated,
            "pruned": pruned,
            "cut_off": cut_off,
            "unplaced": unplaced,
            "pops": taken,
            "h_start": h_start,
        }

    current: Optional[int] = None  # the node being expanded: open until all its successors are stored

    def proved() -> float:
        bound = min(_open_lower_bound(fheap, fval, closed, dead), best, refused, limit + tol)
        if current is not None:
            bound = min(bound, fval[current])
        return max(h_start, bound) if bound < math.inf else h_start

    try:
        progress = budget.progress
        accepting = accept is not None and below is not None and not model.forbid
        try:
            while heap or waiting:
                if w != 1.0:
                    taken_node = _take_focal(heap, waiting, queued, (fheap, fval, closed, dead), w, tol)
                    if taken_node is None:
                        break
                    node = taken_node
                else:
                    node = heapq.heappop(heap)[-1]
                    if dead[node] or closed[node]:
                        continue
                taken += 1
                if cap is not None and taken > cap:
                    raise SearchCapReached(f"search cap of {cap} queue entries reached")
                if accepting and below is not None and accept is not None and below <= accept * proved() + tol:
                    lb = proved()
                    raise IncumbentProved(
                        f"the incumbent of {below:g} s is within {accept:g} of the bound {lb:g} s",
                        {**counts(), "lower_bound": lb, "model_lower_bound": lb},
                    )
                progress["f"] = fval[node]  # the heartbeat shows the f of the node taken (focal: not its key)
                state = states[node]
                closed[node] = True
                current = node
                if model.is_goal(state):
                    c = model.makespan(state)
                    if (
                        c < best
                        and placeable is not None
                        and unplaced < MAX_UNPLACED
                        and not placeable(path_to(parent, node))
                    ):
                        unplaced += 1
                        if c < refused:
                            refused, refused_node = c, node
                        continue
                    if c < best:
                        best, incumbent = c, node
                    bound = proved()
                    if best <= w * bound + tol:
                        assert incumbent is not None
                        final = states[incumbent]
                        return path_to(parent, incumbent), {
                            **counts(),
                            "lower_bound": min(bound, best),
                            "schedule_fc": best,
                            "schedule_stay": final.stay,
                            "weight": w,
                        }
                    continue
                if incumbent is not None and budget.remaining < INCUMBENT_RESERVE * budget.time_limit:
                    raise _Settle()
                budget.tick()
                expanded += 1
                f_parent = fval[node]
                cut = min(limit, best - tol)
                for nxt, commit in model.successors(state):
                    # The bound of one successor costs ~3 ms at n = 300 and a state has hundreds of
                    # successors, so one expansion can outlast a short time limit.
                    budget.check_time()
                    generated += 1
                    key = _front_key(nxt)
                    vec = _times_key(nxt)
                    if front.dominated(key, vec, nxt.wait):
                        pruned += 1
                        continue
                    # Pathmax: every completion of the child is one of its parent's, so f_parent bounds it too.
                    f = max(model.lower_bound(nxt, key), f_parent)
                    if f >= cut:
                        cut_off += 1
                        continue
                    idx = len(states)
                    front.add(key, vec, nxt.wait, idx, dead)
                    states.append(nxt)
                    parent.append((node, commit))
                    dead.append(False)
                    closed.append(False)
                    fval.append(f)
                    d = depth[node] + 1
                    depth.append(d)
                    st = nxt.statuses
                    nbuf = len(st) - st.count(S) - st.count(G)  # objects in buffers
                    qkey = key_of(nxt, f, d, nbuf)
                    if w != 1.0:
                        queued.append(qkey)
                    heapq.heappush(heap, (*qkey, idx))
                    heapq.heappush(fheap, (f, idx))
                current = None
                if len(states) > max_states:
                    raise memory_bound_reached(max_states, expanded)
                reserve_teardown(budget, len(states), sum(map(len, caches)))
                if w == 1.0:
                    # Drop the expanded nodes' entries from the top of fheap as the search goes: left
                    # there, the first bound asked for at the stop pops them all (0.7 s at 800,000 nodes).
                    _open_lower_bound(fheap, fval, closed, dead)
        except BudgetExceeded as exc:
            exc.stats.update(counts(), lower_bound=proved())
            raise
        except _Settle:  # time is nearly up: the incumbent, with what the search proved
            assert incumbent is not None
            return path_to(parent, incumbent), {
                **counts(),
                "lower_bound": min(proved(), best),
                "schedule_fc": best,
                "schedule_stay": states[incumbent].stay,
                "weight": w,
                "settled": True,
            }
        if incumbent is not None:  # every node left was worse than the incumbent: it is optimal (or a refused goal was)
            return path_to(parent, incumbent), {
                **counts(),
                "lower_bound": min(best, refused),
                "schedule_fc": best,
                "schedule_stay": states[incumbent].stay,
                "weight": w,
            }
        if refused_node is not None:  # every goal was refused: the least of them, for the pipeline to repair
            return path_to(parent, refused_node), {
                **counts(),
                "lower_bound": refused,
                "schedule_fc": refused,
                "schedule_stay": states[refused_node].stay,
                "weight": w,
            }
        if below is not None:
            raise NoPlanExists(f"no schedule of the FC model below {below:g} s", counts())
        if model.forbid:  # a repair's restriction left no schedule: the pipeline falls back from the first one
            raise NoPlanExists("no schedule of the FC model without the forbidden buffer stays", counts())
        raise BudgetExceeded(FAILURE, EXHAUSTED, counts())
    finally:
        free_search(budget, states, parent, dead, closed, fval, depth, heap, fheap, queued, waiting, front, *caches)


def rank_timed_moves(commits: list[Commit]) -> list[TimedMove]:
    """The schedule's moves on integer *rank* times (see the module docstring, "Ranks").

    >>> m = Move(0, (0,), S, G)
    >>> rank_timed_moves([Commit((m,), ((1.5, math.nan, math.nan, 3.0, 4.0),))])
    [TimedMove(object=0, arms=(0,), src=0, dst=1, start=0, end=1, exchange=None)]
    """
    instants: set[tuple[float, int]] = set()
    for c in commits:
        for m, (lifted, ex0, ex1, place0, _) in zip(c.moves, c.events):
            instants.update(((lifted, LIFT), (place0, PLACE)))
            if len(m.arms) == 2:
                instants.update(((ex0, EX0), (ex1, EX1)))
    rank = {e: i for i, e in enumerate(sorted(instants))}
    out = []
    for c in commits:
        for m, (lifted, ex0, ex1, place0, _) in zip(c.moves, c.events):
            exchange = (rank[(ex0, EX0)], rank[(ex1, EX1)]) if len(m.arms) == 2 else None
            out.append(
                TimedMove(m.object, tuple(m.arms), m.src, m.dst, rank[(lifted, LIFT)], rank[(place0, PLACE)], exchange)
            )
    return out


def fchs_schedule(
    instance: Instance,
    budget: Budget,
    fc: FCParams = FCParams(),
    max_states: int = 2_000_000,
    stay_weight: float = STAY_WEIGHTS[0],
    weight: float = 1.0,
    below: Optional[float] = None,
    cap: Optional[int] = None,
    beam: Optional[int] = None,
    forbid: frozenset[tuple[int, int]] = frozenset(),
    accept: Optional[float] = None,
    room: Optional[BufferRoom] = None,
    parts: int = BUFFER_PARTS,
) -> tuple[Any, ...]:
    """A primitive schedule of ``instance`` on rank times, FC-optimal or within ``weight``: ``(timed_moves, stats)``.

    ``stats``: ``expanded``, ``generated``, ``pruned``, ``h_start`` (f at the
    start: a lower bound on the FC makespan of every plan of the repertoire,
    buffer travel to nominal poses), ``lower_bound`` (the search's
    proven bound on the model's optimum, :func:`fchs_search`),
    ``schedule_fc`` (the schedule's FC makespan, buffer travel to nominal
    poses), ``schedule_moves``, ``schedule_buffer_moves``. ``below`` and
    ``cap``: :func:`fchs_search`. ``beam``: instead, the beam search of that
    width (:func:`~cdar.planners.beam.beam_search`: no proof of quality,
    ``lower_bound`` is the root's f; ``weight`` and ``cap`` unused).
    ``forbid``: :class:`FcModel`'s (a repair's forbidden buffer stays);
    ``accept`` and ``parts``: :func:`fchs_search`'s. ``room``: the buffer room of
    ``instance`` (:class:`~cdar.planners.room.BufferRoom`); with it, a goal
    is taken only when the lazy pipeline places its buffers
    (:func:`~cdar.planners.lazy.place`), so that a schedule is seldom repaired (a repair
    forbids a stay outright, which can cost far more than another goal of
    the same search).
    """
    model = FcModel(instance, fc.resolve(instance), stay_weight=stay_weight, budget=budget, forbid=forbid)
    placeable = viable = None
    if room is not None:

        def placeable(commits: list[Commit]) -> bool:
            # The pipeline's own placement (grid, then sampling), with a generator of its own so that
            # the test gives the same answer for the same schedule.
            return place(instance, room, rank_timed_moves(commits), np.random.default_rng(0), budget=budget)[0].complete

        def viable(state: FcState, commits: Callable[[], list[Commit]]) -> bool:
            # Each stay of the partial schedule, open ones lasting to the end, keeps a free pose on
            # the room's grid (one stay at a time: the joint placement is the goal's test, and costs
            # several times more). Every completion fills more goals and adds stays, so a failure
            # here dooms the node, but for one case: a goal committed by one arm for later than the
            # other arm's future lift of a buffered object counts as filled during that stay. The
            # beam drops such a node, a heuristic choice (it proves nothing). Without an open stay
            # the closed ones are as the parent's, which passed.
            if not any(st >= B0 for st in state.statuses):
                return True
            return all(stay.free for stay in schedule_stays(instance, room, rank_timed_moves(commits())))

    if beam is not None:
        commits, stats = beam_search(model, budget, beam, below=below, placeable=placeable, viable=viable)
    else:
        commits, stats = fchs_search(
            model,
            budget,
            max_states,
            weight=weight,
            below=below,
            cap=cap,
            accept=accept,
            placeable=placeable,
            parts=parts,
        )
    moves = rank_timed_moves(commits)
    stats.update(schedule_moves=len(moves), schedule_buffer_moves=sum(1 for m in moves if m.dst != G))
    return moves, stats


@dataclass(frozen=True)
class FchsScheduler:
    """:func:`fchs_schedule` as a :class:`~cdar.planners.lazy.Scheduler` of the lazy pipeline.

    Given the pipeline's buffer room, it takes only goals whose buffers
    the pipeline places (``room`` of :func:`fchs_schedule`), and
    it honours the pipeline's forbidden stays (``repairable``: a schedule
    whose buffers find no poses is repaired by searching again without
    that stay). Its length is the
    number of rank instants; its ``lower_bound`` is the search's proven
    bound on the FC optimum of its model (seconds, not steps), and ``below``
    asks for a schedule of FC makespan below that many seconds. Its
    bounded-suboptimal variant (:meth:`fast`) is the search of weight at
    least ``weight``. With ``beam`` it runs the beam search of that width
    instead (a plan finder: its ``lower_bound`` is the root's f); ``accept``
    and ``parts`` are :func:`fchs_search`'s.
    """

    fc: FCParams
    max_states: int = 2_000_000
    stay_weight: float = 0.0
    weight: float = 1.0
    repairable: bool = True
    arms: tuple[Any, ...] = (0, 1)
    beam: Optional[int] = None
    accept: Optional[float] = None
    parts: int = BUFFER_PARTS

    def __call__(
        self,
        instance: Instance,
        budget: Budget,
        room: Optional[BufferRoom] = None,
        forbid: frozenset[Any] = frozenset(),
        below: Optional[float] = None,
        cap: Optional[int] = None,
    ) -> Schedule:
        moves, stats = fchs_schedule(
            instance,
            budget,
            self.fc,
            self.max_states,
            self.stay_weight,
            self.weight,
            below=below,
            cap=cap,
            beam=self.beam,
            forbid=forbid,
            accept=self.accept,
            room=room,
            parts=self.parts,
        )
        return Schedule(moves, max((m.end for m in moves), default=0), stats["lower_bound"], stats)

    def fast(self, weight: float = FALLBACK_WEIGHT) -> "FchsScheduler":
        return replace(self, weight=max(self.weight, weight), beam=None)


#: Weight of the MCHS search whose plan, timed by ``fc_schedule``, seeds the anytime mode's incumbent,
#: and the cap on its queue entries (it must leave the budget to FCHS).
SEED_WEIGHT, SEED_CAP = 1.25, 20_000

#: Widths of the beam searches that give FCHS its first incumbent, each below the plan of the one before
#: (:meth:`FchsPlanner._seed`). Measured on the fig7 instances (rho = 0.5, D = 0.3): width 64 finds
#: plans 4-10% above the root bound at n = 15 in under a second and 7-8% above it at n = 40 in 8-12 s,
#: below the plans of a minute of best-first search at both sizes.
BEAM_WIDTHS = (16, 64, 256)

#: A wider beam runs only if its estimated cost (the last beam's, times the ratio of the widths) is at
#: most this share of what is left of the budget: the rounds after it need the rest to prove a bound.
BEAM_SHARE = 0.25

#: The beams of the mode ``weight = W`` (``beam_widths`` left at None) and their share of the budget
#: left. There the plan must come within W of a bound that the search after the beams raises only
#: slowly at large n (1-2 % in 50 s at n = 30, fig7 instances), so a better plan is worth more of the
#: budget than a higher bound. Measured on the fig7 instances (rho = 0.5, D = 0.3) where the weight
#: 1.1 missed its factor with the default beams: at n = 30, width 256 (17-32 s of CPU) gave schedules
#: within 1.1 of the bound proved on 7 of 8 (width 64: 2); at n = 20 (seeds 1 and 3), width 1024
#: (22-32 s) did on both (width 256: on neither). The share is large because the widest beam runs
#: on an estimate from the narrower beam's time: with 60 % the estimate for n = 30 seed 13 fell at
#: the share's line, and the plan was proved within 1.1 when the beam ran and missed (1.108) when
#: it did not; with 80 %: 20/20 within 1.1 at n = 20 and 30 (benchmarks/README.md, "Weight 1.1
#: with 80 % of the budget left for the beams").
BOUNDED_BEAM_WIDTHS = (16, 64, 256, 1024)
BOUNDED_BEAM_SHARE = 0.8


@register
class FchsPlanner(LazyPlanner):
    """FCHS with lazy buffer allocation, the bi-directional fall-back, and the plan re-timed by ``fc_schedule``.

    The FC parameters are those of :class:`cdar.timing.FCParams` (given one by
    one, or as ``fc``); bad ones raise :class:`cdar.timing.TimingError` here,
    or when solving if they do not fit the instance (a handoff point out of
    reach). The plan is a ``clock="seconds"`` plan with ``meta.fc``;
    ``stats["fc_makespan"]`` is its FC makespan.

    Modes, the rounds of :meth:`~cdar.planners.lazy.LazyPlanner.rounds` with
    costs in FC seconds: exact (``weight = 1``: an incumbent search of weight
    1.25, a capped one of 1.1, then the exact search below the best);
    ``weight = W``: the search of weight W (after an incumbent search when W
    < 1.25, :meth:`rounds`), whose schedule's FC makespan is at most W times
    the search's proven lower bound, or at the time limit the best plan with
    the factor proved (``bound_factor``, then possibly above W); ``anytime``:
    decreasing weights down to exact, each below the best plan so far, which
    is seeded (``mchs_seed``) with the MCHS plan timed by ``fc_schedule``.
    Every mode first runs the beam searches of ``beam_widths`` (:meth:`_seed`),
    whose plan takes the place of the incumbent rounds (:meth:`_skip`);
    ``beam_widths=()`` leaves them out, None (the default) takes
    :data:`BEAM_WIDTHS`, or :data:`BOUNDED_BEAM_WIDTHS` with a larger share
    of the budget (:data:`BOUNDED_BEAM_SHARE`) in the mode ``weight = W``.
    ``buffer_parts``: the searches' buffer parts (:func:`fchs_search`; 0
    searches from the single root).

    Certificate (:meth:`_certify`): ``fc_lower_bound`` (seconds) is the
    largest bound a round proved on the optimum of FCHS's model (its
    repertoire with buffer travel to nominal poses; see the module
    docstring); ``bound_factor`` is the plan's FC makespan over it (None
    after the fall-back, whose plan is not the model's); ``model_optimal``
    whether the plan meets it; ``model_lower_bound`` (steps) is None;
    ``incumbent_source`` ``search`` or ``mchs_seed``.
    """

    name = "fchs"
    #: Left out of the run configuration, which gives its ``fc`` node whole: the FC parameters one by one.
    config_skip = ("speed", "t_grasp", "t_release", "t_handoff", "rest_margin", "handoff_point")

    def __init__(
        self,
        fc: Optional[FCParams] = None,
        stay_weights: tuple[Any, ...] = STAY_WEIGHTS,
        mchs_seed: bool = True,
        beam_widths: Optional[tuple[Any, ...]] = None,
        buffer_parts: int = BUFFER_PARTS,
        speed: float = DEFAULT_SPEED,
        t_grasp: Optional[float] = None,
        t_release: Optional[float] = None,
        t_handoff: Optional[float] = None,
        rest_margin: float = DEFAULT_REST_MARGIN,
        handoff_point: Optional[tuple[Any, ...]] = None,
        **options: Any,
    ):
        super().__init__(**options)  # the options of every lazy-pipeline planner (LazyPlanner)
        self.stay_weights = tuple(float(w) for w in stay_weights)
        if not self.stay_weights or min(self.stay_weights) < 0:
            raise ValueError(f"stay_weights must be a non-empty list of weights >= 0, got {stay_weights!r}")
        self.mchs_seed = bool(mchs_seed)
        if beam_widths is None:
            beam_widths = BOUNDED_BEAM_WIDTHS if self.bounded else BEAM_WIDTHS
        self.beam_widths = tuple(int(w) for w in beam_widths)
        self.beam_share = BOUNDED_BEAM_SHARE if self.bounded else BEAM_SHARE
        if any(w < 1 for w in self.beam_widths):
            raise PlannerError(f"beam_widths must be widths >= 1, got {beam_widths!r}")
        if isinstance(buffer_parts, bool) or not isinstance(buffer_parts, int) or buffer_parts < 0:
            raise PlannerError(f"buffer_parts must be a whole number >= 0, got {buffer_parts!r}")
        self.buffer_parts = buffer_parts
        if fc is None:
            fc = FCParams(
                speed=speed,
                t_grasp=t_grasp,
                t_release=t_release,
                t_handoff=t_handoff,
                rest_margin=rest_margin,
                handoff_point=None if handoff_point is None else tuple(handoff_point),
            )
        self.fc = fc

    @property
    def bounded(self) -> bool:
        """Whether this is the mode ``weight = W``: a plan proved within W, not the anytime mode."""
        return self.weight > 1.0 and not self.anytime

    def rounds(self) -> list[Any]:
        """The shared rounds, with an incumbent search of weight 1.25 before a weight below it.

        Focal search at a weight ``W`` near 1 takes only nodes within ``W``
        of the least f, and when the bound is more than ``W - 1`` below the
        optimum no goal is in reach until the search has raised it that far;
        the incumbent of the first round lets the search settle at the time
        limit (:func:`fchs_search`) with a plan and its proven factor. The
        anytime mode's round of :data:`~cdar.planners.lazy.IMPROVE_WEIGHT` is
        capped as the exact mode's is (:data:`~cdar.planners.lazy.IMPROVE_CAP`
        queue entries) and always run (:meth:`_skip`). With beams, the mode
        ``weight = W`` runs a focal round for a first plan only if the beams
        found none, then the exact search below the best, which stops as soon
        as the best is proved within W (``accept``, :meth:`scheduler`): it
        raises the bound faster than focal search of W, which takes only
        nodes within W of the least f (measured at n = 15: one minute raised
        it 6.3% against 1.7% for the round of 1.1).

        >>> FchsPlanner(weight=1.1).rounds(), FchsPlanner(weight=1.5, beam_widths=()).rounds()
        ([(1.25, None), (1.0, None)], [(1.5, None)])
        >>> FchsPlanner(anytime=True).rounds()
        [(2.0, None), (1.5, None), (1.25, None), (1.1, 20000), (1.0, None)]
        """
        rounds = super().rounds()
        if self.anytime:
            return [(w, IMPROVE_CAP if w == IMPROVE_WEIGHT else cap) for w, cap in rounds]
        if self.weight > 1.0 and self.beam_widths:
            return [(max(self.weight, INCUMBENT_WEIGHT), None), (1.0, None)]
        if 1.0 < self.weight < INCUMBENT_WEIGHT:
            return [(INCUMBENT_WEIGHT, None), *rounds]
        return rounds

    def _skip(self, weight: float, best: float, lower: Optional[float]) -> bool:
        """Whether to leave out the round of ``weight`` while a plan of FC makespan ``best`` is held.

        * Mode ``weight = W > 1``: every round once the plan is proved within
          W (``best <= W * lower``); with beams, also the focal round for a
          first plan (:meth:`rounds`), which the beams have given.
        * The capped round of :data:`~cdar.planners.lazy.IMPROVE_WEIGHT`
          always runs in the other modes: its better incumbent lets the exact
          search prune more (without it, 3 of 11 instances at n = 10 that had
          finished within 60 s did not), and in the anytime mode it found the
          plans that brought the mean factor at n = 15 from 1.126 to 1.074.
        * With ``beam_widths``, the other rounds of ``weight > 1`` are left
          out: they are there to find a first plan or a better one quickly,
          which the beams of the seed do better (at n = 15 and 40, plans
          below those of a minute of focal search within seconds).
        * Without beams, the anytime mode leaves out a focal round whose
          reach (weight times the bound) is below the best plan: it can end
          only with a plan within ``weight`` of the bound, so below the best
          it must first raise the bound, which the exact round, taking the
          least f first, does with fewer expansions (measured at n = 15: one
          minute of the round of 1.1 raised the bound 1.7%, of the exact
          round 6.3%).
        """
        if self.bounded:
            if lower is not None and best <= self.weight * lower:
                return True
            return bool(self.beam_widths) and weight > 1.0
        if weight == IMPROVE_WEIGHT:
            return False
        if self.beam_widths:
            return weight > 1.0
        return self.anytime and weight > 1.0 and lower is not None and weight * lower < best

    def scheduler(self, weight: float) -> FchsScheduler:
        """The search of ``weight``; in the mode ``weight = W`` it accepts an incumbent proved within W."""
        accept = self.weight if self.bounded else None
        return FchsScheduler(
            self.fc,
            self.max_states,
            stay_weight=self.stay_weights[0],
            weight=weight,
            accept=accept,
            parts=self.buffer_parts,
        )

    def _round(
        self,
        instance: Instance,
        budget: Budget,
        rng: np.random.Generator,
        weight: float,
        cap: Optional[int],
        below: Optional[float],
        fallback: bool,
        beam: Optional[int] = None,
    ) -> Outcome:
        """The search of ``weight`` with each stay weight in turn until its buffers are placed; the plan re-timed.

        Only the last stay weight's attempt may fall back (and only if
        ``fallback``). The outcome's ``fc_makespan`` is the re-timed plan's.
        ``beam``: the beam search of that width instead of the best-first
        search of ``weight``.
        """
        for attempt, stay_weight in enumerate(self.stay_weights, 1):
            last = attempt == len(self.stay_weights)
            schedule = replace(self.scheduler(weight), stay_weight=stay_weight, beam=beam)
            outcome = plan_lazily(
                instance,
                schedule,
                budget,
                rng,
                samples=self.buffer_samples,
                fallback=fallback and last,
                below=below,  # type: ignore[arg-type]  # FC seconds: FchsScheduler takes a float
                cap=cap,
            )
            if outcome.plan is not None or last:
                break
        outcome.stats.update(fchs_attempts=attempt, stay_weight=stay_weight, weight=weight)
        if outcome.plan is None:
            return outcome
        timed, makespan = fc_schedule(instance, outcome.plan, self.fc)
        return Outcome(timed, SUCCESS, "", {**outcome.stats, "fc_makespan": makespan})

    def _cost(self, outcome: Outcome) -> float:
        """The plan's FC makespan (seconds)."""
        return float(outcome.stats["fc_makespan"])

    def _seed(self, instance: Instance, budget: Budget, rng: np.random.Generator) -> Optional[Outcome]:
        """The first incumbent: the MCHS seed (:meth:`_mchs_seed`), then beam searches below the best so far.

        Each width of ``beam_widths`` in turn (:func:`~cdar.planners.beam.beam_search`
        in FCHS's model, buffers placed lazily, the plan re-timed) asks for a
        plan below the best; a wider beam runs only when its estimated cost
        fits the mode's share of the budget left (:data:`BEAM_SHARE`,
        :data:`BOUNDED_BEAM_SHARE`; :func:`_beam_fits`). A
        beam that reaches no plan, or whose buffers find no poses, leaves the
        best as it was; at the time limit (or the memory bound) the best so
        far is kept (without one the run stops with that status). ``stats["generated"]`` counts the successors
        of every search of the seed; ``stats["found_at"]`` is when the seed
        first held a plan (seconds into the budget).
        """
        best = self._mchs_seed(instance, budget, rng)
        generated = 0 if best is None else best.stats.get("generated") or 0
        found_at = None if best is None else budget.elapsed
        last: Optional[tuple[int, float, int]] = None  # the last beam's width, seconds and ticks
        for width in self.beam_widths:
            if last is not None and not _beam_fits(last, width, budget, self.beam_share):
                break
            t0, n0 = budget.elapsed, budget.nodes
            below = None if best is None else self._cost(best)
            try:
                out = self._round(instance, budget, rng, 1.0, None, below, False, beam=width)
            except SearchCapReached as exc:  # no plan below the best in this beam
                generated += exc.stats.get("generated") or 0
                last = (width, budget.elapsed - t0, budget.nodes - n0)
                continue
            except BudgetExceeded as exc:  # out of time or memory: the best so far, if any, is kept
                generated += exc.stats.get("generated") or 0
                if best is None:
                    exc.stats["generated"] = generated
                    raise
                break
            generated += out.stats.get("generated") or 0
            last = (width, budget.elapsed - t0, budget.nodes - n0)
            if out.plan is not None and (best is None or self._cost(out) < self._cost(best)):
                best = out
                found_at = budget.elapsed if found_at is None else found_at
                best.stats["incumbent_source"] = "search"
        if best is not None:
            best.stats.update(generated=generated, found_at=found_at)
        return best

    def _mchs_seed(self, instance: Instance, budget: Budget, rng: np.random.Generator) -> Optional[Outcome]:
        """In the anytime mode with ``mchs_seed``: the MCHS plan (weight :data:`SEED_WEIGHT`), timed by ``fc_schedule``.

        None when that search reaches its cap (:data:`SEED_CAP`), fails or
        finds no plan: the rounds then start without an incumbent.
        """
        if not (self.anytime and self.mchs_seed):
            return None
        from cdar.planners.mchs import StepScheduler

        try:
            out = plan_lazily(
                instance,
                StepScheduler(weight=SEED_WEIGHT, max_states=self.max_states),
                budget,
                rng,
                samples=self.buffer_samples,
                fallback=self.fallback,
                cap=SEED_CAP,
            )
        except (SearchCapReached, NoPlanExists):
            return None
        except BudgetExceeded as exc:  # its statistics are MCHS's (steps): none of them is this run's
            if exc.status == TIMEOUT:
                raise BudgetExceeded(exc.status, str(exc)) from None
            return None
        if out.plan is None:
            return None
        timed, makespan = fc_schedule(instance, out.plan, self.fc)
        stats = {
            "incumbent_source": "mchs_seed",
            "fc_makespan": makespan,
            "seed_fc_makespan": makespan,
            "fallback_used": out.stats.get("fallback_used"),
            "generated": out.stats.get("generated"),
            "repairs": out.stats.get("repairs"),
        }
        return Outcome(timed, SUCCESS, "", stats)

    def _certify(self, outcome: Outcome) -> Outcome:
        """The FC certificate: ``fc_lower_bound``, ``bound_factor``, ``model_optimal`` (see the class docstring)."""
        st = outcome.stats
        st["fc_lower_bound"] = lb = _fc_bound(st)
        if outcome.plan is None or lb is None:
            st.setdefault("model_optimal", None)
            st.setdefault("bound_factor", None)
            return outcome
        fc = float(st["fc_makespan"])
        in_model = not st.get("fallback_used") and not st.get("room_infeasible")
        st["model_optimal"] = optimal = bool(in_model and fc <= lb * (1.0 + 1e-9))
        st["bound_factor"] = (1.0 if optimal or lb <= 0 else fc / lb) if in_model else None
        return outcome

    def _plan(self, instance: Instance, budget: Budget) -> Outcome:
        self.fc.resolve(instance)  # a handoff point out of reach is bad input: say so before searching
        try:
            return super()._plan(instance, budget)
        except (BudgetExceeded, NoPlanExists) as exc:
            exc.stats["fc_lower_bound"] = _fc_bound(exc.stats)
            raise


def _beam_fits(last: tuple[int, float, int], width: int, budget: Budget, share: float = BEAM_SHARE) -> bool:
    """Whether a beam of ``width`` fits ``share`` of the budget left after ``last = (width, seconds, ticks)``.

    Its cost is estimated as the last beam's times the ratio of the widths
    (a layer's work grows with the width), in ticks against the node budget
    when there is one (so a run with ``max_nodes`` decides the same on every
    machine), and in seconds against the time left.

    >>> _beam_fits((16, 1.0, 500), 64, Budget(60.0, started=0.0, clock=lambda: 10.0))
    True
    >>> _beam_fits((16, 4.0, 500), 64, Budget(60.0, started=0.0, clock=lambda: 10.0))
    False
    >>> _beam_fits((16, 4.0, 500), 64, Budget(60.0, started=0.0, clock=lambda: 10.0), BOUNDED_BEAM_SHARE)
    True
    """
    ratio = width / last[0]
    if budget.max_nodes is not None:
        return last[2] * ratio <= share * (budget.max_nodes - budget.nodes)
    return last[1] * ratio <= share * budget.remaining


def _fc_bound(stats: dict[Any, Any]) -> Optional[float]:
    """The FC lower bound of a round's statistics, moved out of ``model_lower_bound`` (a column of steps)."""
    lb = stats.pop("model_lower_bound", None)
    stats["model_lower_bound"] = None
    if lb is None:
        lb = stats.get("fc_lower_bound")
    return None if lb is None else float(lb)
