"""The PyBullet executor: URDF kinematics, execution of small plans, refusals and failures, conflicts."""

import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import hydra
import numpy as np
import pybullet as p
import pytest

from cdar.executors import PlanRefused, get_executor, result_columns, ur5e
from cdar.executors.kinematic import KinematicExecutor
from cdar.executors.pybullet_exec import PybulletExecutor
from cdar.executors.pybullet_sim.sim import _Sim
from cdar.executors.pybullet_sim.state import CARRY_HEIGHT, HANDOFF_HEIGHT, _Op
from cdar.model import Instance, arm_mounts, rest_points, strip_reach
from cdar.plan import Action, Plan
from cdar.timing import FCParams, fc_makespan

pytestmark = pytest.mark.pybullet


@pytest.fixture
def compose_executor(compose_cfg):
    """The ``executor=pybullet`` node of the composed config (with ``overrides``), built."""

    def build(*overrides):
        return hydra.utils.instantiate(compose_cfg("executor=pybullet", *overrides).executor, _convert_="all")

    return build


def test_urdf_tool_frame_matches_dh_forward_kinematics():
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(ur5e.urdf_path(), useFixedBase=True, physicsClientId=cid)
        names = [
            p.getJointInfo(body, j, physicsClientId=cid)[12].decode()
            for j in range(p.getNumJoints(body, physicsClientId=cid))
        ]
        tool0, tcp = names.index("tool0"), names.index("tcp")
        rng = np.random.default_rng(3)
        for q in [np.zeros(6), [0, -math.pi / 2, 0, -math.pi / 2, 0, 0], *rng.uniform(-math.pi, math.pi, (6, 6))]:
            for j in range(6):
                p.resetJointState(body, j, float(q[j]), physicsClientId=cid)
            for link, tool in ((tool0, 0.0), (tcp, ur5e.TOOL_LENGTH)):
                state = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=cid)
                T = ur5e.fk(q, tool)
                assert np.linalg.norm(np.array(state[4]) - T[:3, 3]) < 1e-3
                R = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
                assert np.abs(R - T[:3, :3]).max() < 1e-3
    finally:
        p.disconnect(cid)
    # The DH table itself: all joints at 0 stretch the arm to a2 + a3 along -x.
    assert ur5e.fk(np.zeros(6))[0, 3] == pytest.approx(-0.425 - 0.3922)


def test_ik_reaches_its_target_or_says_how_far_it_is():
    q, res = ur5e.ik([-0.5, 0.1, -0.05], [0.0, -1.2, 2.0, -2.4, -1.57, 0.0])
    assert res < 1e-4 and np.linalg.norm(ur5e.fk(q, ur5e.TOOL_LENGTH)[:3, 3] - [-0.5, 0.1, -0.05]) < 1e-4
    _, res = ur5e.ik([-1.5, 0.0, 0.0], [0.0, -1.2, 2.0, -2.4, -1.57, 0.0])  # beyond the 0.85 m reach
    assert res > 0.3


def _handoff_instance():
    # rho = 0.5 on the default 0.9 x 0.6 table: arm 0 reaches x <= 0.675, arm 1 x >= 0.225.
    return Instance(
        0.9,
        0.6,
        0.04,
        strip_reach(0.9, 0.5),
        [[0.1, 0.15], [0.8, 0.45], [0.45, 0.5]],
        [[0.8, 0.15], [0.6, 0.45], [0.3, 0.5]],
    )


def _handoff_plan():
    return Plan(
        "steps",
        (
            Action(0, (0, 1), (0.1, 0.15), (0.8, 0.15), 0, 1),
            Action(1, (1,), (0.8, 0.45), (0.6, 0.45), 1, 2),
            Action(2, (0,), (0.45, 0.5), (0.3, 0.5), 1, 2),
        ),
    )


#: The smallest object radius of the paper's grids is about 0.028 m (n = 30, D = 0.2 on the 0.6 m
#: square): a grid of centres inset by less covers every instance's centres.
REACH_INSET = 0.025


@pytest.mark.parametrize(
    "width, height, rho",
    [(0.9, 0.6, 0.0), (0.9, 0.6, 0.25), (0.9, 0.6, 0.5), (0.9, 0.6, 0.75), (0.9, 0.6, 1.0), (0.6, 0.6, 1.0)],
)
def test_the_cell_reaches_both_strips_at_grasp_and_carry_height(width, height, rho):
    """IK (the executor's own, elbow up, tool down) within tolerance on a 15 x 11 grid of each strip's centres."""
    inst = Instance(width, height, REACH_INSET, strip_reach(width, rho), [[0.3, 0.3]], [[0.3, 0.3]])
    ex = PybulletExecutor()
    sim = _Sim(ex, inst, Plan("steps", ()))
    try:
        sim.build()  # the rest poses are solved here (and fail the build if unreachable)
        worst = {}
        for arm, (a, b) in zip(sim.arms, inst.reach):
            xs = np.linspace(max(a, REACH_INSET), min(b, width - REACH_INSET), 15)
            ys = np.linspace(REACH_INSET, height - REACH_INSET, 11)
            for z in (ex.object_height, CARRY_HEIGHT):
                for x in xs:
                    for y in ys:
                        local = sim._to_base(arm, np.array([x, y, z]))
                        q, res = ur5e.ik(local, arm.q_rest, tol=ex.ik_tolerance / 10, yaw=-arm.base_yaw)
                        if res > ex.ik_tolerance or not ur5e.elbow_up(q):
                            q = sim._ik(arm, np.array([x, y, z]), arm.q_rest, "reach check")
                            res = 0.0
                        assert ur5e.elbow_up(q), (arm.k, x, y, z)
                        worst[arm.k] = max(worst.get(arm.k, 0.0), res)
            sim._ik(arm, np.array([*sim.hand, HANDOFF_HEIGHT]), arm.q_rest, "handoff pose")
        assert max(worst.values()) <= ex.ik_tolerance
    finally:
        sim.close()


@pytest.mark.parametrize("overlap", [0.75, 1.0])
def test_plans_beyond_the_side_placement_execute_on_the_strip_table(overlap):
    """n = 10, D = 0.3, seed 0 on the 0.9 x 0.6 table: at rho = 0.75 the arms beside the left and right
    edges stopped at the first far target (IK residual 0.006 m); beside the long edges the plan executes."""
    from cdar.generators import random_instance
    from cdar.planners import get_planner

    inst = random_instance(n=10, density=0.3, overlap=overlap, seed=0, width=0.9, height=0.6)
    assert [m.facing for m in arm_mounts(inst)] == [(0.0, 1.0), (0.0, -1.0)]
    res = PybulletExecutor().execute(inst, get_planner("mchs")(time_limit=60).solve(inst).plan)
    assert res.success, res.message
    assert max(res.pose_errors) < 0.005


def test_one_placement_of_the_bases_for_pybullet_the_kinematic_executor_and_the_fc_rest_points():
    for rho in (0.5, 1.0):
        inst = Instance(0.9, 0.6, 0.04, strip_reach(0.9, rho), [[0.2, 0.3]], [[0.3, 0.3]])
        mounts = arm_mounts(inst)
        sim = _Sim(PybulletExecutor(), replace(inst, goal=inst.start), Plan("steps", ()))
        try:
            sim.build()
            assert [tuple(a.base_pos[:2]) for a in sim.arms] == [m.base for m in mounts]
        finally:
            sim.close()
        plan = Plan("steps", (Action(0, (0,), (0.2, 0.3), (0.3, 0.3), 0, 1),))
        _, trace = KinematicExecutor(conflicts=False).run(inst, plan)
        assert trace.bases == tuple(m.base for m in mounts)
        assert rest_points(inst) == tuple(m.rest() for m in mounts)

    # Beside the left and right edges up to rho = 0.55 on the 0.9 x 0.6 table, beside the long edges beyond.
    def facing(rho):
        return [
            m.facing for m in arm_mounts(Instance(0.9, 0.6, 0.04, strip_reach(0.9, rho), [[0.2, 0.3]], [[0.3, 0.3]]))
        ]

    assert facing(0.55) == [(1.0, 0.0), (-1.0, 0.0)] and facing(0.6) == [(0.0, 1.0), (0.0, -1.0)]


def test_valid_plan_leaves_every_object_at_its_goal_within_5mm(compose_executor):
    ex = compose_executor()
    assert isinstance(ex, PybulletExecutor) and ex.tolerance == 0.005
    res = ex.execute(_handoff_instance(), _handoff_plan())
    assert res.success, res.message
    assert len(res.pose_errors) == 3 and max(res.pose_errors) <= 0.005
    assert res.execution_time > 0 and res.busy[0] > 0 and res.busy[1] > 0
    for k in (0, 1):
        assert res.idle[k] == pytest.approx(res.execution_time - res.busy[k] - res.yielding[k], abs=1e-6)
    cols = result_columns(res)
    assert cols["exec_success"] is True and cols["max_pose_error"] <= 0.005


def test_invalid_plan_is_refused_before_execution():
    inst = _handoff_instance()
    bad = Plan("steps", (Action(0, (0,), (0.1, 0.15), (0.8, 0.15), 0, 1),))  # arm 0 cannot reach x = 0.8
    with pytest.raises(PlanRefused, match="plan refused: .*reach"):
        get_executor("pybullet")().execute(inst, bad)


def test_unreachable_target_is_a_failed_execution_with_a_reason():
    # rho = 0.9 on a 1.4 m table: arm 0's strip is 1.33 m wide, beyond a UR5e from either edge.
    inst = Instance(1.4, 0.6, 0.04, strip_reach(1.4, 0.9), [[0.2, 0.3]], [[1.3, 0.55]])
    plan = Plan("steps", (Action(0, (0,), (0.2, 0.3), (1.3, 0.55), 0, 1),))
    res = PybulletExecutor(time_limit=30.0).execute(inst, plan)
    assert not res.success
    assert "IK residual" in res.message and "arm 0" in res.message


def test_arms_crossing_the_same_region_conflict_and_one_yields():
    # rho = 1 (0.6 x 0.6 table): both arms carry an object across the middle at the same time.
    inst = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.1, 0.3], [0.5, 0.25]], [[0.5, 0.35], [0.1, 0.2]])
    plan = Plan(
        "steps", (Action(0, (0,), (0.1, 0.3), (0.5, 0.35), 0, 1), Action(1, (1,), (0.5, 0.25), (0.1, 0.2), 0, 1))
    )
    res = PybulletExecutor().execute(inst, plan)
    assert res.n_yields >= 1 and len(res.meta["yields"]) == res.n_yields
    for y in res.meta["yields"]:
        if y["rank"][0] == y["other_rank"][0] == 1:  # two moving arms: the later motion yields, ties arm 1
            assert (y["rank"][1], y["arm"]) > (y["other_rank"][1], 1 - y["arm"])
        assert res.yielding[y["arm"]] > 0
    assert 0 < res.conflict_proportion < 0.5
    assert res.success, res.message
    assert res.meta["arm_contact_time"] == 0.0


def test_priority_goes_to_the_motion_that_began_first():
    from cdar.executors.pybullet_exec import _Arm, _Op, _Sim

    inst = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.1, 0.3]], [[0.2, 0.3]])
    sim = _Sim(PybulletExecutor(), inst, Plan("steps", (Action(0, (0,), (0.1, 0.3), (0.2, 0.3), 0, 1),)))
    try:
        a0, a1 = _Arm(0, -1, -1, np.zeros(3), 0.0), _Arm(1, -1, -1, np.zeros(3), 0.0)
        for arm, start in ((a0, 2.0), (a1, 1.0)):
            arm.ops, arm.started, arm.move_start = [_Op("move", 0, "travel")], True, start
        assert max((a0, a1), key=sim._rank) is a0  # arm 0's motion began later: it yields
        a0.move_start = a1.move_start
        assert max((a0, a1), key=sim._rank) is a1  # a tie: arm 0 keeps going
        a1.ops = [_Op("grip", 0, "pick", duration=0.3)]
        assert max((a0, a1), key=sim._rank) is a0  # a gripping arm cannot move out of the way
        a1.ops = [_Op("wait", 0, "wait")]
        assert max((a0, a1), key=sim._rank) is a1  # a waiting arm gives way to a moving one
    finally:
        sim.close()


def test_fc_ur5e_is_the_calibrated_config_group_option(compose_cfg):
    default = compose_cfg()
    cfg = compose_cfg("fc=ur5e", "executor=pybullet")
    assert default.fc.speed == 0.5 and default.fc.t_grasp is None  # the paper's durations stay the default
    fc = hydra.utils.instantiate(cfg.fc, _convert_="all")
    assert 0.3 < fc.speed <= 1.0 and all(t > 0 for t in (fc.t_grasp, fc.t_release, fc.t_handoff))
    assert cfg.executor.fc.speed == fc.speed  # the executor speaks of the same robot


def test_bad_executor_settings_are_a_one_line_cdar_error(compose_cfg):
    from cdar.errors import CdarError
    from cdar.run import build

    cfg = compose_cfg("executor=pybullet", "executor.grip_time=0")
    with pytest.raises(CdarError, match="grip_time = 0.0 must be > 0"):
        build(cfg.executor, "executor")


def test_video_writes_an_animated_gif(tmp_path):
    from PIL import Image

    inst = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.2, 0.2]], [[0.4, 0.4]])
    out = tmp_path / "sub" / "run.gif"
    res = PybulletExecutor(video=str(out), video_fps=3, video_width=64, video_height=48).execute(
        inst, Plan("steps", (Action(0, (1,), (0.2, 0.2), (0.4, 0.4), 0, 1),))
    )
    assert res.success, res.message
    with Image.open(out) as gif:
        assert gif.format == "GIF" and gif.size == (64, 48) and gif.n_frames >= 3
    assert [p.name for p in out.parent.iterdir()] == ["run.gif"]  # no temporary file left


def test_gui_without_a_display_is_a_clean_error(monkeypatch):
    from cdar.executors.pybullet_exec import ExecutorConfigError

    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(ExecutorConfigError, match="needs a display"):
        PybulletExecutor(gui=True).execute(_handoff_instance(), _handoff_plan())


def test_a_knocked_over_or_lost_object_is_a_failed_execution():
    from cdar.executors.pybullet_exec import _Sim

    inst = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.2, 0.2], [0.4, 0.4]], [[0.2, 0.2], [0.4, 0.4]])
    sim = _Sim(PybulletExecutor(), inst, Plan("steps", ()))
    try:
        sim.build()
        assert sim.result("", 0.0).success  # an empty plan on a solved instance
        p.resetBasePositionAndOrientation(
            sim.objects[1], [0.4, 0.4, 0.04], p.getQuaternionFromEuler([1.5, 0, 0]), physicsClientId=sim.cid
        )
        res = sim.result("", 0.0)
        assert not res.success and res.message == "object 1 knocked over; touched by no arm and no held object"
        p.resetBasePositionAndOrientation(sim.objects[1], [0.7, 0.4, 0.03], [0, 0, 0, 1], physicsClientId=sim.cid)
        res = sim.result("", 0.0)
        assert not res.success and res.message.startswith("object 1 off the table")
    finally:
        sim.close()


@pytest.mark.parametrize("planner", ["mchs", "greedy", "split"])
def test_objects_set_down_a_fraction_of_a_mm_from_a_neighbour_do_not_push_it(planner):
    """n = 10, D = 0.2, rho = 0.5, seed 2: object 5 is set down 0.24 mm from object 3 (a hanging grasp
    pushed object 3 46 mm away and failed the pick after it); every planner's plan executes within 5 mm."""
    from cdar.generators import random_instance
    from cdar.planners import get_planner

    inst = random_instance(n=10, density=0.2, overlap=0.5, seed=2)
    plan = get_planner(planner)(time_limit=60).solve(inst).plan
    res = PybulletExecutor().execute(inst, plan)
    assert res.success, res.message
    assert max(res.pose_errors) < 0.005
    assert not [t for t in res.meta["touches"] if " held by " not in t["by"]]  # no arm touched a resting object


def test_a_descent_after_a_retreat_beside_the_table_goes_straight_down():
    """An arm that yielded back beside the table (rho = 1) resumes with a joint-space move to carry
    height above its target; the descent after it is sampled like any other, so the tool stays on
    the vertical line (interpolating the joints from carry height to the target in one step strayed
    8 mm sideways and pushed a neighbour: fig11's n = 10, D = 0.3, seed 5 under MCHS)."""
    inst = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.3, 0.3]], [[0.3, 0.3]])
    sim = _Sim(PybulletExecutor(), inst, Plan("steps", ()))
    try:
        sim.build()
        arm = sim.arms[1]
        beside = np.array([0.77, 0.55, 0.3])  # off the table, where a retreat towards rest ends
        arm.q = sim._ik(arm, beside, arm.q, "test")
        target = np.array([0.5345, 0.2853, 0.062])
        arm.ops = [_Op("move", 0, "descend", target=lambda: target, low=True)]
        sim._plan_move(arm, target, "descend", via_high=True)
        tools = [sim._tool(arm, sim._q_at(arm, t)) for t in np.linspace(0.0, arm.times[-1], 400)]
        low = [pt for pt in tools if pt[2] < CARRY_HEIGHT - 0.005]
        assert low and max(np.hypot(pt[0] - target[0], pt[1] - target[1]) for pt in low) < 0.001
        assert np.linalg.norm(tools[-1] - target) < 0.001
    finally:
        sim.close()


@pytest.mark.slow
def test_a_plan_whose_arm_resumes_a_set_down_from_beside_the_table_executes():
    from cdar.generators import random_instance
    from cdar.planners import get_planner

    inst = random_instance(n=10, density=0.3, overlap=1.0, seed=5)
    plan = get_planner("mchs")(time_limit=60).solve(inst).plan
    res = PybulletExecutor().execute(inst, plan)
    assert res.success, res.message
    assert not [t for t in res.meta["touches"] if t["depth"] > 0.001]


@pytest.mark.slow
def test_an_arm_that_cannot_back_off_is_given_way_to_instead_of_both_waiting():
    """rho = 0.8 on the 0.9 x 0.6 table (the arms beside the long edges), n = 10, D = 0.3, seed 14:
    arm 0 yields just after a pick, and every way back closes the gap to arm 1, which stops short of
    it; without the swap both waited until the simulated time limit (152 s)."""
    from cdar.generators import random_instance
    from cdar.planners import get_planner

    inst = random_instance(n=10, density=0.3, overlap=0.8, seed=14, width=0.9, height=0.6)
    plan = get_planner("mchs")(time_limit=60).solve(inst).plan
    res = PybulletExecutor().execute(inst, plan)
    assert res.success, res.message
    assert res.execution_time < 2 * fc_makespan(inst, plan, FCParams())
    assert res.conflict_proportion < 0.5


def test_what_touched_a_resting_object_is_named_with_its_action():
    """A grasp 5 mm off towards the neighbour: the held object's descent touches it, and the record says so."""
    from cdar.executors.pybullet_sim.script import _Script

    inst = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.2, 0.2], [0.4, 0.3]], [[0.32, 0.3], [0.4, 0.3]])
    plan = Plan("steps", (Action(0, (0,), (0.2, 0.2), (0.32, 0.3), 0, 1),))  # sets object 0 down 0 mm from object 1
    attach = _Script._attach

    def off_centre(self, k, obj):
        attach(self, k, obj)
        self.arms[k].grasp = self.arms[k].grasp + np.array([0.005, 0.0, 0.0])  # held 5 mm towards +x

    mp = pytest.MonkeyPatch()
    mp.setattr(_Script, "_attach", off_centre)
    try:
        res = PybulletExecutor().execute(inst, plan)
    finally:
        mp.undo()
    touches = [t for t in res.meta["touches"] if t["obj"] == 1]
    assert touches and touches[0]["by"] == "object 0 held by arm 0" and touches[0]["action"] == 0
    assert touches[0]["label"] == "descend" and touches[0]["depth"] > 0.001
    assert not res.success and "object 1" in res.message and "touched by object 0 held by arm 0" in res.message


def test_contacts_of_an_arm_link_and_of_resting_objects_are_told_apart():
    from cdar.executors.pybullet_sim.contacts import _Contacts
    from cdar.executors.pybullet_sim.state import _Arm, _Op

    class FakeP:
        def getContactPoints(self, bodyA, physicsClientId):
            # arm 0 (body 1) touches resting object 12 with its forearm (link 2), 2 mm deep, and object 11 not
            # at all (positive distance); its held object 10 touches object 12 too.
            return {
                1: [(0, 1, 12, 2, -1, 0, 0, 0, -0.002), (0, 1, 11, 2, -1, 0, 0, 0, 0.001)],
                10: [(0, 10, 12, -1, -1, 0, 0, 0, 0.0)],
            }.get(bodyA, [])

    rec = _Contacts()
    rec.p, rec.cid, rec.objects, rec.t, rec.touches, rec._body_object = FakeP(), 0, [10, 11, 12], 1.5, {}, {}
    arm = _Arm(0, 1, 0, np.zeros(3), 0.0, holding=0)
    arm.ops = [_Op("move", 4, "carry")]
    rec.arms = [arm, _Arm(1, 2, 0, np.zeros(3), 0.0)]
    rec._record_contacts()
    assert sorted((t.obj, t.by, t.action, t.label) for t in rec.touches.values()) == [
        (2, "arm 0 forearm", 4, "carry"),
        (2, "object 0 held by arm 0", 4, "carry"),
    ]
    assert [t.by for t in rec.touched_by_arm()] == ["arm 0 forearm"]
    assert rec.touch_report(2).startswith(
        "touched by arm 0 forearm (carry of action 4) at t = 1.50-1.50 s, 2.0 mm deep"
    )
    assert rec.touch_report(1) == "touched by no arm and no held object"


def test_a_giver_yielding_away_from_the_handoff_pose_is_not_there_for_the_receiver():
    # Regression (found by benchmarks/executors_compare.py): a giver holding at the handoff pose that
    # yielded (back towards rest, with the object) stayed marked "there", so the receiver went for
    # the object where the giver had taken it (an IK failure near the other arm's rest pose).
    from cdar.executors.pybullet_exec import _Sim

    inst = Instance(0.9, 0.6, 0.04, strip_reach(0.9, 0.5), [[0.1, 0.3]], [[0.8, 0.3]])
    sim = _Sim(PybulletExecutor(), inst, Plan("steps", (Action(0, (0, 1), (0.1, 0.3), (0.8, 0.3), 0, 1),)))
    try:
        sim.build()
        giver, receiver = sim.arms
        while giver.op.label != "hold":
            giver.ops.pop(0)
        while receiver.op.kind != "wait":
            receiver.ops.pop(0)
        sim.at_hand[0] = {-1, 1}  # the giver's carry and the receiver's travel have ended there
        assert receiver.op.ready()
        sim._start_yield(giver)
        assert not receiver.op.ready()  # the giver left with the object: nothing to take
        sim._resume(giver)
        back = giver.op
        assert back.kind == "move" and back.label == "travel"
        back.on_done()  # back at the handoff pose
        assert receiver.op.ready()
    finally:
        sim.close()


@pytest.mark.slow
def test_plan_whose_giver_yields_at_the_handoff_pose_executes(compose_executor):
    # The instance where the stale mark made the execution fail (n = 20, D = 0.3, rho = 0.5, seed 4) with
    # the MCHS plan that showed it, kept as a file so that the scenario does not depend on the planner.
    from cdar.executors import pybullet_exec
    from cdar.formats import load_plan
    from cdar.generators import random_instance
    from cdar.validate import validate_plan

    inst = random_instance(n=20, density=0.3, overlap=0.5, seed=4)
    plan = load_plan(Path(__file__).parent / "golden" / "handoff_yield_plan.json")
    assert validate_plan(inst, plan).ok
    left = []
    start_yield = pybullet_exec._Sim._start_yield

    def spy(sim, arm):
        op = arm.op
        if (
            op is not None
            and op.label == "hold"
            and sim.acts[op.action].is_handoff
            and sim.acts[op.action].arms[0] == arm.k
        ):
            left.append(arm.k)  # a giver holding at the handoff pose
        start_yield(sim, arm)

    pybullet_exec._Sim._start_yield = spy
    try:
        res = compose_executor("fc=ur5e").execute(inst, plan)
    finally:
        pybullet_exec._Sim._start_yield = start_yield
    assert left, "the scenario (an arm yielding away from a handoff pose) did not arise"
    assert res.success, res.message


def test_a_job_on_pybullet_prints_no_build_banner_on_stdout():
    code = (
        "from cdar.catalog import load_instance_file\n"
        "from cdar.executors import get_executor\n"
        "from cdar.planners import get_planner\n"
        "inst = load_instance_file('fig2_left')\n"
        "plan = get_planner('greedy')().solve(inst).plan\n"
        "get_executor('pybullet')().execute(inst, plan)\n"
        "print('done')\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "done\n"
