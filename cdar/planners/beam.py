"""Beam search: a fast, incomplete search for a good schedule in a best-first search model.

FCHS's best-first searches (:func:`cdar.planners.fchs.fchs_search`) take the
node of least f, and with continuous costs nearly every node of a large
instance has an f close to the least: exact or focal search widens thousands
of them before it reaches a goal at n = 40. Beam search goes down one layer
per commit and keeps only the ``width`` best nodes of each layer, so it
reaches a goal after about ``depth x width`` expansions, whatever the bound's
gap. Its schedule comes with no proof of quality (the search can drop every
node of an optimal schedule); what it proves is only the root's f.

The model is duck-typed (:class:`cdar.planners.fchs.FcModel` is one):
``root()``, ``successors(state)`` (``(next_state, edge)`` pairs),
``lower_bound(state)`` (an admissible f, the makespan itself at a goal),
``stay_term(state)`` (added to f to rank nodes: 0, or a tie-breaking term), ``is_goal(state)``,
``makespan(state)`` and ``signature(state)`` (nodes of one layer with the same
signature are duplicates: only the one of least rank is kept), and ``caches()``
(the memo tables the search fills, emptied when it ends).

Like the best-first searches it runs with Python's cyclic collector paused
and frees its nodes and empties the model's caches before it ends
(:func:`~cdar.planners.bestfirst.collector_paused`):
the collections would otherwise traverse every stored node and the model's
caches, a quarter of a beam's time at n = 30.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Optional

from cdar.planners.base import Budget, BudgetExceeded
from cdar.planners.bestfirst import MAX_UNPLACED, collector_paused, free_search, path_to
from cdar.planners.search import SearchCapReached


@collector_paused()
def beam_search(
    model: Any,
    budget: Budget,
    width: int,
    below: Optional[float] = None,
    placeable: Optional[Callable[[list[Any]], bool]] = None,
    max_unplaced: int = MAX_UNPLACED,
    viable: Optional[Callable[[Any, Callable[[], list[Any]]], bool]] = None,
) -> tuple[list[Any], dict[str, Any]]:
    """A schedule of ``model`` found by beam search of ``width`` nodes per layer: ``(edges, stats)``.

    Layer ``i`` holds nodes of ``i`` commits. Every node of a layer is
    expanded (one budget tick each); a successor gets ``f =
    max(lower_bound, parent's f)`` (pathmax) and is dropped when ``f`` is not
    below the best goal found so far (or ``below``); of the successors of one
    signature the one of least rank (``f + stay_term``; ties: the one
    generated first) is kept; the next layer is the ``width`` of least rank. A
    successor that is a goal becomes the best goal if its makespan is the
    least so far and ``placeable`` (if given) accepts its edges; a goal it
    refuses (``unplaced``) is dropped and the beam goes on; after
    ``max_unplaced`` refusals goals are taken untested. The search ends
    when a layer is empty. ``viable(state, edges)`` (``edges()`` gives the
    edges from the root): a test of a node before it joins its layer, taken
    in rank order until the layer is full; a node it refuses
    (``not_viable``) is dropped, so the layer keeps nodes that can still
    become accepted goals instead of filling up with dead ones.

    ``stats``: ``expanded``, ``generated``, ``pruned`` (duplicates),
    ``cut_off``, ``unplaced``, ``not_viable``, ``h_start`` (the root's f), ``lower_bound`` (the least of
    ``h_start`` and the schedule's makespan: a proven bound on the model's
    optimum, as f is admissible), ``schedule_fc`` (the schedule's makespan)
    and ``beam_width``. Raises
    :class:`~cdar.planners.search.SearchCapReached` when no goal (below
    ``below``) was reached: the beam may have dropped it, so that proves
    nothing about the model.

    >>> from cdar.catalog import load_instance_file
    >>> from cdar.planners.fchs import FcModel
    >>> from cdar.timing import FCParams
    >>> inst = load_instance_file("fig2_left")
    >>> model = FcModel(inst, FCParams().resolve(inst))
    >>> edges, stats = beam_search(model, Budget(30.0), width=4)
    >>> stats["lower_bound"] <= stats["schedule_fc"], len(edges) > 0
    (True, True)
    """
    if int(width) < 1:
        raise ValueError(f"beam width {width} must be >= 1")
    root = model.root()
    h_start = float(model.lower_bound(root))
    limit = math.inf if below is None else float(below)
    # Each node of the search: its state, f, and its parent link (parent node, edge) for path_to.
    states: list[Any] = [root]
    fval: list[float] = [h_start]
    parent: list[Any] = [None]
    layer = [0]
    best, best_node = math.inf, -1
    chosen: dict[Any, tuple[Any, ...]] = {}  # of the next layer: signature -> (rank, state, f, parent node, edge)
    expanded = generated = pruned = cut_off = unplaced = not_viable = 0

    def counts() -> dict[str, Any]:
        return {
            "expanded": expanded,
            "generated": generated,
            "pruned": pruned,
            "cut_off": cut_off,
            "unplaced": unplaced,
            "not_viable": not_viable,
            "pops": expanded,
            "h_start": h_start,
            "beam_width": int(width),
        }

    try:  # the nodes are freed however the search ends, while the collector is still paused
        while layer:
            chosen = {}
            for node in layer:
                budget.tick()
                expanded += 1
                f_parent = fval[node]
                for nxt, edge in model.successors(states[node]):
                    budget.check_time()
                    generated += 1
                    f = max(float(model.lower_bound(nxt)), f_parent)
                    if f >= min(best, limit):
                        cut_off += 1
                        continue
                    if model.is_goal(nxt):
                        states.append(nxt)
                        fval.append(f)
                        parent.append((node, edge))
                        if (
                            placeable is not None
                            and unplaced < max_unplaced
                            and not placeable(path_to(parent, len(states) - 1))
                        ):
                            unplaced += 1
                            continue
                        best = float(model.makespan(nxt))
                        best_node = len(states) - 1
                        continue
                    sig = model.signature(nxt)
                    rank = f + float(model.stay_term(nxt))
                    held = chosen.get(sig)
                    if held is not None:
                        pruned += 1
                        if held[0] <= rank:
                            continue
                    chosen[sig] = (rank, nxt, f, node, edge)
            layer = []
            for _rank, nxt, f, node, edge in sorted(chosen.values(), key=lambda c: c[0]):  # stable: ties keep order
                if len(layer) == int(width):
                    break
                if f >= min(best, limit):  # a goal found later in this layer cut it off
                    continue
                if viable is not None and not viable(nxt, _edges_to(parent, node, edge)):
                    not_viable += 1
                    continue
                states.append(nxt)
                fval.append(f)
                parent.append((node, edge))
                layer.append(len(states) - 1)
        if best_node < 0:  # raised here, so that the handler below gives it the counts
            below_text = "" if below is None else f" below {below:g}"
            raise SearchCapReached(f"beam search of width {width} reached no schedule{below_text}")
        return path_to(parent, best_node), {**counts(), "lower_bound": min(h_start, best), "schedule_fc": best}
    except BudgetExceeded as exc:  # SearchCapReached among them
        exc.stats.update(counts(), lower_bound=h_start)
        raise
    finally:
        free_search(budget, states, fval, parent, layer, chosen, *model.caches())


def _edges_to(parent: list[Any], node: int, edge: Any) -> Callable[[], list[Any]]:
    """The edges from the root through ``node`` and then ``edge``, built only when called."""
    return lambda: [*path_to(parent, node), edge]
