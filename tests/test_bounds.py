"""The cycle bounds: admissible against exhaustive search, never below BufferBound, same A* optimum."""

import pytest
from exhaustive import bfs_optimum

from cdar.generators import random_instance
from cdar.model import Instance, strip_reach
from cdar.plan import Action, Plan
from cdar.planners.actions import G, Problem
from cdar.planners.base import Budget
from cdar.planners.heuristic import (
    BufferBound,
    CyclePackingBound,
    cost_counts,
    h_of_counts,
    mc_lower_bound,
    strongly_connected,
)
from cdar.planners.search import astar
from cdar.validate import validate_plan


def three_cycle() -> Instance:
    """Objects 0 -> 1 -> 2 -> 0 in a row, each goal just above the next start; object 3 crosses the table."""
    return Instance(
        1.0,
        0.6,
        0.05,
        strip_reach(1.0, 0.5),
        start=[[0.1, 0.1], [0.3, 0.1], [0.5, 0.1], [0.1, 0.45]],
        goal=[[0.3, 0.17], [0.5, 0.17], [0.1, 0.17], [0.9, 0.45]],
    )


def packed_in_one_component(prob) -> list:
    """The start's packed cycles grouped by strongly connected component of the start's graph."""
    nodes = list(range(prob.n))
    comps = strongly_connected(nodes, {i: list(prob.blockers[i]) for i in nodes})
    where = {i: k for k, c in enumerate(comps) for i in c}
    groups: dict = {}
    for cyc in CyclePackingBound(prob).packing(prob.start_state()):
        groups.setdefault(where[cyc[0]], []).append(cyc)
    return list(groups.values())


def cyclic_instances():
    """Random n <= 7 instances where the packing beats BufferBound (some hold two 3-cycles in one component)."""
    picked = []
    for n, rho, seeds in [
        (6, 0.0, (3, 352)),
        (7, 0.0, (1, 4, 62)),
        (6, 0.5, (1, 4, 648)),
        (7, 0.5, (2, 6, 57)),
        (6, 1.0, (0,)),
        (7, 1.0, (15,)),
    ]:
        for seed in seeds:
            picked.append(random_instance(n, 0.5, rho, seed=seed, goal="random"))
    return [three_cycle()] + picked


INSTANCES = cyclic_instances()


def test_the_fixtures_have_disjoint_cycles_inside_one_component():
    groups = [g for inst in INSTANCES for g in packed_in_one_component(Problem.from_instance(inst))]
    assert any(len(g) >= 2 and any(len(c) >= 3 for c in g) for g in groups)
    assert any(sum(1 for c in g if len(c) >= 3) >= 2 for g in groups)
    prob = Problem.from_instance(three_cycle())
    assert CyclePackingBound(prob).packing(prob.start_state()) == [(0, 1, 2)]


@pytest.mark.parametrize("idx", range(len(INSTANCES)))
def test_packing_never_exceeds_the_exact_optimum_and_never_falls_below_bufferbound(idx):
    prob = Problem.from_instance(INSTANCES[idx])
    exact = bfs_optimum(prob)
    buffer, packing, general = BufferBound(prob), CyclePackingBound(prob), CyclePackingBound(prob, every_plan=True)
    gained = 0
    for state, d in exact.items():
        counts = cost_counts(prob, state)
        b, p, g = buffer(state), packing(state), general(state)
        assert b <= p
        assert h_of_counts(*counts, extra=p) <= d, (state, p, d)
        m = sum(1 for st in state if st != G)
        assert (m + g + 1) // 2 <= d  # the every-plan count (mc_lower_bound's) is admissible too
        gained += p > b
    if idx > 0:
        assert gained > 0  # each random fixture was picked for states where the packing counts more


@pytest.mark.parametrize("idx", range(len(INSTANCES)))
def test_astar_finds_the_same_step_count_with_either_bound(idx):
    prob = Problem.from_instance(INSTANCES[idx])
    with_buffer, _ = astar(prob, Budget(30), cycle_bound=BufferBound(prob))
    with_packing, _ = astar(prob, Budget(30), cycle_bound=CyclePackingBound(prob))
    assert len(with_packing) == len(with_buffer)


def test_a_handoff_held_across_steps_breaks_a_cycle_with_a_crossing_object_for_free():
    """No strip: object 1 must cross; the cycle 0 <-> 1 costs the repertoire a buffer, not every plan.

    Arm 0 lifts object 1 at 0 and passes it to arm 1 at 1 (exchange [1, 1]); arm 1 meanwhile
    moves object 0 onto 1's old start, arm 0 then moves object 2: two steps.
    """
    inst = Instance(
        1.0,
        0.6,
        0.05,
        strip_reach(1.0, 0.0),
        start=[[0.80, 0.36], [0.42, 0.3], [0.5, 0.1]],
        goal=[[0.51, 0.3], [0.80, 0.3], [0.5, 0.5]],
    )
    s, g = inst.start.tolist(), inst.goal.tolist()
    plan = Plan(
        "steps",
        (
            Action(1, (0, 1), tuple(s[1]), tuple(g[1]), 0, 2, (1, 1)),
            Action(0, (1,), tuple(s[0]), tuple(g[0]), 0, 1),
            Action(2, (0,), tuple(s[2]), tuple(g[2]), 1, 2),
        ),
    )
    assert validate_plan(inst, plan).ok and plan.makespan == 2
    prob = Problem.from_instance(inst)
    start = prob.start_state()
    assert h_of_counts(*cost_counts(prob, start), extra=CyclePackingBound(prob)(start)) == 3  # the repertoire's
    assert mc_lower_bound(inst) == 2


@pytest.mark.parametrize("idx", range(len(INSTANCES)))
def test_mc_lower_bound_is_at_most_the_optimal_schedule(idx):
    inst = INSTANCES[idx]
    prob = Problem.from_instance(inst)
    steps, _ = astar(prob, Budget(30), cycle_bound=CyclePackingBound(prob))
    assert mc_lower_bound(inst) <= len(steps)
    start = prob.start_state()
    assert mc_lower_bound(inst) >= (sum(1 for st in start if st != G) + 1) // 2


def test_a_handoff_with_an_idle_giver_beats_algorithm_1_but_not_mc_lower_bound():
    """No strip, two objects cross each way: handoffs with exchange [start, start] keep their givers idle.

    Each step, arm 0 hands one object over to arm 1 while arm 1 hands one over to arm 0; each arm is
    busy only as a receiver, so four crossings take two steps where Algorithm 1 charges four.
    """
    inst = Instance(
        1.0,
        0.6,
        0.05,
        strip_reach(1.0, 0.0),
        start=[[0.2, 0.15], [0.2, 0.45], [0.8, 0.15], [0.8, 0.45]],
        goal=[[0.7, 0.15], [0.7, 0.45], [0.3, 0.15], [0.3, 0.45]],
    )
    s, g = inst.start.tolist(), inst.goal.tolist()
    plan = Plan(
        "steps",
        tuple(
            Action(i, (0, 1) if i < 2 else (1, 0), tuple(s[i]), tuple(g[i]), t, t + 1, (t, t))
            for i, t in ((0, 0), (2, 0), (1, 1), (3, 1))
        ),
    )
    assert validate_plan(inst, plan).ok and plan.makespan == 2
    prob = Problem.from_instance(inst)
    assert h_of_counts(*cost_counts(prob, prob.start_state())) == 4
    assert mc_lower_bound(inst) == 2


@pytest.mark.parametrize("every_plan", [False, True])
def test_the_bound_counts_what_its_packing_lists_on_random_states(every_plan):
    # The value is computed with bit-mask reachability sweeps, packing() with Tarjan's algorithm:
    # they must agree on every state (and family() must give the same value).
    import random

    rng = random.Random(7)
    checked = 0
    for seed in range(12):
        inst = random_instance(rng.choice([10, 20, 30]), rng.choice([0.3, 0.45]), rng.choice([0.0, 0.5]), seed=seed)
        prob = Problem.from_instance(inst)
        bound = CyclePackingBound(prob, every_plan=every_plan)
        for _ in range(60):
            state = tuple(G if rng.random() < 0.3 else s for s in prob.start_state())
            value = bound(state)
            assert value == len(bound.packing(state))
            assert bound.family(state)[0] == value
            checked += value > 0
    assert checked > 0  # some states have cycles left to count
