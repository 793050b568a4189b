"""Exact MCHS against an exhaustive optimum with buffer geometry on a grid, written apart from the planner.

The oracle enumerates every schedule of the repertoire (:func:`cdar.planners.actions.successors`)
of length L = h, h + 1, ... (depth-first, pruned by Algorithm 1), and for each asks whether all
its buffer stays can take grid poses at once: every stay avoids, by ``2r + min_gap``, the starts
occupied at its set-down and the goals filled by its lift, stays in its arms' reach and the
table, and keeps apart from every stay whose closed interval meets its own. Distances are
computed here from the discs, not from the planner's bitmasks. The first L with a placeable
schedule is the optimum of the repertoire with buffer poses on the grid.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from exhaustive import small_instances

from cdar.planners.actions import B0, BS, G, Problem, S, successors
from cdar.planners.heuristic import mc_heuristic, mc_lower_bound
from cdar.planners.mchs import MchsPlanner
from cdar.planners.room import RoomGrid
from cdar.validate import validate_plan


def stays_of(prob, path):
    """``(object, class, t_in, t_out)`` of every buffer stay of a step path (t_out inf: never lifted)."""
    stays, where = [], {}
    for t, (step, _) in enumerate(path):
        for m in step:
            if m.src >= B0:
                o, c, t_in = where.pop(m.object)
                stays.append((o, c, t_in, t))
            if m.dst >= B0:
                where[m.object] = (m.object, m.dst, t + 1)
    stays += [(o, c, t_in, math.inf) for o, c, t_in in where.values()]
    return stays


def stay_options(inst, prob, points, path, stays, gap) -> list:
    """Per stay, the grid points in its arms' reach clear of the starts and goals occupied during it."""
    lift, fill = {}, {}
    for t, (step, _) in enumerate(path):
        for m in step:
            if m.src == S:
                lift[m.object] = t
            if m.dst == G:
                fill.setdefault(m.object, t + 1)
    for i in prob.home:
        fill[i] = -1
    options = []
    for o, c, t_in, t_out in stays:
        arms = {B0: (0,), B0 + 1: (1,), BS: (0, 1)}[c]
        ok = np.ones(len(points), bool)
        for k in arms:
            a, b = inst.reach[k]
            ok &= (points[:, 0] >= a) & (points[:, 0] <= b)
        for j in range(inst.n):
            if j == o:
                continue
            if lift.get(j, math.inf) >= t_in:
                ok &= np.hypot(*(points - inst.start[j]).T) >= gap
            if fill.get(j, math.inf) <= t_out:
                ok &= np.hypot(*(points - inst.goal[j]).T) >= gap
        options.append(ok)
    return options


def placeable(inst, prob, points, path, known=None, far_from=None) -> bool:
    """Whether every buffer stay of ``path`` takes a grid point, all at once (exhaustive).

    ``known`` (a dict) remembers the answers by the stays' candidate points and which stays meet:
    the schedules of one length differ mostly in steps that change neither. ``far_from`` (a dict)
    keeps, per grid point, the points at least the clearance away from it.
    """
    far_from = {} if far_from is None else far_from
    stays = stays_of(prob, path)
    if not stays:
        return True
    gap = 2 * inst.radius + inst.min_gap
    options = stay_options(inst, prob, points, path, stays, gap)
    meets = [
        [j for j in range(k + 1, len(stays)) if stays[j][2] <= stays[k][3] and stays[k][2] <= stays[j][3]]
        for k in range(len(stays))
    ]
    key = (tuple(ok.tobytes() for ok in options), tuple(map(tuple, meets)))
    if known is not None and key in known:
        return known[key]

    def dfs(k, domains):  # forward checking: a choice removes the points too near it from later stays
        if k == len(stays):
            return True
        for p in np.flatnonzero(domains[k]):
            far = far_from.get(p)
            if far is None:
                far = far_from[p] = np.hypot(*(points - points[p]).T) >= gap
            new = list(domains)
            for j in meets[k]:
                new[j] = new[j] & far
            if all(new[j].any() for j in meets[k]) and dfs(k + 1, new):
                return True
        return False

    answer = dfs(0, options)
    if known is not None:
        known[key] = answer
    return answer


def grid_optimum(inst, max_len: int = 9):
    """The fewest steps of a repertoire schedule whose buffers all take grid poses (None beyond ``max_len``)."""
    prob = Problem.from_instance(inst)
    points = RoomGrid(inst).points
    goal = prob.goal_state()

    def paths(state, left, path):
        if state == goal:
            yield list(path)
            return
        if left == 0 or mc_heuristic(prob, state) > left:
            return
        for step, nxt in successors(prob, state):
            path.append((step, nxt))
            yield from paths(nxt, left - 1, path)
            path.pop()

    start = prob.start_state()
    known: dict = {}
    far_from: dict = {}
    for L in range(mc_heuristic(prob, start), max_len + 1):
        if any(len(p) == L and placeable(inst, prob, points, p, known, far_from) for p in paths(start, L, [])):
            return L
    return None


def tiny_instances():
    """``(instance, grid optimum)`` with n <= 4, a dependency cycle or a crossing object, at three overlaps.

    Dense (D = 0.5 on a small table): some have no grid-placeable schedule of at most 7 steps;
    those are left out, as the optimum is what is compared.
    """
    found = {}

    def placeable_within_7(inst):
        found[id(inst)] = grid_optimum(inst, 7)
        return found[id(inst)] is not None

    return [(inst, found[id(inst)]) for _, inst in small_instances(5, (3, 4), 0.5, 2000, placeable_within_7)]


INSTANCES = tiny_instances()


@pytest.mark.parametrize("idx", range(len(INSTANCES)))
def test_exact_mchs_equals_the_grid_optimum(idx):
    inst, best = INSTANCES[idx]
    result = MchsPlanner(time_limit=20).solve(inst)
    assert result.success and validate_plan(inst, result.plan).ok
    assert result.metrics["mc_makespan"] == best
    # The bounds never exceed the optimum: the room model's (a relaxation) and every plan's.
    assert result.stats["model_lower_bound"] <= best
    assert mc_lower_bound(inst) <= best


def test_the_fixtures_need_buffers():
    buffered = sum(MchsPlanner(time_limit=20).solve(inst).metrics["buffer_moves"] > 0 for inst, _ in INSTANCES)
    assert buffered >= 5
