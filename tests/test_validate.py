"""Tests of cdar.validate: valid plans pass, each rule of formats.md is caught, the CLI's exit codes."""

from __future__ import annotations

import json
import math
import time
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cdar.formats import save_instance, save_plan
from cdar.model import Instance, strip_reach
from cdar.plan import Action, Plan
from cdar.validate import RULES, ValidationReport, Violation, main, validate_plan

# A 1 x 1 table, radius 0.1, rho = 0.5: arm 0 reaches x <= 0.75, arm 1 reaches x >= 0.25.
REACH = strip_reach(1.0, 0.5)


def inst(start, goal) -> Instance:
    return Instance(1.0, 1.0, 0.1, REACH, np.array(start, dtype=float), np.array(goal, dtype=float))


def act(obj, arms, frm, to, start, end, exchange=None) -> Action:
    return Action(obj, tuple(arms), tuple(frm), tuple(to), start, end, exchange)


# Object 0 is on arm 0's side only, object 1 in the shared strip, object 2 on arm 1's side only.
BASE = inst([[0.15, 0.2], [0.5, 0.5], [0.85, 0.8]], [[0.15, 0.8], [0.5, 0.2], [0.85, 0.2]])
A0 = act(0, [0], (0.15, 0.2), (0.15, 0.8), 0, 1)
A1 = act(2, [1], (0.85, 0.8), (0.85, 0.2), 0, 1)
A2 = act(1, [0], (0.5, 0.5), (0.5, 0.2), 1, 2)
GOOD = Plan("steps", (A0, A1, A2))


def first(report: ValidationReport) -> Violation:
    assert not report.ok and report.violations, "expected the plan to be rejected"
    return report.violations[0]


# -- valid plans ------------------------------------------------------------------------
def test_base_step_plan_is_valid_with_metrics():
    report = validate_plan(BASE, GOOD)
    assert report.ok and report.violations == []
    assert report.metrics.as_dict() == {"mc_makespan": 2, "n_actions": 3, "buffer_moves": 0, "handoffs": 0}


def test_coordinated_swap_in_one_step_is_valid():
    # Each set-down at t=1 uses the space the other object vacated at t=0.
    swap = inst([[0.3, 0.5], [0.7, 0.5]], [[0.7, 0.5], [0.3, 0.5]])
    plan = Plan("steps", (act(0, [0], (0.3, 0.5), (0.7, 0.5), 0, 1), act(1, [1], (0.7, 0.5), (0.3, 0.5), 0, 1)))
    assert validate_plan(swap, plan).ok


def test_handoff_with_exchange_span_on_seconds_clock_is_valid():
    # The giver (arm 0) is free from b = 2.0 on, the receiver (arm 1) busy only from a = 1.0.
    i = inst([[0.15, 0.5], [0.85, 0.2], [0.15, 0.2]], [[0.85, 0.5], [0.85, 0.8], [0.15, 0.8]])
    plan = Plan(
        "seconds",
        (
            act(1, [1], (0.85, 0.2), (0.85, 0.8), 0.0, 0.9),
            act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0.2, 3.0, exchange=(1.0, 2.0)),
            act(2, [0], (0.15, 0.2), (0.15, 0.8), 2.0, 2.7),
        ),
    )
    report = validate_plan(i, plan)
    assert report.ok, report.violations
    assert report.metrics.mc_makespan is None and report.metrics.handoffs == 1


def test_step_handoff_without_exchange_is_valid():
    i = inst([[0.15, 0.5]], [[0.85, 0.5]])
    assert validate_plan(i, Plan("steps", (act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0, 1),))).ok


def test_buffer_move_counts_in_metrics():
    plan = Plan("steps", (A0, A1, act(1, [0], (0.5, 0.5), (0.4, 0.3), 1, 2), act(1, [1], (0.4, 0.3), (0.5, 0.2), 2, 3)))
    report = validate_plan(BASE, plan)
    assert report.ok and report.metrics.buffer_moves == 1 and report.metrics.mc_makespan == 3


# -- one bad plan per rule ----------------------------------------------------------------
def _bad_instance():
    overlapping = inst([[0.3, 0.5], [0.35, 0.5]], [[0.3, 0.2], [0.3, 0.8]])
    return overlapping, GOOD, None


def _with(*actions, clock="steps"):
    return BASE, Plan(clock, tuple(actions)), None


BAD_PLANS = {
    # rule: () -> (instance, plan, action index expected on the first violation)
    "instance": _bad_instance,
    "clock": lambda: (BASE, replace(GOOD, clock="minutes"), None),
    "times-finite": lambda: (BASE, Plan("steps", (A0, A1, A2.with_times(1, math.nan))), 2),
    # The whole of GOOD two steps earlier: otherwise valid, but it begins before time 0.
    "times-non-negative": lambda: (
        BASE,
        Plan("steps", tuple(a.with_times(a.start - 2, a.end - 2) for a in GOOD.actions)),
        0,
    ),
    "times-integer": lambda: (BASE, Plan("steps", (A0, A1, A2.with_times(1.5, 2))), 2),
    "start-before-end": lambda: (BASE, Plan("steps", (A0, A1, A2.with_times(2, 2))), 2),
    "exchange-span": lambda: (BASE, Plan("steps", (A0, A1, A2.with_times(1, 2, exchange=(1, 2)))), 2),
    "arms": lambda: (BASE, Plan("steps", (A0, A1, replace(A2, arms=(0, 0)))), 2),
    "object-index": lambda: (BASE, Plan("steps", (A0, A1, replace(A2, object=7))), 2),
    # Arm 1 cannot lift object 0 at x = 0.15 (a handoff 1 -> 0 whose giver does not reach).
    "reach-from": lambda: (BASE, Plan("steps", (replace(A0, arms=(1, 0)), A1.with_times(1, 2), A2)), 0),
    # Arm 1 cannot set object 0 down at x = 0.15.
    "reach-to": lambda: (BASE, Plan("steps", (replace(A0, arms=(0, 1)), A1.with_times(1, 2), A2)), 0),
    # Arm 0 would hold objects 0 and 1 in the same step.
    "arm-busy": lambda: (BASE, Plan("steps", (A0, A1, A2.with_times(0, 1))), 2),
    # Arm 1 lifts object 1 while arm 0 is holding it.
    "object-overlap-in-time": lambda: (BASE, Plan("steps", (A0, A1, A2, replace(A2, arms=(1,)))), 3),
    "from-position": lambda: (BASE, Plan("steps", (A0, A1, replace(A2, from_=(0.5, 0.45)))), 2),
    "to-inside-table": lambda: (
        BASE,
        Plan("steps", (A0, A1, replace(A2, to=(0.5, 0.05)), act(1, [0], (0.5, 0.05), (0.5, 0.2), 2, 3))),
        2,
    ),
    # Object 1 set down 0.1 from object 0 resting at its goal (0.15, 0.8).
    "to-collision": lambda: (BASE, Plan("steps", (A0, A1, replace(A2, to=(0.25, 0.8)))), 2),
    # Objects 0 and 2 set down 0.15 apart in the same step, both in free space.
    "simultaneous-set-down": lambda: (BASE, Plan("steps", (A0, replace(A1, to=(0.3, 0.8)))), 1),
    "final-goal": lambda: (BASE, Plan("steps", (A0, A1, replace(A2, to=(0.5, 0.3)))), 2),
}


def test_every_rule_has_a_bad_plan():
    assert BAD_PLANS.keys() == RULES.keys()


@pytest.mark.parametrize("rule", list(RULES))
def test_bad_plan_reports_its_rule_first(rule):
    instance, plan, action = BAD_PLANS[rule]()
    v = first(validate_plan(instance, plan))
    assert (v.rule, v.action) == (rule, action), str(v)
    assert v.message.startswith(f"rule {rule}") and "\n" not in v.message
    if action is not None:
        assert f"at action {action} " in v.message


@pytest.mark.parametrize("rule", list(RULES))
def test_rules_have_one_line_descriptions(rule):
    assert RULES[rule] and "\n" not in RULES[rule]
    assert rule == rule.lower() and " " not in rule


def test_violations_are_sorted_and_all_reported():
    # Two broken rules: from-position of action 2 at t=1, then final-goal afterwards.
    plan = Plan("steps", (A0, A1, replace(A2, from_=(0.5, 0.45), to=(0.5, 0.3))))
    report = validate_plan(BASE, plan)
    assert [v.rule for v in report.violations] == ["from-position", "final-goal"]
    assert report.metrics is None


def test_earliest_broken_rule_comes_first_whatever_the_action_order():
    # Action 0 collides at t=2; action 2 (object 2 given to arm 0, which reaches neither its
    # from nor its to, and is busy with action 1) breaks its rules from t=0: those come first.
    plan = Plan("steps", (replace(A2, to=(0.25, 0.8)), A0, replace(A1, arms=(0,))))
    found = [(v.rule, v.action, v.time) for v in validate_plan(BASE, plan).violations]
    assert found == [
        ("reach-from", 2, 0),
        ("arm-busy", 2, 0),
        ("reach-to", 2, 1),
        ("to-collision", 0, 2),
        ("final-goal", 0, 2),
    ]


def test_empty_plan_on_moved_goals_blames_no_action():
    v = first(validate_plan(BASE, Plan("steps", ())))
    assert (v.rule, v.action, v.time) == ("final-goal", None, 0.0)


def test_exchange_out_of_order_on_a_handoff():
    i = inst([[0.15, 0.5]], [[0.85, 0.5]])
    plan = Plan("seconds", (act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0.0, 3.0, exchange=(2.0, 1.0)),))
    assert (first(validate_plan(i, plan)).rule, first(validate_plan(i, plan)).action) == ("exchange-span", 0)


def test_exchange_bounds_the_busy_intervals():
    # The giver is free from b = 2.0 (above); an arm-0 action from 1.9 would overlap its [0.2, 2.0).
    i = inst([[0.15, 0.5], [0.15, 0.2]], [[0.85, 0.5], [0.15, 0.8]])
    plan = Plan(
        "seconds",
        (
            act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0.2, 3.0, exchange=(1.0, 2.0)),
            act(1, [0], (0.15, 0.2), (0.15, 0.8), 1.9, 2.7),
        ),
    )
    v = first(validate_plan(i, plan))
    assert (v.rule, v.action, v.time) == ("arm-busy", 1, 1.9)


def test_an_empty_busy_interval_holds_no_arm():
    # exchange = (3, 3) = end: the receiver's busy interval [3, 3) is empty, so arm 1 may be
    # busy with another action across t = 3 (the half-open semantics of Action.busy_interval).
    i = inst([[0.15, 0.5], [0.85, 0.2]], [[0.85, 0.5], [0.85, 0.8]])
    plan = Plan(
        "seconds",
        (
            act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0.0, 3.0, exchange=(3.0, 3.0)),
            act(1, [1], (0.85, 0.2), (0.85, 0.8), 2.0, 3.5),
        ),
    )
    assert validate_plan(i, plan).ok
    overlapping = replace(plan, actions=(plan.actions[0].with_times(0.0, 3.0, exchange=(2.9, 3.0)), plan.actions[1]))
    assert (first(validate_plan(i, overlapping)).rule, first(validate_plan(i, overlapping)).action) == ("arm-busy", 0)


def test_non_integer_exchange_on_step_clock():
    i = inst([[0.15, 0.5]], [[0.85, 0.5]])
    plan = Plan("steps", (act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0, 1, exchange=(0.5, 0.5)),))
    v = first(validate_plan(i, plan))
    assert (v.rule, v.action) == ("times-integer", 0) and "exchange[0] 0.5, exchange[1] 0.5" in v.message


def test_fractional_exchange_alone_on_step_clock():
    # start and end are whole steps; only the exchange point b = 0.5 is not.
    i = inst([[0.15, 0.5]], [[0.85, 0.5]])
    plan = Plan("steps", (act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0, 1, exchange=(0, 0.5)),))
    assert [str(v) for v in validate_plan(i, plan).violations] == [
        "rule times-integer at action 0 (object 0, t=0): step-clock times must be integers, got exchange[1] 0.5"
    ]
    assert validate_plan(i, replace(plan, clock="seconds")).ok


# -- finite, non-negative times ----------------------------------------------------------------
def test_plan_shifted_before_time_zero_is_rejected_action_by_action():
    shifted = Plan("steps", tuple(a.with_times(a.start - 2, a.end - 2) for a in GOOD.actions))
    report = validate_plan(BASE, shifted)
    assert report.metrics is None
    assert [(v.rule, v.action, v.time) for v in report.violations] == [
        ("times-non-negative", 0, -2),
        ("times-non-negative", 1, -2),
        ("times-non-negative", 2, -1),
    ]
    assert str(report.violations[0]) == (
        "rule times-non-negative at action 0 (object 0, t=-2): times must be >= 0 "
        "(time 0 is the moment the plan begins), got start -2, end -1"
    )
    assert str(report.violations[2]).endswith("got start -1")  # action 2 runs from -1 to 0: its end is fine


def test_negative_start_alone_is_rejected():
    # A0 held from t=-1 to t=1: nothing else is wrong with the plan.
    plan = Plan("steps", (A0.with_times(-1, 1), A1, A2.with_times(1, 2)))
    assert [str(v) for v in validate_plan(BASE, plan).violations] == [
        "rule times-non-negative at action 0 (object 0, t=-1): times must be >= 0 "
        "(time 0 is the moment the plan begins), got start -1"
    ]
    assert validate_plan(BASE, Plan("steps", (A0.with_times(0, 1), A1, A2))).ok  # t=0 itself is allowed


def test_negative_exchange_is_rejected():
    i = inst([[0.15, 0.5]], [[0.85, 0.5]])
    inside = Plan("seconds", (act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), -1.0, 1.0, exchange=(-0.5, 0.5)),))
    v = first(validate_plan(i, inside))
    assert (v.rule, v.action, v.time) == ("times-non-negative", 0, -1.0)
    assert v.message.endswith("got start -1, exchange[0] -0.5") and len(validate_plan(i, inside).violations) == 1
    # Start at 0 and an exchange before it: negative and outside the action's span.
    early = Plan("seconds", (act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0.0, 1.0, exchange=(-0.5, 0.5)),))
    assert [(v.rule, v.time) for v in validate_plan(i, early).violations] == [
        ("times-non-negative", -0.5),
        ("exchange-span", 0.0),
    ]
    assert "got exchange[0] -0.5" in first(validate_plan(i, early)).message


@pytest.mark.parametrize("field", ["start", "end", "exchange"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, np.float64("nan")])
def test_non_finite_times_of_python_plans_are_rejected(field, bad):
    # JSON cannot hold NaN or infinity, a Plan built in Python can.
    i = inst([[0.15, 0.5]], [[0.85, 0.5]])
    times = {"start": 0.0, "end": 2.0, "exchange": (1.0, 1.0)}
    times[field] = (bad, 1.0) if field == "exchange" else bad
    name = "exchange[0]" if field == "exchange" else field
    for clock in ("steps", "seconds"):
        plan = Plan(clock, (act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), times["start"], times["end"], times["exchange"]),))
        report = validate_plan(i, plan)
        v = first(report)
        assert (v.rule, v.action, v.time) == ("times-finite", 0, None), str(v)
        assert (
            v.message
            == f"rule times-finite at action 0 (object 0): times must be finite numbers, got {name} {float(bad)}"
        )
        # Reported once: no other per-action rule repeats the non-finite time.
        rules = [w.rule for w in report.violations]
        assert rules.count("times-finite") == 1 and not {"times-integer", "start-before-end", "exchange-span"} & set(
            rules
        )
        assert "nan" not in "".join(w.message for w in report.violations[1:])
        assert json.dumps(report.as_dict(), allow_nan=False)


@pytest.mark.parametrize("bad, shown", [("1", "'1'"), (None, "None"), (True, "True")])
def test_non_numeric_time_is_named_with_its_repr(bad, shown):
    # As in the schema, a time is a number: neither a numeric string nor a bool.
    v = first(validate_plan(BASE, Plan("steps", (A0.with_times(0, bad), A1, A2))))
    assert (v.rule, v.action) == ("times-finite", 0) and v.message.endswith(f"got end {shown}")


def test_violation_str_format():
    v = Violation("to-collision", 3, 1, "set-down at (0.1, 0.2) overlaps object 5 at (0.12, 0.2)", object=2)
    assert (
        str(v)
        == "rule to-collision at action 3 (object 2, t=1): set-down at (0.1, 0.2) overlaps object 5 at (0.12, 0.2)"
    )
    assert str(Violation("clock", None, None, "bad")) == "rule clock: bad"


def test_collision_message_names_poses_and_objects():
    _, plan, _ = BAD_PLANS["to-collision"]()
    assert str(first(validate_plan(BASE, plan))) == (
        "rule to-collision at action 2 (object 1, t=2): set-down at (0.25, 0.8)"
        " overlaps object 0 resting at (0.15, 0.8)"
    )


# -- edge cases ---------------------------------------------------------------------------
TWO = inst([[0.3, 0.5], [0.7, 0.5]], [[0.5, 0.5], [0.7, 0.5]])


def test_touching_discs_do_not_overlap():
    assert validate_plan(TWO, Plan("steps", (act(0, [0], (0.3, 0.5), (0.5, 0.5), 0, 1),))).ok


def test_nearly_touching_discs_overlap():
    near = inst([[0.3, 0.5], [0.7, 0.5]], [[0.5 + 1e-6, 0.5], [0.7, 0.5]])
    v = first(validate_plan(near, Plan("steps", (act(0, [0], (0.3, 0.5), (0.5 + 1e-6, 0.5), 0, 1),))))
    assert (v.rule, v.action) == ("instance", None)  # the goal itself overlaps: not a valid instance
    inside = inst([[0.3, 0.5], [0.7, 0.5]], [[0.3, 0.5], [0.7, 0.5]])
    plan = Plan(
        "steps", (act(0, [0], (0.3, 0.5), (0.5 + 1e-6, 0.5), 0, 1), act(0, [0], (0.5 + 1e-6, 0.5), (0.3, 0.5), 1, 2))
    )
    v = first(validate_plan(inside, plan))
    assert (v.rule, v.action, v.time) == ("to-collision", 0, 1)


# Object 1 moves into the place of object 0, which leaves for (0.3, 0.8).
VACATE = inst([[0.3, 0.5], [0.7, 0.5]], [[0.3, 0.8], [0.3, 0.5]])


def test_set_down_into_space_vacated_at_the_same_instant_is_rejected():
    plan = Plan("steps", (act(1, [1], (0.7, 0.5), (0.3, 0.5), 0, 1), act(0, [0], (0.3, 0.5), (0.3, 0.8), 1, 2)))
    v = first(validate_plan(VACATE, plan))
    assert (v.rule, v.action, v.time) == ("to-collision", 0, 1)


def test_set_down_into_space_vacated_at_the_same_instant_is_rejected_on_seconds_clock():
    plan = Plan(
        "seconds", (act(1, [1], (0.7, 0.5), (0.3, 0.5), 0.0, 1.25), act(0, [0], (0.3, 0.5), (0.3, 0.8), 1.25, 2.0))
    )
    assert (first(validate_plan(VACATE, plan)).rule, first(validate_plan(VACATE, plan)).action) == ("to-collision", 0)


def test_set_down_into_space_vacated_earlier_is_accepted():
    steps = Plan("steps", (act(0, [0], (0.3, 0.5), (0.3, 0.8), 0, 1), act(1, [1], (0.7, 0.5), (0.3, 0.5), 1, 2)))
    held = Plan("steps", (act(0, [0], (0.3, 0.5), (0.3, 0.8), 1, 2), act(1, [1], (0.7, 0.5), (0.3, 0.5), 0, 2)))
    seconds = Plan(
        "seconds", (act(1, [1], (0.7, 0.5), (0.3, 0.5), 0.0, 1.25), act(0, [0], (0.3, 0.5), (0.3, 0.8), 1.2, 2.0))
    )
    for plan in (steps, held, seconds):
        assert validate_plan(VACATE, plan).ok, plan


def test_set_down_then_lift_at_the_same_instant_continues_an_object():
    # The next action of an object may start exactly when the previous one ends.
    plan = Plan("steps", (A0, A1, act(1, [0], (0.5, 0.5), (0.4, 0.3), 1, 2), act(1, [1], (0.4, 0.3), (0.5, 0.2), 2, 3)))
    assert validate_plan(BASE, plan).ok


@pytest.mark.parametrize("offset, ok", [(0.5e-6, True), (0.99e-6, True), (2e-6, False), (1e-3, False)])
def test_from_is_checked_within_tol(offset, ok):
    # tol = 1e-6 * max(W, H) = 1e-6 on the 1 x 1 table.
    plan = Plan("steps", (A0, A1, replace(A2, from_=(0.5 + offset, 0.5))))
    report = validate_plan(BASE, plan)
    assert report.ok is ok
    if not ok:
        assert (first(report).rule, first(report).action) == ("from-position", 2)


def test_goal_is_checked_within_tol():
    plan = Plan("steps", (A0, A1, replace(A2, to=(0.5, 0.2 + 0.5e-6))))
    assert validate_plan(BASE, plan).ok


# -- properties -----------------------------------------------------------------------------
@settings(max_examples=25, deadline=None)
@given(order=st.permutations(range(4)), shift=st.integers(0, 5))
def test_validity_ignores_action_order_and_time_shift(order, shift):
    actions = (A0, A1, act(1, [0], (0.5, 0.5), (0.4, 0.3), 1, 2), act(1, [1], (0.4, 0.3), (0.5, 0.2), 2, 3))
    shifted = [a.with_times(a.start + shift, a.end + shift) for a in actions]
    assert validate_plan(BASE, Plan("steps", tuple(shifted[k] for k in order))).ok


@settings(max_examples=25, deadline=None)
@given(dx=st.floats(-0.3, 0.3), dy=st.floats(-0.3, 0.3))
def test_set_down_near_a_resting_disc_is_judged_by_centre_distance(dx, dy):
    # Object 1 is set down at (0.5 + dx, 0.5 + dy) next to object 0 resting at (0.5, 0.5), then moved away.
    i = inst([[0.5, 0.5], [0.5, 0.15]], [[0.5, 0.5], [0.5, 0.15]])
    p = (0.5 + dx, 0.5 + dy)
    plan = Plan("steps", (act(1, [0], (0.5, 0.15), p, 0, 1), act(1, [0], p, (0.5, 0.15), 1, 2)))
    rules = {v.rule for v in validate_plan(i, plan).violations}
    assert ("to-collision" in rules) == (float(np.hypot(dx, dy)) < 0.2 - i.eps)


# -- speed --------------------------------------------------------------------------------------
def _big_plan():
    """60 objects on a 10 x 6 grid, 150 single-step nudges by both arms in parallel."""
    W, H = 2.0, 1.2
    start = np.array([[0.1 + 0.2 * i, 0.1 + 0.2 * j] for i in range(10) for j in range(6)])
    pos = start.copy()
    sides = ([o for o in range(60) if start[o, 0] < 1.0], [o for o in range(60) if start[o, 0] >= 1.0])
    actions = []
    for s in range(75):
        for arm, group in enumerate(sides):
            o = group[s % len(group)]
            new = pos[o] + (0.0, 0.03 if (s // len(group)) % 2 == 0 else -0.03)
            actions.append(Action(o, (arm,), tuple(pos[o]), tuple(new), s, s + 1))
            pos[o] = new
    return Instance(W, H, 0.05, strip_reach(W, 0.5), start, pos), Plan("steps", tuple(actions))


def test_sixty_objects_150_actions_validate_in_milliseconds():
    instance, plan = _big_plan()
    assert validate_plan(instance, plan).ok
    timings = []
    for _ in range(5):
        t = time.perf_counter()
        validate_plan(instance, plan)
        timings.append(time.perf_counter() - t)
    assert sorted(timings)[2] < 0.05  # a few ms on a laptop; generous for a shared 2-core machine


# -- command line -------------------------------------------------------------------------------
@pytest.fixture
def files(tmp_path):
    def write(instance=BASE, plan=GOOD):
        ip, pp = tmp_path / "instance.json", tmp_path / "plan.json"
        save_instance(instance, ip)
        save_plan(plan, pp)
        return str(ip), str(pp)

    return write


def test_cli_valid_plan(files, capsys):
    assert main(list(files())) == 0
    out, err = capsys.readouterr()
    assert out.strip() == "valid plan (steps clock), MC makespan 2, 3 actions, 0 buffer moves, 0 handoffs"
    assert err == ""


def test_cli_invalid_plan_prints_first_rule(files, capsys):
    _, plan, _ = BAD_PLANS["to-collision"]()
    paths = files(plan=replace(plan, actions=plan.actions + (act(0, [0], (0.3, 0.3), (0.3, 0.3), 3, 4),)))
    assert main(list(paths)) == 1
    out, _ = capsys.readouterr()
    lines = out.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("rule to-collision at action 2 (object 1, t=2)")
    # Action 3 lifts object 0 where it is not; objects 0 and 1 then end off their goals.
    assert lines[0].endswith("... and 3 more violations")
    assert main([*paths, "--all"]) == 1
    out, _ = capsys.readouterr()
    assert [line.split()[1] for line in out.strip().splitlines()] == [
        "to-collision",
        "from-position",
        "final-goal",
        "final-goal",
    ]


def test_cli_json_report(files, capsys):
    _, plan, _ = BAD_PLANS["arm-busy"]()
    assert main([*files(plan=plan), "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["ok"] is False and doc["metrics"] is None
    assert doc["violations"][0]["rule"] == "arm-busy" and doc["violations"][0]["action"] == 2
    assert main([*files(), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["metrics"]["mc_makespan"] == 2


def test_cli_malformed_json(files, tmp_path, capsys):
    ip, _ = files()
    bad = tmp_path / "broken.json"
    bad.write_text("{not json")
    assert main([ip, str(bad)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.startswith("error: ") and "malformed JSON" in err and len(err.strip().splitlines()) == 1


def test_cli_schema_failure(files, tmp_path, capsys):
    ip, _ = files()
    bad = tmp_path / "plan.json"
    bad.write_text(json.dumps({"format": "cdar-plan/1", "clock": "minutes", "actions": []}))
    assert main([ip, str(bad)]) == 2
    assert "not a valid cdar-plan/1 file" in capsys.readouterr().err


def test_cli_missing_file(files, tmp_path, capsys):
    _, pp = files()
    assert main([str(tmp_path / "nowhere.json"), pp]) == 2
    assert "no such file" in capsys.readouterr().err


def test_cli_infeasible_instance(files, capsys):
    bad, _, _ = _bad_instance()
    assert main(list(files(instance=bad))) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "overlap" in err


def test_cli_module_entry_point_exit_codes(module_cli, files, tmp_path):
    ip, pp = files()
    ok = module_cli("cdar.validate", ip, pp)
    assert ok.returncode == 0 and ok.stdout.startswith("valid plan")
    _, plan, _ = BAD_PLANS["final-goal"]()
    bad = tmp_path / "bad.json"
    save_plan(plan, bad)
    invalid = module_cli("cdar.validate", ip, str(bad))
    assert invalid.returncode == 1 and invalid.stdout.startswith("rule final-goal at action 2")
    missing = module_cli("cdar.validate", ip, str(tmp_path / "missing.json"))
    assert missing.returncode == 2 and missing.stderr.startswith("error: ")
    for proc in (ok, invalid, missing):
        assert "Traceback" not in proc.stdout + proc.stderr


def test_cli_step_plan_shifted_before_time_zero_exits_1(module_cli, files, tmp_path):
    # The file is well-formed (the schema admits negative numbers); the validator refuses it.
    ip, _ = files()
    shifted = tmp_path / "shifted.json"
    save_plan(Plan("steps", tuple(a.with_times(a.start - 3, a.end - 3) for a in GOOD.actions)), shifted)
    assert json.loads(shifted.read_text())["actions"][0]["start"] == -3
    proc = module_cli("cdar.validate", ip, str(shifted))
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert proc.stdout.splitlines() == [
        "rule times-non-negative at action 0 (object 0, t=-3): times must be >= 0 "
        "(time 0 is the moment the plan begins), got start -3, end -2 ... and 2 more violations"
    ]
    assert proc.stderr == "" and "Traceback" not in proc.stdout


def test_cli_fractional_exchange_in_step_plan_file_exits_1(tmp_path, capsys):
    i = inst([[0.15, 0.5]], [[0.85, 0.5]])
    ip, pp = tmp_path / "i.json", tmp_path / "p.json"
    save_instance(i, ip)
    save_plan(Plan("steps", (act(0, [0, 1], (0.15, 0.5), (0.85, 0.5), 0, 1, exchange=(0.25, 1)),)), pp)
    assert main([str(ip), str(pp)]) == 1
    assert capsys.readouterr().out.strip() == (
        "rule times-integer at action 0 (object 0, t=0): step-clock times must be integers, got exchange[0] 0.25"
    )


def test_file_planner_refuses_a_plan_before_time_zero_with_the_validators_message(tmp_path):
    from cdar.planners.file import FilePlanner, PlanFileError

    path = tmp_path / "shifted.json"
    shifted = Plan("steps", tuple(a.with_times(a.start - 2, a.end - 2) for a in GOOD.actions))
    save_plan(shifted, path)
    with pytest.raises(PlanFileError) as info:
        FilePlanner(str(path)).solve(BASE)
    assert str(info.value) == f"{path}: plan refused: {validate_plan(BASE, shifted).summary()}"
    assert "rule times-non-negative at action 0" in str(info.value) and "\n" not in str(info.value)


def test_file_planner_refuses_a_float_object_index_with_the_schema_message(tmp_path):
    from cdar.formats import plan_to_dict, write_json
    from cdar.planners.file import FilePlanner, PlanFileError

    doc = plan_to_dict(GOOD)
    doc["actions"][1]["object"] = 2.0
    path = tmp_path / "float.json"
    write_json(path, doc)
    with pytest.raises(PlanFileError, match=r"at actions/1/object: 2\.0 is not of type 'integer'$"):
        FilePlanner(str(path)).solve(BASE)
