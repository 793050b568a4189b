"""What the searches share: the path from the root to a node, how they stop, and how they run.

Both searches (:func:`cdar.planners.search.astar` and :func:`cdar.planners.fchs.fchs_search`)
store, for every node, ``parent[node] = (previous node, edge)``, and ``None``
for the root; ``parent`` is a dict or a list indexed by node.

>>> path_to({"c": ("b", 2), "b": ("a", 1), "a": None}, "c")
[1, 2]
>>> path_to([None, (0, "x"), (1, "y")], 2), path_to([None], 0)
(['x', 'y'], [])
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Any, Iterator, Optional, Protocol, TypeVar

from cdar.planners.base import FAILURE, Budget, BudgetExceeded

N = TypeVar("N")
E_co = TypeVar("E_co", covariant=True)


class ParentLinks(Protocol[N, E_co]):
    """``parent[node]``: ``(previous node, edge)``, or None at the root (a dict, or a list indexed by node)."""

    def __getitem__(self, node: N, /) -> Optional[tuple[N, E_co]]: ...


#: Goals a search refuses (its ``placeable`` test fails: their buffers find no poses) before it
#: takes the next goals untested: each test places the schedule's buffers, and a model whose goals
#: all fail it must still end. Beam search and FCHS's best-first search both count against it.
MAX_UNPLACED = 32

#: Why a search stops that has expanded its whole model without reaching the goal.
EXHAUSTED = "search space exhausted without reaching the goal (no plan in the action model)"


#: Seconds that freeing one stored node of a search takes (its state, parent link, queue and
#: dominance entries), held back from the time limit while the search runs (:func:`reserve_teardown`).
#: Measured when exact FCHS searches stop at their time limit (n = 15, rho = 0.5, D = 0.3, 2-core AMD
#: EPYC, CPython 3.11): 2.2-3.4 us a node at 750,000-800,000 nodes (60 s), more while another
#: process runs beside it, and 4.8 us at about 1.9 million (300 s: 9.1 s), where little of what is
#: freed is still in the processor's caches. An exact MCHS search frees its nodes faster (0.21 s for
#: 189,304 at n = 30, D = 0.4) and holds back more than it needs, a few tenths of a second.
FREE_SECONDS_PER_NODE = 5e-6

#: Seconds that emptying one entry of a search model's memo tables takes (FCHS's bound terms and
#: moves per arrangement, :meth:`cdar.planners.fchs.FcModel.caches`), held back likewise. Measured
#: when exact and anytime FCHS stop (same machine): 0.40 s for 197,000 entries at n = 15 (2.0 us),
#: 0.41 s for 567,000 at n = 40 (0.7 us), where its nodes took 4.2 and 2.6 us each.
FREE_SECONDS_PER_ENTRY = 2e-6


def reserve_teardown(budget: Budget, nodes: int, entries: int = 0) -> None:
    """Hold back from ``budget``'s time limit what freeing ``nodes`` stored nodes and ``entries`` cache entries takes.

    A search calls it as it stores nodes (and :func:`free_search` when it
    ends), so that the planner that ran it returns within its time limit.

    >>> budget = Budget(10.0)
    >>> reserve_teardown(budget, 1_000_000); budget.reserved
    5.0
    >>> reserve_teardown(budget, 1_000_000, 500_000); budget.reserved
    6.0
    >>> reserve_teardown(budget, 0); budget.reserved
    0.0
    """
    budget.reserved = FREE_SECONDS_PER_NODE * nodes + FREE_SECONDS_PER_ENTRY * entries


def free_search(budget: Budget, *held: Any) -> None:
    """End a search: empty the containers ``held`` of its stored nodes and release its reserve.

    Called in the search's ``finally``: a raised exception's traceback holds
    the search's frame, so its nodes are freed here, while the cyclic
    collector is still paused (:func:`collector_paused`), not after it
    resumes and would traverse all of them first.

    >>> budget, nodes = Budget(10.0), [1, 2, 3]
    >>> reserve_teardown(budget, len(nodes)); free_search(budget, nodes)
    >>> nodes, budget.reserved
    ([], 0.0)
    """
    for container in held:
        container.clear()
    budget.reserved = 0.0


def path_to(parent: ParentLinks[N, E_co], node: N) -> list[E_co]:
    """The edges from the root to ``node``, in order, by following ``parent`` links to the root."""
    edges: list[E_co] = []
    while (link := parent[node]) is not None:
        node, edge = link
        edges.append(edge)
    edges.reverse()
    return edges


def memory_bound_reached(max_states: int, expanded: int) -> BudgetExceeded:
    """The failure of a search that holds ``max_states`` stored states after ``expanded`` expansions.

    >>> str(memory_bound_reached(10, 3)), memory_bound_reached(10, 3).status
    ('memory bound of 10 stored states reached after 3 expansions', 'failure')
    """
    return BudgetExceeded(FAILURE, f"memory bound of {max_states} stored states reached after {expanded} expansions")


@contextmanager
def collector_paused() -> Iterator[None]:
    """Pause Python's cyclic garbage collector for the block (restored after it, errors included).

    A search allocates millions of tuples, ints and dict entries that form
    no reference cycles, so the collector has nothing to free, but its
    collections traverse them all: about 5 % of an exact MCHS search at
    n = 20, D = 0.4, and a third of an exact FCHS search of 100,000
    expansions at n = 15. Reference counting still frees what a search
    drops. A search run in the block must free what it stored before the
    block ends (:func:`free_search` in a ``finally``): the objects made
    while the collector was paused are all in its youngest generation, and
    its first collection after the block would traverse every one still
    alive (seconds after a search of a minute).

    >>> import gc
    >>> with collector_paused():
    ...     gc.isenabled()
    False
    >>> gc.isenabled()
    True
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
