"""The dependency graph of an instance (Sec. III-B of the paper).

Object ``i`` depends on object ``j`` (arc ``i -> j``) when ``i``'s goal overlaps
``j``'s start: ``j`` must leave its start before ``i`` reaches its goal. An
acyclic graph means the instance is *monotone* (every object can go straight
to its goal in a topological order); cycles need a buffer or, with two arms, a
coordinated move.

Example
-------
>>> from cdar.model import Instance
>>> inst = Instance(1.0, 1.0, 0.1, ((0, 1), (0, 1)),
...                 start=[[0.2, 0.5], [0.5, 0.5]], goal=[[0.5, 0.5], [0.2, 0.5]])
>>> g = dependency_graph(inst)
>>> sorted(g.edges), is_monotone(g), cyclic_components(g)
([(0, 1), (1, 0)], False, [[0, 1]])
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from cdar.model import Instance


def dependency_matrix(instance: Instance) -> np.ndarray:
    """``M[i, j]`` is True when goal ``i`` overlaps start ``j`` (``i != j``).

    Overlap as in formats.md: centre distance ``< 2r - eps``.
    """
    g, s = instance.goal, instance.start
    diff = g[:, None, :] - s[None, :, :]
    m = np.hypot(diff[..., 0], diff[..., 1]) < 2.0 * instance.radius - instance.eps
    np.fill_diagonal(m, False)
    return np.asarray(m)


def dependency_graph(instance: Instance) -> nx.DiGraph[int]:
    """The dependency graph: nodes ``0..n-1``, arc ``i -> j`` when ``i`` depends on ``j``."""
    g: nx.DiGraph[int] = nx.DiGraph()
    g.add_nodes_from(range(instance.n))
    i, j = np.nonzero(dependency_matrix(instance))
    g.add_edges_from(zip(i.tolist(), j.tolist()))
    return g


def is_monotone(graph: nx.DiGraph[int]) -> bool:
    """True when the dependency graph is acyclic (no buffer or coordination needed)."""
    return bool(nx.is_directed_acyclic_graph(graph))


def strongly_connected_components(graph: nx.DiGraph[int]) -> list[list[int]]:
    """All strongly connected components, each sorted, largest first then by first node."""
    comps = [sorted(c) for c in nx.strongly_connected_components(graph)]
    return sorted(comps, key=lambda c: (-len(c), c[0]))


def cyclic_components(graph: nx.DiGraph[int]) -> list[list[int]]:
    """The strongly connected components that contain a cycle (size > 1, or a self-loop)."""
    return [c for c in strongly_connected_components(graph) if len(c) > 1 or graph.has_edge(c[0], c[0])]
