"""Best-first search over arrangement states, shared by the MC schedulers.

:func:`astar` orders states by ``f = g + h`` with ties broken toward deeper
``g`` (with a consistent h this dives straight down the many equal-f paths
instead of widening them), detects duplicate states, charges one budget tick
per expansion and bounds the number of stored states.

The heuristic is evaluated incrementally: every object contributes a fixed
``(c0, c1, shared)`` triple for each status (Algorithm 1), so a step changes
the counts only by the moved objects' differences.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from itertools import count
from typing import TYPE_CHECKING, Any, Callable, Optional

from cdar.errors import PlannerError
from cdar.planners.actions import B0, Problem, S, State, Step
from cdar.planners.base import FAILURE, Budget, BudgetExceeded, NoPlanExists
from cdar.planners.bestfirst import (
    EXHAUSTED,
    collector_paused,
    free_search,
    memory_bound_reached,
    path_to,
    reserve_teardown,
)
from cdar.planners.heuristic import Counts, CyclePackingBound, HeuristicOfCounts, contribution_table, h_of_counts
from cdar.planners.operators import Child, OperatorTable, filtered_successors

if TYPE_CHECKING:
    from cdar.planners.room import BufferRoom, RoomKey

# Queue-entry kinds: a state as generated, its entry after the cycle bound raised its h, the
# entry of an expanded state standing for the children its partial expansion left out, and a
# child of a room search whose key (its free-pose masks) is not computed yet.
FRESH, REFINED, REINSERTED, UNBUILT = 0, 1, 2, 3

# A queue entry: (f, -g, objects in buffers, tie, key, kind, h). The key slot holds a search key,
# or for an UNBUILT entry what builds it: (parent key, step, next statuses, next counts, the
# parent's free-pose masks). Any,
# because which of the two it holds is told by the kind, which the type cannot tie to it.
_QueueEntry = tuple[float, int, int, int, Any, int, int]
# What builds an UNBUILT entry's key.
_Unbuilt = tuple["RoomKey", Step, State, Counts, dict[int, int]]


#: Queue entries a search may still take after its first rejected path (at least; as many as it took
#: to reach that path otherwise) before it returns that path for repair: a plateau with a placeable path
#: is usually searched within it, and a search whose paths all fail placement does not spend the budget.
AFTER_REJECTION_MIN_POPS = 2000
#: Expansions a room search remembers by statuses, g and h (each about ten children).
MEMO_SIZE = 200_000


@dataclass(frozen=True)
class SearchSetup:
    """What a search of one problem builds before its first expansion, for later searches of the same problem.

    ``ops``: the operator table (with the contribution table, ``ops.table``);
    ``cycle_bound``: the cycle-packing buffer bound, whose caches fill as
    states are met (both depend on the problem alone).

    >>> from cdar.catalog import load_instance_file
    >>> setup = SearchSetup.of(Problem.from_instance(load_instance_file("fig2_right")))
    >>> astar(setup.prob, Budget(10), cycle_bound=setup.cycle_bound, ops=setup.ops)[1]["lower_bound"]
    3
    """

    prob: Problem
    ops: OperatorTable
    cycle_bound: CyclePackingBound

    @classmethod
    def of(cls, prob: Problem) -> "SearchSetup":
        return cls(prob, OperatorTable(prob, contribution_table(prob)), CyclePackingBound(prob))


class SearchCapReached(BudgetExceeded):
    """A search stopped at its own cap (``max_pops``), not at the planner's budget."""

    def __init__(self, message: str):
        super().__init__(FAILURE, message)


@collector_paused()
def astar(
    prob: Problem,
    budget: Budget,
    start: Optional[State] = None,
    goal: Optional[State] = None,
    h_counts: HeuristicOfCounts = h_of_counts,
    max_states: int = 2_000_000,
    cycle_bound: Optional[Callable[[State], int]] = None,
    partial: bool = True,
    room: Optional[BufferRoom] = None,
    forbid: frozenset[tuple[int, int]] = frozenset(),
    weight: float = 1.0,
    below: Optional[int] = None,
    select: bool = True,
    max_pops: Optional[int] = None,
    accept: Optional[Callable[[list[Step]], bool]] = None,
    max_rejected: int = 32,
    ops: Optional[OperatorTable] = None,
) -> tuple[list[Step], dict[str, int]]:
    """A* (weighted when ``weight > 1``) from ``start`` to ``goal`` over :func:`~cdar.planners.actions.successors`.

    Returns ``(steps, stats)`` with ``steps`` the list of steps of a path to
    the goal and stats ``{"expanded", "generated", "h_start", "lower_bound"}``.
    With ``weight = 1`` and a consistent ``h_counts`` the path is optimal in
    the action model (and under ``room`` and ``forbid``, below); with
    ``weight = w`` (priority ``g + w h``) it is at most ``w`` times optimal.
    ``lower_bound`` is a proven lower bound on that optimum: the path's
    length for ``weight = 1``, else the larger of the root bound and the
    length divided by ``w`` (rounded up: lengths are integers).

    Raises :class:`BudgetExceeded` when the budget runs out (the time that
    freeing the stored states will take held back from its limit:
    :func:`~cdar.planners.bestfirst.reserve_teardown`) or more than
    ``max_states`` states are stored (with ``weight = 1`` its
    ``stats["lower_bound"]`` is what the search had proved: the f of the last
    queue entry taken, every entry after it being at least as large, or
    ``below``), and :class:`NoPlanExists` when the model has no path (every
    state expanded).

    ``room`` (a :class:`~cdar.planners.room.BufferRoom`): a successor is
    generated only if every object it has in a buffer keeps a free grid
    pose for its whole stay so far; states are keyed by their statuses and
    those free-pose masks, computed when a child's entry reaches the front
    of the queue (most children never do). ``forbid``: ``(object, buffer class)`` pairs
    whose buffer moves are not generated. ``below``: only paths shorter
    than ``below`` steps are sought (an incumbent's length).
    ``max_pops``: a cap on the queue entries this search takes up (expanded
    or discarded), beyond which it raises :class:`SearchCapReached` (the
    pipeline caps its repairs so); ``stats["pops"]`` counts them.
    ``accept(steps)`` (room searches only): a path to the goal is returned
    only if it accepts it (the pipeline's joint buffer placement); a
    rejected path is a dead end and the search goes on, so paths of the same
    length through other states are tried next (the goal is never a
    duplicate). ``stats["rejected"]`` counts them, and ``lower_bound`` stays
    the length of the first path reached (the model's optimum, which the
    room tests alone define). After ``max_rejected`` rejections, once the
    search has taken as many queue entries again as it had when it reached
    the first rejected path (at least :data:`AFTER_REJECTION_MIN_POPS`), or
    when nothing else is left, the first rejected path is returned
    (``stats["accepted"]`` False) for the pipeline to repair.

    ``cycle_bound(state)``, if given, is a lower bound on the extra (buffer)
    actions the state still needs; it raises h when a state reaches the front
    of the queue (lazily: it costs more than the incremental counts). A bound
    with a ``family(state)`` method (:class:`~cdar.planners.heuristic.CyclePackingBound`)
    also gives every child a cheap bound from its parent's counted sets, so a
    child is kept, or left out, by its f with that bound. Every child's h is
    at least its parent's less one (pathmax: h* drops by at most a step's
    cost). States are re-opened when reached more cheaply, so admissible
    bounds keep the result optimal even where the refined h is not consistent.

    ``partial`` (default): *partial expansion* (Yoshizumi, Miura and Ishida,
    "A* with Partial Expansion for Large Branching Factor Problems", AAAI
    2000). An expansion at f stores only the successors whose f is at most f
    and puts the state back in the queue at the least f of the others, which
    it generates again (and stores those at that f) only if the search gets
    there. A step has about a hundred successors in a dense scene and most of
    them have a larger f; they are what filled the memory bound. The result is
    the same optimum: every successor is still stored before any state of its
    f is expanded past the parent's re-insertion.

    ``select`` (default): the successors at f are enumerated by operator
    selection (:class:`~cdar.planners.operators.OperatorTable`; ``ops``, if
    given, is ``prob``'s, built by an earlier search), which builds
    only the kept next states; ``select=False`` filters
    :func:`~cdar.planners.actions.successors` instead. Both expand the same
    states in the same order and return the same path (the tests check it);
    ``generated`` counts the next states built.

    Ties on f (most pops happen on the last level, f = T*) go to the deeper
    g, then to fewer objects in buffers (shorter stays are easier to place),
    then to the entry pushed last (last-in-first-out: Asai and Fukunaga,
    "Tie-Breaking Strategies for Cost-Optimal Best First Search", JAIR 2017).
    """
    n = prob.n
    start = prob.start_state() if start is None else start
    goal = prob.goal_state() if goal is None else goal
    if ops is not None and ops.prob is not prob:
        raise PlannerError("the operator table passed to astar is of another problem")
    table = contribution_table(prob) if ops is None else ops.table
    if select and ops is None:
        ops = OperatorTable(prob, table)
    counts0 = [0, 0, 0]
    for i, st in enumerate(start):
        for k in range(3):
            counts0[k] += table[i][st][k]
    h0 = h_counts(*counts0)
    w = float(weight)
    if w < 1:
        raise PlannerError(f"search weight {weight} must be >= 1")
    root = start if room is None else room.root(start)
    if root is None:
        raise NoPlanExists("a buffered object of the start state has no free pose")
    # Queue order: f, then deeper g, then fewer objects in buffers (shorter buffer stays are
    # easier to allocate), then the latest entry first: on the f = T* plateau the search then
    # backtracks from a dead end to its nearest alternative, depth-first, rather than widening
    # every level (median plan time at n = 20, D = 0.4, 20 seeds: half that of first-in-first-out).
    # ``kind`` marks entries whose h already includes the cycle bound (REFINED, REINSERTED), which is
    # evaluated only when an entry reaches the front.
    nbuf0 = sum(1 for st in start if st >= B0)
    tie = count(0, -1)
    open_heap: list[_QueueEntry] = [(w * h0, 0, nbuf0, next(tie), root, FRESH, h0)]
    best_g: dict[RoomKey, int] = {root: 0}
    counts_of: dict[RoomKey, Counts] = {root: (counts0[0], counts0[1], counts0[2])}
    parent: dict[RoomKey, Optional[tuple[RoomKey, Step]]] = {root: None}
    # statuses -> [(g, free-pose masks)] of the stored states with buffered objects
    front: dict[State, list[tuple[int, tuple[int, ...]]]] = {}
    expanded = generated = pops = taken = 0
    family: Optional[Callable[[State], tuple[int, dict[int, int]]]] = getattr(cycle_bound, "family", None)

    def build(entry: _Unbuilt, g: int) -> Optional[RoomKey]:
        # A child of a room search is keyed by its free-pose masks, which cost more to compute than
        # the rest of the child: they are computed when its entry reaches the front (most never do).
        pkey, step, nxt, cn, masks = entry
        key = room.step(pkey, step, nxt, masks)  # type: ignore[union-attr]  # UNBUILT entries: room searches only
        if key is None:
            return None  # a buffered object would have no pose left for its stay
        if len(key) > n:
            # Same statuses, no more steps and every buffered object's free set at least as large
            # (the same key among them): every continuation of this state is one of that state too.
            ms = key[n:]
            statuses = key[:n]
            entries = front.get(statuses)
            if entries is None:
                front[statuses] = [(g, ms)]
            else:
                for g0, m0 in entries:
                    if g0 <= g:
                        for a, b in zip(m0, ms):
                            if a & b != b:
                                break
                        else:
                            return None
                entries.append((g, ms))
        else:
            old = best_g.get(key)
            if old is not None and old <= g:
                return None
        best_g[key] = g
        counts_of[key] = cn
        parent[key] = (pkey, step)
        return key

    def expand(
        state: State, key: Any, g1: int, h_known: int, bound: float, nbuf: int
    ) -> tuple[list[tuple[float, int, Step, State, Counts, int]], float, int]:
        # The children of an expanded state kept at ``bound``: (f, objects in buffers, step, next
        # statuses, counts, h); the least f of those left out; the next states built.
        c = counts_of[key]
        # Pathmax: a child's h is at least its parent's less one step (h* drops by at most the step's
        # cost). Without it every child of a state whose cycle bound raised its h looks better than
        # its parent until its own bound is computed, and weighted searches paid that for each one.
        h_floor = h_known - 1
        # The parent's counted cycle sets give each child a cheap bound (the sets its step leaves
        # whole), so the children kept are those whose f with that bound stays at the level.
        extra: Optional[int]
        owner: Optional[dict[int, int]]
        extra, owner = family(state) if family is not None and state != goal else (None, None)

        def priority(h1: int) -> float:
            return math.inf if g1 + h1 >= limit else g1 + w * h1  # inf: cannot beat ``below``

        def f_of(c0: int, c1: int, cs: int) -> float:
            return priority(max(h_counts(c0, c1, cs), h_floor))

        kept: list[Child]
        if select:
            # ops: built when select
            kept, later = ops.select(state, c, bound, f_of, budget.check_time)  # type: ignore[union-attr]
            built = len(kept)
        else:
            kept, later, built = filtered_successors(prob, state, table, c, bound, f_of, budget.check_time)
        children = []
        for k, (step, nxt, cn) in enumerate(kept):
            if not k & 255:
                budget.check_time()
            if forbid and any((m.object, m.dst) in forbid for m in step):
                continue
            if owner is not None:
                hit = {owner.get(m.object, -1) for m in step if m.src == S}
                hit.discard(-1)
                # extra: an int whenever owner is a dict
                h1 = max(h_counts(*cn, extra=extra - len(hit)), h_floor)  # type: ignore[operator]
                f1 = priority(h1)
                if f1 > bound:
                    later = min(later, f1)
                    continue
            else:
                h1 = max(h_counts(*cn), h_floor)
                f1 = priority(h1)
            if f1 == math.inf:
                continue
            nb = nbuf
            for m in step:
                nb += (m.dst >= B0) - (m.src >= B0)
            children.append((f1, nb, step, nxt, cn, h1))
        return children, later, built

    memo: dict[tuple[State, int, int, float], tuple[list[Any], float]] = {}
    extra_of: dict[State, int] = {}  # cycle_bound by statuses (a room search meets them with many masks)

    rejected = 0
    first_goal: Optional[int] = None  # the length of the first path to the goal, rejected or not: a path of the model
    first_path: Optional[list[Step]] = None  # the first rejected path

    def found(steps: list[Step]) -> dict[str, int]:
        # The first path reached is the model's optimum (weight 1) or within ``w`` of it.
        first = len(steps) if first_goal is None else first_goal
        bound = first if w == 1 else max(h0, math.ceil(first / w - 1e-9))
        return {
            "expanded": expanded,
            "generated": generated,
            "pops": pops,
            "h_start": h0,
            "lower_bound": bound,
            "rejected": rejected,
            "accepted": steps is not first_path,
        }

    def reject(steps: list[Step]) -> Optional[list[Step]]:
        # A dead end unless the rejections are used up: then the first one is the answer.
        nonlocal first_goal, first_path, rejected
        if first_path is None:
            first_goal, first_path = len(steps), steps
            give_up[0] = pops + max(AFTER_REJECTION_MIN_POPS, pops)
        rejected += 1
        return first_path if rejected >= max_rejected else None

    give_up = [math.inf]  # the pops after which the first rejected path is returned

    limit = math.inf if below is None else below  # paths must have g < limit
    level = 0.0  # the f of the last entry taken: with weight 1, no path of the model is shorter
    progress = budget.progress  # read by the budget's heartbeat
    state: State
    later: float
    try:
        while open_heap:
            f, neg_g, nbuf, _, key, kind, h_known = heapq.heappop(open_heap)
            level = progress["f"] = f
            g = -neg_g
            taken += 1
            if not taken & 63:
                budget.check_time()  # entries discarded without an expansion (room, refined bounds) tick nothing
            if kind == UNBUILT:
                if accept is not None and key[2] == goal:
                    # Every path to the goal is its own candidate: the goal is not deduplicated.
                    if room.step(key[0], key[1], key[2], key[4]) is None:  # type: ignore[union-attr]  # a room search
                        continue
                    steps = path_to(parent, key[0])
                    steps.append(key[1])
                    if accept(steps):
                        return steps, found(steps)
                    if reject(steps) is not None:
                        return first_path, found(first_path)  # type: ignore[arg-type,return-value]  # reject set it
                    continue
                key = build(key, g)
                if key is None:
                    continue
                kind = FRESH
            elif g > best_g[key]:
                continue  # a stale entry: the state was reached more cheaply since
            pops += 1
            if pops > give_up[0]:
                return first_path, found(first_path)  # type: ignore[return-value,arg-type]  # set with give_up
            if max_pops is not None and pops > max_pops:
                raise SearchCapReached(f"search cap of {max_pops} queue entries reached")
            state = key[:n] if room is not None else key
            if room is not None and len(key) > n + 1 and kind == FRESH:
                link = parent[key]  # None at the root, whose buffers are all tested
                if not room.resting_ok(key, None if link is None else link[0]):
                    continue  # its resting buffers cannot all be placed apart (tested here, not when generated)
            if cycle_bound and kind == FRESH and state != goal:
                more = extra_of.get(state)
                if more is None:
                    more = extra_of[state] = cycle_bound(state)
                h_ref = max(h_counts(*counts_of[key], extra=more), h_known)
                if g + h_ref >= limit:
                    continue
                if g + w * h_ref > f:
                    heapq.heappush(open_heap, (g + w * h_ref, neg_g, nbuf, next(tie), key, REFINED, h_ref))
                    continue
                h_known = h_ref
            if state == goal:
                steps = path_to(parent, key)
                if accept is None or accept(steps):
                    return steps, found(steps)
                if reject(steps) is not None:
                    return first_path, found(first_path)  # type: ignore[arg-type,return-value]  # reject set it
                continue
            budget.tick()
            expanded += 1

            g1 = g + 1
            bound = f if partial else math.inf
            # A room search expands one status vector once per set of free-pose masks it is reached
            # with; its children's statuses, counts and f follow from the statuses, g and h alone.
            memo_key = (state, g, h_known, bound) if room is not None else None
            hit_children = memo.get(memo_key) if memo_key is not None else None
            if hit_children is not None:
                children, later = hit_children
            else:
                children, later, built = expand(state, key, g1, h_known, bound, nbuf)
                generated += built
                if memo_key is not None and len(memo) < MEMO_SIZE:
                    memo[memo_key] = (children, later)
            if room is not None:
                masks = room.masks(key) if len(key) > n else {}  # every child's step starts from them
                for f1, nb, step, nxt, cn, h1 in children:
                    heapq.heappush(open_heap, (f1, -g1, nb, next(tie), (key, step, nxt, cn, masks), UNBUILT, h1))
            else:
                for f1, nb, step, nxt, cn, h1 in children:
                    old = best_g.get(nxt)
                    if old is not None and old <= g1:
                        continue
                    best_g[nxt] = g1
                    counts_of[nxt] = cn
                    parent[nxt] = (key, step)
                    heapq.heappush(open_heap, (f1, -g1, nb, next(tie), nxt, FRESH, h1))
            if later < math.inf:  # come back for the left-out successors if the search reaches their f
                heapq.heappush(open_heap, (later, neg_g, nbuf, next(tie), key, REINSERTED, h_known))
            if len(best_g) > max_states:
                raise memory_bound_reached(max_states, expanded)
            reserve_teardown(budget, len(best_g))
    except BudgetExceeded as exc:
        if w == 1:  # what the search proved before it stopped: paths below ``level`` (or ``below``) are none
            proved = min(level, limit, math.inf if first_goal is None else first_goal)
            exc.stats.setdefault("lower_bound", max(h0, int(proved)))
        raise
    finally:
        free_search(budget, open_heap, best_g, counts_of, parent, front, memo, extra_of)
    if first_path is not None:
        return first_path, found(first_path)
    raise NoPlanExists(EXHAUSTED)
