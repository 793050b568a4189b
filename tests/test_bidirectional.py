"""The bi-directional fall-back: plan reversal, joining, perturbation, and MCHS with the fall-back on."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cdar.generators import random_instance
from cdar.model import Instance, strip_reach
from cdar.plan import Action, Plan, join, reverse_actions, span
from cdar.planners.base import FAILURE, TIMEOUT, Budget, BudgetExceeded
from cdar.planners.bidirectional import connect, perturbation
from cdar.planners.buffers import Allocation
from cdar.planners.lazy import INCUMBENT_WEIGHT, plan_between, sub_instance
from cdar.planners.mchs import MchsPlanner, StepScheduler
from cdar.planners.single import SinglePlanner, single_scheduler
from cdar.validate import validate_plan


def swapped(inst: Instance) -> Instance:
    """The reversed problem: the goal as start, the start as goal."""
    return Instance(inst.width, inst.height, inst.radius, inst.reach, inst.goal, inst.start, dict(inst.meta))


def act(obj, arms, frm, to, start, end, exchange=None) -> Action:
    return Action(obj, tuple(arms), tuple(frm), tuple(to), start, end, exchange)


def dense(seed: int, n: int = 20) -> Instance:
    return random_instance(n=n, density=0.4, overlap=0.5, seed=seed)


@dataclass(frozen=True)
class Blind(StepScheduler):
    """MCHS's scheduler without buffer room or repair: at D = 0.4 its buffers often find no pose."""

    repairable: bool = False

    def __call__(self, instance, budget, room=None, forbid=frozenset(), below=None, cap=None):
        return super().__call__(instance, budget, None, forbid, below, cap)


class BlindMchs(MchsPlanner):
    """MCHS on the blind scheduler: the planner that needs the fall-back most."""

    def scheduler(self, weight):
        return Blind(weight=weight, max_states=self.max_states)


class BlindSingle(SinglePlanner):
    def scheduler(self, weight):
        s = single_scheduler(weight, self.max_states)
        return Blind(arms=s.arms, h_counts=s.h_counts, weight=weight, max_states=self.max_states)


# -- reversal ---------------------------------------------------------------------------
# A 1 x 1 table, radius 0.1, rho = 0.5: arm 0 reaches x <= 0.75, arm 1 reaches x >= 0.25.
REACH = strip_reach(1.0, 0.5)
HAND = Instance(1.0, 1.0, 0.1, REACH, [[0.15, 0.5], [0.5, 0.5], [0.5, 0.8]], [[0.85, 0.5], [0.5, 0.2], [0.5, 0.5]])
# Object 0 crosses by a handoff (both arms, step 0); object 1 clears object 2's goal (step 1), which
# object 2 then fills (step 2). The seconds-clock variant has an exchange span, which reversal mirrors.
HAND_PLAN = Plan(
    "steps",
    (
        act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0, 1),
        act(1, [0], (0.5, 0.5), (0.5, 0.2), 1, 2),
        act(2, [1], (0.5, 0.8), (0.5, 0.5), 2, 3),
    ),
)
HAND_SECONDS = Plan(
    "seconds",
    (
        act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0.0, 3.0, (1.0, 2.0)),
        act(1, [0], (0.5, 0.5), (0.5, 0.2), 2.0, 4.0),
        act(2, [1], (0.5, 0.8), (0.5, 0.5), 4.0, 5.0),
    ),
)


@pytest.mark.parametrize("plan", [HAND_PLAN, HAND_SECONDS], ids=["steps", "seconds-exchange"])
def test_reversed_hand_made_plan_is_valid_on_the_swapped_instance(plan):
    assert validate_plan(HAND, plan).ok
    back = Plan(plan.clock, tuple(reverse_actions(plan.actions)))
    report = validate_plan(swapped(HAND), back)
    assert report.ok, report.summary()
    hand = next(a for a in back.actions if a.object == 0)
    assert hand.arms == (1, 0) and hand.from_ == (0.85, 0.5) and hand.to == (0.15, 0.5)
    if plan.clock == "seconds":
        assert hand.exchange == (3.0, 4.0) and (hand.start, hand.end) == (2.0, 5.0)


def test_reversal_is_an_involution_and_ordered_by_start():
    back = reverse_actions(HAND_PLAN.actions)
    assert [a.start for a in back] == sorted(a.start for a in back)
    assert reverse_actions(back) == sorted(HAND_PLAN.actions, key=lambda a: (a.start, a.end, a.object))
    assert span(back) == span(HAND_PLAN.actions) == 3


def test_reversal_over_a_longer_duration_pads_the_start_and_a_shorter_one_is_refused():
    back = reverse_actions(HAND_PLAN.actions, duration=5)
    assert min(a.start for a in back) == 2 and span(back) == 5

    with pytest.raises(ValueError, match="shorter duration"):
        reverse_actions(HAND_PLAN.actions, duration=2)


def test_a_reversed_invalid_plan_stays_invalid():
    # Object 2 lands on object 1 at the instant 1 is lifted: set-downs come first, both ways in time.
    bad = Plan(
        "steps", (HAND_PLAN.actions[0], HAND_PLAN.actions[2].with_times(1, 2), HAND_PLAN.actions[1].with_times(2, 3))
    )
    assert first_rule(validate_plan(HAND, bad)) == "to-collision"
    back = Plan("steps", tuple(reverse_actions(bad.actions)))
    assert first_rule(validate_plan(swapped(HAND), back)) == "to-collision"


def first_rule(report) -> str:
    assert not report.ok
    return report.violations[0].rule


@pytest.mark.parametrize("n,density,overlap", [(8, 0.2, 0.5), (10, 0.3, 0.0), (12, 0.2, 1.0), (15, 0.3, 0.5)])
def test_reversed_mchs_plans_are_valid_on_the_swapped_instance(n, density, overlap):
    checked = 0
    for seed in range(6):
        inst = random_instance(n=n, density=density, overlap=overlap, seed=seed)
        result = MchsPlanner(time_limit=10, fallback=False).solve(inst)
        if not result.success:
            continue  # allocation failed; the fall-back's plans are checked below
        back = Plan("steps", tuple(reverse_actions(result.plan.actions)))
        report = validate_plan(swapped(inst), back)
        assert report.ok, f"seed {seed}: {report.summary()}"
        checked += 1
    assert checked >= 4


def test_reversed_fallback_plans_with_buffers_are_valid_on_the_swapped_instance():
    for seed in (0, 2):
        inst = dense(seed)
        result = MchsPlanner(time_limit=30).solve(inst)
        assert result.success and result.metrics["buffer_moves"] > 0
        back = Plan("steps", tuple(reverse_actions(result.plan.actions)))
        assert validate_plan(swapped(inst), back).ok


# -- joining and perturbation -----------------------------------------------------------------
def test_join_chains_segments_in_time_and_keeps_the_plan_valid():
    first, second, third = ([a.with_times(a.start - k, a.end - k)] for k, a in enumerate(HAND_PLAN.actions))
    joined = join([first, [], second, third])
    assert [(a.object, a.start, a.end) for a in joined] == [(0, 0, 1), (1, 1, 2), (2, 2, 3)]
    assert validate_plan(HAND, Plan("steps", tuple(joined))).ok


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 40), draw=st.integers(0, 2**32 - 1))
def test_perturbation_is_a_valid_single_arm_move_of_a_blocker(seed, draw):
    inst = dense(seed % 20, n=12)
    action = perturbation(inst, inst.start, inst.goal, np.random.default_rng(draw), prefer=[-1])
    assert action is not None and len(action.arms) == 1 and (action.start, action.end) == (0, 1)
    o = action.object
    assert action.from_ == tuple(inst.start[o])
    moved = inst.start.copy()
    moved[o] = action.to
    # Valid as a plan of its own, with the generator's clearance kept.
    assert validate_plan(sub_instance(inst, inst.start, moved), Plan("steps", (action,))).ok
    gaps = np.hypot(*(np.delete(inst.start, o, axis=0) - action.to).T)
    assert gaps.min() >= 2 * inst.radius + inst.min_gap - 1e-12
    # It moved an object whose start overlaps another object's goal.
    blocked = np.hypot(*(np.delete(inst.goal, o, axis=0) - inst.start[o]).T) < 2 * inst.radius
    assert blocked.any()


def test_perturbation_prefers_the_hinted_object_and_a_pose_blocking_no_goal():
    # Two discs swap places on a roomy table: any free pose off both goals will do.
    inst = Instance(1.0, 0.6, 0.1, strip_reach(1.0, 1.0), [[0.3, 0.3], [0.5, 0.3]], [[0.5, 0.3], [0.3, 0.3]])
    for draw in range(5):
        action = perturbation(inst, inst.start, inst.goal, np.random.default_rng(draw), prefer=[1])
        assert action.object == 1
        assert np.hypot(*(np.subtract(action.to, inst.goal[0]))) >= 2 * inst.radius


# -- connect with stand-in planners ------------------------------------------------------------------
def stuck_prefix(inst: Instance) -> Allocation:
    return Allocation(actions=[], complete=False, cut=0, positions=np.array(inst.start))


def test_connect_gives_up_with_a_failure_after_max_rounds():
    inst = dense(0, n=10)

    def never(start, goal):  # a planner that never allocates anything
        return Allocation(actions=[], complete=False, cut=0, positions=np.array(start))

    with pytest.raises(BudgetExceeded, match="no connection in 5 rounds") as info:
        connect(inst, stuck_prefix(inst), never, Budget(10), np.random.default_rng(0), max_rounds=5)
    assert info.value.status == FAILURE


def test_connect_passes_a_timeout_through():
    inst = dense(0, n=10)

    def slow(start, goal):
        raise BudgetExceeded(TIMEOUT, "time limit of 1 s exceeded")

    with pytest.raises(BudgetExceeded) as info:
        connect(inst, stuck_prefix(inst), slow, Budget(10), np.random.default_rng(0))
    assert info.value.status == TIMEOUT


def test_connect_joins_the_prefix_to_a_complete_plan_and_reports_its_trees():
    inst = dense(3)
    budget, rng = Budget(30), np.random.default_rng(0)

    def between(start, goal):
        return plan_between(inst, Blind(), budget, rng, start, goal).alloc

    prefix = between(inst.start, inst.goal)
    assert not prefix.complete and prefix.actions  # this seed keeps a non-empty prefix
    actions, stats = connect(inst, prefix, between, budget, rng)
    assert actions[: len(prefix.actions)] == sorted(prefix.actions, key=lambda a: (a.start, a.end, a.object))
    assert validate_plan(inst, Plan("steps", tuple(actions))).ok
    assert stats["connected_from"] in ("start", "goal") and stats["rounds"] >= 1
    assert stats["start_nodes"] >= 1 and stats["goal_nodes"] >= 1


# -- MCHS with the fall-back --------------------------------------------------------------------------
def test_mchs_with_fallback_solves_dense_instances_where_allocation_fails():
    fell_back, slowest = 0, 0.0
    for seed in range(10):
        inst = dense(seed)
        t = time.perf_counter()
        result = BlindMchs(time_limit=30).solve(inst)
        slowest = max(slowest, time.perf_counter() - t)
        assert result.success, f"seed {seed}: {result.status} {result.message}"
        assert validate_plan(inst, result.plan).ok
        assert result.metrics["mc_makespan"] >= result.stats["schedule_steps"]
        fell_back += result.stats["fallback_used"]
    assert fell_back >= 8  # measured: every seed fails allocation at D = 0.4
    assert slowest < 30


def test_mchs_fallback_is_deterministic_for_a_seed():
    inst = dense(5)
    a, b = BlindMchs(time_limit=30, seed=3).solve(inst), BlindMchs(time_limit=30, seed=3).solve(inst)
    assert a.success and a.stats["fallback_used"]
    assert a.plan.actions == b.plan.actions
    assert {k: v for k, v in a.stats.items() if k.startswith("bidir_")} == {
        k: v for k, v in b.stats.items() if k.startswith("bidir_")
    }


def test_too_small_a_budget_never_gives_an_invalid_success():
    # One search (a weighted planner runs no incumbent round): a budget that runs out anywhere leaves no plan.
    inst = dense(0)
    full = BlindMchs(time_limit=30, weight=1.25).solve(inst)
    assert full.success and full.stats["fallback_used"]
    needed, first = full.nodes, full.stats["expanded"]  # all ticks; those of the first schedule
    assert needed > first + 1
    # The node budget is deterministic: the exact need succeeds again, anything less stops cleanly,
    # whether it runs out in the first schedule or inside the fall-back.
    assert BlindMchs(time_limit=30, weight=1.25, max_nodes=needed).solve(inst).plan.actions == full.plan.actions
    for max_nodes in (1, first // 2, first + 1, (first + needed) // 2, needed - 1):
        result = BlindMchs(time_limit=30, weight=1.25, max_nodes=max_nodes).solve(inst)
        assert result.status in ("timeout", "failure") and result.plan is None
        assert "node budget" in result.message


def test_a_budget_that_stops_the_exact_search_returns_the_incumbent_with_its_bound():
    inst = dense(0)
    incumbent = BlindMchs(time_limit=30, weight=INCUMBENT_WEIGHT).solve(inst)
    full = BlindMchs(time_limit=30).solve(inst)
    assert full.success and incumbent.success
    for max_nodes in (incumbent.nodes + 1, (incumbent.nodes + full.nodes) // 2, full.nodes - 1):
        result = BlindMchs(time_limit=30, max_nodes=max_nodes).solve(inst)
        assert result.success and validate_plan(inst, result.plan).ok
        assert result.plan.makespan <= incumbent.plan.makespan
        lb = result.stats["model_lower_bound"]
        assert lb is not None and lb <= full.stats["model_lower_bound"] <= full.plan.makespan
        assert result.stats["model_optimal"] is False or result.plan.makespan <= lb
        assert "search_rounds" in result.stats


def test_a_short_time_limit_times_out_cleanly():
    result = MchsPlanner(time_limit=0.05).solve(dense(14))  # its first schedule alone takes seconds
    assert result.status == "timeout" and result.plan is None


@pytest.mark.parametrize("seed", range(3))
def test_single_uses_arm_0_alone_on_every_path_fallback_included(seed):
    inst = random_instance(n=12, density=0.45, overlap=1.0, seed=seed)
    result = BlindSingle(time_limit=30).solve(inst)
    assert result.success and result.stats["fallback_used"], result.message
    assert {a.arms for a in result.plan.actions} == {(0,)}
    assert validate_plan(inst, result.plan).ok
