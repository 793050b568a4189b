"""The bi-directional fall-back of the lazy pipeline: start and goal trees of concrete arrangements.

When lazy buffer allocation (:mod:`cdar.planners.buffers`) finds no pose for
a buffer, the pipeline (:mod:`cdar.planners.lazy`) keeps the valid prefix and
calls :func:`connect`, which searches between two trees whose nodes are
concrete arrangements, as TRLB does (the paper, Sec. V: "when buffer
allocation fails, we accept partial plans and conduct a bi-directional search
in the arrangement state to connect the start and goal arrangement"):

* the **start tree** is rooted at the arrangement the prefix reaches; it grows
  by planning (scheduler plus allocation, the pipeline's ``between``) from one
  of its nodes toward the goal root, or now and then toward another goal-tree
  node;
* the **goal tree** is rooted at the instance's goal; it grows by planning the
  *reversed* problem, from one of its nodes toward a start-tree node (the start
  root, now and then another); its plans are reversed in time when joined;
* a planning attempt that is only partly allocated still grows its tree by the
  arrangement its valid prefix reaches; each new node is then the target of
  the other tree, planning from the node of that tree nearest to it (fewest
  objects elsewhere), as in RRT-Connect, as TRLB does;
* the trees **connect** when a plan from a node of one tree reaches a node of
  the other fully allocated, or when a partial plan ends at an arrangement
  that is already a node of the other tree.

Each growth picks the tree's newest node half of the time (a dive) and a
random one otherwise. The scheduler is deterministic, so a node plans toward
each node of the other tree at most once (a repeat would only redraw buffer
samples). A node that makes no progress ``stuck_after`` times (no action
allocated, a known arrangement reached, or a scheduler that gives up at its
state bound, which makes it stuck at once), or has tried every target, is
**perturbed** instead (:func:`perturbation`): the object whose move frees the
most pending targets, preferring the one whose buffer found no pose last, is
moved by one pick-n-place to a random free pose of its arm's reach; the moved
arrangement becomes a child node. This is what gets the search out of dense
arrangements where no buffer of any schedule fits, as at density 0.4, where
the first schedule's allocation fails on nearly every instance.

The plan returned is the prefix, the start-tree path from its root to the
connecting start node, the connecting plan, and the goal-tree path from the
connecting goal node back to its root reversed (:func:`reverse_actions`),
each shifted to follow the previous (:func:`join`). It is checked with
:func:`cdar.validate.validate_plan` before it is returned.

The search shares the planner's :class:`~cdar.planners.base.Budget` (a tick
per planning attempt, a time check every round and before each candidate of
a perturbation; its ``BudgetExceeded`` passes through) and draws all randomness from one ``numpy`` generator, so a seed
fixes the result. It stops with ``BudgetExceeded(FAILURE, ...)`` after
``max_rounds`` rounds without a connection.

Example
-------
>>> import numpy as np
>>> from cdar.generators import random_instance
>>> from cdar.planners.base import Budget
>>> from cdar.planners.buffers import allocate_buffers
>>> from cdar.planners.lazy import plan_between
>>> from cdar.planners.mchs import StepScheduler
>>> from cdar.validate import validate_plan
>>> from cdar.plan import Plan
>>> inst, budget, rng = random_instance(n=10, density=0.4, overlap=0.5, seed=1), Budget(30), np.random.default_rng(0)
>>> def between(start, goal):
...     return plan_between(inst, StepScheduler(), budget, rng, start, goal).alloc
>>> prefix = allocate_buffers(inst, [], rng)  # start from the start arrangement
>>> actions, stats = connect(inst, prefix, between, budget, rng)
>>> validate_plan(inst, Plan("steps", tuple(actions))).ok, stats["connected_from"] in ("start", "goal")
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence, Union

import numpy as np

from cdar.errors import PlannerError
from cdar.model import Instance
from cdar.plan import Action, Plan, join, reverse_actions
from cdar.planners.base import FAILURE, Budget, BudgetExceeded, NoPlanExists
from cdar.planners.buffers import Allocation

#: Plans from one concrete arrangement to another: the pipeline's scheduler plus allocation.
Between = Callable[[np.ndarray, np.ndarray], Allocation]

START, GOAL = "start", "goal"


# -- perturbation ------------------------------------------------------------------------
def perturbation(
    instance: Instance,
    positions: np.ndarray,
    targets: np.ndarray,
    rng: np.random.Generator,
    samples: int = 400,
    prefer: Sequence[int] = (),
    arms: Sequence[int] = (0, 1),
    budget: Optional[Budget] = None,
) -> Optional[Action]:
    """One pick-n-place that moves a goal blocker of ``positions`` to a random free pose, or None.

    ``targets`` is where the search is heading (the goal for the start tree,
    the start root for the goal tree). Candidates are the objects whose pose
    overlaps the target of another object not yet at its target (every object
    not at its target when none blocks); for each, every arm reaching it, and
    ``samples`` uniform poses of the table inside that arm's reach, keeping
    ``2r + min_gap`` from every other disc (so the action is valid on its own,
    from ``positions``). An object's best pose overlaps the fewest pending
    targets, then lies nearest its own target. The move that unblocks the
    most targets (those its pose blocks now, less those its new pose blocks)
    wins; ties go to the objects of ``prefer`` (the search passes the object
    whose buffer found no pose in the last attempt: the scheduler wanted it
    out of the way), then to a random order. If no move unblocks anything,
    the first free pose found is used. The action spans ``[0, 1]``. With a
    ``budget`` (:class:`~cdar.planners.base.Budget`), its time is checked
    before each candidate object.

    >>> from cdar.model import Instance, strip_reach
    >>> inst = Instance(1.0, 0.4, 0.1, strip_reach(1.0, 1.0), [[0.3, 0.2], [0.5, 0.2]], [[0.5, 0.2], [0.3, 0.2]])
    >>> a = perturbation(inst, inst.start, inst.goal, np.random.default_rng(0))
    >>> other = 1 - a.object                   # the pose left must clear the other disc and its goal
    >>> [bool(np.hypot(*np.subtract(a.to, p)) >= 0.2) for p in (inst.start[other], inst.goal[other])]
    [True, True]
    """
    pos = np.asarray(positions, dtype=float)
    tgt = np.asarray(targets, dtype=float)
    n, r = len(pos), instance.radius
    limit = 2.0 * r - instance.eps  # the dependency test's overlap (formats.md, "Dependency")
    away = np.hypot(*(pos - tgt).T) > instance.tol
    # blocks[i, j]: object j's pose overlaps the target of object i (i != j, i still away).
    dist = np.hypot(tgt[:, None, 0] - pos[None, :, 0], tgt[:, None, 1] - pos[None, :, 1])
    blocks = (dist < limit) & away[:, None]
    np.fill_diagonal(blocks, False)
    blockers = np.flatnonzero(blocks.any(axis=0))
    candidates = blockers if len(blockers) else np.flatnonzero(away)
    first = [int(o) for o in prefer if 0 <= o < n and away[o]]
    fallback: Optional[Action] = None
    best: Optional[Action]
    best, best_gain = None, 0
    for o in first + [int(o) for o in rng.permutation(candidates) if int(o) not in first]:
        if budget is not None:
            budget.check_time()  # one perturbation samples for every candidate: 2.4 s in all at n = 300
        able = [k for k in arms if instance.reaches(k, pos[o])]
        for arm in rng.permutation(able):
            found = _free_pose(instance, pos, tgt, away, o, int(arm), rng, samples)
            if found is None:
                continue
            pose, blocked = found
            action = Action(
                o, (int(arm),), (float(pos[o][0]), float(pos[o][1])), (float(pose[0]), float(pose[1])), 0, 1
            )
            gain = int(blocks[:, o].sum()) - blocked
            if gain > best_gain:
                best, best_gain = action, gain
            fallback = fallback or action
    return best or fallback


def _free_pose(
    instance: Instance,
    pos: np.ndarray,
    tgt: np.ndarray,
    away: np.ndarray,
    o: int,
    arm: int,
    rng: np.random.Generator,
    samples: int,
) -> Optional[tuple[np.ndarray, int]]:
    """The best of ``samples`` free poses for object ``o`` carried by ``arm``: ``(pose, targets it blocks)``."""
    r = instance.radius
    lo, hi = max(r, instance.reach[arm][0]), min(instance.width - r, instance.reach[arm][1])
    if lo > hi:
        return None
    cand = np.column_stack([rng.uniform(lo, hi, samples), rng.uniform(r, instance.height - r, samples)])
    others = np.arange(len(pos)) != o
    obs = pos[others]
    if len(obs):
        d = np.hypot(cand[:, None, 0] - obs[None, :, 0], cand[:, None, 1] - obs[None, :, 1]).min(axis=1)
        cand = cand[d >= 2.0 * r + instance.min_gap]
    if not len(cand):
        return None
    pending = tgt[others & away]
    if len(pending):
        d = np.hypot(cand[:, None, 0] - pending[None, :, 0], cand[:, None, 1] - pending[None, :, 1])
        blocked = (d < 2.0 * r - instance.eps).sum(axis=1)
    else:
        blocked = np.zeros(len(cand), dtype=int)
    detour = np.hypot(*(cand - tgt[o]).T)
    best = int(np.lexsort((detour, blocked))[0])
    return cand[best], int(blocked[best])


# -- the trees ---------------------------------------------------------------------------
@dataclass
class Node:
    """A concrete arrangement of a tree, the node it was reached from and how.

    ``actions`` go from the parent's arrangement to this one, timed from 0, in
    the tree's own direction (for the goal tree: the reversed problem's time).
    ``failures`` counts the attempts from this node that made no progress,
    ``tried`` the other tree's nodes that attempts from it aimed at, ``hint``
    the object whose buffer found no pose in the last failed one (-1: none).
    """

    positions: np.ndarray
    parent: Optional[int]
    actions: list[Action] = field(default_factory=list)
    failures: int = 0
    tried: set[int] = field(default_factory=set)
    hint: int = -1


class _Tree:
    def __init__(self, root: np.ndarray, tol: float):
        self.nodes = [Node(np.array(root, dtype=float), None)]
        self.tol = tol

    def add(self, positions: np.ndarray, parent: int, actions: Sequence[Action]) -> int:
        self.nodes.append(Node(np.array(positions, dtype=float), parent, list(actions)))
        return len(self.nodes) - 1

    def differing(self, positions: np.ndarray) -> np.ndarray:
        """For every node, how many objects of ``positions`` are elsewhere."""
        stack = np.stack([nd.positions for nd in self.nodes])
        counts: np.ndarray = (np.hypot(*(stack - positions).transpose(2, 0, 1)) > self.tol).sum(axis=1)
        return counts

    def find(self, positions: np.ndarray) -> Optional[int]:
        hits = np.flatnonzero(self.differing(positions) == 0)
        return int(hits[0]) if len(hits) else None

    def nearest(self, positions: np.ndarray) -> int:
        return int(np.argmin(self.differing(positions)))

    def path(self, i: int) -> list[list[Action]]:
        """The edges' action lists from the root to node ``i``, root side first."""
        edges: list[list[Action]] = []
        while (up := self.nodes[i].parent) is not None:
            edges.append(self.nodes[i].actions)
            i = up
        return edges[::-1]


@dataclass
class _Link:
    start_node: int
    goal_node: int
    actions: list[Action]  # from the start node's arrangement to the goal node's
    side: str  # the tree whose plan made the connection


class _Search:
    def __init__(
        self,
        instance: Instance,
        prefix: Allocation,
        between: Between,
        budget: Budget,
        rng: np.random.Generator,
        explore: float,
        stuck_after: int,
        samples: int,
        arms: tuple[int, ...],
    ):
        self.instance, self.between, self.budget, self.rng, self.arms = instance, between, budget, rng, arms
        self.explore, self.stuck_after, self.samples = explore, stuck_after, samples
        tol = instance.tol
        self.trees = {START: _Tree(prefix.positions, tol), GOAL: _Tree(instance.goal, tol)}
        # Where each tree's plans head when it perturbs: the other tree's root.
        self.targets = {START: np.asarray(instance.goal, float), GOAL: np.array(prefix.positions, float)}
        self.attempts = self.perturbations = 0
        if not prefix.actions:  # the pipeline's own attempt, start to goal, was this pair's
            self.trees[START].nodes[0].tried.add(0)
            self.trees[START].nodes[0].failures = 1
            self.trees[START].nodes[0].hint = -1 if prefix.failed is None else prefix.failed.object

    @staticmethod
    def other(side: str) -> str:
        return GOAL if side == START else START

    def link(self, side: str, i: int, j: int, actions: Sequence[Action]) -> _Link:
        """A connection by a plan from node ``i`` of ``side`` to node ``j`` of the other tree."""
        if side == START:
            return _Link(i, j, list(actions), side)
        return _Link(j, i, reverse_actions(actions), side)

    def new_node(
        self, side: str, parent: int, positions: np.ndarray, actions: Sequence[Action]
    ) -> tuple[Optional[_Link], int]:
        """Add a node to ``side``: ``(link, index)``, the link not None if the other tree holds it already."""
        k = self.trees[side].add(positions, parent, actions)
        m = self.trees[self.other(side)].find(positions)
        if m is not None:
            return self.link(side, k, m, []), k
        return None, k

    def extend(self, side: str, i: int, j: int) -> tuple[Optional[_Link], Optional[int]]:
        """Plan from node ``i`` of ``side`` toward node ``j`` of the other tree: ``(link, new node)``."""
        tree, node = self.trees[side], self.trees[side].nodes[i]
        self.budget.tick()
        self.attempts += 1
        # The scheduler is deterministic: planning this pair again would repeat its schedule and
        # only redraw the buffer samples, so each pair is tried once.
        node.tried.add(j)
        alloc: Optional[Allocation]
        try:
            alloc = self.between(node.positions, self.trees[self.other(side)].nodes[j].positions)
        except (BudgetExceeded, NoPlanExists) as exc:
            if exc.status != FAILURE:
                raise
            alloc = None  # the scheduler gave up on this pair (memory bound, or no schedule): no progress from here
        if alloc is not None and alloc.complete:
            return self.link(side, i, j, alloc.actions), None
        if alloc is not None and alloc.actions and tree.find(alloc.positions) is None:
            return self.new_node(side, i, alloc.positions, alloc.actions)
        # No progress. A scheduler that gave up here (its state bound, after many seconds) is likely to give up
        # again from this node toward any target: perturb it next time rather than retry.
        node.failures = max(node.failures + 1, self.stuck_after if alloc is None else 0)
        node.hint = -1 if alloc is None or alloc.failed is None else alloc.failed.object
        return None, None

    def pick(self, side: str) -> int:
        """A node to grow from: the newest half of the time (a dive), else one at random."""
        size = len(self.trees[side].nodes)
        return size - 1 if self.rng.random() < 0.5 else int(self.rng.integers(size))

    def unstick(self, side: str, i: int) -> tuple[Optional[_Link], Optional[int]]:
        """A child of stuck node ``i`` by a perturbation: ``(link, child)``, ``child`` None if none is found."""
        node = self.trees[side].nodes[i]
        action = perturbation(
            self.instance,
            node.positions,
            self.targets[side],
            self.rng,
            self.samples,
            prefer=[node.hint],
            arms=self.arms,
            budget=self.budget,
        )
        if action is None:
            return None, None
        self.perturbations += 1
        moved = node.positions.copy()
        moved[action.object] = action.to
        return self.new_node(side, i, moved, [action])

    def grow(self, side: str) -> Optional[_Link]:
        """One growth of ``side``, then one connection attempt of the other tree toward its new node."""
        tree, other = self.trees[side], self.trees[self.other(side)]
        i: Optional[int]  # None when a perturbation finds no child
        i = self.pick(side)
        node = tree.nodes[i]
        untried = [j for j in range(len(other.nodes)) if j not in node.tried]
        if node.failures >= self.stuck_after or not untried:
            link, i = self.unstick(side, i)
            if link is not None or i is None:
                return link
            untried = list(range(len(other.nodes)))
        if 0 in untried and self.rng.random() >= self.explore:
            j = 0  # the other tree's root
        else:
            j = untried[int(self.rng.integers(len(untried)))]
        link, new = self.extend(side, i, j)
        if link is not None or new is None:
            return link
        # RRT-Connect: the other tree plans toward the new node from its nearest node.
        k = other.nearest(tree.nodes[new].positions)
        link, _ = self.extend(self.other(side), k, new)
        return link

    def plan(self, prefix: Allocation, link: _Link) -> list[Action]:
        start_edges = self.trees[START].path(link.start_node)
        goal_edges = self.trees[GOAL].path(link.goal_node)
        back = [reverse_actions(edge) for edge in reversed(goal_edges)]
        return join([prefix.actions, *start_edges, link.actions, *back])


def connect(
    instance: Instance,
    prefix: Allocation,
    between: Between,
    budget: Budget,
    rng: np.random.Generator,
    max_rounds: int = 200,
    explore: float = 0.3,
    stuck_after: int = 2,
    samples: int = 400,
    arms: tuple[int, ...] = (0, 1),
) -> tuple[list[Action], dict[str, Union[int, str]]]:
    """A step plan from ``instance.start`` to ``instance.goal`` that begins with ``prefix``'s actions.

    ``prefix`` is a partial :class:`~cdar.planners.buffers.Allocation` (its
    ``actions`` reach ``prefix.positions`` from the start); ``between(start,
    goal)`` plans between two concrete arrangements of the instance's table.
    Each round grows the start tree, then the goal tree (see the module
    docstring); ``explore`` is the chance of aiming at a random node of the
    other tree instead of its root, ``stuck_after`` the failed attempts after
    which a node is perturbed, ``samples`` the poses tried per perturbation,
    ``arms`` the arms perturbations may use (the single-arm planner's: arm 0).

    Returns ``(actions, stats)``: the actions (:class:`cdar.plan.Action`,
    steps clock, ordered by start) of a plan validated with
    :func:`cdar.validate.validate_plan`, and ``stats`` with ``rounds``,
    ``start_nodes``, ``goal_nodes``, ``connected_from`` (``"start"`` or
    ``"goal"``: the tree whose plan made the connection), ``attempts``
    (planning calls) and ``perturbations``. Raises ``BudgetExceeded`` when
    the budget runs out (passed through) or, with status ``"failure"``, when
    ``max_rounds`` rounds find no connection.
    """
    if max_rounds < 1:
        raise PlannerError(f"max_rounds={max_rounds} must be >= 1")
    search = _Search(instance, prefix, between, budget, rng, explore, stuck_after, samples, tuple(arms))
    link: Optional[_Link] = None
    rounds = 0
    if search.trees[GOAL].find(prefix.positions) is not None:
        link = _Link(0, 0, [], START)  # the prefix already ends at the goal
    while link is None:
        if rounds >= max_rounds:
            raise BudgetExceeded(
                FAILURE,
                f"bi-directional search found no connection in {max_rounds} rounds "
                f"({len(search.trees[START].nodes)} start nodes, "
                f"{len(search.trees[GOAL].nodes)} goal nodes)",
            )
        budget.check_time()
        rounds += 1
        link = search.grow(START) or search.grow(GOAL)
    actions = search.plan(prefix, link)
    from cdar.validate import validate_plan  # the independent checker (formats.md), not a planner helper

    report = validate_plan(instance, Plan("steps", tuple(actions)))
    if not report.ok:
        raise BudgetExceeded(FAILURE, f"the bi-directional search joined an invalid plan: {report.violations[0]}")
    stats: dict[str, Union[int, str]] = {
        "rounds": rounds,
        "start_nodes": len(search.trees[START].nodes),
        "goal_nodes": len(search.trees[GOAL].nodes),
        "connected_from": link.side,
        "attempts": search.attempts,
        "perturbations": search.perturbations,
    }
    return actions, stats
