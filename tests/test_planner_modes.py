"""Every mode of the lazy planners (exact, weighted, anytime) gives validated plans with a consistent certificate."""

import pandas as pd
import pytest

from cdar.generators import random_instance
from cdar.planners import get_planner
from cdar.planners.heuristic import mc_lower_bound
from cdar.results import planner_columns
from cdar.validate import validate_plan

MODES = [{}, {"weight": 1.5}, {"anytime": True}, {"weight": 2.0, "anytime": True}]
CASES = [(8, 0.3, 0.5, 0), (12, 0.4, 0.5, 1), (10, 0.4, 1.0, 2), (14, 0.35, 1.0, 3)]


# single needs one arm that reaches the whole table: rho = 1 only.
RUNS = [(p, mode, case) for p in ("mchs", "single") for mode in MODES for case in CASES if p == "mchs" or case[2] == 1]


@pytest.mark.parametrize(
    "planner, mode, case",
    RUNS,
    ids=[f"{p}-{','.join(f'{k}={v}' for k, v in m.items()) or 'exact'}-{c}" for p, m, c in RUNS],
)
def test_every_mode_validates_and_states_its_bound(planner, mode, case):
    n, density, rho, seed = case
    inst = random_instance(n=n, density=density, overlap=rho, seed=seed)
    result = get_planner(planner)(time_limit=20, **mode).solve(inst)
    assert result.success, result.message
    assert validate_plan(inst, result.plan).ok
    st, makespan = result.stats, result.metrics["mc_makespan"]
    assert st["mc_lower_bound"] == mc_lower_bound(inst) <= makespan
    assert st["model_lower_bound"] <= makespan or st["fallback_used"]
    if st["fallback_used"]:
        assert st["bound_factor"] is None and not st["model_optimal"]
    else:
        weight = mode.get("weight", 1.0)
        assert 1.0 <= st["bound_factor"] == makespan / st["model_lower_bound"]
        if not mode.get("anytime"):
            # One search of weight w: within w of its own optimum, a bound that repairs can only loosen.
            assert st["model_lower_bound"] >= -(-st["schedule_steps"] // weight) - 1e-9
        assert st["model_optimal"] == (st["bound_factor"] == 1.0)
    assert st["time_to_first"] is not None and 0 <= st["time_to_first"] <= result.plan_time
    if planner == "single":
        assert {a.arms for a in result.plan.actions} == {(0,)}


def test_weights_below_one_are_refused():
    from cdar.errors import PlannerError

    with pytest.raises(PlannerError, match="weight"):
        get_planner("mchs")(weight=0.5)
    with pytest.raises(PlannerError, match="weight"):
        get_planner("fchs")(weight=0.5)


def test_the_anytime_plan_is_never_longer_than_the_weighted_one():
    inst = random_instance(n=16, density=0.4, overlap=0.5, seed=5)
    weighted = get_planner("mchs")(time_limit=20, weight=2.0).solve(inst)
    anytime = get_planner("mchs")(time_limit=20, weight=2.0, anytime=True).solve(inst)
    assert weighted.success and anytime.success
    assert anytime.metrics["mc_makespan"] <= weighted.metrics["mc_makespan"]
    assert anytime.stats["model_lower_bound"] >= weighted.stats["model_lower_bound"]


def random_cases(count: int, seed: int = 7) -> list:
    """Varied small instances (n 3-12, D 0.05-0.5, rho in {0, 0.2, 0.5, 0.8, 1}, ordered or random goals)."""
    import numpy as np

    from cdar.errors import GenerationError

    rng, out = np.random.default_rng(seed), []
    while len(out) < count:
        n, density = int(rng.integers(3, 13)), float(rng.uniform(0.05, 0.5))
        rho, goal = float(rng.choice([0.0, 0.2, 0.5, 0.8, 1.0])), str(rng.choice(["ordered", "random"]))
        try:
            out.append(random_instance(n=n, density=density, overlap=rho, seed=int(rng.integers(10_000)), goal=goal))
        except GenerationError:
            continue
    return out


@pytest.mark.slow
def test_mc_lower_bound_never_exceeds_a_valid_plan_of_any_planner():
    checked = 0
    for inst in random_cases(20):
        bound = mc_lower_bound(inst)
        for name in ("mchs", "greedy", "split"):
            result = get_planner(name)(time_limit=10).solve(inst)
            if result.success:
                assert bound <= result.metrics["mc_makespan"], (name, inst.n)
                checked += 1
    assert checked >= 50


def test_a_search_stopped_by_the_memory_bound_says_so_in_its_success():
    """FCHS's beams give it a plan before the exact search stops on the memory bound: a success that says so."""
    from cdar.planners.base import BEST_KEPT
    from cdar.sweeps.stats import search_stopped

    inst = random_instance(n=6, density=0.3, overlap=0.5, seed=0)
    kept = get_planner("fchs")(time_limit=30, max_states=40).solve(inst)
    done = get_planner("fchs")(time_limit=30).solve(inst)
    assert kept.status == "success" and validate_plan(inst, kept.plan).ok
    assert kept.message.startswith(BEST_KEPT) and "memory bound of 40 stored states" in kept.message
    assert done.status == "success" and done.message == ""
    rows = pd.DataFrame(
        {
            "plan_time": [kept.plan_time, done.plan_time],
            "message": [kept.message, done.message],
            "planner.time_limit": 30.0,
        }
    )
    assert search_stopped(rows).tolist() == [True, False]  # both well within the budget: the message tells
    # The rows the runner writes say it in their own column, which is judged alone: the finished
    # search still counts as finished with a planning time past the settle time.
    said = pd.DataFrame([planner_columns(kept), planner_columns(done)]).assign(
        plan_time=29.0, **{"planner.time_limit": 30.0}
    )
    assert said["stopped"].tolist() == [True, False] and search_stopped(said).tolist() == [True, False]


def test_a_search_that_returns_its_schedule_as_the_time_limit_nears_says_so(monkeypatch):
    # A settled search (fchs_search's stats["settled"]) did not end by itself: its row must not
    # count as finished whatever its planning time, which the time limit less the search's
    # teardown reserve can bring below settle_time.
    from cdar.planners.base import BEST_KEPT, SETTLED
    from cdar.planners.fchs import FchsPlanner
    from cdar.sweeps.stats import search_stopped

    inst = random_instance(n=6, density=0.3, overlap=0.5, seed=1)
    planner = FchsPlanner(time_limit=30, beam_widths=())
    inner = planner._round

    def settling(*args, **kwargs):
        out = inner(*args, **kwargs)
        out.stats["settled"] = True
        return out

    monkeypatch.setattr(planner, "_round", settling)
    result = planner.solve(inst)
    assert result.status == "success" and result.message == BEST_KEPT + SETTLED
    assert result.stats["search_rounds"] == 1  # the first round settled: no other ran
    rows = pd.DataFrame({"planner.time_limit": [30.0], "plan_time": [result.plan_time], "message": [result.message]})
    assert result.plan_time < 27.0 and search_stopped(rows).tolist() == [True]
    assert planner_columns(result)["stopped"] is True
