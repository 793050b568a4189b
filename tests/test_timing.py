"""Tests of the FC model (cdar.timing): hand-computed timelines, parameters, meta.fc, random plans.

The hand-made instances use a 1.0 x 0.6 table, radius 0.05, rho = 0.5 (arm 0
reaches x <= 0.75, arm 1 x >= 0.25), rest points (-0.1, 0.3) and (1.1, 0.3),
handoff point (0.5, 0.3), and UNIT = speed 1, t_grasp = t_release = t_handoff
= 1, so every figure below is a sum of straight-line distances and ones.
"""

import math

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from cdar.errors import CdarError
from cdar.formats import load_instance, load_plan, save_instance, save_plan
from cdar.generators import random_instance
from cdar.model import Instance, strip_reach
from cdar.plan import Action, Plan
from cdar.planners.greedy import GreedyPlanner
from cdar.timing import (
    DEFAULT_SPEED,
    SEGMENT_KINDS,
    FCParams,
    ResolvedFC,
    TimingError,
    fc_makespan,
    fc_makespan_from_meta,
    fc_schedule,
    fc_timeline,
)
from cdar.validate import validate_plan

Y = 0.3  # every hand-made pose is on the table's mid line
#: Rest points 0.1 m beside the left and right edges of the 1.0 x 0.6 table, given explicitly: at
#: rho = 0.5 a UR5e could not reach its strip from there (cdar.model.arm_mounts stands the arms
#: beside the long edges), but these hand-computed timelines are about the FC arithmetic.
SIDE_RESTS = ((-0.1, Y), (1.1, Y))
UNIT = FCParams(speed=1.0, t_grasp=1.0, t_release=1.0, t_handoff=1.0, rest_points=SIDE_RESTS)


def table(starts, goals, rho=0.5):
    """A 1.0 x 0.6 instance, radius 0.05, with objects at (x, 0.3)."""
    return Instance(1.0, 0.6, 0.05, strip_reach(1.0, rho), [[x, Y] for x in starts], [[x, Y] for x in goals]).checked()


def act(obj, arms, x0, x1, start, end, exchange=None):
    return Action(obj, tuple(arms), (x0, Y), (x1, Y), start, end, exchange)


def timed(instance, actions, clock="steps", params=UNIT):
    """The FC timeline of a hand-made plan, after checking that input and output are valid."""
    plan = Plan(clock, tuple(actions))
    assert validate_plan(instance, plan).ok, validate_plan(instance, plan).summary()
    tl = fc_timeline(instance, plan, params)
    report = validate_plan(instance, tl.plan)
    assert report.ok, report.summary()
    assert tl.plan.clock == "seconds"
    return tl


def times(tl, i):
    a = tl.plan.actions[i]
    return (a.start, a.end) if a.exchange is None else (a.start, *a.exchange, a.end)


def kinds(tl, arm):
    return [(s.kind, pytest.approx(s.t0), pytest.approx(s.t1)) for s in tl.segments[arm]]


# -- hand-computed timelines ------------------------------------------------------------
def test_single_pick_n_place():
    inst = table([0.2], [0.6])
    tl = timed(inst, [act(0, (0,), 0.2, 0.6, 0, 1)])
    # travel 0.3, pick 1, carry 0.4, place 1, return 0.7
    assert times(tl, 0) == pytest.approx((1.3, 2.7))
    assert tl.makespan == pytest.approx(3.4)
    assert kinds(tl, 0) == [
        ("travel", 0, 0.3),
        ("pick", 0.3, 1.3),
        ("carry", 1.3, 1.7),
        ("place", 1.7, 2.7),
        ("return", 2.7, 3.4),
    ]
    assert tl.segments[1] == () and tl.finish(1) == 0.0
    assert fc_schedule(inst, tl.plan, UNIT)[1] == tl.makespan == fc_makespan(inst, tl.plan, UNIT)


def test_two_independent_pick_n_places_run_in_parallel():
    inst = table([0.2, 0.9], [0.4, 0.7])
    tl = timed(inst, [act(0, (0,), 0.2, 0.4, 0, 1), act(1, (1,), 0.9, 0.7, 0, 1)])
    assert times(tl, 0) == pytest.approx((1.3, 2.5))  # 0.3 + 1, + 0.2 + 1
    assert times(tl, 1) == pytest.approx((1.2, 2.4))  # 0.2 + 1, + 0.2 + 1
    assert (tl.finish(0), tl.finish(1)) == pytest.approx((3.0, 2.8))  # returns 0.5 and 0.4
    assert tl.makespan == pytest.approx(3.0)


@pytest.mark.parametrize("b_step", [0, 1])
def test_a_place_waits_for_the_lift_of_what_it_covers(b_step):
    # A: arm 1 takes object 0 from 0.3 to 0.9; B: arm 0 puts object 1 where object 0 was.
    inst = table([0.3, 0.1], [0.9, 0.3])
    tl = timed(inst, [act(0, (1,), 0.3, 0.9, 0, 1), act(1, (0,), 0.1, 0.3, b_step, b_step + 1)])
    assert times(tl, 0) == pytest.approx((1.8, 3.4))  # A lifts at 0.8 + 1
    # B is above its target at 0.2 + 1 + 0.2 = 1.4 and holds it there until A's lift.
    assert times(tl, 1) == pytest.approx((1.2, 2.8))
    assert ("hold", pytest.approx(1.4), pytest.approx(1.8)) in kinds(tl, 0)
    assert tl.makespan == pytest.approx(3.6)  # arm 1 returns from 0.9 at 3.4 + 0.2


def test_handoff():
    inst = table([0.1], [0.9])
    tl = timed(inst, [act(0, (0, 1), 0.1, 0.9, 0, 1)])
    # giver: travel 0.2, pick 1, carry 0.4 to the handoff point; receiver there at 0.6
    assert times(tl, 0) == pytest.approx((1.2, 1.6, 2.6, 4.0))
    assert kinds(tl, 0) == [
        ("travel", 0, 0.2),
        ("pick", 0.2, 1.2),
        ("carry", 1.2, 1.6),
        ("handoff", 1.6, 2.6),
        ("return", 2.6, 3.2),
    ]
    assert kinds(tl, 1) == [
        ("travel", 0, 0.6),
        ("wait", 0.6, 1.6),
        ("handoff", 1.6, 2.6),
        ("carry", 2.6, 3.0),
        ("place", 3.0, 4.0),
        ("return", 4.0, 4.2),
    ]
    assert tl.makespan == pytest.approx(4.2)
    assert tl.segments[1][1].p0 == tl.fc.handoff_point == (0.5, 0.3)


def test_handoff_giver_holds_while_the_receiver_is_busy():
    inst = table([0.1, 0.9], [0.9, 0.7])
    tl = timed(inst, [act(1, (1,), 0.9, 0.7, 0, 1), act(0, (0, 1), 0.1, 0.9, 1, 2)])
    assert times(tl, 0) == pytest.approx((1.2, 2.4))
    # receiver free at 2.4 at 0.7, at the handoff point at 2.6; the giver has been there since 1.6
    assert times(tl, 1) == pytest.approx((1.2, 2.6, 3.6, 5.0))
    assert ("hold", pytest.approx(1.6), pytest.approx(2.6)) in kinds(tl, 0)
    assert (tl.finish(0), tl.finish(1)) == pytest.approx((4.2, 5.2))


def test_three_actions_mixing_a_wait_for_a_lift_and_a_handoff():
    inst = table([0.7, 0.9, 0.4], [0.1, 0.7, 0.3])
    tl = timed(
        inst,
        [
            act(0, (0,), 0.7, 0.1, 0, 1),  # arm 0: travel 0.8, lifts at 1.8
            act(1, (1,), 0.9, 0.7, 0, 1),  # arm 1 covers what arm 0 lifts
            act(2, (1, 0), 0.4, 0.3, 1, 2),
        ],
    )  # arm 1 hands object 2 to arm 0
    assert times(tl, 0) == pytest.approx((1.8, 3.4))
    assert times(tl, 1) == pytest.approx((1.2, 2.8))  # above 0.7 at 1.4, holds until 1.8
    # giver (arm 1): free 2.8 at 0.7, at 0.4 at 3.1, lifts 4.1, at the point 4.2;
    # receiver (arm 0): free 3.4 at 0.1, at the point 3.8, waits; then 0.2 to 0.3 and places
    assert times(tl, 2) == pytest.approx((4.1, 4.2, 5.2, 6.4))
    assert ("wait", pytest.approx(3.8), pytest.approx(4.2)) in kinds(tl, 0)
    assert (tl.finish(0), tl.finish(1)) == pytest.approx((6.8, 5.8))
    assert tl.makespan == pytest.approx(6.8)


def test_receiver_order_follows_its_busy_interval_in_seconds_plans():
    # Arm 1 receives the handoff (started at 0.5) only after its own action [1, 4): ordering
    # arm 1's actions by start would put the handoff first and contradict the pose order.
    inst = table([0.1, 0.9], [0.9, 0.7])
    seconds = timed(inst, [act(0, (0, 1), 0.1, 0.9, 0.5, 7, (5, 6)), act(1, (1,), 0.9, 0.7, 1, 4)], "seconds")
    steps = timed(inst, [act(1, (1,), 0.9, 0.7, 0, 1), act(0, (0, 1), 0.1, 0.9, 1, 2)])
    assert times(seconds, 0) == times(steps, 1) and times(seconds, 1) == times(steps, 0)
    assert seconds.makespan == steps.makespan


def test_empty_plan_has_makespan_zero():
    inst = table([0.2], [0.2])
    plan, makespan = fc_schedule(inst, Plan("steps", ()), UNIT)
    assert makespan == 0.0 and plan.actions == () and plan.meta["fc"]["makespan"] == 0.0
    assert fc_makespan_from_meta(inst, plan) == 0.0


def test_rescheduling_a_timed_plan_changes_nothing():
    inst = table([0.7, 0.9, 0.4], [0.1, 0.7, 0.3])
    tl = timed(inst, [act(0, (0,), 0.7, 0.1, 0, 1), act(1, (1,), 0.9, 0.7, 0, 1), act(2, (1, 0), 0.4, 0.3, 1, 2)])
    again, makespan = fc_schedule(inst, tl.plan, UNIT)
    assert again.actions == tl.plan.actions and makespan == tl.makespan


# -- parameters ----------------------------------------------------------------------
def test_default_durations_are_the_diagonal_time():
    inst = table([0.2], [0.6])
    t_d = math.hypot(1.0, 0.6) / DEFAULT_SPEED
    fc = FCParams().resolve(inst)
    assert (fc.speed, fc.t_grasp, fc.t_release, fc.t_handoff) == pytest.approx((DEFAULT_SPEED, t_d, t_d, t_d))
    assert FCParams(speed=2.0, t_release=0.5).resolve(inst).t_grasp == pytest.approx(math.hypot(1.0, 0.6) / 2.0)
    assert FCParams(speed=2.0, t_release=0.5).resolve(inst).t_release == 0.5
    plan, makespan = fc_schedule(inst, Plan("steps", (act(0, (0,), 0.2, 0.6, 0, 1),)), FCParams(rest_points=SIDE_RESTS))
    assert plan.actions[0].start == pytest.approx(0.3 / DEFAULT_SPEED + t_d)
    assert makespan == pytest.approx(1.4 / DEFAULT_SPEED + 2 * t_d)


def test_rest_margin_rest_points_and_handoff_point_are_configurable():
    inst = table([0.1], [0.9], rho=0.0)  # arms beside the left and right edges (cdar.model.arm_mounts)
    fc = FCParams(rest_margin=0.0, handoff_point=(0.5, 0.2)).resolve(inst)
    assert fc.rest_points == ((0.0, 0.3), (1.0, 0.3)) and fc.handoff_point == (0.5, 0.2)
    assert FCParams().resolve(inst).handoff_point == (0.5, 0.3)  # the dividing line
    wide = table([0.1], [0.9])  # rho = 0.5: beside the long edges, the rest points in front of the bases
    assert FCParams(rest_margin=0.0).resolve(wide).rest_points == ((0.375, 0.0), (0.625, 0.6))
    assert FCParams(rest_points=[[-0.2, 0.1], [1.2, 0.5]]).resolve(wide).rest_points == ((-0.2, 0.1), (1.2, 0.5))
    with pytest.raises(TimingError, match="rest_points"):
        FCParams(rest_points=[[0.0, 0.0]])
    tl = timed(wide, [act(0, (0, 1), 0.1, 0.9, 0, 1)], params=FCParams(1, 1, 1, 1, 0.1, (0.3, 0.3), SIDE_RESTS))
    assert times(tl, 0) == pytest.approx((1.2, 1.4, 2.4, 4.0))  # receiver: 0.8 to the point, 0.6 to place


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"speed": 0}, "speed = 0"),
        ({"speed": -1.0}, "speed = -1.0"),
        ({"speed": math.nan}, "speed = nan"),
        ({"t_grasp": -1.0}, "t_grasp = -1.0"),
        ({"t_release": 0}, "t_release = 0"),
        ({"t_handoff": "slow"}, "t_handoff = 'slow'"),
        ({"rest_margin": -0.1}, "rest_margin = -0.1"),
        ({"handoff_point": (0.5,)}, "handoff_point"),
    ],
)
def test_bad_parameters_raise_with_one_line(kwargs, words):
    with pytest.raises(TimingError) as err:
        FCParams(**kwargs)
    assert words in str(err.value) and "\n" not in str(err.value)
    assert isinstance(err.value, CdarError)


@pytest.mark.parametrize(
    "point, words",
    [
        ((0.1, 0.3), "not reached by arm 1"),
        ((0.9, 0.3), "not reached by arm 0"),
        ((0.5, 0.58), "not inside the 1 x 0.6 table"),
    ],
)
def test_handoff_point_outside_a_reach_region_or_the_table_raises(point, words):
    inst = table([0.1], [0.9])
    with pytest.raises(TimingError) as err:
        FCParams(handoff_point=point).resolve(inst)
    assert words in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(TimingError):
        fc_schedule(inst, Plan("steps", (act(0, (0, 1), 0.1, 0.9, 0, 1),)), FCParams(handoff_point=point))


def test_an_invalid_plan_is_refused():
    inst = table([0.3, 0.1], [0.9, 0.3])
    late = Plan("steps", (act(0, (1,), 0.3, 0.9, 1, 2), act(1, (0,), 0.1, 0.3, 0, 1)))  # B covers A before A lifts
    with pytest.raises(TimingError, match="cannot time an invalid plan: rule to-collision"):
        fc_schedule(inst, late, UNIT)


# -- meta.fc --------------------------------------------------------------------------
def test_makespan_is_recomputable_from_the_two_files(tmp_path):
    inst = table([0.7, 0.9, 0.4], [0.1, 0.7, 0.3])
    step = Plan(
        "steps",
        (act(0, (0,), 0.7, 0.1, 0, 1), act(1, (1,), 0.9, 0.7, 0, 1), act(2, (1, 0), 0.4, 0.3, 1, 2)),
        {"planner": "hand"},
    )
    plan, makespan = fc_schedule(inst, step, FCParams(speed=0.7, rest_points=SIDE_RESTS))
    fc = plan.meta["fc"]
    assert plan.meta["planner"] == "hand" and fc["makespan"] == makespan
    assert fc["rest_points"] == [[-0.1, 0.3], [1.1, 0.3]] and fc["handoff_point"] == [0.5, 0.3]
    save_instance(inst, tmp_path / "i.json")
    save_plan(plan, tmp_path / "p.json")
    back_inst, back = load_instance(tmp_path / "i.json"), load_plan(tmp_path / "p.json")
    assert validate_plan(back_inst, back).ok
    assert fc_makespan_from_meta(back_inst, back) == pytest.approx(makespan, rel=1e-12)
    assert ResolvedFC.from_meta(back.meta["fc"]) == FCParams(speed=0.7, rest_points=SIDE_RESTS).resolve(inst)


def test_recomputing_needs_a_seconds_plan_with_meta_fc():
    inst = table([0.2], [0.6])
    step = Plan("steps", (act(0, (0,), 0.2, 0.6, 0, 1),))
    with pytest.raises(TimingError, match="'seconds' plan"):
        fc_makespan_from_meta(inst, step)
    with pytest.raises(TimingError, match="meta.fc must be a dict"):
        fc_makespan_from_meta(inst, Plan("seconds", step.actions))
    plan, _ = fc_schedule(inst, step, UNIT)
    broken = {k: v for k, v in plan.meta["fc"].items() if k != "speed"}
    with pytest.raises(TimingError, match="meta.fc lacks speed"):
        fc_makespan_from_meta(inst, Plan("seconds", plan.actions, {"fc": broken}))
    with pytest.raises(TimingError, match="speed = 0"):
        fc_makespan_from_meta(inst, Plan("seconds", plan.actions, {"fc": {**plan.meta["fc"], "speed": 0}}))


# -- random plans ----------------------------------------------------------------------
def arm_order(plan, arm):
    return [
        i
        for i in sorted(
            (i for i, a in enumerate(plan.actions) if arm in a.arms),
            key=lambda i: (*plan.actions[i].busy_interval(arm), i),
        )
    ]


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(n=st.integers(3, 12), rho=st.sampled_from([0.0, 0.3, 0.5, 1.0]), seed=st.integers(0, 10_000))
def test_greedy_plans_get_valid_fc_timelines(n, rho, seed):
    inst = random_instance(n, 0.3, rho, seed)
    result = GreedyPlanner().solve(inst)
    assume(result.success)
    plan, makespan = fc_schedule(inst, result.plan)
    assert validate_plan(inst, plan).ok
    tl = fc_timeline(inst, result.plan)
    fc = tl.fc
    bound = [0.0, 0.0]  # each arm's pick, place and handoff durations
    path = [0.0, 0.0]  # and its straight-line path, rest to rest
    for a in plan.actions:
        if not a.is_handoff:
            bound[a.arms[0]] += fc.t_grasp + fc.t_release
        else:
            bound[a.arms[0]] += fc.t_grasp + fc.t_handoff
            bound[a.arms[1]] += fc.t_handoff + fc.t_release
    for k in (0, 1):
        segs = tl.segments[k]
        assert all(s.kind in SEGMENT_KINDS for s in segs)
        assert all(s.t0 <= s.t1 for s in segs)
        if segs:
            assert segs[0].t0 == 0.0 and segs[0].p0 == fc.rest_points[k] and segs[-1].p1 == fc.rest_points[k]
            # contiguous (a plan's `from` may differ from the previous `to` by up to tol)
            assert all(x.t1 == y.t0 and math.dist(x.p1, y.p0) <= inst.tol for x, y in zip(segs, segs[1:]))
        path[k] = sum(math.dist(s.p0, s.p1) for s in segs)
        assert arm_order(plan, k) == arm_order(result.plan, k)
    assert makespan >= max(bound) > 0
    assert makespan >= max(p / fc.speed + b for p, b in zip(path, bound)) - 1e-9
    assert makespan == tl.makespan == max(tl.finish(0), tl.finish(1))
    assert fc_makespan_from_meta(inst, plan) == pytest.approx(makespan, rel=1e-12)
