"""Lazy buffer allocation: every buffer pose keeps clear of every pose occupied while it is.

The check is computed from the concrete actions alone (when each object rests
where), not from the allocator's own bookkeeping: a buffer occupied over the
closed interval [set down, picked up] must keep the generator's clearance
``2 r + min_gap`` from every other object resting anywhere during any instant
of it, lie on the table, and lie in the reach of the arm that sets it down and
of the arm that takes it away.
"""

import math

import numpy as np
import pytest

from cdar.generators import random_instance
from cdar.planners.base import Budget
from cdar.planners.buffers import allocate_buffers
from cdar.planners.mchs import MchsPlanner, StepScheduler


def resting_intervals(instance, actions):
    """``{object: [(t0, t1, (x, y), kind)]}``: where each object rests and when (closed intervals).

    ``kind`` is ``"start"``, ``"goal"`` or ``"buffer"``; the last interval ends at infinity.
    """
    by_object = {i: sorted((a for a in actions if a.object == i), key=lambda a: a.start) for i in range(instance.n)}
    out = {}
    for i, acts in by_object.items():
        spans, t, pose = [], 0.0, tuple(instance.start[i])
        for a in acts:
            spans.append((t, a.start, pose))
            t, pose = a.end, a.to
        spans.append((t, math.inf, pose))
        goal = tuple(instance.goal[i])
        out[i] = [
            (
                t0,
                t1,
                p,
                "goal"
                if math.dist(p, goal) <= 1e-9
                else ("start" if math.dist(p, instance.start[i]) <= 1e-9 else "buffer"),
            )
            for t0, t1, p in spans
        ]
    return out


def assert_buffers_clear(instance, actions):
    clearance = 2 * instance.radius + instance.min_gap - 1e-9
    rest = resting_intervals(instance, actions)
    by_object = {i: sorted((a for a in actions if a.object == i), key=lambda a: a.start) for i in range(instance.n)}
    checked = 0
    for j, spans in rest.items():
        for k, (a, b, q, kind) in enumerate(spans):
            if kind != "buffer":
                continue
            checked += 1
            r, (x, y) = instance.radius, q
            assert r - 1e-9 <= x <= instance.width - r + 1e-9 and r - 1e-9 <= y <= instance.height - r + 1e-9
            put = by_object[j][k - 1]  # the action that set it down (span k starts at its end)
            arms = {put.arms[-1]}
            if k < len(by_object[j]):
                arms.add(by_object[j][k].arms[0])  # the arm that takes it away
            for arm in arms:
                lo, hi = instance.reach[arm]
                assert lo - 1e-9 <= x <= hi + 1e-9, f"buffer of {j} at x={x} outside arm {arm}'s reach"
            for i, other in rest.items():
                if i == j:
                    continue
                for c, d, p, _ in other:
                    if c <= b and a <= d:  # closed intervals that share an instant
                        assert math.dist(p, q) >= clearance, (
                            f"buffer of object {j} at {q} over [{a}, {b}] is {math.dist(p, q):.4f} from object "
                            f"{i} resting at {p} over [{c}, {d}]"
                        )
    return checked


#: (n, D, rho, goal, seed): sparse enough that most schedules' buffers find poses, dense enough that
#: some do not (their feasible prefixes are checked too).
CASES = [
    (n, D, rho, goal, seed)
    for seed in range(4)
    for n, D, rho, goal in (
        (10, 0.3, 0.5, "ordered"),
        (12, 0.3, 1.0, "ordered"),
        (15, 0.3, 0.5, "ordered"),
        (10, 0.3, 0.5, "random"),
        (12, 0.35, 0.0, "random"),
        (12, 0.3, 1.0, "random"),
        (10, 0.4, 0.5, "ordered"),
    )
]


@pytest.mark.parametrize("n, density, rho, goal, seed", CASES)
def test_allocated_buffers_never_overlap_occupied_poses(n, density, rho, goal, seed):
    inst = random_instance(n=n, density=density, overlap=rho, seed=seed, goal=goal)
    moves = StepScheduler()(inst, Budget(30.0, None)).moves  # no buffer room: schedules that may not place
    alloc = allocate_buffers(inst, moves, np.random.default_rng(seed))
    if not alloc.complete:  # the feasible prefix must hold the same promise up to its cut
        assert all(a.end <= alloc.cut for a in alloc.actions)
    assert_buffers_clear(inst, alloc.actions)


def test_the_cases_exercise_buffers_and_failed_allocations():
    counted, failed = 0, 0
    for n, density, rho, goal, seed in CASES:
        inst = random_instance(n=n, density=density, overlap=rho, seed=seed, goal=goal)
        moves = StepScheduler()(inst, Budget(30.0, None)).moves  # no buffer room: schedules that may not place
        alloc = allocate_buffers(inst, moves, np.random.default_rng(seed))
        counted += assert_buffers_clear(inst, alloc.actions)
        failed += not alloc.complete
    assert counted >= 20 and failed >= 1


@pytest.mark.parametrize("seed", range(4))
def test_buffers_of_fallback_plans_never_overlap_occupied_poses(seed):
    inst = random_instance(n=12, density=0.45, overlap=0.5, seed=seed)
    result = MchsPlanner(time_limit=60).solve(inst)
    assert result.status == "success"
    assert_buffers_clear(inst, result.plan.actions)


def test_the_check_catches_a_buffer_on_an_occupied_pose():
    inst = random_instance(n=10, density=0.3, overlap=0.5, seed=0, goal="random")
    moves = StepScheduler()(inst, Budget(30.0, None)).moves  # no buffer room: schedules that may not place
    alloc = allocate_buffers(inst, moves, np.random.default_rng(0))
    buffered = [k for k, a in enumerate(alloc.actions) if math.dist(a.to, inst.goal[a.object]) > 1e-9]
    assert buffered
    k = buffered[0]
    a = alloc.actions[k]
    # Put the buffer onto the start of an object that is still there when the buffer is made.
    take = next(b for b in alloc.actions if b.object == a.object and b.start >= a.end)
    lo = max(inst.reach[a.arms[-1]][0], inst.reach[take.arms[0]][0])
    hi = min(inst.reach[a.arms[-1]][1], inst.reach[take.arms[0]][1])
    still = next(
        i
        for i in range(inst.n)
        if i != a.object
        and lo <= inst.start[i][0] <= hi
        and all(b.start >= a.end for b in alloc.actions if b.object == i)
    )
    bad = list(alloc.actions)
    bad[k] = a.__class__(a.object, a.arms, a.from_, tuple(inst.start[still]), a.start, a.end, a.exchange)
    with pytest.raises(AssertionError, match=f"from object {still} resting"):
        assert_buffers_clear(inst, bad)
