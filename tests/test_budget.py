"""The planning budget (cdar.planners.base.Budget) on fake clocks: no test here reads the real time.

Two fake clocks: :class:`StepClock` advances by a fixed amount on every read,
so it counts reads; :class:`WorkClock` stands still until a test advances it,
which the planner tests do after each unit of a planner's work (a greedy step,
one successor's bound in FCHS), so the time a planner sees is the work it did.
"""

import time

import numpy as np
import pytest

from cdar.generators import random_instance
from cdar.planners import TIMEOUT, Budget, BudgetExceeded
from cdar.planners.bestfirst import FREE_SECONDS_PER_ENTRY, FREE_SECONDS_PER_NODE, reserve_teardown
from cdar.planners.bidirectional import perturbation
from cdar.planners.fchs import BUFFER_PARTS, FchsPlanner, FcModel, fchs_search
from cdar.planners.greedy import GreedyPlanner
from cdar.planners.mchs import MchsPlanner
from cdar.timing import FCParams


class StepClock:
    """Reads ``0, step, 2 step, ...``: each read advances the time by ``step``."""

    def __init__(self, step: float):
        self.step, self.now, self.reads = step, 0.0, 0

    def __call__(self) -> float:
        t = self.now
        self.now += self.step
        self.reads += 1
        return t


class WorkClock:
    """A clock that stands still until :meth:`advance` is called."""

    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


def expired_budget() -> Budget:
    """A budget whose time limit has already passed."""
    clock = WorkClock()
    budget = Budget(1.0, clock=clock)
    clock.advance(2.0)
    return budget


# -- the budget --------------------------------------------------------------------------
def test_the_first_tick_after_the_limit_raises():
    clock = StepClock(0.25)  # binary fractions: the readings are exact
    budget = Budget(1.0, clock=clock)  # started at 0
    for _ in range(4):  # readings 0.25 .. 1.0: not past the limit
        budget.tick()
    with pytest.raises(BudgetExceeded, match="time limit of 1 s exceeded") as info:
        budget.tick()  # reading 1.25
    assert info.value.status == TIMEOUT
    assert budget.nodes == 5  # not 64: the clock is read on every tick
    assert clock.reads == 6  # the start and one read per tick


def test_check_time_reads_the_clock_and_counts_no_node():
    clock = StepClock(0.5)
    budget = Budget(1.0, clock=clock)
    budget.check_time()
    budget.check_time()
    with pytest.raises(BudgetExceeded) as info:
        budget.check_time()
    assert info.value.status == TIMEOUT and budget.nodes == 0


def test_the_node_budget_stays_deterministic():
    budget = Budget(1.0, max_nodes=3, clock=lambda: 0.0)
    budget.tick(3)
    with pytest.raises(BudgetExceeded, match="node budget of 3 exhausted") as info:
        budget.tick()
    assert info.value.status == TIMEOUT


def test_elapsed_and_remaining_follow_the_clock():
    clock = WorkClock()
    budget = Budget(2.0, clock=clock)
    clock.advance(0.5)
    assert (budget.elapsed, budget.remaining) == (0.5, 1.5)
    clock.advance(5.0)
    assert (budget.elapsed, budget.remaining) == (5.5, 0.0)


def test_the_default_clock_is_perf_counter():
    assert Budget().clock is time.perf_counter
    assert Budget(started=5.0, clock=lambda: 7.0).elapsed == 2.0


# -- planners under a budget ---------------------------------------------------------------
def test_solve_plans_under_the_budget_it_is_given():
    inst = random_instance(n=6, density=0.2, overlap=0.5, seed=1)
    clock = WorkClock()
    result = GreedyPlanner().solve(inst, budget=Budget(5.0, clock=clock))
    assert result.status == "success" and result.plan_time == 0.0 and result.nodes == result.stats["steps"]
    # An expired budget stops the planner at its first tick.
    result = GreedyPlanner().solve(inst, budget=expired_budget())
    assert result.status == TIMEOUT and result.nodes == 1 and result.plan_time == 2.0


def test_greedy_stops_within_one_step_of_the_limit():
    inst = random_instance(n=30, density=0.3, overlap=0.5, seed=0)  # needs about 30 steps
    planner = GreedyPlanner()
    clock = WorkClock()
    step_time, steps = 0.25, []
    inner = planner._step

    def timed_step(*args):
        out = inner(*args)
        steps.append(len(out))
        clock.advance(step_time)  # each step takes 0.25 s
        return out

    planner._step = timed_step
    result = planner.solve(inst, budget=Budget(2.0, clock=clock))
    assert result.status == TIMEOUT and "time limit" in result.message
    # 8 steps reach the limit exactly, the 9th passes it, the next tick stops the run.
    assert len(steps) == 9 and result.nodes == 10
    assert result.plan_time == 2.25


def test_fchs_stops_within_one_successor_of_the_limit(monkeypatch):
    inst = random_instance(n=8, density=0.4, overlap=0.5, seed=0)
    clock = WorkClock()
    bounds = []
    inner = FcModel.lower_bound

    def timed_bound(self, state):
        out = inner(self, state)
        bounds.append(out)
        clock.advance(0.25)  # each successor's bound takes 0.25 s
        return out

    monkeypatch.setattr(FcModel, "lower_bound", timed_bound)
    result = FchsPlanner().solve(inst, budget=Budget(2.0, clock=clock))
    assert result.status == TIMEOUT and "time limit" in result.message
    # The root's bound and 7 successors' reach the limit, the 8th successor's passes it, and the
    # check before the next successor stops the search inside its first expansion.
    assert len(bounds) == 9 and result.nodes == 1
    assert result.plan_time == 2.25


def test_fchs_set_up_checks_the_time():
    inst = random_instance(n=8, density=0.4, overlap=0.5, seed=0)
    with pytest.raises(BudgetExceeded) as info:
        FcModel(inst, FCParams().resolve(inst), budget=expired_budget())
    assert info.value.status == TIMEOUT
    FcModel(inst, FCParams().resolve(inst))  # without a budget nothing is checked


def test_perturbation_checks_the_time():
    inst = random_instance(n=8, density=0.4, overlap=0.5, seed=0)
    with pytest.raises(BudgetExceeded) as info:
        perturbation(inst, inst.start, inst.goal, np.random.default_rng(0), budget=expired_budget())
    assert info.value.status == TIMEOUT
    assert perturbation(inst, inst.start, inst.goal, np.random.default_rng(0)) is not None


# -- the teardown reserve -------------------------------------------------------------------
def test_a_reserve_brings_the_limit_forward():
    clock = WorkClock()
    budget = Budget(1.0, clock=clock, reserved=0.25)
    clock.advance(0.75)
    budget.check_time()  # 0.75 s: exactly the limit less the reserve
    assert budget.remaining == 0.0
    clock.advance(0.125)
    with pytest.raises(BudgetExceeded, match="time limit of 1 s exceeded"):
        budget.check_time()


def stored_nodes(stats: dict) -> int:
    """The nodes an FCHS search stored: its roots and the successors neither dominated nor cut off."""
    return BUFFER_PARTS + 1 + stats["generated"] - stats["pruned"] - stats["cut_off"]


@pytest.mark.parametrize("search, n, seed", [("fchs", 8, 0), ("mchs", 10, 3)])
def test_a_search_holds_back_the_time_to_free_what_it_stored(search, n, seed, monkeypatch):
    # The clock stands 1 ms before the limit: only the reserve for freeing the stored nodes
    # (FREE_SECONDS_PER_NODE each) and FCHS's cache entries (FREE_SECONDS_PER_ENTRY each) can stop
    # the search, once they come to more than 1 ms.
    import cdar.planners.fchs as fchs_module

    inst = random_instance(n=n, density=0.4, overlap=0.5, seed=seed)
    left = 1e-3
    if search == "fchs":
        model = FcModel(inst, FCParams().resolve(inst))
        _, stats = fchs_search(model, Budget(10.0, clock=lambda: 0.0))  # far from the limit: the optimum
        assert stored_nodes(stats) > left / FREE_SECONDS_PER_NODE
        reserves = []

        def recorded(budget, nodes, entries=0):
            reserve_teardown(budget, nodes, entries)
            reserves.append((nodes, entries, budget.reserved))

        monkeypatch.setattr(fchs_module, "reserve_teardown", recorded)
        budget = Budget(10.0, started=0.0, clock=lambda: 10.0 - left)
        with pytest.raises(BudgetExceeded, match="time limit") as info:
            fchs_search(model, budget)
        held = stored_nodes(info.value.stats)
    else:
        planner = MchsPlanner(fallback=False)
        assert planner.solve(inst, budget=Budget(10.0, clock=lambda: 0.0)).status == "success"
        budget = Budget(10.0, started=0.0, clock=lambda: 10.0 - left)
        result = planner.solve(inst, budget=budget)
        assert result.status == TIMEOUT
        held = None
    assert budget.reserved == 0.0  # set back when the search ended
    if held is not None:  # stopped at the first expansion after the reserve passed 1 ms
        (*_, before), (nodes, entries, last) = reserves[-2:]
        assert before <= left < last and nodes == held and entries > 0
        assert last == pytest.approx(FREE_SECONDS_PER_NODE * nodes + FREE_SECONDS_PER_ENTRY * entries)
