"""The buffer room's fast paths answer exactly what their plain definitions do."""

import itertools
import math
import random

import pytest

from cdar.generators import random_instance
from cdar.planners.actions import B0, BS, S
from cdar.planners.room import BufferRoom, RoomGrid, indices_of


@pytest.mark.parametrize(("n", "density", "overlap", "seed"), [(20, 0.4, 0.5, 0), (5, 0.1, 1.0, 2), (60, 0.4, 0.8, 3)])
def test_a_grid_points_near_mask_is_that_of_its_centre(n, density, overlap, seed):
    grid = RoomGrid(random_instance(n, density, overlap, seed=seed))
    for k in range(0, grid.size, 7):
        assert grid.near_point(k) == grid.near(grid.points[k])[0]


def _small_sets(room: BufferRoom, rng: random.Random, k: int) -> list[int]:
    # k sets of 1-6 grid points, clustered so that some groups cannot be placed apart
    centre = rng.randrange(room.grid.size)
    around = indices_of(room.grid.near_point(centre), room.grid.size).tolist()
    return [sum(1 << p for p in rng.sample(around, rng.randint(1, 6))) for _ in range(k)]


def _apart_by_enumeration(room: BufferRoom, sets: list[int]) -> bool:
    pts = room.grid.points
    choices = [indices_of(m, room.grid.size).tolist() for m in sets]
    for pick in itertools.product(*choices):
        if all(math.dist(pts[a], pts[b]) >= room.grid.clearance for a, b in itertools.combinations(pick, 2)):
            return True
    return False


def test_the_joint_packing_test_agrees_with_enumeration():
    room = BufferRoom(random_instance(20, 0.4, 0.5, seed=0))
    rng = random.Random(3)
    answers = set()
    for _ in range(300):
        sets = _small_sets(room, rng, rng.randint(2, 4))
        want = _apart_by_enumeration(room, sets)
        assert room.packable(sets) == want
        answers.add(want)
    assert answers == {True, False}


def test_resting_buffers_pass_exactly_when_they_can_be_placed_apart():
    # resting_ok first tries to extend the parent's witness greedily; its answer must be the tests'.
    inst = random_instance(20, 0.4, 0.5, seed=0)
    room = BufferRoom(inst)
    rng = random.Random(5)
    statuses = [S] * inst.n
    answers = set()
    parent = None
    for _ in range(200):
        k = rng.randint(2, 4)
        sets = _small_sets(room, rng, k)
        state = list(statuses)
        for i in range(k):
            state[i] = rng.choice([B0, BS])
        key = tuple(state) + tuple(sets)
        want = _apart_by_enumeration(room, sets)
        assert room.resting_ok(key) == want
        if parent is not None and len(parent) == len(key):
            assert room.resting_ok(key, parent) == (want or all(a == b for a, b in zip(parent, key)))
        answers.add(want)
        parent = key if want else parent
    assert answers == {True, False}
