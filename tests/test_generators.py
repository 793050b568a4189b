"""Tests of cdar.generators: random and ordered instances, density limits, TRLB import."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cdar import generators as gen
from cdar.errors import CdarError, FormatError, GenerationError
from cdar.formats import instance_to_dict
from cdar.model import instance_problems, overlapping_pairs, strip_reach

GAP = gen.DEFAULT_MIN_GAP


def min_clearance(points: np.ndarray, radius: float) -> float:
    """Smallest centre distance minus 2r over all pairs (inf for one disc)."""
    diff = points[:, None, :] - points[None, :, :]
    dist = np.hypot(diff[..., 0], diff[..., 1])
    np.fill_diagonal(dist, np.inf)
    return float(dist.min() - 2 * radius)


def assert_generated_arrangement(points: np.ndarray, radius: float, width: float, height: float, gap: float) -> None:
    assert points.shape[1] == 2
    assert min_clearance(points, radius) >= gap - 1e-12
    assert points[:, 0].min() >= radius and points[:, 0].max() <= width - radius
    assert points[:, 1].min() >= radius and points[:, 1].max() <= height - radius


def assert_generated_instance(inst, n, density, overlap, gap=GAP):
    assert instance_problems(inst) == []
    assert inst.n == n
    assert inst.reach == strip_reach(inst.width, overlap)
    assert math.isclose(gen.density_for_radius(n, inst.radius, inst.width, inst.height), density, rel_tol=1e-12)
    for pts in (inst.start, inst.goal):
        assert_generated_arrangement(pts, inst.radius, inst.width, inst.height, gap)
    assert inst.min_gap == gap


# -- random goals: feasibility, clearance ----------------------------------------------
@settings(max_examples=100, deadline=None)
@given(n=st.integers(10, 40), density=st.floats(0.05, 0.6), overlap=st.floats(0.0, 1.0), seed=st.integers(0, 2**32 - 1))
def test_random_goal_instances_are_feasible_with_the_gap(n, density, overlap, seed):
    inst = gen.random_instance(n, density, overlap, seed=seed, goal="random")
    assert_generated_instance(inst, n, density, overlap)
    assert (inst.width, inst.height) == gen.default_table(overlap)
    assert inst.meta == {
        "generator": "random",
        "n": n,
        "density": density,
        "overlap": overlap,
        "seed": seed,
        "goal": "random",
        "min_gap": GAP,
    }


@pytest.mark.parametrize(
    "n,overlap,seed", [(10, 0.5, 0), (17, 0.0, 1), (25, 1.0, 2), (33, 0.3, 3), (40, 0.5, 4), (40, 1.0, 5)]
)
def test_density_06_random_goals_generate(n, overlap, seed):
    inst = gen.random_instance(n, 0.6, overlap, seed=seed, goal="random")
    assert_generated_instance(inst, n, 0.6, overlap)


def test_dense_random_arrangements_are_not_a_lattice():
    # A lattice start left unshaken would put many discs on a few rows and columns.
    for seed in range(3):
        pts = gen.random_instance(40, 0.6, 0.5, seed=seed, goal="random").start
        for axis in (0, 1):
            assert len(np.unique(np.round(pts[:, axis], 4))) >= 36


def test_random_arrangement_is_spread_over_the_table():
    pts = np.vstack([gen.random_arrangement(30, 0.03, 0.9, 0.6, GAP, rng=s) for s in range(5)])
    # The four quadrants of the table each get a fair share of the 150 discs.
    quadrants = np.bincount((pts[:, 0] > 0.45).astype(int) * 2 + (pts[:, 1] > 0.3).astype(int), minlength=4)
    assert quadrants.min() > 20


def test_random_arrangement_accepts_a_seed_or_a_generator():
    a = gen.random_arrangement(20, 0.04, 0.9, 0.6, GAP, rng=11)
    b = gen.random_arrangement(20, 0.04, 0.9, 0.6, GAP, rng=np.random.default_rng(11))
    assert np.array_equal(a, b)


@pytest.mark.parametrize("gap", [0.0, 0.01])
def test_other_gaps_and_tables(gap):
    inst = gen.random_instance(15, 0.5, 0.5, seed=3, goal="random", width=1.2, height=0.4, min_gap=gap)
    assert (inst.width, inst.height) == (1.2, 0.4)
    assert_generated_instance(inst, 15, 0.5, 0.5, gap)


def test_single_object():
    inst = gen.random_instance(1, 0.3, 0.5, seed=0)
    assert instance_problems(inst) == []
    assert inst.goal.tolist() == [[0.45, 0.3]]


# -- ordered goals -------------------------------------------------------------------
def grid_rows(points: np.ndarray) -> list[np.ndarray]:
    """The rows of an ordered goal, bottom to top, each sorted by x."""
    ys = np.unique(np.round(points[:, 1], 9))
    return [np.sort(points[np.isclose(points[:, 1], y, atol=1e-9), 0]) for y in ys]


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(10, 40), fraction=st.floats(0.05, 1.0), overlap=st.floats(0.0, 1.0), seed=st.integers(0, 2**32 - 1)
)
def test_ordered_goal_instances(n, fraction, overlap, seed):
    width, height = gen.default_table(overlap)
    limit = gen.max_ordered_density(n, width, height, GAP)
    density = fraction * min(0.6, limit)
    inst = gen.random_instance(n, density, overlap, seed=seed, goal="ordered")
    assert_generated_instance(inst, n, density, overlap)
    assert inst.meta["goal"] == "ordered"
    assert inst.meta["max_ordered_density"] == limit
    rows = grid_rows(inst.goal)
    c = len(rows[0])
    assert all(len(row) == c for row in rows[:-1]) and 1 <= len(rows[-1]) <= c
    assert len(rows) == -(-n // c)


def test_ordered_arrangement_is_a_centred_square_grid():
    pts = gen.ordered_arrangement(10, 0.05, 0.9, 0.6, GAP)
    rows = grid_rows(pts)
    assert [len(r) for r in rows] == [4, 4, 2]
    s = rows[0][1] - rows[0][0]
    ys = np.unique(np.round(pts[:, 1], 9))
    assert np.allclose(np.diff(ys), s) and all(np.allclose(np.diff(r), s) for r in rows)
    # The binding axis (here y: 0.5 / 2 rows < 0.8 / 3 columns) is spread edge to edge.
    assert math.isclose(ys[0], 0.05) and math.isclose(ys[-1], 0.55)
    for row in rows:  # every row, the partial last one included, is centred
        assert math.isclose(row.mean(), 0.45)
    assert math.isclose(ys.mean(), 0.3)


def brute_force_ordered_density(n, width, height, gap):
    """Largest density over every c x m grid with c*m >= n, by bisection on r with explicit pair checks."""
    best = 0.0
    for c in range(1, n + 1):
        for m in range(1, n + 1):
            if c * m < n:
                continue

            def fits(r, c=c, m=m):
                xs = np.linspace(r, width - r, c) if c > 1 else np.array([width / 2])
                ys = np.linspace(r, height - r, m) if m > 1 else np.array([height / 2])
                if 2 * r > min(width, height):
                    return False
                pts = np.array([(x, y) for y in ys for x in xs])[:n]
                return not overlapping_pairs(pts, r, gap=gap - 1e-12)

            lo, hi = 0.0, min(width, height) / 2
            for _ in range(50):
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if fits(mid) else (lo, mid)
            best = max(best, gen.density_for_radius(n, lo, width, height))
    return best


@pytest.mark.parametrize(
    "n,width,height,gap", [(3, 0.9, 0.6, GAP), (5, 0.9, 0.6, GAP), (7, 0.6, 0.6, 0.01), (6, 1.0, 1.0, 0.0)]
)
def test_ordered_limit_matches_brute_force(n, width, height, gap):
    assert math.isclose(
        gen.max_ordered_density(n, width, height, gap), brute_force_ordered_density(n, width, height, gap), rel_tol=1e-6
    )


def test_ordered_limit_known_value():
    assert math.isclose(gen.max_ordered_density(4, 1.0, 1.0, 0.0), math.pi / 4)  # 2 x 2 discs of radius 1/4


@pytest.mark.parametrize("n,overlap", [(10, 0.5), (20, 1.0), (40, 0.0)])
def test_ordered_limit_is_where_generation_stops(n, overlap):
    width, height = gen.default_table(overlap)
    limit = gen.max_ordered_density(n, width, height, GAP)
    below = gen.random_instance(n, limit * (1 - 1e-9), overlap, seed=1, goal="ordered")
    assert_generated_instance(below, n, limit * (1 - 1e-9), overlap)
    with pytest.raises(GenerationError) as err:
        gen.random_instance(n, limit * 1.001, overlap, seed=1, goal="ordered")
    message = str(err.value)
    assert f"ordered-goal limit {limit:.4g}" in message and f"n={n}" in message and "\n" not in message
    # A random goal is not bound by the grid.
    if limit * 1.001 < gen.max_random_density(n, width, height, GAP):
        gen.random_instance(n, limit * 1.001, overlap, seed=1, goal="random")


def test_ordered_example_message():
    with pytest.raises(
        GenerationError, match=r"density D=0.8 exceeds the ordered-goal limit 0.574 for n=10 on a 0.9 x 0.6 table"
    ):
        gen.random_instance(10, 0.8, 0.5, goal="ordered")


# -- the random generator's limit -----------------------------------------------------
@pytest.mark.parametrize("n", [10, 20, 40])
def test_random_limit_is_where_generation_stops(n):
    limit = gen.max_random_density(n, 0.9, 0.6, GAP)
    assert 0.6 < limit < math.pi / (2 * math.sqrt(3))  # hexagonal packing bounds any arrangement
    r = gen.radius_for_density(n, limit, 0.9, 0.6)
    pts = gen.random_arrangement(n, r, 0.9, 0.6, GAP, rng=0)  # so dense only the lattice fallback can do it
    assert_generated_arrangement(pts, r, 0.9, 0.6, GAP)
    with pytest.raises(GenerationError) as err:
        gen.random_instance(n, limit * 1.001, 0.5, goal="random")
    message = str(err.value)
    assert (
        f"random-arrangement limit {limit:.4g}" in message
        and f"n={n}" in message
        and f"D={limit * 1.001:.4g}" in message
    )


def test_random_limit_falls_with_the_gap():
    assert gen.max_random_density(20, 0.9, 0.6, 0.01) < gen.max_random_density(20, 0.9, 0.6, 0.002)


# -- determinism ---------------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(n=st.integers(10, 40), density=st.floats(0.1, 0.6), seed=st.integers(0, 2**31), goal=st.sampled_from(gen.GOALS))
def test_same_seed_same_instance_other_seed_other_instance(n, density, seed, goal):
    if goal == "ordered":
        density = min(density, gen.max_ordered_density(n, 0.9, 0.6, GAP))
    a = gen.random_instance(n, density, 0.5, seed=seed, goal=goal)
    b = gen.random_instance(n, density, 0.5, seed=seed, goal=goal)
    c = gen.random_instance(n, density, 0.5, seed=seed + 1, goal=goal)
    assert np.array_equal(a.start, b.start) and np.array_equal(a.goal, b.goal) and a.meta == b.meta
    assert not np.array_equal(a.start, c.start)
    if goal == "random":
        assert not np.array_equal(a.goal, c.goal)


#: sha256 (first 16 hex digits) of ``json.dumps(instance_to_dict(random_instance(n, D, rho, seed)), sort_keys=True)``,
#: recorded before the arms could stand beside the long edges: the cells whose arms stood beside the
#: left and right edges (rho <= 0.55 on the 0.9 x 0.6 table, rho = 1 on the 0.6 x 0.6 square) must
#: generate exactly what they did.
REACHING_CELLS = {
    (10, 0.2, 0.25, 2): "84227798e0f6b356",
    (10, 0.2, 0.5, 2): "ab09e277490106bb",
    (20, 0.3, 0.0, 1): "e1d2da5b0f963e74",
    (20, 0.4, 0.55, 3): "1a2251bd2187a76c",
    (15, 0.3, 0.5, 7): "231ba55094cd3b62",
    (10, 0.3, 1.0, 0): "a0f2bb4fec5cb328",
    (20, 0.4, 1.0, 4): "8db5eac8e75549b8",
    (30, 0.2, 0.35, 5): "6d56d021c405244c",
}


@pytest.mark.parametrize("cell", sorted(REACHING_CELLS))
def test_instances_of_the_cells_that_reached_before_are_unchanged(cell):
    n, density, overlap, seed = cell
    doc = instance_to_dict(gen.random_instance(n=n, density=density, overlap=overlap, seed=seed))
    assert hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16] == REACHING_CELLS[cell]


def test_the_table_does_not_follow_rho_beyond_the_reach_of_the_side_placement():
    """rho = 0.75 is generated on the same 0.9 x 0.6 table: the arms move (cdar.model.arm_mounts), not the table."""
    assert (gen.random_instance(10, 0.3, 0.75, seed=0).width, gen.random_instance(10, 0.3, 0.75, seed=0).height) == (
        0.9,
        0.6,
    )


# -- parameters ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs",
    [
        {"n": 0},
        {"n": -3},
        {"n": 2.5},
        {"n": True},
        {"density": 0.0},
        {"density": -0.1},
        {"density": float("nan")},
        {"density": float("inf")},
        {"overlap": -0.1},
        {"overlap": 1.5},
        {"width": 0.0},
        {"width": -1.0},
        {"height": 0.0},
        {"height": float("nan")},
        {"min_gap": -0.001},
        {"goal": "grid"},
        {"seed": -1},
        {"seed": "7"},
        {"density": 0.95, "goal": "random"},
    ],
)
def test_bad_parameters_raise(kwargs):
    params = {"n": 10, "density": 0.3, "overlap": 0.5, "seed": 0, "goal": "ordered", **kwargs}
    with pytest.raises(CdarError) as err:
        gen.random_instance(**params)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    "call",
    [
        lambda: gen.ordered_arrangement(0, 0.1, 1, 1, 0),
        lambda: gen.ordered_arrangement(3, -0.1, 1, 1, 0),
        lambda: gen.ordered_arrangement(3, 0.3, 1, 1, 0),
        lambda: gen.random_arrangement(3, 0.1, 1, 0, 0, rng=0),
        lambda: gen.random_arrangement(3, 0.1, 1, 1, -1, rng=0),
        lambda: gen.max_ordered_density(0, 1, 1, 0),
        lambda: gen.max_random_density(5, 1, -1, 0),
        lambda: gen.default_table(2.0),
    ],
)
def test_bad_parameters_of_the_parts_raise(call):
    with pytest.raises(GenerationError):
        call()


def test_default_table():
    assert gen.default_table(1.0) == (0.6, 0.6)
    assert gen.default_table(0.0) == gen.default_table(0.99) == (0.9, 0.6)
    assert gen.random_instance(10, 0.3, 1.0).width == 0.6


# -- TRLB ------------------------------------------------------------------------------
@pytest.mark.parametrize("density,n", gen.trlb_cells())
def test_trlb_instances_scale_into_the_square(density, n):
    for k in (0, 18):
        inst = gen.trlb_instance(density, n, k, size=0.6)
        assert instance_problems(inst) == []
        assert (inst.width, inst.height, inst.n) == (0.6, 0.6, n)
        assert math.isclose(gen.density_for_radius(n, inst.radius, 0.6, 0.6), density, rel_tol=1e-9)
        assert not np.allclose(inst.start, inst.goal)
        assert inst.meta["min_gap"] == 0 and inst.meta["k"] == k and inst.meta["generator"] == "trlb"
        assert inst.meta["source"] == [f"D={density:g}/n={n}/{j}_{n}_{density:g}.json" for j in (k, k + 1)]


def test_trlb_cells_cover_the_published_grid():
    assert gen.trlb_cells() == [(d, n) for d in (0.3, 0.4, 0.5) for n in (10, 20, 30, 40, 50, 60)]


def test_trlb_scaling_and_reach():
    small = gen.trlb_instance(0.4, 20, 3, size=0.6, overlap=0.5)
    big = gen.trlb_instance(0.4, 20, 3, size=1.2, overlap=0.5)
    assert np.allclose(big.start, 2 * small.start) and math.isclose(big.radius, 2 * small.radius)
    assert big.reach == strip_reach(1.2, 0.5)
    # consecutive instances share an arrangement: the goal of k is the start of k + 1
    assert np.array_equal(small.goal, gen.trlb_instance(0.4, 20, 4, size=0.6).start)


@pytest.mark.parametrize("k", [-1, 19, 20, 1.5, True])
def test_trlb_k_bounds(k):
    with pytest.raises(GenerationError, match="k="):
        gen.trlb_instance(0.3, 10, k)


def test_trlb_missing_cell_lists_the_cells():
    with pytest.raises(GenerationError) as err:
        gen.trlb_instance(0.6, 10, 0)
    message = str(err.value)
    assert "D=0.6, n=10" in message and "D=0.3: n=10,20,30,40,50,60" in message


def test_trlb_bad_size_and_overlap():
    with pytest.raises(GenerationError):
        gen.trlb_instance(0.3, 10, 0, size=0)
    with pytest.raises(CdarError):
        gen.trlb_instance(0.3, 10, 0, overlap=1.5)


def write_cell(root, points_by_k, radius=1.0, side=10):
    cell = root / "D=0.2" / "n=2"
    cell.mkdir(parents=True)
    for k, points in points_by_k.items():
        doc = {
            "Object_Radius": radius,
            "Object_Shape": "disc",
            "Workspace_Density": 0.2,
            "Workspace_Height": side,
            "Workspace_Width": side,
            "number_of_objects": len(points),
            "point_list": points,
        }
        (cell / f"{k}_2_0.2.json").write_text(json.dumps(doc))


def test_trlb_root_override(tmp_path):
    write_cell(tmp_path, {0: [[2, 2], [8, 8]], 1: [[8, 2], [2, 8]]})
    inst = gen.trlb_instance(0.2, 2, 0, size=1.0, root=tmp_path)
    assert inst.start.tolist() == [[0.2, 0.2], [0.8, 0.8]] and inst.goal.tolist() == [[0.8, 0.2], [0.2, 0.8]]
    assert inst.radius == 0.1
    assert gen.trlb_cells(tmp_path) == [(0.2, 2)]
    with pytest.raises(GenerationError, match="missing"):
        gen.trlb_instance(0.2, 2, 1, root=tmp_path)


def test_trlb_bad_files(tmp_path):
    write_cell(tmp_path, {0: [[2, 2], [8, 8]], 1: [[8, 2]]})
    with pytest.raises(FormatError, match="points"):
        gen.trlb_instance(0.2, 2, 0, root=tmp_path)
    (tmp_path / "D=0.2" / "n=2" / "1_2_0.2.json").write_text("{not json")
    with pytest.raises(FormatError, match="JSON"):
        gen.trlb_instance(0.2, 2, 0, root=tmp_path)


def test_trlb_infeasible_file_is_refused(tmp_path):
    write_cell(tmp_path, {0: [[2, 2], [3, 2]], 1: [[8, 2], [2, 8]]})  # centres 1 apart, radius 1
    with pytest.raises(CdarError, match="overlap"):
        gen.trlb_instance(0.2, 2, 0, root=tmp_path)


# -- from a config -------------------------------------------------------------------
def test_instance_from_config():
    a = gen.instance_from_config({"generator": "random", "n": 12, "density": 0.4, "overlap": 0.3, "seed": 5})
    b = gen.random_instance(12, 0.4, 0.3, seed=5)
    assert np.array_equal(a.start, b.start) and np.array_equal(a.goal, b.goal)
    t = gen.instance_from_config({"generator": "trlb", "density": 0.3, "n": 10, "k": 2})
    assert t.meta["generator"] == "trlb"
    with pytest.raises(GenerationError, match="no parameter 'radius'"):
        gen.instance_from_config({"generator": "random", "n": 12, "density": 0.4, "radius": 0.1})
    with pytest.raises(GenerationError, match="unknown generator"):
        gen.instance_from_config({"generator": "poisson", "n": 12})
    with pytest.raises(GenerationError, match="density"):
        gen.instance_from_config({"generator": "random", "n": 12})
