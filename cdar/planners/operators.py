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
>>> from cdar.planners.search import contribution_table, h_of_counts
>>> inst = Instance(1.0, 1.0, 0.1, strip_reach(1.0, 1.0),
...                 start=[[0.2, 0.5], [0.4, 0.5]], goal=[[0.4, 0.5], [0.2, 0.5]])
>>> prob = Problem.from_instance(inst)
>>> table = contribution_table(prob)
>>> f_of = lambda c0, c1, cs: 1 + h_of_counts(c0, c1, cs)
>>> kept, later = selected_successors(prob, prob.start_state(), table, (0, 0, 2),
...                                   keep=lambda *c: f_of(*c) <= 1, f_of=f_of)
>>> [state for step, state, counts in kept], later
([(1, 1)], 2)
"""

from __future__ import annotations

import math
from typing import Callable, Optional

from cdar.model import ARM0, ARM1
from cdar.planners.actions import B0, B1, BS, G, S, Move, Problem

Counts = tuple  # (c0, c1, shared)

_ARM_BIT = (ARM0, ARM1)
_BUFFER = (B0, B1)


def _code(d0: int, d1: int, ds: int) -> int:
    # Balanced base 5: each component of a one- or two-move delta is in -2..2, so the code is
    # unique and the code of a sum of deltas is the sum of their codes (class pairs add codes).
    return 25 * d0 + 5 * d1 + ds


class OperatorTable:
    """Per-problem data for :meth:`select`: build once per search, reuse for every expansion.

    ``table`` is :func:`cdar.planners.search.contribution_table` of ``prob``
    (or any table of the same shape: ``table[i][status]`` is a count triple).
    Every :class:`~cdar.planners.actions.Move` the repertoire can use is made
    here once, with its delta code and its next-state key ``object * 5 + dst``.
    """

    def __init__(self, prob: Problem, table: tuple):
        self.prob, self.table = prob, table
        n, arms = prob.n, tuple(prob.arms)
        self.two = len(arms) == 2
        self.arms = arms
        relay = prob.shared and self.two
        decode = {}
        for d0 in range(-2, 3):
            for d1 in range(-2, 3):
                for ds in range(-2, 3):
                    decode[_code(d0, d1, ds)] = (d0, d1, ds)
        self.decode = decode

        def entry(i, arms_, src, dst):
            a, b = table[i][src], table[i][dst]
            return (Move(i, arms_, src, dst), i, i * 5 + dst, _code(b[0] - a[0], b[1] - a[1], b[2] - a[2]), dst)

        # opt[k][i][st] = (to_goal, to_buffer): arm k's single-move entries for object i at status st,
        # None where the arm does not reach i there (``to_goal`` still needs the goal free,
        # ``to_buffer`` at S needs i to block a goal or to cross; see actions.arm_options).
        self.opt = []
        for k in range(2):
            bit = _ARM_BIT[k]
            per_obj = []
            for i in range(n):
                row = []
                for st in range(5):
                    if st == G or not prob.status_mask(i, st) & bit:
                        row.append(None)
                        continue
                    to_goal = entry(i, (k,), st, G) if prob.goal_mask[i] & bit else None
                    vacate = cross = None
                    if st == S:
                        vacate = entry(i, (k,), S, prob.buffer_class(i, k))
                        if not (prob.start_mask[i] & prob.goal_mask[i]) and relay:
                            cross = entry(i, (k,), S, BS)
                    row.append((to_goal, vacate, cross))
                per_obj.append(tuple(row))
            self.opt.append(tuple(per_obj))
        # hand[i][st] = (to_goal, to_buffer) handoff entries, None when one arm can do it alone.
        hand = []
        for i in range(n):
            row = []
            for st in range(5):
                smask = prob.status_mask(i, st)
                if st == G or smask & prob.goal_mask[i] or not self.two:
                    row.append(None)
                    continue
                giver = 0 if smask & ARM0 else 1
                pair = (giver, 1 - giver)
                row.append((entry(i, pair, st, G), entry(i, pair, S, _BUFFER[1 - giver]) if st == S else None))
            hand.append(tuple(row))
        self.hand = tuple(hand)
        # clear[b][k] = (to_goal or None, to_buffer): arm k clearing blocker b from its start.
        self.clear = tuple(tuple((entry(b, (k,), S, G) if prob.goal_mask[b] & _ARM_BIT[k] else None,
                                  entry(b, (k,), S, prob.buffer_class(b, k))) for k in range(2))
                           for b in range(n))
        self.smask = tuple(tuple(prob.status_mask(i, st) for st in range(5)) for i in range(n))
        self.blockers, self.blocking = prob.blockers, prob.blocking
        self.goal_mask, self.start_mask = prob.goal_mask, prob.start_mask
        self.key_base = 5 * n  # pair keys (1 + a) * key_base + b never collide with single keys

    def select(self, state: tuple, counts: Counts, keep: Callable[[int, int, int], bool],
               f_of: Callable[[int, int, int], float]) -> tuple:
        """``(kept, later)``: see :func:`selected_successors`."""
        c0, c1, cs = counts
        decode = self.decode
        verdict = {}  # delta code -> child counts if kept, else None
        later = math.inf
        kept = []
        seen = set()
        n_state = len(state)

        def judge(code):
            nonlocal later
            d0, d1, ds = decode[code]
            c = (c0 + d0, c1 + d1, cs + ds)
            if keep(*c):
                verdict[code] = c
                return c
            f = f_of(*c)
            if f < later:
                later = f
            verdict[code] = None
            return None

        # One pass over the state: the blockers of each goal still at their start. They decide
        # goal availability (none), the coordinated moves (exactly one) and vacating.
        blockers = self.blockers
        n_at_start = [0] * n_state
        last_at_start = [-1] * n_state
        active = []
        for i, st in enumerate(state):
            if st == G:
                continue
            active.append(i)
            m = 0
            for j in blockers[i]:
                if state[j] == S:
                    m += 1
                    last_at_start[i] = j
            n_at_start[i] = m

        # Single-move options of each arm in use, in arm_options' order.
        opts = {}
        blocking = self.blocking
        for k in self.arms:
            out = []
            table_k = self.opt[k]
            for i in active:
                st = state[i]
                row = table_k[i][st]
                if row is None:
                    continue
                to_goal, vacate, cross = row
                if to_goal is not None and n_at_start[i] == 0:
                    out.append(to_goal)
                if st == S:
                    if any(state[j] != G for j in blocking[i]):
                        out.append(vacate)
                    elif cross is not None:
                        out.append(cross)
            opts[k] = out

        def single(e):
            code = e[3]
            c = verdict[code] if code in verdict else judge(code)
            if c is not None and e[2] not in seen:
                seen.add(e[2])
                o = e[1]
                kept.append(((e[0],), state[:o] + (e[4],) + state[o + 1:], c))

        for k in self.arms:
            for e in opts[k]:
                single(e)
        if not self.two:
            return kept, later

        base = self.key_base

        def double(ea, eb, c):
            ka, kb = ea[2], eb[2]
            key = (1 + ka) * base + kb if ka < kb else (1 + kb) * base + ka
            if key in seen:
                return
            seen.add(key)
            s = list(state)
            s[ea[1]] = ea[4]
            s[eb[1]] = eb[4]
            kept.append(((ea[0], eb[0]), tuple(s), c))

        # Coordinated pick-n-places, in actions.coordinated's order.
        smask, gmask, start_mask, clear = self.smask, self.goal_mask, self.start_mask, self.clear
        for i in active:
            if n_at_start[i] != 1:
                continue
            b = last_at_start[i]
            st = state[i]
            si, gi = smask[i][st], gmask[i]
            for k in (0, 1):
                bit, other = _ARM_BIT[k], 1 - k
                if not (si & bit and gi & bit and start_mask[b] & _ARM_BIT[other]):
                    continue
                fill = self.opt[k][i][st][0]
                to_goal, to_buffer = clear[b][other]
                # b's goal is free after the step if its only blocker at start is i, leaving now
                if to_goal is not None and (n_at_start[b] == 0 or (n_at_start[b] == 1 and st == S
                                                                   and last_at_start[b] == i)):
                    e = to_goal
                else:
                    e = to_buffer
                code = fill[3] + e[3]
                c = verdict[code] if code in verdict else judge(code)
                if c is None:
                    continue
                if b == i:  # both moves on one object: the later move decides the state
                    key = e[2]
                    if key not in seen:
                        seen.add(key)
                        step = (fill[0], e[0]) if k == 0 else (e[0], fill[0])
                        kept.append((step, state[:b] + (step[1].dst,) + state[b + 1:], c))
                    continue
                if k == 0:
                    double(fill, e, c)
                else:
                    double(e, fill, c)  # arm 0's move first, as in actions.coordinated

        # Handoffs.
        hand = self.hand
        for i in active:
            st = state[i]
            row = hand[i][st]
            if row is None:
                continue
            if n_at_start[i] == 0:
                single(row[0])
            elif row[1] is not None:
                single(row[1])

        # Pairs of arm 0's and arm 1's options on different objects, m0-major. Decide per pair of
        # delta classes; build states only in the kept class pairs.
        opts0, opts1 = opts[0], opts[1]
        if not opts0 or not opts1:
            return kept, later
        classes1 = {}  # code -> [indices into opts1], objects
        for j, e in enumerate(opts1):
            cl = classes1.get(e[3])
            if cl is None:
                classes1[e[3]] = ([j], {e[1]})
            else:
                cl[0].append(j)
                cl[1].add(e[1])
        allowed = {}  # arm 0 code -> sorted indices into opts1 of the kept class pairs
        objs0 = {}
        for e in opts0:
            objs0.setdefault(e[3], set()).add(e[1])
        for code0, o0 in objs0.items():
            lists = []
            for code1, (idx, o1) in classes1.items():
                # a class pair has a child unless both classes hold one and the same object
                if len(o0) == 1 and len(o1) == 1 and o0 == o1:
                    continue
                code = code0 + code1
                c = verdict[code] if code in verdict else judge(code)
                if c is not None:
                    lists.append(idx)
            if lists:
                allowed[code0] = sorted(j for idx in lists for j in idx) if len(lists) > 1 else lists[0]
        if not allowed:
            return kept, later
        for e0 in opts0:
            idx = allowed.get(e0[3])
            if idx is None:
                continue
            o0, code0 = e0[1], e0[3]
            for j in idx:
                e1 = opts1[j]
                if e1[1] == o0:
                    continue
                double(e0, e1, verdict[code0 + e1[3]])
        return kept, later


_cache: list = [None]  # the last (prob, table, OperatorTable), held so the identity check is sound


def selected_successors(prob: Problem, state: tuple, table: tuple, counts: Counts,
                        keep: Callable[[int, int, int], bool], f_of: Callable[[int, int, int], float],
                        ops: Optional[OperatorTable] = None) -> tuple:
    """The children of ``state`` whose counts pass ``keep``, and the least ``f_of`` of the others.

    Returns ``(kept, later)``. ``kept`` is the list of ``(step, next_state,
    child_counts)`` that ``successors(prob, state)`` yields, in its order and
    with its step for each next state, restricted to the children whose counts
    ``c = (c0, c1, shared)`` (``counts`` of ``state`` plus the step's
    differences in ``table``) satisfy ``keep(*c)``. ``later`` is the least
    ``f_of(*c)`` over the children not kept (``math.inf`` if none). Next states
    of children not kept are never built.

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
