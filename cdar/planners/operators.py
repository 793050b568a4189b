"""Selective successor generation for partial expansion (EPEA*-style operator selection).

:func:`~cdar.planners.actions.successors` builds every next state of a state,
and a partially expanding search (:func:`cdar.planners.search.astar`) then
throws most of them away because their f is above the current one. Here the
repertoire is enumerated by the heuristic counts alone: a move of object o
from ``src`` to ``dst`` changes the counts ``(c0, c1, shared)`` by
``table[o][dst] - table[o][src]``, which takes only a handful of distinct
values. The moves of each arm are grouped by that *delta class*; whether a
child is kept, and the least f of those left out, follow from the class (or
the pair of classes, for two-arm steps), so next states are built only for the
kept children (Felner et al., "Partial-expansion A* with selective node
generation", AAAI 2012).

The result is exactly ``successors()`` filtered: the same steps in the same
order, the same step for each next state (the first one emitted), only the
children whose counts pass ``keep``.

Example
-------
>>> from cdar.model import Instance, strip_reach
>>> from cdar.planners.actions import G, Problem
>>> from cdar.planners.heuristic import contribution_table, h_of_counts
>>> inst = Instance(1.0, 1.0, 0.1, strip_reach(1.0, 1.0),
...                 start=[[0.2, 0.5], [0.4, 0.5]], goal=[[0.4, 0.5], [0.2, 0.5]])
>>> prob = Problem.from_instance(inst)
>>> table = contribution_table(prob)
>>> f_of = lambda c0, c1, cs: 1 + h_of_counts(c0, c1, cs)
>>> kept, later = selected_successors(prob, prob.start_state(), table, (0, 0, 2),
...                                   keep=lambda *c: f_of(*c) <= 1, f_of=f_of)
>>> [state for step, state, counts in kept], later
([(1, 1)], 2)
>>> selected_successors(prob, prob.start_state(), table, (0, 0, 2), 1, f_of) == (kept, later)
True
"""

from __future__ import annotations

import math
from typing import Any, Callable, Optional, Union

from cdar.model import ARM0, ARM1
from cdar.planners.actions import B0, B1, BS, G, Move, Problem, S, State, Step
from cdar.planners.heuristic import ContributionTable, Counts

#: A child of a state: ``(step, next state, the next state's counts)``.
Child = tuple[Step, State, Counts]
# An operator entry: (move, object, next-state key, delta code, dst, (move,) as a one-move step).
_Entry = tuple[Move, int, int, int, int, Step]
_Row = tuple[_Entry, ...]
# A coordinated step: (moves, delta code, key, object a, dst a, object b, dst b).
_CoordStep = tuple[Step, int, int, int, int, int, int]
# (b, the steps if b's goal is blocked after the step, the steps if it is free).
_CoordVariants = tuple[int, tuple[_CoordStep, ...], tuple[_CoordStep, ...]]
# {1 << b: _CoordVariants} over the blockers b of an object; None if there is none.
_CoordRow = Optional[dict[int, _CoordVariants]]

_ARM_BIT = (ARM0, ARM1)
_BUFFER = (B0, B1)


def _code(d0: int, d1: int, ds: int) -> int:
    # Balanced base 5: each component of a one- or two-move delta is in -2..2, so the code is
    # unique and the code of a sum of deltas is the sum of their codes (class pairs add codes).
    return 25 * d0 + 5 * d1 + ds


_AT_S = bytes.maketrans(bytes(range(5)), b"10000")  # status -> whether it is S, as a binary digit
_NOT_G = bytes.maketrans(bytes(range(5)), b"10111")
_MISS: Any = object()  # a sentinel; Any, so that dict.get(key, _MISS) keeps the dict's value type


def _bits(state: State, digits: bytes) -> int:
    """The set of objects whose status maps to 1 under ``digits``, as a bit mask (bit i: object i)."""
    return int(bytes(state).translate(digits)[::-1], 2)


def _classes(opts: list[_Entry]) -> dict[int, list[int]]:
    """``{delta code: [indices into opts]}``, indices ascending."""
    out: dict[int, list[int]] = {}
    for j, e in enumerate(opts):
        idx = out.get(e[3])
        if idx is None:
            out[e[3]] = [j]
        else:
            idx.append(j)
    return out


class OperatorTable:
    """Per-problem data for :meth:`select`: build once per search, reuse for every expansion.

    ``table`` is :func:`cdar.planners.search.contribution_table` of ``prob``
    (or any table of the same shape: ``table[i][status]`` is a count triple
    of 0s and 1s). Every :class:`~cdar.planners.actions.Move` the repertoire
    can use is made here once, with its delta code and its next-state key
    ``object * 5 + dst``.
    """

    def __init__(self, prob: Problem, table: ContributionTable):
        if any(v not in (0, 1) for row in table for triple in row for v in triple):
            raise ValueError("table entries must be 0 or 1: two-move deltas must fit the delta codes")
        self.prob, self.table = prob, table
        n, arms = prob.n, tuple(prob.arms)
        self.n, self.arms, self.two = n, arms, len(arms) == 2
        relay = prob.shared and self.two
        self.decode = {
            _code(d0, d1, ds): (d0, d1, ds) for d0 in range(-2, 3) for d1 in range(-2, 3) for ds in range(-2, 3)
        }

        # An entry is (move, object, next-state key, delta code, dst, (move,) as a one-move step).
        def entry(i: int, arms_: tuple[int, ...], src: int, dst: int) -> _Entry:
            a, b = table[i][src], table[i][dst]
            move = Move(i, arms_, src, dst)
            return (move, i, i * 5 + dst, _code(b[0] - a[0], b[1] - a[1], b[2] - a[2]), dst, (move,))

        # Everything a state decides about object i is its status st and two flags: whether its
        # goal is free (no blocker at S) and, at S, whether it blocks the goal of an object not at
        # G. Rows are indexed by st * 4 + 2 * free + vacate and hold the entries to emit, in the
        # order of actions.arm_options (per arm) and actions.handoffs.
        def arm_row(i: int, k: int, st: int, free: int, vacate: int) -> _Row:
            bit = _ARM_BIT[k]
            if st == G or not prob.status_mask(i, st) & bit:
                return ()
            out: list[_Entry] = []
            if prob.goal_mask[i] & bit and free:
                out.append(entry(i, (k,), st, G))
            if st == S:
                if vacate:
                    out.append(entry(i, (k,), S, prob.buffer_class(i, k)))
                elif not (prob.start_mask[i] & prob.goal_mask[i]) and relay:
                    out.append(entry(i, (k,), S, BS))
            return tuple(out)

        def hand_row(i: int, st: int, free: int) -> _Row:
            smask = prob.status_mask(i, st)
            if st == G or not self.two or smask & prob.goal_mask[i]:
                return ()
            giver = 0 if smask & ARM0 else 1
            if free:
                return (entry(i, (giver, 1 - giver), st, G),)
            return (entry(i, (giver, 1 - giver), S, _BUFFER[1 - giver]),) if st == S else ()

        flags = [(st, free, vacate) for st in range(5) for free in (0, 1) for vacate in (0, 1)]
        base = self.key_base = 5 * n  # pair keys (1 + a) * key_base + b never collide with single keys

        def pair_key(ka: int, kb: int) -> int:
            if ka // 5 == kb // 5:  # both moves on one object: the later one decides the state
                return kb
            return (1 + ka) * base + kb if ka < kb else (1 + kb) * base + ka

        def coord_row(i: int, st: int) -> _CoordRow:
            # {1 << b: (b, steps if b's goal is blocked after the step, steps if it is free)} over
            # the blockers b of i, each step as (moves, code, key, o_a, dst_a, o_b, dst_b) in
            # actions.coordinated's order; None if there is none.
            if st == G or not self.two:
                return None
            out: dict[int, _CoordVariants] = {}
            for b in prob.blockers[i]:
                variants: list[tuple[_CoordStep, ...]] = []
                for b_free in (False, True):
                    steps: list[_CoordStep] = []
                    for k, other in ((0, 1), (1, 0)):
                        bit, other_bit = _ARM_BIT[k], _ARM_BIT[other]
                        if not (
                            prob.status_mask(i, st) & bit and prob.goal_mask[i] & bit and prob.start_mask[b] & other_bit
                        ):
                            continue
                        fill = entry(i, (k,), st, G)
                        if b_free and prob.goal_mask[b] & other_bit:
                            clear = entry(b, (other,), S, G)
                        else:
                            clear = entry(b, (other,), S, prob.buffer_class(b, other))
                        ea, eb = (fill, clear) if k == 0 else (clear, fill)
                        steps.append(
                            ((ea[0], eb[0]), ea[3] + eb[3], pair_key(ea[2], eb[2]), ea[1], ea[4], eb[1], eb[4])
                        )
                    variants.append(tuple(steps))
                if any(variants):
                    out[1 << b] = (b, variants[0], variants[1])
            return out or None

        # rows[i][st * 4 + 2 * free + vacate] = (arm 0's entries, arm 1's entries, handoffs,
        # coordinated steps) when both arms are in use, else (the arm's entries,)
        coord = [[coord_row(i, st) for st in range(5)] for i in range(n)]
        # Any: a row is (_Row, _Row, _Row, _CoordRow) when both arms are in use (self.two), else
        # (_Row,), which the type cannot tie to self.two.
        self.rows: tuple[tuple[tuple[Any, ...], ...], ...] = tuple(
            tuple(
                (arm_row(i, 0, *f), arm_row(i, 1, *f), hand_row(i, f[0], f[1]), coord[i][f[0]])
                if self.two
                else (arm_row(i, arms[0], *f),)
                for f in flags
            )
            for i in range(n)
        )
        self.blocker_bits = tuple(sum(1 << j for j in prob.blockers[i]) for i in range(n))
        self.blocking_bits = tuple(sum(1 << i for i in prob.blocking[j]) for j in range(n))

    def select(
        self,
        state: State,
        counts: Counts,
        keep: Union[Callable[[int, int, int], bool], float],
        f_of: Callable[[int, int, int], float],
        every: Optional[Callable[[], None]] = None,
    ) -> tuple[list[Child], float]:
        """``(kept, later)``: see :func:`selected_successors`.

        ``every`` is called once per option of arm 0 while pairs are built (a
        budget check: at n = 300 one state keeps tens of thousands of pairs).
        """
        later = math.inf
        kept: list[Child] = []
        if not state:
            return kept, later
        c0, c1, cs = counts
        decode = self.decode
        verdict: dict[int, Optional[Counts]] = {}  # delta code -> child counts if kept, else None

        bound = None if callable(keep) else keep

        def judge(code: int) -> Optional[Counts]:
            nonlocal later
            d0, d1, ds = decode[code]
            c = (c0 + d0, c1 + d1, cs + ds)
            if bound is None:
                if keep(*c):  # type: ignore[operator]  # bound is None: keep is the callable
                    verdict[code] = c
                    return c
                f = f_of(*c)
            else:
                f = f_of(*c)
                if f <= bound:
                    verdict[code] = c
                    return c
            if f < later:
                later = f
            verdict[code] = None
            return None

        # One pass over the objects collects each arm's options, the handoffs and the goals with
        # exactly one blocker at S (the coordinated candidates), in index order.
        at_s, not_g = _bits(state, _AT_S), _bits(state, _NOT_G)
        blocker_bits, blocking_bits = self.blocker_bits, self.blocking_bits
        two, rows = self.two, self.rows
        opts0: list[_Entry] = []
        opts1: list[_Entry] = []
        hands: list[_Entry] = []
        coord: list[tuple[int, int, _CoordVariants]] = []
        r0: _Row
        r1: _Row
        rh: _Row
        if two:
            for i, st in enumerate(state):
                if st == G:
                    continue
                x = blocker_bits[i] & at_s
                if st == S:
                    r0, r1, rh, co = rows[i][(0 if x else 2) + (1 if blocking_bits[i] & not_g else 0)]
                else:
                    r0, r1, rh, co = rows[i][4 * st + (0 if x else 2)]
                if r0:
                    opts0 += r0
                if r1:
                    opts1 += r1
                if rh:
                    hands += rh
                if co is not None and x and not x & (x - 1):
                    co = co.get(x)
                    if co is not None:
                        coord.append((i, st, co))
        else:
            for i, st in enumerate(state):
                if st == G:
                    continue
                x = blocker_bits[i] & at_s
                if st == S:
                    (r0,) = rows[i][(0 if x else 2) + (1 if blocking_bits[i] & not_g else 0)]
                else:
                    (r0,) = rows[i][4 * st + (0 if x else 2)]
                if r0:
                    opts0 += r0

        # Group each arm's options by delta class: one verdict per class, and the kept singles are
        # the kept classes' indices merged back into emission order.
        get = verdict.get
        classes0 = _classes(opts0)
        classes1 = _classes(opts1) if two else {}
        seen: set[int] = set()
        for opts, classes in ((opts0, classes0), (opts1, classes1)):
            lists: list[list[int]] = []
            for code, idx in classes.items():
                c = get(code, _MISS)
                if c is _MISS:
                    c = judge(code)
                if c is not None:
                    lists.append(idx)
            if not lists:
                continue
            for j in sorted(j for idx in lists for j in idx) if len(lists) > 1 else lists[0]:
                e = opts[j]
                if e[2] not in seen:
                    seen.add(e[2])
                    o = e[1]
                    # verdict: a kept class's entry is its counts, never None
                    kept.append((e[5], state[:o] + (e[4],) + state[o + 1 :], verdict[e[3]]))  # type: ignore[arg-type]
        if not two:
            return kept, later

        base = self.key_base

        def double(ea: _Entry, eb: _Entry, c: Counts) -> None:
            ka, kb = ea[2], eb[2]
            key = (1 + ka) * base + kb if ka < kb else (1 + kb) * base + ka
            if key in seen:
                return
            seen.add(key)
            s = list(state)
            s[ea[1]] = ea[4]
            s[eb[1]] = eb[4]
            kept.append(((ea[0], eb[0]), tuple(s), c))

        # Coordinated pick-n-places (i to its goal, its one blocker b at S cleared), in index order.
        for i, st, (b, blocked, free) in coord:
            xb = blocker_bits[b] & at_s
            # b's goal is free after the step if no blocker is at S but i, which leaves it now
            for moves, code, key, oa, da, ob, db in free if not xb or (st == S and xb == 1 << i) else blocked:
                c = get(code, _MISS)
                if c is _MISS:
                    c = judge(code)
                if c is not None and key not in seen:
                    seen.add(key)
                    s = list(state)
                    s[oa] = da
                    s[ob] = db
                    kept.append((moves, tuple(s), c))

        for e in hands:
            c = get(e[3], _MISS)
            if c is _MISS:
                c = judge(e[3])
            if c is not None and e[2] not in seen:
                seen.add(e[2])
                o = e[1]
                kept.append((e[5], state[:o] + (e[4],) + state[o + 1 :], c))

        # Pairs of arm 0's and arm 1's options on different objects, m0-major. Decide per pair of
        # delta classes; build states only in the kept class pairs.
        allowed: dict[int, list[int]] = {}  # arm 0 code -> sorted indices into opts1 of its kept class pairs
        for code0, idx0 in classes0.items():
            lists = []
            for code1, idx1 in classes1.items():
                # a class pair has a child unless both classes hold one and the same object (an
                # arm's options on one object are adjacent, at most two of them)
                if (
                    len(idx0) <= 2
                    and len(idx1) <= 2
                    and opts0[idx0[0]][1] == opts0[idx0[-1]][1] == opts1[idx1[0]][1] == opts1[idx1[-1]][1]
                ):
                    continue
                code = code0 + code1
                c = get(code, _MISS)
                if c is _MISS:
                    c = judge(code)
                if c is not None:
                    lists.append(idx1)
            if lists:
                allowed[code0] = sorted(j for idx in lists for j in idx) if len(lists) > 1 else lists[0]
        if not allowed:
            return kept, later
        for e0 in opts0:
            partners = allowed.get(e0[3])
            if partners is None:
                continue
            if every is not None:
                every()
            o0, code0 = e0[1], e0[3]
            for j in partners:
                e1 = opts1[j]
                if e1[1] != o0:
                    # verdict: a kept class pair's entry is its counts, never None
                    double(e0, e1, verdict[code0 + e1[3]])  # type: ignore[arg-type]
        return kept, later


# The last (prob, table, OperatorTable), held so the identity check is sound.
_cache: list[Optional[tuple[Problem, ContributionTable, OperatorTable]]] = [None]


def selected_successors(
    prob: Problem,
    state: State,
    table: ContributionTable,
    counts: Counts,
    keep: Union[Callable[[int, int, int], bool], float],
    f_of: Callable[[int, int, int], float],
    ops: Optional[OperatorTable] = None,
) -> tuple[list[Child], float]:
    """The children of ``state`` whose counts pass ``keep``, and the least ``f_of`` of the others.

    Returns ``(kept, later)``. ``kept`` is the list of ``(step, next_state,
    child_counts)`` that ``successors(prob, state)`` yields, in its order and
    with its step for each next state, restricted to the children whose counts
    ``c = (c0, c1, shared)`` (``counts`` of ``state`` plus the step's
    differences in ``table``) satisfy ``keep(*c)``. ``later`` is the least
    ``f_of(*c)`` over the children not kept (``math.inf`` if none). Next states
    of children not kept are never built. ``keep`` may also be a number t,
    for ``f_of(*c) <= t`` (one call of ``f_of`` per delta class instead of two).

    ``counts`` must be the counts of ``state`` under ``table``
    (:func:`cdar.planners.search.contribution_table`). ``ops``: an
    :class:`OperatorTable` of ``(prob, table)``; without it the one of the
    last call is reused when ``prob`` and ``table`` are the same objects, else
    one is built.
    """
    if ops is None:
        last = _cache[0]
        if last is not None and last[0] is prob and last[1] is table:
            ops = last[2]
        else:
            ops = OperatorTable(prob, table)
            _cache[0] = (prob, table, ops)
    return ops.select(state, counts, keep, f_of)


def filtered_successors(
    prob: Problem,
    state: State,
    table: ContributionTable,
    counts: Counts,
    bound: float,
    f_of: Callable[[int, int, int], float],
    every: Optional[Callable[[], None]] = None,
) -> tuple[list[Child], float, int]:
    """The reference of :func:`selected_successors`: build every child of ``successors()``, then filter.

    Returns ``(kept, later, generated)``: the ``(step, next_state,
    child_counts)`` whose ``f_of(*c)`` is at most ``bound`` (and finite), the
    least ``f_of`` above ``bound``, and how many children were built.
    ``every`` is called every 256 children (a budget check: one state has
    ~50,000 children at n = 300).

    >>> from cdar.model import Instance, strip_reach
    >>> from cdar.planners.heuristic import contribution_table, h_of_counts
    >>> inst = Instance(1.0, 1.0, 0.1, strip_reach(1.0, 1.0),
    ...                 start=[[0.2, 0.5], [0.4, 0.5]], goal=[[0.4, 0.5], [0.2, 0.5]])
    >>> prob = Problem.from_instance(inst)
    >>> f_of = lambda c0, c1, cs: 1 + h_of_counts(c0, c1, cs)
    >>> kept, later, built = filtered_successors(prob, prob.start_state(), contribution_table(prob), (0, 0, 2), 1, f_of)
    >>> (kept, later) == selected_successors(prob, prob.start_state(), contribution_table(prob), (0, 0, 2), 1, f_of)
    True
    """
    from cdar.planners.actions import successors

    kept: list[Child]
    kept, later, generated = [], math.inf, 0
    for step, nxt in successors(prob, state):
        generated += 1
        if every is not None and not generated & 255:
            every()
        c0, c1, cs = counts
        for m in step:
            a, b = table[m.object][m.src], table[m.object][m.dst]
            c0 += b[0] - a[0]
            c1 += b[1] - a[1]
            cs += b[2] - a[2]
        f1 = f_of(c0, c1, cs)
        if f1 > bound:
            if f1 < later:
                later = f1
        elif f1 < math.inf:
            kept.append((step, nxt, (c0, c1, cs)))
    return kept, later, generated
