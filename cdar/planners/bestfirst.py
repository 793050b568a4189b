"""What the best-first searches share: the path from the root to a node, read back from parent links.

Both searches (:func:`cdar.planners.search.astar` and :func:`cdar.planners.fchs.fchs_search`)
store, for every node, ``parent[node] = (previous node, edge)``, and ``None``
for the root; ``parent`` is a dict or a list indexed by node.

>>> path_to({"c": ("b", 2), "b": ("a", 1), "a": None}, "c")
[1, 2]
>>> path_to([None, (0, "x"), (1, "y")], 2), path_to([None], 0)
(['x', 'y'], [])
"""

from __future__ import annotations

from typing import Any


def path_to(parent: Any, node: Any) -> list:
    """The edges from the root to ``node``, in order, by following ``parent`` links to the root."""
    edges = []
    while parent[node] is not None:
        node, edge = parent[node]
        edges.append(edge)
    edges.reverse()
    return edges
