"""FCHS: optimality against exhaustive search, admissibility of its bound, valid timed plans, bad input.

The exhaustive reference is a memoised search over *every* commit sequence of
the repertoire (:meth:`FcModel.items`, both arms, no "who decides" rule and no
dominance pruning), timed by :meth:`FcModel.commit`: it shares only the
timing rules with FCHS, not the expansion order, the waits or the pruning that
FCHS's optimality rests on.
"""

import math
import random
from dataclasses import dataclass

import numpy as np
import pytest

from cdar.catalog import load_instance_file
from cdar.errors import PlannerError
from cdar.generators import random_instance
from cdar.plan import plan_metrics
from cdar.planners.actions import ARM_BIT, B0, BS, G, S
from cdar.planners.base import Budget
from cdar.planners.fchs import (
    BEAM_SHARE,
    BEAM_WIDTHS,
    BOUNDED_BEAM_SHARE,
    BOUNDED_BEAM_WIDTHS,
    FchsPlanner,
    FchsScheduler,
    FcModel,
    fchs_search,
)
from cdar.planners.lazy import plan_lazily
from cdar.planners.mchs import MchsPlanner
from cdar.timing import FCParams, TimingError, fc_schedule
from cdar.validate import validate_plan

FC = FCParams()


def exhaustive(model: FcModel, state, buffers: bool = True, memo=None) -> float:
    """The least FC makespan over all commit sequences from ``state`` (only goal moves if not ``buffers``).

    A state of a buffer part (:meth:`FcModel.roots`) counts only the sequences of that part.
    """
    memo = {} if memo is None else memo
    key = state._replace(wait=None)
    if key in memo:
        return memo[key]
    if model.is_goal(state):
        best = model.makespan(state) if state.need == 0 else math.inf  # a buffer part's moves all made
    else:
        best = math.inf
        for item in model.items(state):
            if not buffers and any(m.dst != G for m in item):
                continue
            nxt, _ = model.commit(state, item)
            if nxt.exact and nxt.need < 0:
                continue  # more buffer moves than the part allows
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


def walks(model, start, count, seed, least=0):
    """States reached by random walks of FCHS expansions from ``start`` (waits included), ``least`` to 2n steps."""
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        state = start
        for _ in range(rng.randrange(least, 2 * model.n + 1)):
            succ = model.successors(state)
            if not succ or model.is_goal(state):
                break
            state = rng.choice(succ)[0]
        out.append(state)
    return out


def random_states(inst, count, seed):
    """States reached by random walks of FCHS expansions from the root."""
    model = FcModel(inst, FC.resolve(inst))
    return model, walks(model, model.root(), count, seed)


@pytest.mark.parametrize("idx", range(len(TINY)))
def test_the_bound_never_exceeds_the_true_remaining_time(idx):
    model, states = random_states(TINY[idx], 24, seed=idx)
    memo = {}
    for state in states:
        true = exhaustive(model, state, buffers=True, memo=memo)
        if math.isinf(true):
            continue  # a dead end of the repertoire: any bound is admissible
        assert model.lower_bound(state) <= true + 1e-9, (state, model.lower_bound(state), true)
        if model.is_goal(state):
            assert model.lower_bound(state) == pytest.approx(model.makespan(state))


def region_visit(model, o, arm, dst):
    """A coarser :meth:`FcModel.visit`: the box of the buffer region the object is set down in."""
    if dst == BS and not (model.prob.goal_mask[o] & ARM_BIT[arm]):
        return model.RS
    return model.RB[arm]


@pytest.mark.parametrize(
    "weaker",
    [
        pytest.param({"barred": lambda model, o, tgt: ()}, id="no-barred-goals"),
        pytest.param({"visit": region_visit}, id="buffer-visits-at-their-region"),
    ],
)
def test_each_refinement_of_the_bound_raises_it_on_some_states_and_stays_admissible(weaker, monkeypatch):
    # States of the tiny instances: the exhaustive optimum bounds the refined bound from above, and the
    # bound without the refinement is below it somewhere, so removing the refinement fails this test.
    raised = 0
    for idx in (1, 2, 5, 6, 10, 11):
        model, states = random_states(TINY[idx], 24, seed=idx)
        full = [model.lower_bound(s) for s in states]
        with monkeypatch.context() as patch:
            for name, fn in weaker.items():
                patch.setattr(FcModel, name, fn)
            coarse = FcModel(TINY[idx], FC.resolve(TINY[idx]))
            weak = [coarse.lower_bound(s) for s in states]
        memo: dict = {}
        for state, bound, low in zip(states, full, weak):
            true = exhaustive(model, state, buffers=True, memo=memo)
            assert bound <= true + 1e-9 and low <= true + 1e-9
            raised += bound > low + 1e-6
    assert raised >= 5


@pytest.mark.parametrize("idx", range(len(TINY)))
def test_the_buffer_parts_split_the_schedules_and_their_bounds_stay_admissible(idx):
    # Every schedule lies in one part: the least of the parts' exhaustive optima is the optimum. The
    # bound of a part's state never exceeds the exhaustive optimum of that part from the state.
    inst = TINY[idx]
    model = FcModel(inst, FC.resolve(inst))
    memo: dict = {}
    roots = model.roots(2)
    optima = [exhaustive(model, r, memo=memo) for r in roots]
    assert min(optima) == pytest.approx(exhaustive(model, model.root(), memo=memo), rel=1e-12)
    for j, root in enumerate(roots):
        for state in [root, *walks(model, root, 12, seed=idx + 100 * j, least=1)]:
            true = exhaustive(model, state, memo=memo)
            bound = model.lower_bound(state)
            assert bound <= true + 1e-9, (j, state, bound, true)
            if math.isinf(true) and model.is_goal(state):
                assert math.isinf(bound)  # a goal of the wrong number of buffer moves is no schedule


def test_a_part_that_asks_for_buffer_moves_the_cycles_do_not_force_starts_from_a_higher_bound():
    # Removing the part's charge (or the parts) fails this: the last part, with more buffer moves than
    # the dependency cycles need, is bounded above the single root wherever some object can be buffered.
    raised = 0
    for inst in TINY + [random_instance(n=8, density=0.3, overlap=0.5, seed=s) for s in range(4)]:
        model = FcModel(inst, FC.resolve(inst))
        single = model.lower_bound(model.root())
        bounds = [model.lower_bound(r) for r in model.roots(2)]
        assert bounds[0] >= single - 1e-9
        raised += bounds[-1] > single + 0.5
    assert raised >= 8


@pytest.mark.parametrize("seed", range(3))
def test_the_models_caches_change_no_bound_and_no_successor(seed):
    # The bound's terms and the moves of an arrangement are cached by what they depend on; a cache
    # keyed too coarsely (one arm pose, the part, or the arrangement left out) would hand one state
    # another's values. Each state is compared with a fresh model, which has nothing cached.
    inst = random_instance(n=8, density=0.3, overlap=0.5, seed=seed)
    model = FcModel(inst, FC.resolve(inst))
    states = [s for root in model.roots(2) for s in walks(model, root, 40, seed=seed, least=1)]
    for state in states + states[::-1]:  # the second pass meets every state with warm caches
        fresh = FcModel(inst, FC.resolve(inst))
        assert model.lower_bound(state) == fresh.lower_bound(state)
        assert model.successors(state) == fresh.successors(state)
    assert len(model._aggregates) < 2 * len(states)  # the second pass hit the cache


@pytest.mark.parametrize("idx", range(0, len(TINY), 2))
def test_the_search_finds_the_optimum_with_and_without_buffer_parts(idx):
    inst = TINY[idx]
    best = exhaustive(FcModel(inst, FC.resolve(inst)), FcModel(inst, FC.resolve(inst)).root())
    for parts in (0, 1, 3):
        _, stats = fchs_search(FcModel(inst, FC.resolve(inst)), Budget(60.0, None), parts=parts)
        assert stats["schedule_fc"] == pytest.approx(best, rel=1e-9)
        assert stats["lower_bound"] == pytest.approx(best, rel=1e-9)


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
        ({"buffer_parts": -1}, "buffer_parts"),
        ({"buffer_parts": 1.5}, "buffer_parts"),
    ],
)
def test_bad_parameters_fail_at_construction(kwargs, words):
    with pytest.raises((TimingError, ValueError, PlannerError), match=words):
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


OPTIMA: dict = {}


def optimum(idx):
    """The exhaustive optimum of TINY[idx] (every commit sequence, buffers at their nominal poses), memoised."""
    if idx not in OPTIMA:
        inst = TINY[idx]
        model = FcModel(inst, FC.resolve(inst))
        OPTIMA[idx] = exhaustive(model, model.root(), buffers=True)
    return OPTIMA[idx]


@pytest.mark.parametrize("weight", [1.1, 1.5, 3.0])
@pytest.mark.parametrize("idx", range(len(TINY)))
def test_weighted_schedules_are_within_the_weight_of_the_exhaustive_optimum(idx, weight):
    inst = TINY[idx]
    model = FcModel(inst, FC.resolve(inst), stay_weight=0.01)
    _, stats = fchs_search(model, Budget(60.0, None), weight=weight)
    best = optimum(idx)
    assert stats["schedule_fc"] <= weight * best + 1e-9
    assert stats["lower_bound"] <= best + 1e-9  # a proven bound never exceeds the optimum
    assert stats["schedule_fc"] <= weight * stats["lower_bound"] + 1e-9  # the factor the row reports


@pytest.mark.parametrize("idx", range(len(TINY)))
def test_the_exact_search_is_exact_in_makespan_whatever_the_stay_weight(idx):
    inst = TINY[idx]
    model = FcModel(inst, FC.resolve(inst), stay_weight=1.0)
    _, stats = fchs_search(model, Budget(60.0, None))
    assert stats["schedule_fc"] == pytest.approx(optimum(idx), rel=1e-9)
    assert stats["lower_bound"] == pytest.approx(optimum(idx), rel=1e-9)


@pytest.mark.parametrize("idx", range(0, len(TINY), 3))
def test_a_search_below_the_optimum_proves_that_nothing_is_shorter(idx):
    from cdar.planners.base import NoPlanExists

    inst = TINY[idx]
    model = FcModel(inst, FC.resolve(inst))
    with pytest.raises(NoPlanExists):
        fchs_search(model, Budget(60.0, None), below=optimum(idx))
    _, stats = fchs_search(model, Budget(60.0, None), below=optimum(idx) * 1.001)
    assert stats["schedule_fc"] == pytest.approx(optimum(idx), rel=1e-9)


@pytest.mark.parametrize("idx", range(len(TINY)))
def test_anytime_fchs_with_a_growing_node_budget_ends_at_the_optimum(idx):
    inst, best = TINY[idx], optimum(idx)
    last = None
    for max_nodes in (3, 30, 100_000):
        result = FchsPlanner(time_limit=60, anytime=True, max_nodes=max_nodes).solve(inst)
        lb = result.stats.get("fc_lower_bound")
        assert lb is None or lb <= best + 1e-9  # never above the optimum, whatever the budget
        if result.success:
            assert validate_plan(inst, result.plan).ok
            assert result.stats["incumbent_source"] in ("search", "mchs_seed")
            if last is not None:  # more nodes never give a worse plan
                assert result.stats["fc_makespan"] <= last + 1e-9
            last = result.stats["fc_makespan"]
    if not result.success:  # no buffer placement and no fall-back connection (the exact mode fails too)
        assert "bi-directional" in result.message and FchsPlanner(time_limit=60).solve(inst).status == "failure"
        return
    # The proof completed: up to the optimum, or up to the plan itself where its buffers landed nearer
    # than nominal and made it faster than the model's optimum (nothing below it exists in the model).
    assert lb == pytest.approx(min(best, result.stats["fc_makespan"]), rel=1e-9)
    if result.stats["incumbent_source"] == "search" and result.metrics["buffer_moves"] == 0:
        assert result.stats["fc_makespan"] == pytest.approx(best, rel=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_weighted_and_exact_plans_validate_and_report_their_factor(seed):
    inst = random_instance(n=6, density=0.3, overlap=0.5, seed=seed)
    exact = FchsPlanner(time_limit=60).solve(inst)
    weighted = FchsPlanner(time_limit=60, weight=1.5).solve(inst)
    for result in (exact, weighted):
        assert result.success and validate_plan(inst, result.plan).ok
        st = result.stats
        assert st["fc_lower_bound"] <= st["schedule_fc"] + 1e-9 and st["model_lower_bound"] is None
        if not st["fallback_used"]:
            assert st["bound_factor"] == pytest.approx(max(1.0, st["fc_makespan"] / st["fc_lower_bound"]))
        else:
            assert st["bound_factor"] is None
    assert exact.stats["schedule_fc"] <= weighted.stats["fc_lower_bound"] * 1.5 + 1e-9


@pytest.mark.parametrize("idx", range(len(TINY)))
def test_the_cycle_packing_bound_is_no_weaker_than_the_component_bound(idx, monkeypatch):
    from cdar.planners.heuristic import buffer_components

    model, states = random_states(TINY[idx], 12, seed=100 + idx)
    packed = [model.lower_bound(s) for s in states]

    def components(self, statuses):
        live = [i for i, st in enumerate(statuses) if st == S]
        return tuple(buffer_components(self.prob, live, crossing_free=False))

    monkeypatch.setattr(FcModel, "_cycles_needing_buffers", components)
    model._terms.clear()
    for s, bound in zip(states, packed):
        assert bound >= model.lower_bound(s) - 1e-9


def test_a_weighted_search_on_a_larger_instance_settles_with_its_plan_and_factor():
    inst = random_instance(n=12, density=0.3, overlap=0.5, seed=2)
    result = FchsPlanner(time_limit=4, weight=1.02).solve(inst)
    assert result.success and validate_plan(inst, result.plan).ok
    assert result.stats["bound_factor"] is None or result.stats["bound_factor"] >= 1.0


@pytest.mark.parametrize("idx", range(len(TINY)))
def test_a_beam_schedule_is_never_below_the_optimum_and_proves_only_the_root_bound(idx):
    from cdar.planners.beam import beam_search
    from cdar.planners.search import SearchCapReached

    inst, best = TINY[idx], optimum(idx)
    model = FcModel(inst, FC.resolve(inst), stay_weight=0.01)
    for width in (1, 4, 64):
        try:
            commits, stats = beam_search(model, Budget(60.0, None), width)
        except SearchCapReached:  # every node of a layer was a dead end: a narrow beam may give up
            assert width < 64
            continue
        assert stats["schedule_fc"] >= best - 1e-9
        assert stats["lower_bound"] == pytest.approx(min(stats["h_start"], stats["schedule_fc"]))
        assert stats["lower_bound"] <= best + 1e-9
        state = model.root()  # the commits replay to a goal state of that makespan
        for c in commits:
            state, _ = model.commit(state, c.moves)
        assert model.is_goal(state) and model.makespan(state) == pytest.approx(stats["schedule_fc"])
    with pytest.raises(SearchCapReached):  # nothing below the optimum exists; the beam says it gave up
        beam_search(model, Budget(60.0, None), 64, below=best)


@pytest.mark.parametrize("search", ["beam", "best_first"])
@pytest.mark.parametrize("enabled", [True, False])
def test_the_fc_searches_run_with_the_collector_paused_and_leave_it_as_they_found_it(search, enabled):
    # ... and empty what they stored, the model's caches included, before the collector resumes
    # (its first collection would traverse every object made while it was paused).
    import gc

    from cdar.planners.base import BudgetExceeded
    from cdar.planners.beam import beam_search

    inst = TINY[0]
    seen, models = [], []

    def run(budget):
        model = FcModel(inst, FC.resolve(inst))
        models.append(model)
        successors = model.successors

        def watched(state):
            seen.append(gc.isenabled())
            return successors(state)

        model.successors = watched
        return beam_search(model, budget, 4) if search == "beam" else fchs_search(model, budget)

    was = gc.isenabled()
    try:
        gc.enable() if enabled else gc.disable()
        run(Budget(30.0))
        assert gc.isenabled() is enabled
        with pytest.raises(BudgetExceeded):
            run(Budget(30.0, max_nodes=1))  # stops inside the search
        assert gc.isenabled() is enabled
    finally:
        gc.enable() if was else gc.disable()
    assert seen and not any(seen)
    assert all(not cache for model in models for cache in model.caches())


@pytest.mark.parametrize("seed", range(3))
def test_the_beam_seed_gives_the_first_plan_and_the_rounds_only_improve_it(seed):
    inst = random_instance(n=8, density=0.3, overlap=0.5, seed=seed)
    beams = FchsPlanner(time_limit=60, beam_widths=(8,))
    seed_only = beams._seed(inst, Budget(60.0, None), np.random.default_rng(0))
    result = beams.solve(inst)
    assert result.success and validate_plan(inst, result.plan).ok
    assert result.stats["incumbent_source"] == "search"
    if seed_only is not None:
        assert result.stats["fc_makespan"] <= seed_only.stats["fc_makespan"] + 1e-9


def test_a_weighted_mode_whose_beam_plan_is_already_within_the_weight_runs_no_round():
    inst = random_instance(n=8, density=0.3, overlap=0.5, seed=0)
    result = FchsPlanner(time_limit=60, weight=3.0).solve(inst)
    assert result.success and result.stats["search_rounds"] == 0
    assert result.stats["fc_lower_bound"] == pytest.approx(result.stats["h_start"])
    assert 1.0 <= result.stats["bound_factor"] <= 3.0
    without = FchsPlanner(time_limit=60, weight=3.0, beam_widths=()).solve(inst)
    assert without.success and without.stats["search_rounds"] == 1


def test_beam_widths_below_one_are_refused():
    from cdar.errors import PlannerError

    with pytest.raises(PlannerError, match="beam_widths"):
        FchsPlanner(beam_widths=(16, 0))


@pytest.mark.parametrize(
    "options, widths",
    [({}, BEAM_WIDTHS), ({"anytime": True}, BEAM_WIDTHS), ({"weight": 1.1}, BOUNDED_BEAM_WIDTHS)],
)
def test_each_mode_seeds_with_its_beam_widths_while_the_budget_allows(options, widths):
    class Recorded(FchsPlanner):
        def _round(self, *args, beam=None, **kwargs):
            run.append(beam)
            return super()._round(*args, beam=beam, **kwargs)

    inst = random_instance(n=6, density=0.3, overlap=0.5, seed=0)
    run: list = []
    planner = Recorded(time_limit=60, max_nodes=10**8, mchs_seed=False, **options)
    planner._seed(inst, Budget(60.0, 10**8), np.random.default_rng(0))
    assert tuple(run) == widths  # a node budget this large fits every width
    assert planner.beam_share == (BOUNDED_BEAM_SHARE if "weight" in options else BEAM_SHARE)
    assert Recorded(beam_widths=(8,), **options).beam_widths == (8,)


def test_a_forbidden_buffer_stay_is_never_committed_and_the_bound_ignores_it():
    inst = random_instance(n=7, density=0.3, overlap=0.5, seed=3)
    free = FcModel(inst, FC.resolve(inst))
    stays = {(m.object, m.dst) for c in free.items(free.root()) for m in c if m.dst >= B0}
    assert stays  # the instance's first commits include buffer moves
    model = FcModel(inst, FC.resolve(inst), forbid=frozenset(stays))
    for _, commit in model.successors(model.root()):
        assert not any((m.object, m.dst) in stays for m in commit.moves)
    assert model.lower_bound(model.root()) == free.lower_bound(free.root())


def _places(inst, moves) -> bool:
    """Whether the lazy pipeline places the buffers of ``moves``."""
    from cdar.planners.lazy import place
    from cdar.planners.room import BufferRoom

    return place(inst, BufferRoom(inst), moves, np.random.default_rng(1))[0].complete


@dataclass(frozen=True)
class _Roomless:
    """FchsScheduler searching as if the pipeline had passed no buffer room (its goals untested)."""

    inner: FchsScheduler
    repairable: bool = True
    arms: tuple = (0, 1)

    def __call__(self, instance, budget, room=None, forbid=frozenset(), below=None, cap=None):
        return self.inner(instance, budget, None, forbid, below, cap)

    def fast(self, weight=1.5):
        return _Roomless(self.inner.fast(weight))


# n = 7, seed 3: the FC model's optimal schedule sets a buffer down where the grid has no pose for it.
UNPLACEABLE = dict(n=7, density=0.3, overlap=0.5, seed=3)


@pytest.mark.parametrize("beam", [None, 16])
def test_the_search_takes_only_schedules_whose_buffers_find_poses(beam):
    from cdar.planners.room import BufferRoom

    inst = random_instance(**UNPLACEABLE)
    scheduler = FchsScheduler(FC, stay_weight=0.01, beam=beam)
    blind = scheduler(inst, Budget(60.0))
    assert not _places(inst, blind.moves)  # the instance's point: without the room its schedule fails
    sched = scheduler(inst, Budget(60.0), BufferRoom(inst))
    assert _places(inst, sched.moves)
    assert sched.stats["unplaced"] + sched.stats.get("not_viable", 0) >= 1
    assert sched.lower_bound <= blind.stats["schedule_fc"] + 1e-9  # the bound still covers the refused goal
    result = FchsPlanner(time_limit=60).solve(inst)
    assert result.success and validate_plan(inst, result.plan).ok
    assert result.stats["repairs"] == 0 and not result.stats["fallback_used"]


def test_a_schedule_whose_buffer_finds_no_pose_is_repaired_instead_of_searched_again():
    inst = random_instance(**UNPLACEABLE)
    scheduler = _Roomless(FchsScheduler(FC, stay_weight=0.01))
    out = plan_lazily(inst, scheduler, Budget(60.0), np.random.default_rng(0), fallback=False)
    assert out.plan is not None and validate_plan(inst, out.plan).ok
    assert out.stats["repairs"] >= 1 and not out.stats["fallback_used"]


@pytest.mark.parametrize("idx", range(0, len(TINY), 2))
def test_a_search_that_accepts_an_incumbent_within_its_factor_stops_with_a_sound_bound(idx):
    from cdar.planners.base import IncumbentProved

    inst, best = TINY[idx], optimum(idx)
    model = FcModel(inst, FC.resolve(inst))
    with pytest.raises(IncumbentProved) as proved:  # an incumbent 5% above the optimum, accepted within 1.1
        fchs_search(model, Budget(60.0, None), below=1.05 * best, accept=1.1)
    lb = proved.value.stats["model_lower_bound"]
    assert lb <= best + 1e-9 and 1.05 * best <= 1.1 * lb + 1e-9
    # Without the factor the same search goes on to the optimum, below the incumbent.
    _, stats = fchs_search(model, Budget(60.0, None), below=1.05 * best)
    assert stats["schedule_fc"] == pytest.approx(best, rel=1e-9)
    # A repair's model (forbidden stays) proves nothing about the whole model: it does not stop so.
    restricted = FcModel(inst, FC.resolve(inst), forbid=frozenset({(-1, B0)}))
    _, stats = fchs_search(restricted, Budget(60.0, None), below=1.05 * best, accept=1.1)
    assert stats["schedule_fc"] == pytest.approx(best, rel=1e-9)


def test_an_exact_round_that_reaches_the_memory_bound_keeps_the_plan_it_holds():
    inst = random_instance(n=10, density=0.3, overlap=0.5, seed=6)
    result = FchsPlanner(time_limit=60, max_states=3000).solve(inst)
    assert result.success and validate_plan(inst, result.plan).ok
    st = result.stats
    assert not st["model_optimal"] and st["fc_lower_bound"] <= st["fc_makespan"]
