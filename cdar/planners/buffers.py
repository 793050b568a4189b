"""Lazy buffer allocation (Sec. V of the paper): concrete poses for a primitive schedule.

A scheduler decides *when* an object goes to a buffer and which arms put it
there and take it away; this module decides *where*. A buffer's occupancy
interval is closed, ``[a, b]``: ``a`` is the instant it is set down, ``b`` the
instant it is lifted again (both instants included, because at one instant
every set-down happens before every lift). During it the buffer must avoid
every pose occupied at any instant of ``[a, b]``:

* the start of every other object still there at ``a`` (lifted at ``>= a``);
* the goal of every other object filled by ``b`` (set down at ``<= b``);
* every other buffer whose interval meets ``[a, b]``;

and it must lie inside the table, in the reach of both the arm that puts it
there and the arm that takes it away, and keep the instance's minimum gap
(``instance.min_gap``) from those discs. Candidates are sampled uniformly in
that region, in batches, with a bounded number of tries, then (to find small
pockets in dense scenes) on a jittered grid of pitch r/3 with at most
``GRID_POINTS`` points; among the valid candidates of a batch the pose that
shortens the object's detour (from its pose to the buffer, then to its goal)
wins.

Buffers are allocated in the order they are created. When one cannot be
placed, allocation stops: the actions before the failing one form a *partial
plan* that is valid on its own, and the pipeline (:mod:`cdar.planners.lazy`)
continues from the arrangement it reaches.

Example
-------
>>> import numpy as np
>>> from cdar.generators import random_instance
>>> from cdar.planners.actions import Problem
>>> from cdar.planners.search import astar
>>> from cdar.planners.base import Budget
>>> inst = random_instance(n=8, density=0.3, overlap=0.5, seed=5)
>>> steps, _ = astar(Problem.from_instance(inst), Budget(10))
>>> alloc = allocate_buffers(inst, steps_to_timed(steps), np.random.default_rng(0))
>>> alloc.complete, len(alloc.buffers)
(True, 3)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping, NamedTuple, Optional, Sequence

import numpy as np

from cdar.model import Instance
from cdar.plan import Action
from cdar.planners.actions import G, S, Step

#: Most grid candidates tried for one buffer after the random samples fail.
GRID_POINTS = 6000


class TimedMove(NamedTuple):
    """A primitive move with integer times: lifted at ``start``, set down at ``end``.

    A handoff may carry its ``exchange`` span (both arms holding), as in ``cdar-plan/1``.
    """

    object: int
    arms: tuple[int, ...]
    src: int
    dst: int
    start: int
    end: int
    exchange: Optional[tuple[float, float]] = None


#: A placed buffer: ``(object, pose, t_in, t_out)``, resting at ``pose`` over ``[t_in, t_out]``.
BufferRest = tuple[int, np.ndarray, float, float]


def steps_to_timed(steps: Iterable[Step]) -> list[TimedMove]:
    """Unit-length timed moves of a step schedule: step ``t`` spans ``[t, t + 1]``."""
    return [TimedMove(m.object, m.arms, m.src, m.dst, t, t + 1) for t, step in enumerate(steps) for m in step]


def occupancy_times(
    moves: Iterable[TimedMove], start: np.ndarray, goal: np.ndarray, tol: float
) -> tuple[np.ndarray, np.ndarray]:
    """When each object leaves its start and when it first reaches its goal under ``moves`` (inf: never).

    An object that never moves and whose start is its goal is at its goal
    from the start (``-inf``). With these, a buffer resting over ``[a, b]``
    must avoid the starts lifted at or after ``a`` and the goals reached at
    or before ``b``.

    >>> m = [TimedMove(0, (0,), S, G, 1, 2)]
    >>> occupancy_times(m, np.zeros((2, 2)), np.array([[1.0, 0.0], [0.0, 0.0]]), 1e-6)
    (array([ 1., inf]), array([  2., -inf]))
    """
    n = len(start)
    lift_start = np.full(n, np.inf)
    set_goal = np.full(n, np.inf)
    touched: set[int] = set()
    for m in moves:
        touched.add(m.object)
        if m.src == S:
            lift_start[m.object] = min(lift_start[m.object], m.start)
        if m.dst == G:
            set_goal[m.object] = min(set_goal[m.object], m.end)
    for i in range(n):
        if i not in touched and np.hypot(*(start[i] - goal[i])) <= tol:
            set_goal[i] = -np.inf
    return lift_start, set_goal


@dataclass
class Allocation:
    """The concrete actions of a schedule, as far as its buffers could be placed.

    ``complete``: every buffer was placed and ``actions`` is the whole plan;
    otherwise ``actions`` is the valid prefix up to ``cut`` (an instant no kept
    action spans) and ``failed`` names the move whose buffer found no pose.
    ``positions`` is the arrangement the actions reach.
    """

    actions: list[Action]
    complete: bool
    cut: int
    positions: np.ndarray
    failed: Optional[TimedMove] = None
    buffers: list[BufferRest] = field(default_factory=list)


def allocate_buffers(
    instance: Instance,
    moves: Sequence[TimedMove],
    rng: np.random.Generator,
    samples: int = 400,
    batch: int = 100,
    start_positions: Optional[np.ndarray] = None,
    goal_positions: Optional[np.ndarray] = None,
    preset: Optional[Mapping[tuple[int, float], tuple[float, float]]] = None,
) -> Allocation:
    """Place every buffer of ``moves`` (timed primitive moves) and return the concrete actions.

    ``start_positions`` / ``goal_positions`` default to the instance's; the
    lazy pipeline passes others when it plans between intermediate arrangements.
    ``preset`` maps ``(object, set-down time)`` to a pose chosen beforehand
    (:func:`cdar.planners.room.place_stays`); such a pose is used when it
    passes the same checks as a sampled one, else the buffer is sampled.
    """
    start = instance.start if start_positions is None else np.asarray(start_positions, float)
    goal = instance.goal if goal_positions is None else np.asarray(goal_positions, float)
    n, r = len(start), instance.radius
    clearance = 2.0 * r + instance.min_gap
    moves = sorted(moves, key=lambda m: (m.start, m.end, m.object))
    by_object: dict[int, list[TimedMove]] = {i: [] for i in range(n)}
    for m in moves:
        by_object[m.object].append(m)

    lift_start, set_goal = occupancy_times(moves, start, goal, instance.tol)

    placed: list[BufferRest] = []
    pos = start.copy()
    actions: list[Action] = []
    for m in moves:
        frm = pos[m.object].copy()
        if m.dst == G:
            to = goal[m.object]
        else:
            nxt = _next_move(by_object[m.object], m)
            t_out = np.inf if nxt is None else nxt.start
            take_arm = None if nxt is None else nxt.arms[0]
            chosen = None if preset is None else preset.get((m.object, m.end))
            pose = _sample_buffer(
                instance,
                m,
                frm,
                goal[m.object],
                m.end,
                t_out,
                take_arm,
                start,
                goal,
                lift_start,
                set_goal,
                placed,
                clearance,
                rng,
                samples,
                batch,
                chosen,
            )
            if pose is None:
                return _prefix(instance, moves, actions, m, start, placed)
            placed.append((m.object, pose, m.end, t_out))
            to = pose
        actions.append(
            Action(
                object=m.object,
                arms=tuple(m.arms),
                from_=(float(frm[0]), float(frm[1])),
                to=(float(to[0]), float(to[1])),
                start=m.start,
                end=m.end,
                exchange=m.exchange,
            )
        )
        pos[m.object] = to
    return Allocation(
        actions=actions, complete=True, cut=max((m.end for m in moves), default=0), positions=pos, buffers=placed
    )


def _next_move(object_moves: list[TimedMove], m: TimedMove) -> Optional[TimedMove]:
    later = [x for x in object_moves if x.start >= m.end and x is not m]
    return later[0] if later else None


def _sample_buffer(
    instance: Instance,
    m: TimedMove,
    frm: np.ndarray,
    goal_i: np.ndarray,
    t_in: float,
    t_out: float,
    take_arm: Optional[int],
    start: np.ndarray,
    goal: np.ndarray,
    lift_start: np.ndarray,
    set_goal: np.ndarray,
    placed: list[BufferRest],
    clearance: float,
    rng: np.random.Generator,
    samples: int,
    batch: int,
    chosen: Optional[tuple[float, float]] = None,
) -> Optional[np.ndarray]:
    """A free pose for ``m``'s buffer over ``[t_in, t_out]`` (``chosen`` if it is one).

    None after ``samples`` tries and the grid sweep.
    """
    i = m.object
    others = np.arange(len(start)) != i
    obstacles = [start[others & (lift_start >= t_in)], goal[others & (set_goal <= t_out)]]
    obstacles += [pose[None, :] for (j, pose, a, b) in placed if a <= t_out and t_in <= b]
    obs = np.concatenate(obstacles) if obstacles else np.zeros((0, 2))
    put_arm = m.arms[-1]  # the arm that sets it down: the receiver of a handoff
    lo, hi = instance.radius, instance.width - instance.radius
    for arm in {put_arm, take_arm} - {None}:
        a, b = instance.reach[arm]  # type: ignore[index]  # None is taken out of the set
        lo, hi = max(lo, a), min(hi, b)
    if lo > hi:
        return None
    ylo, yhi = instance.radius, instance.height - instance.radius

    def valid(cand: np.ndarray) -> np.ndarray:
        if len(obs) and len(cand):
            d = np.hypot(cand[:, None, 0] - obs[None, :, 0], cand[:, None, 1] - obs[None, :, 1]).min(axis=1)
            cand = cand[d >= clearance]
        return cand

    def best(cand: np.ndarray) -> np.ndarray:
        detour = np.hypot(*(cand - frm).T) + np.hypot(*(cand - goal_i).T)
        pose: np.ndarray = cand[int(np.argmin(detour))]  # a row of cand
        return pose

    if chosen is not None:
        c = np.asarray(chosen, dtype=float)[None, :]
        if lo <= c[0, 0] <= hi and ylo <= c[0, 1] <= yhi and len(valid(c)):
            pose: np.ndarray = c[0]
            return pose
    tries = 0
    while tries < samples:
        k = min(batch, samples - tries)
        tries += k
        cand = valid(np.column_stack([rng.uniform(lo, hi, k), rng.uniform(ylo, yhi, k)]))
        if len(cand):
            return best(cand)
    # Random samples miss small pockets of free space in dense scenes: sweep a jittered grid of
    # pitch r/3 over the region (at most GRID_POINTS candidates) before giving up.
    pitch = max(instance.radius / 3.0, np.sqrt((hi - lo) * (yhi - ylo) / GRID_POINTS))
    xs, ys = np.arange(lo, hi + 1e-12, pitch), np.arange(ylo, yhi + 1e-12, pitch)
    grid = np.array(np.meshgrid(xs, ys)).reshape(2, -1).T
    grid += rng.uniform(-pitch / 2, pitch / 2, grid.shape)
    grid = grid[(grid[:, 0] >= lo) & (grid[:, 0] <= hi) & (grid[:, 1] >= ylo) & (grid[:, 1] <= yhi)]
    for chunk in np.array_split(grid, max(1, len(grid) // 1000)):
        cand = valid(chunk)
        if len(cand):
            return best(cand)
    return None


def _prefix(
    instance: Instance,
    moves: Sequence[TimedMove],
    actions: list[Action],
    failed: TimedMove,
    start: np.ndarray,
    placed: list[BufferRest],
) -> Allocation:
    """The valid prefix before ``failed``: actions ending by the latest instant no move spans."""
    cut = failed.start
    while any(x.start < cut < x.end for x in moves):
        cut -= 1
    kept = [a for a in actions if a.end <= cut]
    pos = start.copy()
    for a in kept:
        pos[a.object] = a.to
    return Allocation(
        actions=kept, complete=False, cut=cut, positions=pos, failed=failed, buffers=[p for p in placed if p[2] <= cut]
    )
