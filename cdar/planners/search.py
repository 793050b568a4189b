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
from itertools import count
from typing import Callable, Optional

from cdar.planners.actions import B0, Problem, successors
from cdar.planners.base import FAILURE, BudgetExceeded
from cdar.planners.heuristic import contribution_table, h_of_counts


def astar(prob: Problem, budget, start: Optional[tuple] = None, goal: Optional[tuple] = None,
          h_counts: Callable[..., int] = h_of_counts, max_states: int = 2_000_000,
          cycle_bound: Optional[Callable[[tuple], int]] = None, partial: bool = True):
    """A* from ``start`` to ``goal`` over :func:`~cdar.planners.actions.successors`.

    Returns ``(steps, stats)`` with ``steps`` the list of steps of an optimal
    path (under the action model, for a consistent ``h_counts``), and stats
    ``{"expanded", "generated", "h_start"}``. Raises :class:`BudgetExceeded`
    when the budget runs out or more than ``max_states`` states are stored.

    ``cycle_bound(state)``, if given, is a lower bound on the extra (buffer)
    actions the state still needs; it raises h when a state reaches the front
    of the queue (lazily: it costs more than the incremental counts). States
    are re-opened when reached more cheaply, so an admissible bound keeps the
    result optimal even where the refined h is not consistent.

    ``partial`` (default): *partial expansion* (Yoshizumi, Miura and Ishida,
    "A* with Partial Expansion for Large Branching Factor Problems", AAAI
    2000). An expansion at f stores only the successors whose f is at most f
    and puts the state back in the queue at the least f of the others, which
    it generates again (and stores those at that f) only if the search gets
    there. A step has about a hundred successors in a dense scene and most of
    them have a larger f; they are what filled the memory bound. The result is
    the same optimum: every successor is still stored before any state of its
    f is expanded past the parent's re-insertion.
    """
    start = prob.start_state() if start is None else start
    goal = prob.goal_state() if goal is None else goal
    table = contribution_table(prob)
    counts0 = [0, 0, 0]
    for i, st in enumerate(start):
        for k in range(3):
            counts0[k] += table[i][st][k]
    h0 = h_counts(*counts0)
    tie = count()
    # Queue order: f, then deeper g, then fewer objects in buffers (shorter buffer stays are
    # easier to allocate), then insertion order. ``refined`` marks entries whose h already
    # includes the cycle bound, which is evaluated only when an entry reaches the front.
    nbuf0 = sum(1 for st in start if st >= B0)
    open_heap = [(h0, 0, nbuf0, next(tie), start, False)]
    best_g = {start: 0}
    counts_of = {start: tuple(counts0)}
    parent: dict = {start: None}
    expanded = generated = 0
    while open_heap:
        f, neg_g, nbuf, _, state, refined = heapq.heappop(open_heap)
        g = -neg_g
        if g > best_g[state]:
            continue  # a stale entry: the state was reached more cheaply since
        if cycle_bound and not refined and state != goal:
            h_ref = h_counts(*counts_of[state], extra=cycle_bound(state))
            if g + h_ref > f:
                heapq.heappush(open_heap, (g + h_ref, neg_g, nbuf, next(tie), state, True))
                continue
        if state == goal:
            steps = []
            while parent[state] is not None:
                prev, step = parent[state]
                steps.append(step)
                state = prev
            steps.reverse()
            return steps, {"expanded": expanded, "generated": generated, "h_start": h0}
        budget.tick()
        expanded += 1
        c = counts_of[state]
        g1 = g + 1
        later = math.inf  # the least f of the successors left out at this f (partial expansion)
        for step, nxt in successors(prob, state):
            generated += 1
            old = best_g.get(nxt)
            if old is not None and old <= g1:
                continue
            c0, c1, cs = c
            nb = nbuf
            for m in step:
                nb += (m.dst >= B0) - (m.src >= B0)
                a, b = table[m.object][m.src], table[m.object][m.dst]
                c0 += b[0] - a[0]
                c1 += b[1] - a[1]
                cs += b[2] - a[2]
            f1 = g1 + h_counts(c0, c1, cs)
            if partial and f1 > f:
                if f1 < later:
                    later = f1
                continue
            best_g[nxt] = g1
            counts_of[nxt] = (c0, c1, cs)
            parent[nxt] = (state, step)
            heapq.heappush(open_heap, (f1, -g1, nb, next(tie), nxt, False))
        if later < math.inf:  # come back for the left-out successors if the search reaches their f
            heapq.heappush(open_heap, (later, neg_g, nbuf, next(tie), state, True))
        if len(best_g) > max_states:
            raise BudgetExceeded(FAILURE, f"memory bound of {max_states} stored states reached "
                                          f"after {expanded} expansions")
    raise BudgetExceeded(FAILURE, "search space exhausted without reaching the goal (no plan in the action model)")
