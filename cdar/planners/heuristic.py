"""Algorithm 1 of the paper (the manipulation-cost heuristic of MCHS) and the cycle bounds added to it.

Algorithm 1
    For every object not at its goal, the arms reaching both its current pose
    (read from its status) and its goal decide who must pay one action
    (:func:`contribution`): both arms -> a shared cost; one arm -> that arm's
    exclusive cost; no arm -> a handoff or relay, one action of each arm. Then

        h = (c0 + c1 + shared) / 2   if |c0 - c1| <= shared   (the shared cost balances the arms)
        h = max(c0, c1)              otherwise                 (the busier arm bounds the rest)

    which equals ``max(c0, c1, (c0 + c1 + shared) / 2)``; :func:`h_of_counts`
    computes its ceiling, with ``extra`` actions that either arm may take
    added to the sum. One step lowers any arm's count by at most one and the
    sum by at most two, so h is consistent (Prop. IV.1).

Cycle bounds
    A set of objects at their starts that is strongly connected in the
    dependency graph (arc i -> j: j's start overlaps i's goal) and is *costly*
    (:func:`forces_buffer`) costs one action beyond Algorithm 1's count.
    :class:`BufferBound` adds one per costly strongly connected component;
    :class:`CyclePackingBound` adds one per cycle of a packing of
    vertex-disjoint costly cycles, which is never less. :func:`mc_lower_bound`
    is Algorithm 1 plus the packing at the start of an instance.

Why the bounds hold, for every step plan of the format
    Take a plan from a state (time 0) in which every arm of every action is
    busy for at least one step (a handoff's exchange span ``[a, b]`` has
    ``b > start`` and ``a < end``; always so without one). An *arm-step* is a
    pair (arm, unit interval ``[t, t+1)``) in which the arm is busy; busy
    intervals of one arm are disjoint, so each arm-step belongs to one action
    and one object, and a plan of makespan T has at most T arm-steps per arm.

    1. Each object o not at its goal gets at least the arm-steps Algorithm 1
       charges it. Its last action sets it down at its goal by an arm reaching
       the goal; its first lifts it from its pose by an arm reaching that pose.
       If only arm k reaches both, one of these two arms is k (``(1, 0, 0)``
       for k = 0). If no arm reaches both, the lifter is one arm and the
       setter the other: one arm-step of each (``(1, 1, 0)``). Otherwise some
       action and some arm (``(0, 0, 1)``).
    2. Let Z be a costly cycle of objects at their starts (or any costly
       strongly connected set). Let t* be the first instant at which an object
       of Z is set down at its goal and X the objects of Z set down at their
       goals at t*. Every blocker y in Z of an x in X must be lifted before
       t*: set-downs at an instant precede its lifts, so a blocker lifted at
       t* would still rest on x's goal, and one set back at its start by t*
       would rest there or collide with x at the same instant. If X held every
       Z-blocker of its members, X would be closed under Z's arcs, so X = Z.
       An arm sets down at most one object per instant (its busy intervals
       ending at t* would overlap), so ``|X| <= 2``: impossible for
       ``|Z| >= 3``. For ``|Z| = 2``, X = Z means both objects set down at
       t*, lifted before t*, by the two arms; if both actions are single
       steps neither is a handoff (it would hold both arms in
       ``[t* - 1, t*)``), so they are two pick-n-places, each arm reaching its
       object's start and goal: a coordinated swap, which a costly 2-cycle
       does not allow; otherwise one of them spans two steps or is not its
       object's first action, and that object takes the extra below. So some
       y in Z, lifted before t*, is not at its goal at t*. Either y rests at
       t* at a pose other than its start and its goal, and needs a second
       action (two arm-steps where Algorithm 1 charges one), or y is held
       across t* by an action spanning at least two steps (a pick-n-place: two
       arm-steps of its arm; a handoff on ``[s, e)`` with exchange ``[a, b]``:
       ``(b - s) + (e - a) >= e - s >= 2`` arm-steps). Either way y has one
       arm-step more than Algorithm 1 charges, provided Algorithm 1 charges y
       a single one, i.e. y does not have to cross between the arms. A
       crossing y is charged two, and a relay through a pose both arms reach,
       or a handoff held across t* and passed over mid-air (giver busy
       ``[s, t*)``, receiver ``[t*, e)``), uses exactly two; so cycles with a
       crossing object are not counted.
    3. Disjoint cycles give distinct objects y, so with ``extra`` cycles the
       two arms have at least ``c0 + c1 + shared + extra`` arm-steps, arm k
       at least ``c_k``; with ``T >= arm-steps of either arm`` and
       ``2T >= their sum``, ``T >= max(c0, c1, ceil((c0 + c1 + shared + extra) / 2))``.

    The search's repertoire (:mod:`cdar.planners.actions`) has one-step
    actions only, and a relay only through the shared strip ``BS``, so there a
    crossing object in a cycle costs an extra action unless a shared strip
    exists: :class:`BufferBound` and :class:`CyclePackingBound` count such
    cycles when ``prob.shared`` is false (valid for the search's optimum).

Every plan the validator accepts
    The format also accepts a handoff whose exchange span ``[start, start]``
    keeps its giver busy for no time (or ``[end, end]``, its receiver), so an
    arm may touch an object without an arm-step and Algorithm 1's per-arm
    counts do not bound every plan. What still holds: every arm is busy on
    ``[start, b) U [a, end)``, which covers ``[start, end)`` since ``a <= b``,
    so each action has at least ``end - start >= 1`` arm-steps, and at every
    instant at most two objects are in the air. So each object not at its
    goal has at least one arm-step, and in step 2 above ``|X| <= 2`` still
    holds (each x in X is in the air over ``[t* - 1, t*)``), while the extra
    arm-step of y holds whatever y's reach (a second action, or an action of
    ``>= 2`` steps, against the one arm-step charged). Hence, with ``m``
    objects not at their goals and ``P`` vertex-disjoint cycles of length
    ``>= 3`` among those at their starts (2-cycles and crossing objects are
    not excluded then: any pair may be in the air at once),
    ``T >= ceil((m + P) / 2)``: :func:`mc_lower_bound`, with
    ``CyclePackingBound(prob, every_plan=True)`` for P.

Example
-------
>>> from cdar.planners.actions import Problem, S
>>> from cdar.model import Instance, strip_reach
>>> inst = Instance(1.0, 0.6, 0.05, strip_reach(1.0, 0.3), start=[[0.44, 0.3], [0.56, 0.3], [0.15, 0.3]],
...                 goal=[[0.56, 0.33], [0.44, 0.27], [0.85, 0.3]])
>>> mc_heuristic(Problem.from_instance(inst), (S, S, S))   # Fig. 2 [Left]: h = 2
2
"""

from __future__ import annotations

from typing import Iterable, Mapping, Optional, Protocol, Sequence

from cdar.model import ARM0, ARM1, BOTH, Instance
from cdar.planners.actions import G, Problem, S, State

#: Algorithm 1's ``(c0, c1, shared)`` counts: arm 0's, arm 1's and the shared cost.
Counts = tuple[int, int, int]
#: ``table[i][status]``: object i's :data:`Counts` share in each of the five statuses (:func:`contribution_table`).
ContributionTable = tuple[tuple[Counts, ...], ...]


class HeuristicOfCounts(Protocol):
    """A heuristic of the counts, as :func:`h_of_counts`: ``extra`` actions either arm may take are added."""

    def __call__(self, c0: int, c1: int, shared: int, extra: int = 0) -> int: ...


_SHARE: dict[int, Counts] = {BOTH: (0, 0, 1), ARM0: (1, 0, 0), ARM1: (0, 1, 0)}


# -- Algorithm 1 -------------------------------------------------------------------------
def contribution(prob: Problem, i: int, status: int) -> Counts:
    """Object ``i``'s ``(c0, c1, shared)`` share of Algorithm 1's costs in ``status``.

    >>> from cdar.planners.actions import Problem, B1
    >>> prob = Problem(n=1, start_mask=(ARM0,), goal_mask=(BOTH,), blockers=((),), blocking=((),), shared=True)
    >>> contribution(prob, 0, S), contribution(prob, 0, B1), contribution(prob, 0, G)
    ((1, 0, 0), (0, 1, 0), (0, 0, 0))
    """
    if status == G:
        return (0, 0, 0)
    return _SHARE.get(prob.status_mask(i, status) & prob.goal_mask[i], (1, 1, 0))


def contribution_table(prob: Problem) -> ContributionTable:
    """``table[i][status]`` = :func:`contribution` of object i in each of the five statuses.

    The search keeps the counts of a state and updates them by the moved
    objects' rows, so a step costs a few additions.
    """
    return tuple(tuple(contribution(prob, i, st) for st in range(5)) for i in range(prob.n))


def h_of_counts(c0: int, c1: int, shared: int, extra: int = 0) -> int:
    """``ceil`` of Algorithm 1's value for the counts, plus ``extra`` actions either arm may take.

    ``max(c0, c1, ceil((c0 + c1 + shared + extra) / 2))``; with ``extra = 0``
    this is exactly Algorithm 1 (its two branches are the two sides of the max).

    >>> h_of_counts(3, 1, 1), h_of_counts(2, 1, 2), h_of_counts(2, 1, 2, extra=2)
    (3, 3, 4)
    """
    return max(c0, c1, (c0 + c1 + shared + extra + 1) // 2)


def cost_counts(prob: Problem, state: State) -> Counts:
    """``(c0, c1, shared)`` of Algorithm 1 for ``state``: the sum of its objects' :func:`contribution`."""
    c0 = c1 = shared = 0
    for i, st in enumerate(state):
        a, b, s = contribution(prob, i, st)
        c0 += a
        c1 += b
        shared += s
    return c0, c1, shared


def mc_heuristic(prob: Problem, state: State) -> int:
    """``ceil(h(state))`` of Algorithm 1: ``h_of_counts(*cost_counts(prob, state))``."""
    return h_of_counts(*cost_counts(prob, state))


# -- the buffer-forcing rule ---------------------------------------------------------------
def crossing_objects(prob: Problem) -> tuple[bool, ...]:
    """``out[i]``: whether no arm reaches both object i's start and goal (it must cross between the arms)."""
    return tuple(not (prob.start_mask[i] & prob.goal_mask[i]) for i in range(prob.n))


def swappable(prob: Problem, a: int, b: int) -> bool:
    """Whether a coordinated swap can exchange objects ``a`` and ``b``: one arm reaches start and goal of each.

    >>> from cdar.planners.actions import Problem
    >>> p = Problem(n=2, start_mask=(ARM0, BOTH), goal_mask=(BOTH, ARM0), blockers=((1,), (0,)),
    ...             blocking=((1,), (0,)), shared=True)
    >>> swappable(p, 0, 1)   # both need arm 0
    False
    """
    if len(prob.arms) < 2:
        return False
    fa = prob.start_mask[a] & prob.goal_mask[a]
    fb = prob.start_mask[b] & prob.goal_mask[b]
    return bool((fa & ARM0 and fb & ARM1) or (fa & ARM1 and fb & ARM0))


def forces_buffer(
    prob: Problem, objects: Sequence[int], crossing_free: bool, crossing: Optional[Sequence[bool]] = None
) -> bool:
    """The rule: whether a strongly connected set of objects at their starts costs an extra action.

    Three or more objects do, and a 2-cycle does unless a coordinated swap
    breaks it (:func:`swappable`); with ``crossing_free`` a set with an object
    that must cross between the arms does not (its relay is the extra action,
    and Algorithm 1 already pays for it). ``crossing`` is
    :func:`crossing_objects`, if the caller has it. See the module docstring
    for why.

    >>> from cdar.planners.actions import Problem
    >>> p = Problem(n=3, start_mask=(ARM0, ARM1, ARM0), goal_mask=(ARM0, ARM1, ARM1),
    ...             blockers=((1,), (0,), ()), blocking=((1,), (0,), ()), shared=True)
    >>> forces_buffer(p, (0, 1), True), forces_buffer(p, (0, 1, 2), True), forces_buffer(p, (0, 1, 2), False)
    (False, False, True)
    """
    if len(objects) < 2:
        return False
    if crossing_free:
        crossing = crossing_objects(prob) if crossing is None else crossing
        if any(crossing[i] for i in objects):
            return False
    if len(objects) == 2:
        return not swappable(prob, *objects)
    return True


def buffer_components(
    prob: Problem, nodes: Iterable[int], crossing_free: bool, crossing: Optional[Sequence[bool]] = None
) -> list[tuple[int, ...]]:
    """The strongly connected components among ``nodes`` (objects at their starts) that :func:`forces_buffer`.

    Each as a sorted tuple.

    >>> from cdar.planners.actions import Problem
    >>> p = Problem(n=4, start_mask=(ARM0,) * 4, goal_mask=(ARM0,) * 4,
    ...             blockers=((1,), (2,), (0,), ()), blocking=((2,), (0,), (1,), ()), shared=False)
    >>> buffer_components(p, [0, 1, 2, 3], crossing_free=False), buffer_components(p, [0, 1, 3], crossing_free=False)
    ([(0, 1, 2)], [])
    """
    live = set(nodes)
    adj = {i: [j for j in prob.blockers[i] if j in live] for i in live}
    return [
        tuple(sorted(c))
        for c in strongly_connected(sorted(live), adj)
        if forces_buffer(prob, c, crossing_free, crossing)
    ]


def strongly_connected(nodes: Iterable[int], adj: Mapping[int, Sequence[int]]) -> list[list[int]]:
    """Strongly connected components (iterative Tarjan) of the graph ``adj`` on ``nodes``.

    >>> sorted(map(sorted, strongly_connected([0, 1, 2, 3], {0: [1], 1: [0, 2], 2: [3], 3: [2]})))
    [[0, 1], [2, 3]]
    """
    index: dict[int, int]
    low: dict[int, int]
    on_stack: set[int]
    stack: list[int]
    out: list[list[int]]
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work = [(root, 0)]
        while work:
            v, pi = work.pop()
            if pi == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on_stack.add(v)
            recurse = False
            nbrs = adj[v]
            for k in range(pi, len(nbrs)):
                w = nbrs[k]
                if w not in index:
                    work.append((v, k + 1))
                    work.append((w, 0))
                    recurse = True
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            if recurse:
                continue
            if low[v] == index[v]:
                comp: list[int] = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                out.append(comp)
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
    return out


def _bits(mask: int) -> list[int]:
    out: list[int] = []
    while mask:
        low = mask & -mask
        out.append(low.bit_length() - 1)
        mask ^= low
    return out


def _state_key(state: State) -> int:
    key = 0
    for i, st in enumerate(state):
        if st == S:
            key |= 1 << i
    return key


# -- the bounds ----------------------------------------------------------------------------
class BufferBound:
    """Extra actions a state still needs: one per costly strongly connected component of objects at S.

    The components of the dependency graph among the objects still at their
    starts that :func:`forces_buffer` (crossing objects are free when a shared
    strip exists); components are vertex-disjoint, so their counts add up.
    Only the cyclic components of the whole dependency graph are examined,
    each restricted to its objects still at their starts; results are cached
    by that set, which is all a component's count depends on.

    >>> from cdar.catalog import load_instance_file
    >>> from cdar.planners.actions import Problem
    >>> prob = Problem.from_instance(load_instance_file("fig2_right"))
    >>> BufferBound(prob)(prob.start_state())   # a swappable 2-cycle and a 3-cycle
    1
    """

    def __init__(self, prob: Problem):
        self.prob = prob
        self.cache: dict[int, int] = {}  # a cyclic component's objects at S -> its count
        self.crossing = crossing_objects(prob)
        everyone = list(range(prob.n))
        comps = strongly_connected(everyone, {i: list(prob.blockers[i]) for i in everyone})
        # A component of a subgraph lies inside one component of the whole graph, and most
        # objects of a scene are in no cycle: only the whole graph's cyclic components matter.
        self.components = [sum(1 << i for i in c) for c in comps if len(c) >= 2]

    def __call__(self, state: State) -> int:
        key = _state_key(state)
        extra = 0
        cache = self.cache
        for mask in self.components:
            sub = key & mask
            hit = cache.get(sub)
            if hit is None:
                hit = cache[sub] = len(buffer_components(self.prob, _bits(sub), self.prob.shared, self.crossing))
            extra += hit
        return extra


class CyclePackingBound:
    """Extra actions a state still needs: a packing of vertex-disjoint costly cycles among the objects at S.

    ``bound(state)`` counts, inside each strongly connected component of the
    objects still at their starts, vertex-disjoint *costly* cycles (length
    >= 3, or a 2-cycle no coordinated swap breaks; none through a crossing
    object when a shared strip exists, or at all with ``every_plan``), plus
    one for each costly component of what the packing leaves: each is a
    disjoint costly strongly connected set, and each costs one action beyond
    Algorithm 1 (module docstring). Every costly component of the state
    either holds a packed cycle or is left whole, so the value is at least
    :class:`BufferBound`'s. Use it as ``h_of_counts(c0, c1, cs, extra=bound(state))``.

    ``every_plan``: count only cycles of length >= 3, through crossing objects
    too: the packing of :func:`mc_lower_bound`, for every plan of the format
    (module docstring); it is not meant to be added to Algorithm 1.
    ``crossing_free``: whether sets through a crossing object are left out
    (default: when a shared strip exists and not ``every_plan``); FCHS's FC
    bound counts them (``False``), as it charges a relay's buffer path itself.

    How: objects never return to their starts, so every cycle of a state is a
    cycle of the start's graph. At construction a pool of short costly cycles
    of each cyclic component is listed (every costly 2-cycle, the simple
    cycles of length 3 and 4 up to a cap, and a shortest cycle of length >= 3
    through every arc); a state packs greedily, shortest first, the pool's
    cycles whose objects are all still at S (bit tests), then counts the costly
    components of the rest (one Tarjan pass, as :class:`BufferBound`). The
    result is cached per component by its set of objects at S.

    >>> from cdar.generators import random_instance
    >>> prob = Problem.from_instance(random_instance(7, 0.5, 0.0, seed=4, goal="random"))
    >>> bound = CyclePackingBound(prob)
    >>> bound.packing(prob.start_state()), BufferBound(prob)(prob.start_state()), bound(prob.start_state())
    ([(2, 3), (1, 4), (5, 6)], 1, 3)
    """

    MAX_SHORT = 4  # longest simple cycles listed exhaustively
    MAX_POOL = 4000  # cap on listed cycles per component, so construction stays fast on dense graphs

    def __init__(self, prob: Problem, every_plan: bool = False, crossing_free: Optional[bool] = None):
        self.prob = prob
        self.every_plan = every_plan
        self.crossing_free = prob.shared and not every_plan if crossing_free is None else bool(crossing_free)
        self.crossing = crossing_objects(prob)
        # Cycles through a crossing object never count then: drop those objects from the graph.
        allowed = [i for i in range(prob.n) if not (self.crossing_free and self.crossing[i])]
        ok = set(allowed)
        self.adj = [tuple(j for j in prob.blockers[i] if j in ok) if i in ok else () for i in range(prob.n)]
        comps = strongly_connected(allowed, {i: list(self.adj[i]) for i in allowed})
        self.components: list[tuple[int, tuple[int, ...]]] = []  # (objects as a bit mask, its cycle pool)
        for c in comps:
            if len(c) >= 2:
                mask = sum(1 << i for i in c)
                self.components.append((mask, self._pool(sorted(c), mask)))
        self.cache: dict[int, int] = {}  # a component's objects at S -> its count
        self.sets: dict[int, tuple[int, ...]] = {}  # a component's objects at S -> its counted sets (bit masks)
        # the arcs as bit masks, each way, for the reachability sweeps of _leftover_sets
        self.out_bits = [sum(1 << j for j in self.adj[i]) for i in range(prob.n)]
        self.in_bits = [sum(1 << i for i in range(prob.n) if j in self.adj[i]) for j in range(prob.n)]

    def __call__(self, state: State) -> int:
        key = _state_key(state)
        extra = 0
        cache = self.cache
        for mask, pool in self.components:
            sub = key & mask
            hit = cache.get(sub)
            if hit is None:
                hit = cache[sub] = len(self._counted_sets(sub, pool))
            extra += hit
        return extra

    def _counted_sets(self, sub: int, pool: tuple[int, ...]) -> tuple[int, ...]:
        """The packed cycles, then the costly leftover components, of a component's objects at S (bit masks, cached)."""
        sets = self.sets.get(sub)
        if sets is None:
            used, cycles = self._pack(sub, pool)
            sets = self.sets[sub] = tuple(cycles) + self._leftover_sets(sub & ~used)
            self.cache.setdefault(sub, len(sets))
        return sets

    def _leftover_sets(self, rest: int) -> tuple[int, ...]:
        """The costly strongly connected components among ``rest`` (bit masks), as :meth:`_leftover` finds them.

        A node's component is what it reaches and what reaches it, swept with
        bit masks (a search meets thousands of sets at n = 20-40, and this is
        several times faster than Tarjan's dicts); the order is by least node.
        """
        if rest & (rest - 1) == 0:
            return ()  # fewer than two objects
        out_bits, in_bits = self.out_bits, self.in_bits
        # Objects with no arc into or out of the rest are components of their own: trim them first.
        trimmed = True
        while trimmed and rest:
            trimmed = False
            m = rest
            while m:
                bit = m & -m
                m ^= bit
                i = bit.bit_length() - 1
                if not out_bits[i] & rest or not in_bits[i] & rest:
                    rest ^= bit
                    trimmed = True
        found: list[int] = []
        todo = rest
        while todo:
            low = todo & -todo
            both = rest
            for arcs in (out_bits, in_bits):
                seen = frontier = low
                while frontier:
                    nxt = 0
                    while frontier:
                        bit = frontier & -frontier
                        frontier ^= bit
                        nxt |= arcs[bit.bit_length() - 1]
                    frontier = nxt & rest & ~seen
                    seen |= frontier
                both &= seen
            todo &= ~both
            if both & (both - 1):
                comp = _bits(both)
                costly = (
                    len(comp) >= 3
                    if self.every_plan
                    else forces_buffer(self.prob, comp, self.crossing_free, self.crossing)
                )
                if costly:
                    found.append(both)
        return tuple(found)

    def family(self, state: State) -> tuple[int, dict[int, int]]:
        """``(bound(state), owner)``: ``owner`` maps each object of a counted set to that set's index.

        The counted sets (packed cycles and costly leftover components) are
        disjoint and costly; those a step leaves whole, its objects all still
        at S, are costly disjoint strongly connected sets of the next state
        too, so ``bound(state)`` minus the number of sets whose objects leave
        S in a step is a lower bound on the next state's value (the search's
        cheap bound for a child before its own is computed).

        >>> from cdar.generators import random_instance
        >>> prob = Problem.from_instance(random_instance(7, 0.5, 0.0, seed=4, goal="random"))
        >>> bound = CyclePackingBound(prob)
        >>> extra, owner = bound.family(prob.start_state())
        >>> extra, sorted(owner.items())
        (3, [(1, 1), (2, 0), (3, 0), (4, 1), (5, 2), (6, 2)])
        """
        key = _state_key(state)
        owner: dict[int, int] = {}
        extra = 0
        for mask, pool in self.components:
            sub = key & mask
            sets = self.sets.get(sub)
            if sets is None:
                sets = self._counted_sets(sub, pool)
            for c in sets:
                idx = extra
                extra += 1
                while c:
                    low = c & -c
                    owner[low.bit_length() - 1] = idx
                    c ^= low
        return extra, owner

    def packing(self, state: State) -> list[tuple[int, ...]]:
        """The packed cycles of ``state`` (each a sorted tuple of objects), then the costly leftover components."""
        key = _state_key(state)
        out: list[tuple[int, ...]] = []
        for mask, pool in self.components:
            sub = key & mask
            used, cycles = self._pack(sub, pool)
            out += [tuple(_bits(c)) for c in cycles]
            out += self._leftover(sub & ~used)
        return out

    @staticmethod
    def _pack(sub: int, pool: tuple[int, ...]) -> tuple[int, list[int]]:
        cycles: list[int]
        used, cycles = 0, []
        for c in pool:
            if c & sub == c and not c & used:
                used |= c
                cycles.append(c)
        return used, cycles

    def _leftover(self, rest: int) -> list[tuple[int, ...]]:
        if rest & (rest - 1) == 0:
            return []  # fewer than two objects
        nodes = _bits(rest)
        adj = {i: [j for j in self.adj[i] if rest >> j & 1] for i in nodes}
        return [
            tuple(sorted(c))
            for c in strongly_connected(nodes, adj)
            if (len(c) >= 3 if self.every_plan else forces_buffer(self.prob, c, self.crossing_free, self.crossing))
        ]

    def _pool(self, comp: list[int], mask: int) -> tuple[int, ...]:
        """Costly cycles (as bit masks) of one component, shortest first."""
        adj, prob = self.adj, self.prob
        found: set[int] = set()
        for v in comp:
            for u in adj[v]:
                if not self.every_plan and u > v and mask >> u & 1 and v in adj[u] and not swappable(prob, v, u):
                    found.add(1 << v | 1 << u)
        # Simple cycles of length 3..MAX_SHORT, each listed from its least vertex.
        for s in comp:
            stack = [(s, 1 << s, 1)]
            while stack and len(found) < self.MAX_POOL:
                v, seen, length = stack.pop()
                for w in adj[v]:
                    if w == s and length >= 3:
                        found.add(seen)
                    elif w > s and mask >> w & 1 and not seen >> w & 1 and length < self.MAX_SHORT:
                        stack.append((w, seen | 1 << w, length + 1))
        # A shortest cycle of length >= 3 through each arc v -> u: v, u, then a shortest path from
        # u back to v that does not return to v at once (longer cycles the listing above misses).
        for v in comp:
            for u in adj[v]:
                if not mask >> u & 1 or u == v:
                    continue
                prev: dict[int, Optional[int]] = {u: None}
                frontier = [u]
                hit: Optional[int] = None
                while frontier and hit is None:
                    nxt: list[int] = []
                    for x in frontier:
                        for y in adj[x]:
                            if y == v and x != u:
                                hit = x
                                break
                            if y != v and y not in prev and mask >> y & 1:
                                prev[y] = x
                                nxt.append(y)
                        if hit is not None:
                            break
                    frontier = nxt
                if hit is not None:
                    cyc = 1 << v
                    back: Optional[int] = hit  # the path's vertices, from the last back to u
                    while back is not None:
                        cyc |= 1 << back
                        back = prev[back]
                    found.add(cyc)
        return tuple(sorted(found, key=lambda c: (bin(c).count("1"), c)))


def mc_lower_bound(instance: Instance) -> int:
    """A lower bound on the MC makespan of every plan of ``instance`` that :func:`cdar.validate.validate_plan` accepts.

    ``ceil((m + P) / 2)`` (at least 1 when ``m > 0``), with ``m`` the objects
    not at their goals at the start and ``P`` a packing of vertex-disjoint
    dependency cycles of length >= 3 among them
    (``CyclePackingBound(prob, every_plan=True)``): each such object needs an
    arm-step, each such cycle one more, and two arms give at most ``2T``
    arm-steps in T steps (module docstring). It uses no per-arm counts: the
    format lets a handoff keep one of its arms busy for no time. The
    search's own bound (Algorithm 1 plus :class:`CyclePackingBound`) is larger
    and bounds the plans of its repertoire only.

    >>> from cdar.generators import random_instance
    >>> inst = random_instance(7, 0.5, 0.5, seed=6, goal="random")   # MCHS needs 5 steps
    >>> mc_lower_bound(inst)
    5
    """
    prob = Problem.from_instance(instance)
    start = prob.start_state()
    m = sum(1 for st in start if st != G)
    if m == 0:
        return 0
    return max(1, (m + CyclePackingBound(prob, every_plan=True)(start) + 1) // 2)
