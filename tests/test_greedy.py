"""Tests of the Greedy baseline (cdar.planners.greedy): validity, its rules, termination."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cdar.dependency import dependency_graph, is_monotone
from cdar.errors import InstanceError, PlannerError
from cdar.generators import random_instance
from cdar.model import Instance, strip_reach
from cdar.planners import FAILURE, SUCCESS, TIMEOUT, get_planner
from cdar.planners.greedy import GreedyPlanner
from cdar.validate import validate_plan

RHOS = (0.0, 0.3, 0.5, 1.0)


def sweep_cases(count=100, first_seed=100):
    """The fixed success-rate set: ``(n, D, rho, seed)`` of random instances (random start and goal).

    rho cycles through {0, 0.3, 0.5, 1}, n through 5..30, and D is spread evenly
    over [0.1, 0.5] (all within the random generator's limits). Measured, not
    asserted here: with *ordered* goals the same set gives 92%, and the greedy
    dead-ends in most ordered-goal instances at D = 0.5 with rho < 1 (no free
    pose left for a buffer; see the module docstring's "Limits").
    """
    for k in range(count):
        yield 5 + (7 * k) % 26, round(0.1 + 0.4 * ((37 * k) % 100) / 99, 3), RHOS[k % 4], first_seed + k


def generated(n, density, rho, seed):
    """A random instance: random start, random goal."""
    return random_instance(n, density, rho, seed, goal="random")


def table(start, goal, rho, width=0.9, height=0.6, radius=0.05):
    return Instance(width, height, radius, strip_reach(width, rho), start, goal, meta={"min_gap": 0.002})


def test_registered_under_its_name():
    assert get_planner("greedy") is GreedyPlanner


def test_success_rate_and_validity_on_random_instances():
    results = []
    for n, density, rho, seed in sweep_cases():
        inst = generated(n, density, rho, seed)
        result = GreedyPlanner().solve(inst)
        assert result.status in (SUCCESS, FAILURE), result.message
        if result.success:
            report = validate_plan(inst, result.plan)
            assert report.ok, f"n={n} D={density} rho={rho} seed={seed}: {report.violations[0]}"
            assert result.plan.clock == "steps"
            assert result.stats["steps"] == result.plan.makespan
            assert result.stats["buffer_moves"] == result.metrics["buffer_moves"]
            assert result.stats["handoffs"] == result.metrics["handoffs"]
        else:
            assert result.plan is None and result.message
        results.append(result.success)
    assert len(results) == 100
    assert np.mean(results) >= 0.95


def test_monotone_instance_needs_no_buffer():
    # A chain 0 -> 1 -> 2 -> 3 (each goal on the next start) and one free object.
    start = [[0.1, 0.1], [0.2, 0.1], [0.3, 0.1], [0.4, 0.1], [0.5, 0.5]]
    goal = [[0.2, 0.1], [0.3, 0.1], [0.4, 0.1], [0.5, 0.1], [0.2, 0.5]]
    inst = table(start, goal, rho=1.0, width=0.6)
    graph = dependency_graph(inst)
    assert is_monotone(graph) and graph.number_of_edges() == 3
    result = GreedyPlanner().solve(inst)
    assert result.status == SUCCESS, result.message
    assert result.metrics["buffer_moves"] == 0 and result.stats["buffer_moves"] == 0
    assert len(result.plan.actions) == inst.n


def test_two_cycle_is_swapped_in_one_step_in_cdrf():
    inst = table([[0.2, 0.3], [0.3, 0.3]], [[0.3, 0.3], [0.2, 0.3]], rho=1.0, width=0.6)
    assert not is_monotone(dependency_graph(inst))
    result = GreedyPlanner().solve(inst)
    assert result.status == SUCCESS, result.message
    actions = result.plan.actions
    assert result.plan.makespan == 1 and len(actions) == 2
    assert sorted(a.arms for a in actions) == [(0,), (1,)]
    assert result.metrics["buffer_moves"] == 0


def test_crossing_object_is_handed_off_without_overlap():
    inst = table([[0.1, 0.3], [0.8, 0.1]], [[0.8, 0.3], [0.7, 0.5]], rho=0.0)
    result = GreedyPlanner().solve(inst)
    assert result.status == SUCCESS, result.message
    (handoff,) = [a for a in result.plan.actions if a.is_handoff]
    assert handoff.object == 0 and handoff.arms == (0, 1)
    assert tuple(handoff.to) == (0.8, 0.3)


def test_blocker_whose_goal_is_across_is_relayed_through_the_shared_strip():
    # Objects 0 and 1 sit on each other's goals on opposite sides: neither can be
    # handed off while the other is there. Arm 0 parks 0 where arm 1 can pick it
    # up again (the shared strip), 1 is then handed off, and 0 finishes by relay.
    inst = table([[0.1, 0.3], [0.8, 0.3]], [[0.8, 0.3], [0.1, 0.3]], rho=0.5)
    result = GreedyPlanner().solve(inst)
    assert result.status == SUCCESS, result.message
    moves = {}
    for a in result.plan.actions:
        moves.setdefault(a.object, []).append(a)
    park, finish = moves[0]
    assert park.arms == (0,) and inst.arms_reaching(park.to) == 3, f"buffer {park.to} is outside the shared strip"
    assert finish.arms == (1,) and tuple(finish.to) == (0.8, 0.3)
    assert [a.arms for a in moves[1]] == [(1, 0)]


def test_each_arm_takes_the_object_nearest_its_end_effector():
    # Two free objects near each arm's rest point: each arm takes its own, in one step.
    inst = table([[0.1, 0.3], [0.5, 0.3]], [[0.1, 0.1], [0.5, 0.1]], rho=1.0, width=0.6)
    result = GreedyPlanner().solve(inst)
    assert result.status == SUCCESS
    assert {a.object: a.arms for a in result.plan.actions} == {0: (0,), 1: (1,)}
    assert result.plan.makespan == 1


def test_same_seed_gives_the_same_plan():
    inst = generated(20, 0.35, 0.5, seed=11)
    first, second = GreedyPlanner(seed=3).solve(inst), GreedyPlanner(seed=3).solve(inst)
    assert first.status == SUCCESS, first.message
    assert first.metrics["buffer_moves"] > 0  # the seed matters only where buffers are sampled
    assert first.plan.actions == second.plan.actions
    others = {GreedyPlanner(seed=s).solve(inst).plan.actions for s in range(3)}
    assert len(others | {first.plan.actions}) > 1  # and it does reach the sampler


def test_step_cap_ends_with_failure():
    inst = generated(20, 0.3, 0.5, seed=5)
    result = GreedyPlanner(max_steps=1).solve(inst)
    assert result.status == FAILURE and result.plan is None
    assert result.message.startswith("step cap of 1 reached with ")
    assert result.message.endswith(" objects not at goal")


def test_a_dead_end_stalls_with_failure():
    # Two discs fill a two-slot table and must cross: a handoff needs a free goal
    # and there is no room for a buffer, so no arm can ever act.
    inst = Instance(0.4, 0.2, 0.095, strip_reach(0.4, 0.0), [[0.1, 0.1], [0.3, 0.1]], [[0.3, 0.1], [0.1, 0.1]])
    result = GreedyPlanner().solve(inst)
    assert result.status == FAILURE and result.plan is None
    assert result.message.startswith("stalled at step 0: ")


def test_node_budget_counts_steps():
    inst = generated(20, 0.3, 0.5, seed=5)
    assert GreedyPlanner().solve(inst).plan.makespan > 2
    result = GreedyPlanner(max_nodes=2).solve(inst)
    assert result.status == TIMEOUT and result.plan is None


def test_instance_already_at_goal_gives_an_empty_plan():
    inst = table([[0.1, 0.1]], [[0.1, 0.1]], rho=0.5)
    result = GreedyPlanner().solve(inst)
    assert result.status == SUCCESS and result.plan.actions == ()


@pytest.mark.parametrize("kwargs", [{"max_steps": 0}, {"buffer_samples": 0}, {"rest_margin": -1.0}, {"time_limit": 0}])
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(PlannerError):
        GreedyPlanner(**kwargs)


def test_infeasible_instance_is_refused():
    inst = table([[0.1, 0.1], [0.12, 0.1]], [[0.5, 0.1], [0.7, 0.1]], rho=0.5)
    with pytest.raises(InstanceError, match="overlap"):
        GreedyPlanner().solve(inst)


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(1, 25),
    density=st.sampled_from([0.1, 0.2, 0.3]),
    rho=st.sampled_from(RHOS),
    seed=st.integers(0, 10_000),
    planner_seed=st.integers(0, 3),
)
def test_every_reported_success_is_valid(n, density, rho, seed, planner_seed):
    inst = generated(n, density, rho, seed)
    result = GreedyPlanner(seed=planner_seed).solve(inst)
    assert result.status in (SUCCESS, FAILURE)
    if result.success:
        assert validate_plan(inst, result.plan).ok
