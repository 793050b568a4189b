"""The primitive action repertoire over arrangement states (Sec. IV of the paper).

An *arrangement state* is a tuple with one status per object:

* ``S`` at its start pose, ``G`` at its goal pose,
* ``B0`` / ``B1`` in a buffer reached by arm 0 / arm 1 (the paper's B(r1), B(r2)),
* ``BS`` in a buffer in the shared strip, reached by both arms (cdar's addition:
  it lets an object cross between the arms by a *relay*).

Buffer poses are unknown here: goal availability comes from the dependency
graph alone (a goal is free once every object whose start overlaps it has left
its start), so the schedulers need no collision checks; the lazy pipeline
(:mod:`cdar.planners.lazy`) finds concrete buffer poses afterwards.

A :class:`Move` is one primitive action of one step: ``(object, arms, src,
dst)``, ``arms == (k,)`` for a pick-n-place, ``(giver, receiver)`` for a
handoff. A step is a tuple of moves that two arms can do at once. The
repertoire (:func:`successors`) is the paper's three kinds:

1. individual pick-n-places by one or both arms, to a goal that is free now or
   to a buffer;
2. the coordinated pick-n-place: arm k sends object o (from S or a buffer) to
   its goal while the other arm clears that goal's *last* blocker b in the same
   step; b goes to its own goal if that is free after the step (o has left its
   start), else to a buffer. This breaks 2-cycles without a buffer;
3. the coordinated handoff of an object that no single arm can take from its
   current pose to its goal: into the goal if free, else into a buffer of the
   receiver.

Pruning rules that keep the repertoire small (documented, shared by every
scheduler and by the exhaustive search of the tests):

* objects at ``G`` never move; no buffer-to-buffer moves;
* only an object at ``S`` moves to a buffer, and only when its start blocks
  the goal of an object not at ``G`` or when it must cross between the arms
  (then only to ``BS``, a relay);
* the buffer class of a move by arm k: ``BS`` when the strip exists and the
  object's goal is reached by the other arm (so either arm may finish it),
  else ``B{k}``; a handoff into a buffer uses the receiver's class ``B{q}``.

Example
-------
>>> from cdar.model import Instance, strip_reach
>>> inst = Instance(1.0, 1.0, 0.1, strip_reach(1.0, 1.0),
...                 start=[[0.2, 0.5], [0.4, 0.5]], goal=[[0.4, 0.5], [0.2, 0.5]])
>>> prob = Problem.from_instance(inst)
>>> swap = [step for step, state in successors(prob, prob.start_state()) if state == (G, G)]
>>> len(swap) > 0
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, NamedTuple, Optional

import numpy as np

from cdar.dependency import dependency_matrix
from cdar.model import ARM0, ARM1, BOTH, Instance

S, G, B0, B1, BS = 0, 1, 2, 3, 4
STATUS_NAMES = ("S", "G", "B0", "B1", "BS")
BUFFER_OF_ARM = (B0, B1)
ARM_BIT = (ARM0, ARM1)


class Move(NamedTuple):
    """One primitive action: ``object`` goes from status ``src`` to ``dst`` by ``arms``."""

    object: int
    arms: tuple[int, ...]
    src: int
    dst: int

    def __repr__(self) -> str:
        arms = "->".join(map(str, self.arms))
        return f"Move(o{self.object} arm{arms} {STATUS_NAMES[self.src]}->{STATUS_NAMES[self.dst]})"


#: An arrangement state: one status (``S``, ``G``, ``B0``, ``B1``, ``BS``) per object.
State = tuple[int, ...]
#: The moves of one action step, arm 0's first.
Step = tuple[Move, ...]


@dataclass(frozen=True)
class Problem:
    """A compact view of an instance for the schedulers (tuples and ints only).

    ``start_mask[i]`` / ``goal_mask[i]``: arms reaching object i's start / goal;
    ``blockers[i]``: objects whose start overlaps i's goal (the dependency
    arcs out of i); ``blocking[j]``: objects whose goal j's start overlaps;
    ``shared``: whether a shared strip exists (rho > 0); ``arms``: the arms in
    use (both, or one for the single-arm search).
    """

    n: int
    start_mask: tuple[int, ...]
    goal_mask: tuple[int, ...]
    blockers: tuple[tuple[int, ...], ...]
    blocking: tuple[tuple[int, ...], ...]
    shared: bool
    arms: tuple[int, ...] = (0, 1)
    home: tuple[int, ...] = ()  # objects whose start is their goal: at G from the start

    @classmethod
    def from_instance(cls, instance: Instance, arms: tuple[int, ...] = (0, 1)) -> "Problem":
        dep = dependency_matrix(instance)
        blockers = tuple(tuple(np.nonzero(dep[i])[0].tolist()) for i in range(instance.n))
        blocking = tuple(tuple(np.nonzero(dep[:, j])[0].tolist()) for j in range(instance.n))
        (a0, b0), (a1, b1) = instance.reach
        shared = min(b0, b1) - max(a0, a1) > instance.eps  # a strip of positive width
        offset = np.hypot(*(instance.start - instance.goal).T)
        home = tuple(np.nonzero(offset <= instance.tol)[0].tolist())
        return cls(
            n=instance.n,
            start_mask=tuple(int(m) for m in instance.reach_masks(instance.start)),
            goal_mask=tuple(int(m) for m in instance.reach_masks(instance.goal)),
            blockers=blockers,
            blocking=blocking,
            shared=shared,
            arms=tuple(arms),
            home=home,
        )

    def start_state(self) -> State:
        """Every object at its start, except those whose start is their goal (already ``G``)."""
        return tuple(G if i in self.home else S for i in range(self.n))

    def goal_state(self) -> State:
        return (G,) * self.n

    def status_mask(self, i: int, status: int) -> int:
        """Arms that reach object ``i`` in ``status``."""
        if status == S:
            return self.start_mask[i]
        if status == G:
            return self.goal_mask[i]
        return (ARM0, ARM1, BOTH)[status - B0]

    def goal_free(self, state: State, i: int, lifted: int = -1) -> bool:
        """Whether ``i``'s goal is free: no blocker at its start (``lifted`` has just left it)."""
        return all(state[j] != S or j == lifted for j in self.blockers[i])

    def buffer_class(self, i: int, arm: int) -> int:
        """The buffer class arm ``arm`` uses for object ``i`` (see the module's pruning rules)."""
        if self.shared and len(self.arms) == 2 and self.goal_mask[i] & ARM_BIT[1 - arm]:
            return BS
        return BUFFER_OF_ARM[arm]


def _needs_vacating(prob: Problem, state: State, j: int) -> bool:
    """Whether object ``j`` (at S) blocks the goal of some object not at G."""
    return any(state[i] != G for i in prob.blocking[j])


def arm_options(prob: Problem, state: State, arm: int) -> list[Move]:
    """Individual pick-n-places arm ``arm`` can do in ``state`` on its own (goals free now)."""
    bit = ARM_BIT[arm]
    out: list[Move] = []
    for i, st in enumerate(state):
        if st == G:
            continue
        if not prob.status_mask(i, st) & bit:
            continue
        if prob.goal_mask[i] & bit and prob.goal_free(state, i):
            out.append(Move(i, (arm,), st, G))
        if st == S:
            crossing = not (prob.start_mask[i] & prob.goal_mask[i])
            if _needs_vacating(prob, state, i):
                out.append(Move(i, (arm,), S, prob.buffer_class(i, arm)))
            elif crossing and prob.shared and len(prob.arms) == 2:
                out.append(Move(i, (arm,), S, BS))  # a relay through the shared strip
    return out


def handoffs(prob: Problem, state: State) -> list[Move]:
    """Coordinated handoffs: objects no single arm takes from their pose to their goal."""
    if len(prob.arms) < 2:
        return []
    out: list[Move] = []
    for i, st in enumerate(state):
        if st == G:
            continue
        smask = prob.status_mask(i, st)
        if smask & prob.goal_mask[i]:
            continue
        giver = 0 if smask & ARM0 else 1
        receiver = 1 - giver
        if prob.goal_free(state, i):
            out.append(Move(i, (giver, receiver), st, G))
        elif st == S:
            out.append(Move(i, (giver, receiver), S, BUFFER_OF_ARM[receiver]))
    return out


def coordinated(prob: Problem, state: State) -> list[Step]:
    """Coordinated pick-n-places: one arm fills a goal whose last blocker the other arm clears."""
    if len(prob.arms) < 2:
        return []
    out: list[Step] = []
    for i, st in enumerate(state):
        if st == G:
            continue
        at_start = [j for j in prob.blockers[i] if state[j] == S]
        if len(at_start) != 1:
            continue
        b = at_start[0]
        smask, gmask = prob.status_mask(i, st), prob.goal_mask[i]
        for k in (0, 1):
            bit, other = ARM_BIT[k], 1 - k
            if not (smask & bit and gmask & bit and prob.start_mask[b] & ARM_BIT[other]):
                continue
            lifted = i if st == S else -1
            if prob.goal_mask[b] & ARM_BIT[other] and prob.goal_free(state, b, lifted):
                clear = Move(b, (other,), S, G)
            else:
                clear = Move(b, (other,), S, prob.buffer_class(b, other))
            out.append((Move(i, (k,), st, G), clear) if k == 0 else (clear, Move(i, (k,), st, G)))
    return out


def apply(state: State, step: Step) -> State:
    """The state after ``step``."""
    s = list(state)
    for m in step:
        s[m.object] = m.dst
    return tuple(s)


def successors(prob: Problem, state: State) -> Iterator[tuple[Step, State]]:
    """Every ``(step, next_state)`` of the repertoire, one per distinct next state.

    Steps are tuples of moves, arm 0's first. With a single arm in use only
    one-move steps are generated.
    """
    seen: set[State] = set()
    opts = {k: arm_options(prob, state, k) for k in prob.arms}

    def emit(step: Step) -> Optional[State]:
        nxt = apply(state, step)
        if nxt not in seen:
            seen.add(nxt)
            return nxt
        return None

    for k in prob.arms:
        for m in opts[k]:
            nxt = emit((m,))
            if nxt is not None:
                yield (m,), nxt
    if len(prob.arms) < 2:
        return
    for pair in coordinated(prob, state):
        nxt = emit(pair)
        if nxt is not None:
            yield pair, nxt
    for m in handoffs(prob, state):
        nxt = emit((m,))
        if nxt is not None:
            yield (m,), nxt
    for m0 in opts[0]:
        for m1 in opts[1]:
            if m0.object == m1.object:
                continue
            nxt = emit((m0, m1))
            if nxt is not None:
                yield (m0, m1), nxt
