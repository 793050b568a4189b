"""The kinematic executor's parameters calibrated to PyBullet: the configs that hold them load, and
each parameter does what the executor's docstring says (handoffs, the resume dwell, the wrist disc)."""

import math

import numpy as np
import pytest
from omegaconf import OmegaConf

from cdar.executors.geometry import arm_clearance, point_seg2, wrist_points
from cdar.executors.kinematic import KinematicError, KinematicExecutor
from cdar.generators import random_instance
from cdar.model import Instance, strip_reach
from cdar.plan import Action, Plan
from cdar.planners.greedy import GreedyPlanner
from cdar.resources import CONF_DIR
from cdar.run import build
from cdar.timing import FCParams, fc_makespan


def test_fc_ur5e_with_executor_kinematic_ur5e_builds_the_calibrated_executor(compose_cfg):
    fc_file, ex_file = CONF_DIR / "fc" / "ur5e.yaml", CONF_DIR / "executor" / "kinematic_ur5e.yaml"
    for path in (fc_file, ex_file):
        assert "benchmarks/calibrate_executors.py" in path.read_text()  # numbers name their source
    ex = build(compose_cfg("fc=ur5e", "executor=kinematic_ur5e").executor, "executor")
    assert isinstance(ex, KinematicExecutor)
    assert ex.fc == FCParams(**OmegaConf.to_container(OmegaConf.load(fc_file)))
    for key, value in OmegaConf.to_container(OmegaConf.load(ex_file)).items():
        if key not in ("defaults", "fc"):
            assert getattr(ex, key) == value, key
    # The paper's timing is untouched: fc=default is FCParams() and executor=kinematic its defaults.
    plain = build(compose_cfg("executor=kinematic").executor, "executor")
    assert plain.fc == FCParams() and plain.resume_time == 0.0


def test_bad_calibration_parameters_are_refused():
    with pytest.raises(KinematicError, match="resume_time"):
        KinematicExecutor(resume_time=-1.0)


def crossing():
    """rho = 1, 0.6 x 0.6: the two carries cross mid-table in step 0; arm 1 gives way (a tie goes to arm 0)."""
    inst = Instance(
        0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.15, 0.15], [0.45, 0.15]], [[0.45, 0.45], [0.15, 0.45]]
    ).checked()
    plan = Plan(
        "steps", (Action(0, (0,), (0.15, 0.15), (0.45, 0.45), 0, 1), Action(1, (1,), (0.45, 0.15), (0.15, 0.45), 0, 1))
    )
    return inst, plan


def test_resume_time_is_a_busy_dwell_before_each_re_approach():
    inst, plan = crossing()
    fc = FCParams(speed=0.5, t_grasp=0.3, t_release=0.3, t_handoff=0.3)
    base, base_trace = KinematicExecutor(fc=fc).run(inst, plan)
    res, trace = KinematicExecutor(fc=fc, resume_time=0.4).run(inst, plan)
    assert res.success and res.meta["contact_time"] == 0.0 and res.meta["resume_time"] == 0.4
    dwells = [s for arm in trace.segments for s in arm if s[4] == "resume"]
    moving_back = [s for arm in trace.segments for s in arm if s[4] == "reapproach" and s[2] != s[3]]
    assert dwells and len(dwells) == len(moving_back)
    for s in dwells:
        assert s[1] - s[0] == pytest.approx(0.4) and s[2] == s[3] and s[5] == "busy"  # still, and busy
    assert not any(s[4] == "resume" for arm in base_trace.segments for s in arm)
    # The dwell delays the arm that yielded; its yielding seconds do not grow by it.
    assert res.execution_time > base.execution_time
    assert res.yielding[1] <= base.yielding[1] + 1e-9
    assert res.busy[1] == pytest.approx(base.busy[1] + 0.4 * len(dwells))


def test_the_two_arms_of_every_handoff_exchange_together():
    # rho = 0: every object crossing the dividing line is handed over at one point, one handoff
    # after another; an arm waiting there that gives way must not leave its partner to exchange alone.
    inst = random_instance(n=10, density=0.2, overlap=0.0, seed=0)
    plan = GreedyPlanner(time_limit=20).solve(inst).plan
    handoffs = [i for i, a in enumerate(plan.actions) if a.is_handoff]
    assert len(handoffs) >= 3
    fc = FCParams(speed=0.97, t_grasp=0.55, t_release=0.54, t_handoff=0.4)
    res, trace = KinematicExecutor(fc=fc).run(inst, plan)
    assert res.success and res.meta["contact_time"] == 0.0
    for i in handoffs:
        spans = [[(s[0], s[1]) for s in trace.segments[k] if s[4] == "handoff" and s[6] == i] for k in (0, 1)]
        assert len(spans[0]) == len(spans[1]) == 1 and spans[0] == spans[1], (i, spans)
    # Near the handoff point after an exchange the arms are not in conflict: a few yields at most.
    assert res.execution_time < 1.1 * fc_makespan(inst, plan, fc)


def test_a_receiver_goes_to_the_handoff_point_while_its_partner_carries_the_object_there():
    # rho = 0: arm 0 carries object 0 to the handoff point (0.45, 0.3) from 0.7 to 1.4 s; arm 1 sets
    # off for it at 1.36 s, after its own place, and arrives after arm 0. The pair is not checked on
    # the way to their exchange (nor in PyBullet): arm 1 does not wait for arm 0's carry to end.
    inst = Instance(
        0.9, 0.6, 0.04, strip_reach(0.9, 0.0), [[0.10, 0.30], [0.85, 0.40]], [[0.80, 0.30], [0.85, 0.20]]
    ).checked()
    plan = Plan(
        "steps",
        (Action(0, (0, 1), (0.10, 0.30), (0.80, 0.30), 1, 2), Action(1, (1,), (0.85, 0.40), (0.85, 0.20), 0, 1)),
    )
    fc = FCParams(speed=0.5, t_grasp=0.3, t_release=0.3, t_handoff=0.3)
    res, trace = KinematicExecutor(fc=fc).run(inst, plan)
    carry = next(s for s in trace.segments[0] if s[4] == "carry")
    travel = [s for s in trace.segments[1] if s[4] == "travel"][-1]
    assert travel[0] < carry[1] < travel[1]  # arm 1 is on its way while arm 0 still carries
    assert res.success and res.meta["contact_time"] == 0.0
    assert res.yielding == (0.0, 0.0) and res.execution_time == pytest.approx(fc_makespan(inst, plan, fc))


def test_the_wrist_disc_sits_where_the_ur5e_holds_wrist_1():
    # TOP_VIEW_WRIST is read off the UR5e's kinematics: within 2.5 cm of wrist 1 at every reach of the
    # table work, at grasp and at carry height.
    from cdar.executors.geometry import TOP_VIEW_WRIST, wrist_offset

    for reach in np.linspace(0.4, 0.85, 10):
        for height in (-0.04, 0.05):
            back, side = wrist_offset(float(reach), height)
            assert abs(back - TOP_VIEW_WRIST[0]) < 0.025 and abs(side - TOP_VIEW_WRIST[1]) < 0.025, (reach, back, side)


def test_a_wrist_disc_only_narrows_the_gap_and_is_exact_below_the_cut():
    rng = np.random.default_rng(3)
    base_a, base_b = (-0.17, 0.3), (0.77, 0.3)
    ee_a, ee_b = rng.uniform(0, 0.6, (400, 2)), rng.uniform(0, 0.6, (400, 2))
    plain = arm_clearance(base_a, ee_a, base_b, ee_b, 0.045, 0.05)
    wrist = arm_clearance(base_a, ee_a, base_b, ee_b, 0.045, 0.05, wrist=(0.13, 0.10))
    assert np.all(wrist <= plain) and np.any(wrist < plain - 0.01)
    # The same pair seen from the other arm.
    assert np.allclose(wrist, arm_clearance(base_b, ee_b, base_a, ee_a, 0.045, 0.05, wrist=(0.13, 0.10)))
    # Gaps below the cut are exact; the others are reported at least as large as the cut.
    cut = arm_clearance(base_a, ee_a, base_b, ee_b, 0.045, 0.05, wrist=(0.13, 0.10), exact_below=0.05)
    below = wrist < 0.05
    assert np.array_equal(cut[below], wrist[below]) and np.all(cut[~below] >= 0.05)
    # Gaps below `decided_below` may be any value below it; between the two cuts they are exact.
    both = arm_clearance(
        base_a, ee_a, base_b, ee_b, 0.045, 0.05, wrist=(0.13, 0.10), exact_below=0.05, decided_below=0.02
    )
    mid = (wrist >= 0.02) & (wrist < 0.05)
    assert mid.any() and np.array_equal(both[mid], wrist[mid])
    assert np.all(both[wrist < 0.02] < 0.02) and np.all(both[wrist >= 0.05] >= 0.05)
    # The wrist is the disc wrist_points puts beside each end-effector: a lone point there touches it.
    wx, wy = wrist_points(base_a, ee_a[:, 0], ee_a[:, 1], (0.13, 0.10))
    assert np.allclose(np.hypot(ee_a[:, 0] - wx, ee_a[:, 1] - wy), math.hypot(0.13, 0.10))
    # Every gap is the least of the capsules' and the wrist discs' own distances, computed directly
    # (the bounds that leave wrists out never leave out one that matters).
    vx, vy = wrist_points(base_b, ee_b[:, 0], ee_b[:, 1], (0.13, 0.10))
    (ax, ay), (bx, by) = base_a, base_b
    to_axis = np.minimum(
        point_seg2(wx, wy, bx, by, ee_b[:, 0], ee_b[:, 1]), point_seg2(vx, vy, ax, ay, ee_a[:, 0], ee_a[:, 1])
    )
    to_tool = np.minimum(np.hypot(wx - ee_b[:, 0], wy - ee_b[:, 1]), np.hypot(vx - ee_a[:, 0], vy - ee_a[:, 1]))
    direct = np.minimum.reduce(
        [plain, np.sqrt(to_axis) - 0.09, np.hypot(wx - vx, wy - vy) - 0.09, to_tool - 0.05 - 0.045]
    )
    assert np.allclose(wrist, direct)


def test_an_execution_with_wrist_discs_keeps_them_apart():
    # rho = 1, 0.6 x 0.6: arm 0 carries along y = 0.4 to the right, arm 1 comes down from (0.5, 0.35):
    # the capsules clear each other, the wrist discs (each beside its tool, to its right) do not.
    s0, g0, s1, g1 = (0.25, 0.4), (0.45, 0.4), (0.5, 0.35), (0.4, 0.25)
    inst = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [s0, s1], [g0, g1]).checked()
    plan = Plan("steps", (Action(0, (0,), s0, g0, 0, 1), Action(1, (1,), s1, g1, 0, 1)))
    fc = FCParams(speed=0.97, t_grasp=0.55, t_release=0.54, t_handoff=0.4)
    with pytest.raises(KinematicError, match="wrist_side"):
        KinematicExecutor(wrist_side=-0.1)
    base = KinematicExecutor(fc=fc, clearance=0.025).execute(inst, plan)
    res = KinematicExecutor(fc=fc, clearance=0.025, wrist_back=0.13, wrist_side=0.10).execute(inst, plan)
    assert base.success and res.success and res.meta["contact_time"] == 0.0
    assert res.meta["wrist"] == [0.13, 0.10] and base.meta["wrist"] is None
    # Without the wrists nobody yields; with them one arm gives way, and the execution is longer.
    assert sum(base.yielding) == 0.0 and sum(res.yielding) > 0.3 and res.n_yields >= 1
    assert res.execution_time > base.execution_time
