"""The problem model, the dependency graph and the two JSON formats."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cdar.dependency import cyclic_components, dependency_graph, is_monotone, strongly_connected_components
from cdar.errors import FormatError, InstanceError
from cdar.formats import (
    instance_from_dict,
    instance_to_dict,
    load_instance,
    load_plan,
    plan_from_dict,
    plan_to_dict,
    save_instance,
    save_plan,
)
from cdar.model import ARM0, ARM1, BOTH, Instance, instance_problems, strip_reach
from cdar.plan import Action, Plan, plan_metrics


def make(start, goal, rho=0.5, W=1.0, H=1.0, r=0.1):
    return Instance(W, H, r, strip_reach(W, rho), start, goal)


def test_strip_reach_matches_its_formula():
    (a0, b0), (a1, b1) = strip_reach(0.9, 0.3)
    assert (a0, b1) == (0.0, 0.9)
    assert b0 == pytest.approx(0.9 * 1.3 / 2) and a1 == pytest.approx(0.9 * 0.7 / 2)
    assert make([[0.5, 0.5]], [[0.5, 0.5]], rho=0.3).overlap == pytest.approx(0.3)


@pytest.mark.parametrize("rho", [-0.1, 1.5])
def test_overlap_outside_unit_interval_is_rejected(rho):
    with pytest.raises(InstanceError, match="outside"):
        strip_reach(1.0, rho)


def test_reach_masks_by_centre():
    inst = make([[0.2, 0.5]], [[0.8, 0.5]], rho=0.5)  # arm 0: x <= 0.75, arm 1: x >= 0.25
    assert inst.arms_reaching((0.2, 0.5)) == ARM0
    assert inst.arms_reaching((0.5, 0.5)) == BOTH
    assert inst.arms_reaching((0.8, 0.5)) == ARM1
    assert inst.reach_masks(np.array([[0.2, 0], [0.5, 0], [0.8, 0]])).tolist() == [1, 3, 2]
    rho0 = make([[0.2, 0.5]], [[0.8, 0.5]], rho=0.0)
    assert rho0.arms_reaching((0.5, 0.5)) == BOTH  # the dividing line belongs to both strips


def test_touching_discs_do_not_overlap_but_closer_ones_do():
    inst = make([[0.2, 0.5], [0.4, 0.5]], [[0.2, 0.2], [0.4, 0.2]])
    assert instance_problems(inst) == []
    bad = make([[0.2, 0.5], [0.39, 0.5]], [[0.2, 0.2], [0.4, 0.2]])
    assert any("overlap" in p for p in instance_problems(bad))


def test_instance_problems_name_each_defect():
    assert "not inside" in instance_problems(make([[0.05, 0.5]], [[0.5, 0.5]]))[0]
    gap = Instance(1.0, 1.0, 0.1, ((0.0, 0.3), (0.7, 1.0)), [[0.5, 0.5]], [[0.5, 0.5]])
    assert "do not cover" in instance_problems(gap)[0]
    with pytest.raises(InstanceError, match="same length"):
        make([[0.2, 0.2], [0.5, 0.5]], [[0.2, 0.2]])


def test_dependency_arcs_match_brute_force():
    rng = np.random.default_rng(3)
    for _ in range(20):
        n, r = 12, 0.05
        start, goal = rng.uniform(r, 1 - r, (n, 2)), rng.uniform(r, 1 - r, (n, 2))
        inst = Instance(1.0, 1.0, r, strip_reach(1.0, 1.0), start, goal)
        brute = {
            (i, j) for i in range(n) for j in range(n) if i != j and np.hypot(*(goal[i] - start[j])) < 2 * r - inst.eps
        }
        assert set(dependency_graph(inst).edges) == brute


def test_monotone_and_components():
    chain = make([[0.2, 0.5], [0.4, 0.5]], [[0.4, 0.5], [0.6, 0.5]])  # o0 waits for o1: monotone
    g = dependency_graph(chain)
    assert list(g.edges) == [(0, 1)] and is_monotone(g) and cyclic_components(g) == []
    swap = make([[0.2, 0.5], [0.4, 0.5]], [[0.4, 0.5], [0.2, 0.5]])
    g = dependency_graph(swap)
    assert not is_monotone(g) and strongly_connected_components(g) == [[0, 1]]


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 8), st.integers(0, 10_000))
def test_instance_round_trip(n, seed):
    rng = np.random.default_rng(seed)
    inst = Instance(
        2.0,
        1.0,
        0.01,
        strip_reach(2.0, 0.4),
        rng.uniform(0.1, 0.9, (n, 2)),
        rng.uniform(0.1, 0.9, (n, 2)),
        {"seed": seed},
    )
    back = instance_from_dict(json.loads(json.dumps(instance_to_dict(inst))), check=False)
    assert np.array_equal(back.start, inst.start) and np.array_equal(back.goal, inst.goal)
    assert back.reach == inst.reach and back.meta == {"seed": seed}


def test_plan_round_trip_and_metrics(tmp_path):
    inst = make([[0.2, 0.5], [0.2, 0.2]], [[0.8, 0.5], [0.5, 0.2]], rho=0.2)
    plan = Plan(
        "steps",
        (
            Action(0, (0, 1), (0.2, 0.5), (0.8, 0.5), 0, 1),
            Action(1, (0,), (0.2, 0.2), (0.45, 0.4), 0, 1),
            Action(1, (0,), (0.45, 0.4), (0.5, 0.2), 1, 2),
        ),
        {"planner": "hand"},
    )
    save_instance(inst, tmp_path / "i.json")
    save_plan(plan, tmp_path / "p.json")
    assert load_plan(tmp_path / "p.json") == plan
    assert load_instance(tmp_path / "i.json").goal.tolist() == inst.goal.tolist()
    assert json.loads((tmp_path / "p.json").read_text())["actions"][0]["start"] == 0  # integer steps
    m = plan_metrics(inst, plan)
    assert (m.mc_makespan, m.n_actions, m.buffer_moves, m.handoffs) == (2, 3, 1, 1)
    timed = Plan("seconds", (Action(0, (0, 1), (0.2, 0.5), (0.8, 0.5), 0.5, 2.5, exchange=(1.0, 1.5)),))
    assert plan_from_dict(plan_to_dict(timed)) == timed
    assert plan_metrics(inst, timed).mc_makespan is None


@pytest.mark.parametrize(
    "doc, match",
    [
        ({"format": "cdar-instance/2"}, "cdar-instance/1"),
        (
            {
                "format": "cdar-instance/1",
                "workspace": {"width": 1, "height": 1},
                "radius": -1,
                "reach": [[0, 1], [0, 1]],
                "start": [[0.5, 0.5]],
                "goal": [[0.5, 0.5]],
            },
            "radius",
        ),
        (
            {
                "format": "cdar-instance/1",
                "workspace": {"width": 1, "height": 1},
                "radius": 0.1,
                "reach": [[0, 1], [0, 1]],
                "start": [[0.5, 0.5]],
                "goal": [[0.5]],
            },
            "goal",
        ),
    ],
)
def test_schema_failures_are_one_line_format_errors(doc, match):
    with pytest.raises(FormatError, match=match) as info:
        instance_from_dict(doc)
    assert "\n" not in str(info.value)


def _plan_doc(**action):
    a = {"object": 0, "arms": [0], "from": [0.2, 0.5], "to": [0.4, 0.5], "start": 0, "end": 1}
    a.update(action)
    return {"format": "cdar-plan/1", "clock": "steps", "actions": [a]}


@pytest.mark.parametrize(
    "action, where, message",
    [
        ({"object": 2.0}, "actions/0/object", "2.0 is not of type 'integer'"),
        ({"object": 1.5}, "actions/0/object", "1.5 is not of type 'integer'"),
        ({"object": True}, "actions/0/object", "True is not of type 'integer'"),
        ({"object": -1}, "actions/0/object", "-1 is less than the minimum of 0"),
        ({"arms": [0.0]}, "actions/0/arms/0", "0.0 is not of type 'integer'"),
        ({"start": "0"}, "actions/0/start", "'0' is not of type 'number'"),
    ],
)
def test_plan_indices_are_integer_literals(action, where, message):
    # JSON Schema counts 2.0 as an integer; the plan format's indices are integer literals.
    with pytest.raises(FormatError) as info:
        plan_from_dict(_plan_doc(**action), source="p.json")
    assert str(info.value) == f"p.json is not a valid cdar-plan/1 file: at {where}: {message}"


def test_plan_schema_leaves_time_values_to_the_validator():
    # Negative and fractional step times are well-formed documents: cdar.validate judges them
    # (rules times-non-negative and times-integer), so they are not schema errors.
    plan = plan_from_dict(_plan_doc(object=3, arms=[0, 1], start=-2, end=0.5, exchange=[-1, 0.25]))
    assert plan.actions[0].object == 3 and type(plan.actions[0].object) is int
    assert (plan.actions[0].start, plan.actions[0].end, plan.actions[0].exchange) == (-2, 0.5, (-1, 0.25))


@pytest.mark.parametrize("field", ["start", "end"])
@pytest.mark.parametrize("text", ["NaN", "Infinity", "-Infinity"])
def test_plan_file_with_non_finite_time_is_a_format_error(tmp_path, field, text):
    doc = json.dumps(_plan_doc(**{field: 12345})).replace("12345", text)
    (tmp_path / "p.json").write_text(doc)
    with pytest.raises(FormatError, match=f"at actions/0/{field}: .* is not a finite number$"):
        load_plan(tmp_path / "p.json")


def test_loaded_instance_geometry_is_checked(tmp_path):
    doc = instance_to_dict(make([[0.2, 0.5], [0.25, 0.5]], [[0.2, 0.2], [0.5, 0.2]]))
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    with pytest.raises(InstanceError, match="start poses 0 and 1 overlap"):
        load_instance(tmp_path / "bad.json")
    (tmp_path / "broken.json").write_text("{ not json")
    with pytest.raises(FormatError, match="malformed JSON at line 1"):
        load_instance(tmp_path / "broken.json")
    with pytest.raises(FormatError, match="no such file"):
        load_instance(tmp_path / "missing.json")


def test_atomic_write_leaves_old_file_when_serialisation_fails(tmp_path):
    inst = make([[0.2, 0.5]], [[0.8, 0.5]])
    save_instance(inst, tmp_path / "i.json")
    before = (tmp_path / "i.json").read_text()
    bad = Instance(1.0, 1.0, 0.1, strip_reach(1.0, 0.5), [[0.2, 0.5]], [[0.8, 0.5]], {"x": object()})
    with pytest.raises(TypeError):
        save_instance(bad, tmp_path / "i.json")
    assert (tmp_path / "i.json").read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["i.json"]
