"""FCHS: optimality against exhaustive search, admissibility of its bound, valid timed plans, bad input.

The exhaustive reference is a memoised search over *every* commit sequence of
the repertoire (:meth:`FcModel.items`, both arms, no "who decides" rule and no
dominance pruning), timed by :meth:`FcModel.commit`: it shares only the
timing rules with FCHS, not the expansion order, the waits or the pruning that
FCHS's optimality rests on.
"""

import math
import random

import pytest

from cdar.catalog import load_instance_file
from cdar.generators import random_instance
from cdar.plan import plan_metrics
from cdar.planners.actions import B0, G
from cdar.planners.base import Budget
from cdar.planners.fchs import FchsPlanner, FcModel, fchs_search
from cdar.planners.mchs import MchsPlanner
from cdar.timing import FCParams, TimingError, fc_schedule
from cdar.validate import validate_plan

FC = FCParams()


def exhaustive(model: FcModel, state, buffers: bool = True, memo=None) -> float:
    """The least FC makespan over all commit sequences from ``state`` (only goal moves if not ``buffers``)."""
    memo = {} if memo is None else memo
    key = state._replace(wait=None)
    if key in memo:
        return memo[key]
    if model.is_goal(state):
        best = model.makespan(state)
    else:
        best = math.inf
        for item in model.items(state):
            if not buffers and any(m.dst != G for m in item):
                continue
            nxt, _ = model.commit(state, item)
            best = min(best, exhaustive(model, nxt, buffers, memo))
    memo[key] = best
    return best


def tiny_instances():
    """Random instances with n <= 4 over the three overlap classes, random and ordered goals."""
    out = []
    for rho in (0.0, 0.5, 1.0):
        for seed in range(4):
            n = 2 + seed % 3
            goal = "random" if seed % 2 else "ordered"
            out.append(random_instance(n=n, density=0.35, overlap=rho, seed=300 + seed, goal=goal))
    return out


TINY = tiny_instances()


@pytest.mark.parametrize("idx", range(len(TINY)))
def test_fchs_equals_the_exhaustive_optimum_without_buffer_moves(idx):
    inst = TINY[idx]
    model = FcModel(inst, FC.resolve(inst))
    root = model.root()
    best_free = exhaustive(model, root, buffers=False)
    best_all = exhaustive(model, root, buffers=True)
    commits, stats = fchs_search(model, Budget(60.0, None))
    assert stats["schedule_fc"] == pytest.approx(best_all, rel=1e-9)
    uses_buffers = any(m.dst >= B0 for c in commits for m in c.moves)
    if not uses_buffers:
        assert stats["schedule_fc"] == pytest.approx(best_free, rel=1e-9)
    assert best_all <= best_free + 1e-9


def test_the_tiny_set_contains_instances_whose_optimum_needs_no_buffer():
    free = 0
    for inst in TINY:
        model = FcModel(inst, FC.resolve(inst))
        root = model.root()
        if exhaustive(model, root, buffers=False) <= exhaustive(model, root, buffers=True) + 1e-9:
            free += 1
    assert free >= len(TINY) // 2


def random_states(inst, count, seed):
    """States reached by random walks of FCHS expansions from the root (waits included)."""
    model = FcModel(inst, FC.resolve(inst))
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        state = model.root()
        for _ in range(rng.randrange(0, 2 * inst.n + 1)):
            succ = model.successors(state)
            if not succ or model.is_goal(state):
                break
            state = rng.choice(succ)[0]
        out.append(state)
    return model, out


@pytest.mark.parametrize("idx", range(len(TINY)))
def test_the_bound_never_exceeds_the_true_remaining_time(idx):
    model, states = random_states(TINY[idx], 12, seed=idx)
    memo = {}
    for state in states:
        true = exhaustive(model, state, buffers=True, memo=memo)
        if math.isinf(true):
            continue  # a dead end of the repertoire: any bound is admissible
        assert model.lower_bound(state) <= true + 1e-9, (state, model.lower_bound(state), true)
        if model.is_goal(state):
            assert model.lower_bound(state) == pytest.approx(model.makespan(state))


def test_the_bound_at_the_root_is_below_the_plan_it_finds():
    inst = random_instance(n=6, density=0.3, overlap=0.5, seed=3)
    result = FchsPlanner(time_limit=60).solve(inst)
    assert result.status == "success"
    assert result.stats["h_start"] <= result.stats["schedule_fc"] + 1e-9


@pytest.mark.parametrize("name", ["fig2_left", "fig2_right", "fig5_top"])
def test_paper_examples_give_valid_timed_plans(name):
    inst = load_instance_file(name)
    result = FchsPlanner(time_limit=60).solve(inst)
    assert result.status == "success", result.message
    assert result.plan.clock == "seconds" and "fc" in result.plan.meta
    assert validate_plan(inst, result.plan).ok
    _, makespan = fc_schedule(inst, result.plan, FC)
    assert makespan == pytest.approx(result.stats["fc_makespan"])


@pytest.mark.parametrize("seed", range(6))
def test_fchs_is_never_slower_than_mchs_when_neither_buffers(seed):
    inst = random_instance(n=5, density=0.3, overlap=0.5, seed=seed)
    fchs = FchsPlanner(time_limit=60).solve(inst)
    mchs = MchsPlanner(time_limit=60).solve(inst)
    assert fchs.status == mchs.status == "success"
    assert validate_plan(inst, fchs.plan).ok
    if plan_metrics(inst, fchs.plan).buffer_moves == 0 and plan_metrics(inst, mchs.plan).buffer_moves == 0:
        assert fchs.stats["fc_makespan"] <= fc_schedule(inst, mchs.plan, FC)[1] + 1e-9


def test_the_plan_is_timed_with_the_planners_own_fc_parameters():
    inst = load_instance_file("fig2_left")
    slow = FchsPlanner(time_limit=30, speed=0.25).solve(inst)
    fast = FchsPlanner(time_limit=30, speed=1.0).solve(inst)
    assert slow.plan.meta["fc"]["speed"] == 0.25
    assert slow.stats["fc_makespan"] == pytest.approx(4 * fast.stats["fc_makespan"])


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"speed": 0}, "speed"),
        ({"speed": -1}, "speed"),
        ({"t_grasp": 0}, "t_grasp"),
        ({"t_handoff": -2}, "t_handoff"),
        ({"stay_weights": []}, "stay_weights"),
    ],
)
def test_bad_parameters_fail_at_construction(kwargs, words):
    with pytest.raises((TimingError, ValueError), match=words):
        FchsPlanner(time_limit=5, **kwargs).fc.resolve(load_instance_file("fig2_left"))


def test_a_handoff_point_outside_both_reach_regions_fails_before_searching():
    inst = random_instance(n=5, density=0.3, overlap=0.5, seed=0)
    with pytest.raises(TimingError, match="handoff"):
        FchsPlanner(time_limit=5, handoff_point=(0.05, 0.3)).solve(inst)


def test_an_exhausted_budget_is_a_status_not_a_hang():
    inst = random_instance(n=12, density=0.4, overlap=0.5, seed=1)
    result = FchsPlanner(time_limit=60, max_nodes=50).solve(inst)
    assert result.status in ("timeout", "failure") and result.plan is None
    assert result.message
