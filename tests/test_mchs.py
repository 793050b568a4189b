"""MCHS: optimality against exhaustive search, the heuristic's properties, the paper's examples."""

import numpy as np
import pytest
from exhaustive import bfs_optimum, small_instances
from hypothesis import given, settings
from hypothesis import strategies as st

from cdar.catalog import load_instance_file
from cdar.dependency import cyclic_components, dependency_graph
from cdar.generators import random_instance
from cdar.planners.actions import BS, G, Problem, successors
from cdar.planners.base import Budget
from cdar.planners.heuristic import BufferBound, cost_counts, h_of_counts, mc_heuristic
from cdar.planners.mchs import MchsPlanner
from cdar.planners.search import astar
from cdar.validate import validate_plan


def interesting_instances():
    """>= 50 random instances with n <= 6 and a dependency cycle or an object that must cross."""
    return small_instances(18, (3, 4, 5, 6), 0.45, 1000)


INSTANCES = interesting_instances()


def test_there_are_enough_instances_for_the_optimality_check():
    assert len(INSTANCES) >= 50
    assert {rho for rho, _ in INSTANCES} == {0.0, 0.5, 1.0}


@pytest.mark.parametrize("idx", range(len(INSTANCES)))
def test_mchs_step_count_equals_breadth_first_optimum(idx):
    rho, inst = INSTANCES[idx]
    prob = Problem.from_instance(inst)
    exact = bfs_optimum(prob)
    steps, stats = astar(prob, Budget(30), cycle_bound=BufferBound(prob))
    assert len(steps) == exact[prob.start_state()]
    # Algorithm 1 (and the refined bound) never overestimates, on every reachable state.
    bound = BufferBound(prob)
    for state, d in exact.items():
        counts_h = mc_heuristic(prob, state)
        assert counts_h <= d
        assert h_of_counts(*cost_counts(prob, state), extra=bound(state)) <= d


@settings(max_examples=40, deadline=None)
@given(st.integers(4, 9), st.sampled_from([0.0, 0.3, 0.5, 1.0]), st.integers(0, 10_000), st.integers(0, 10_000))
def test_algorithm1_is_admissible_and_consistent_on_random_states(n, rho, seed, walk_seed):
    """h never drops by more than 1 per step, and h = 0 only at the goal (random walks)."""
    inst = random_instance(n=n, density=0.4, overlap=rho, seed=seed, goal="random")
    prob = Problem.from_instance(inst)
    rng = np.random.default_rng(walk_seed)
    state = prob.start_state()
    for _ in range(3 * n):
        succ = list(successors(prob, state))
        if not succ:
            break
        h = mc_heuristic(prob, state)
        for _, nxt in succ:
            assert h <= 1 + mc_heuristic(prob, nxt)  # consistency with unit step cost
        state = succ[rng.integers(len(succ))][1]
    assert mc_heuristic(prob, prob.goal_state()) == 0
    assert all(mc_heuristic(prob, s) > 0 for s in [prob.start_state()] if s != prob.goal_state())


def test_fig2_left_h2_two_steps():
    result = MchsPlanner(time_limit=10).solve(load_instance_file("fig2_left"))
    assert result.status == "success"
    assert result.stats["h_start"] == 2 and result.metrics["mc_makespan"] == 2
    assert result.metrics["buffer_moves"] == 0 and result.metrics["handoffs"] == 1


def test_fig2_right_three_steps_one_buffer():
    inst = load_instance_file("fig2_right")
    assert sorted(map(sorted, cyclic_components(dependency_graph(inst)))) == [[0, 1], [2, 3, 4]]
    result = MchsPlanner(time_limit=10).solve(inst)
    assert result.status == "success"
    assert result.metrics["mc_makespan"] == 3 and result.metrics["buffer_moves"] == 1


def test_fig5_top_h3_four_steps_with_a_buffer():
    result = MchsPlanner(time_limit=10).solve(load_instance_file("fig5_top"))
    assert result.status == "success"
    assert result.stats["h_start"] == 3 and result.metrics["mc_makespan"] == 4
    assert result.metrics["buffer_moves"] >= 1


def test_coordinated_swap_breaks_a_two_cycle_without_a_buffer():
    inst = load_instance_file("fig2_left")
    prob = Problem.from_instance(inst)
    steps = [step for step, nxt in successors(prob, prob.start_state()) if nxt[0] == G and nxt[1] == G]
    assert steps and all(len(step) == 2 for step in steps)


def test_relay_through_the_shared_strip_is_in_the_repertoire():
    inst = random_instance(n=6, density=0.3, overlap=0.5, seed=4)
    prob = Problem.from_instance(inst)
    crossing = [i for i in range(inst.n) if not (prob.start_mask[i] & prob.goal_mask[i])]
    assert crossing, "fixture should have an object that must cross"
    moves = {m for step, _ in successors(prob, prob.start_state()) for m in step}
    assert any(m.object in crossing and m.dst == BS and len(m.arms) == 1 for m in moves)


@pytest.mark.parametrize("seed", range(6))
def test_mchs_plans_are_valid_and_never_longer_than_greedy(seed):
    from cdar.planners.greedy import GreedyPlanner

    inst = random_instance(n=10, density=0.3, overlap=[0.0, 0.5, 1.0][seed % 3], seed=seed)
    mchs = MchsPlanner(time_limit=30).solve(inst)
    assert mchs.status == "success", mchs.message
    assert validate_plan(inst, mchs.plan).ok
    greedy = GreedyPlanner(time_limit=30).solve(inst)
    if greedy.status == "success" and not mchs.stats["fallback_used"]:
        assert mchs.metrics["mc_makespan"] <= greedy.metrics["mc_makespan"]


def test_bad_budget_and_exhausted_budget():
    from cdar.errors import PlannerError

    with pytest.raises(PlannerError, match="time limit"):
        MchsPlanner(time_limit=0)
    inst = random_instance(n=20, density=0.4, overlap=0.5, seed=0)
    result = MchsPlanner(time_limit=30, max_nodes=3).solve(inst)
    assert result.status == "timeout" and result.plan is None and "node budget" in result.message


def test_a_rejected_path_is_a_dead_end_and_the_bound_stays_the_first_paths_length():
    # fig5_top needs a buffer: its room search reaches the goal by several 4-step paths.
    from cdar.planners.heuristic import CyclePackingBound
    from cdar.planners.room import BufferRoom

    inst = load_instance_file("fig5_top")
    prob = Problem.from_instance(inst)
    room = BufferRoom(inst)
    seen = []

    def accept(steps):
        seen.append(tuple(steps))
        return len(seen) > 1  # the first path reached is refused

    kw = dict(cycle_bound=CyclePackingBound(prob), room=room)
    plain, plain_stats = astar(prob, Budget(30), **kw)
    steps, stats = astar(prob, Budget(30), accept=accept, **kw)
    assert seen[0] == tuple(plain) and tuple(steps) == seen[1] != seen[0]
    assert stats["rejected"] == 1 and stats["accepted"]
    assert stats["lower_bound"] == len(plain) == plain_stats["lower_bound"] <= len(steps)
    # Every path refused: after max_rejected of them the first is returned, marked not accepted.
    steps, stats = astar(prob, Budget(30), accept=lambda s: False, max_rejected=3, **kw)
    assert steps == plain and stats["rejected"] == 3 and not stats["accepted"]


def test_a_search_may_start_with_several_objects_in_buffers():
    # The root's resting buffers are tested against each other; the root has no parent to compare with.
    from cdar.planners.actions import B0, B1
    from cdar.planners.heuristic import CyclePackingBound
    from cdar.planners.room import BufferRoom

    inst = random_instance(n=6, density=0.2, overlap=0.5, seed=0)
    prob = Problem.from_instance(inst)
    start = list(prob.start_state())
    for i in range(inst.n):
        if len([s for s in start if s >= B0]) < 2 and prob.status_mask(i, B0) & 1:
            start[i] = B0
    start = tuple(start)
    assert sum(s >= B0 for s in start) >= 2 and B1 not in start
    steps, stats = astar(prob, Budget(30), start=start, cycle_bound=CyclePackingBound(prob), room=BufferRoom(inst))
    assert stats["lower_bound"] <= len(steps)


@pytest.mark.parametrize("enabled", [True, False])
def test_a_search_leaves_the_garbage_collector_as_it_found_it(enabled):
    import gc

    from cdar.planners.base import BudgetExceeded

    prob = Problem.from_instance(load_instance_file("fig5_top"))
    was = gc.isenabled()
    try:
        gc.enable() if enabled else gc.disable()
        astar(prob, Budget(10))
        assert gc.isenabled() is enabled
        with pytest.raises(BudgetExceeded):
            astar(prob, Budget(10, max_nodes=1))  # stops inside the search
        assert gc.isenabled() is enabled
    finally:
        gc.enable() if was else gc.disable()
