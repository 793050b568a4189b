"""The executor interface and the kinematic executor: FC agreement, conflicts and yields, refusal, CLI, GIF."""

import json
import math

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from cdar.executors import PlanRefused, executor_names, get_executor, kinematic, result_columns
from cdar.executors.animate import animate_plan
from cdar.executors.base import RESULT_COLUMNS, ExecutorError
from cdar.executors.kinematic import KinematicExecutor, arm_clearance
from cdar.formats import load_plan, save_instance, save_plan
from cdar.generators import random_instance
from cdar.model import Instance, strip_reach
from cdar.plan import Action, Plan
from cdar.planners.fchs import FchsPlanner
from cdar.planners.greedy import GreedyPlanner
from cdar.planners.mchs import MchsPlanner
from cdar.planners.split import SplitPlanner
from cdar.results import RESULT_SCHEMA
from cdar.run import build, run_job
from cdar.timing import FCParams, fc_makespan, fc_schedule
from cdar.validate import validate_plan


def plans():
    """(name, instance, plan): MCHS and Greedy plans, a plan with handoffs (rho = 0), an FCHS plan in seconds."""
    out = []
    inst = random_instance(n=8, density=0.3, overlap=0.5, seed=2)
    out.append(("mchs", inst, MchsPlanner(time_limit=20).solve(inst).plan))
    inst = random_instance(n=10, density=0.35, overlap=0.5, seed=3)
    out.append(("greedy", inst, GreedyPlanner(time_limit=20).solve(inst).plan))
    inst = random_instance(n=8, density=0.3, overlap=0.0, seed=1)
    out.append(("handoffs", inst, MchsPlanner(time_limit=20).solve(inst).plan))
    inst = random_instance(n=6, density=0.3, overlap=0.5, seed=5)
    out.append(("fchs-seconds", inst, FchsPlanner(time_limit=20).solve(inst).plan))  # a timed plan
    return out


PLANS = plans()
#: The UR5e timing (cdar/conf/fc/ur5e.yaml) of the runs in which the regression cases below arose,
#: pinned here so that a later re-fit of that file leaves those cases as they were.
UR5E_TIMING = FCParams(speed=0.9711, t_grasp=0.5506, t_release=0.5359, t_handoff=0.3865, rest_margin=0.295)
#: The conflict parameters (cdar/conf/executor/kinematic_ur5e.yaml) of a regression case below, pinned
#: for the same reason.
UR5E_CONFLICTS = dict(arm_radius=0.045, clearance=0.025, resume_time=0.2, wrist_back=0.13, wrist_side=0.1)


# -- conflicts off: exactly the FC model ------------------------------------------------------
@pytest.mark.parametrize("name,inst,plan", PLANS, ids=[p[0] for p in PLANS])
def test_conflicts_off_reproduces_the_fc_makespan_exactly(name, inst, plan):
    assert plan is not None
    if name == "handoffs":
        assert sum(a.is_handoff for a in plan.actions) >= 1
    for fc in (FCParams(), FCParams(speed=0.8, t_grasp=1.0, t_release=0.5, t_handoff=0.7)):
        res = KinematicExecutor(fc=fc, conflicts=False).execute(inst, plan)
        assert res.execution_time == fc_schedule(inst, plan, fc)[1]
        assert res.success and res.n_yields == 0 and res.yielding == (0.0, 0.0) and res.conflict_proportion == 0.0


@pytest.mark.parametrize("name,inst,plan", PLANS, ids=[p[0] for p in PLANS])
def test_conflicts_on_keep_the_arms_apart_and_account_for_every_second(name, inst, plan):
    res = KinematicExecutor().execute(inst, plan)
    assert res.success, res.message
    assert res.meta["contact_time"] == 0.0 and res.meta["min_gap"] >= 0.0
    assert res.execution_time >= fc_makespan(inst, plan) - 1e-9  # yielding never makes it faster
    for k in (0, 1):
        total = res.busy[k] + res.yielding[k] + res.idle[k]
        assert total == pytest.approx(res.execution_time, abs=1e-6)
        assert min(res.busy[k], res.yielding[k], res.idle[k]) >= 0
    assert res.conflict_proportion == pytest.approx(sum(res.yielding) / (2 * res.execution_time))
    assert res.pose_errors == tuple([0.0] * inst.n)
    assert res.n_detours <= res.n_yields


# -- a hand-made conflict -------------------------------------------------------------------------
def crossing():
    """rho = 1, 0.6 x 0.6: arm 0 moves object 0 from bottom left to top right while arm 1 moves
    object 1 from bottom right to top left, both in step 0: the two carries cross mid-table."""
    inst = Instance(
        0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.15, 0.15], [0.45, 0.15]], [[0.45, 0.45], [0.15, 0.45]]
    ).checked()
    plan = Plan(
        "steps", (Action(0, (0,), (0.15, 0.15), (0.45, 0.45), 0, 1), Action(1, (1,), (0.45, 0.15), (0.15, 0.45), 0, 1))
    )
    assert validate_plan(inst, plan).ok
    return inst, plan


def first_yield(trace):
    """The arm that yields first in a kinematic trace."""
    starts = [min((s[0] for s in trace.segments[k] if s[5] == "yield"), default=math.inf) for k in (0, 1)]
    assert min(starts) < math.inf, "nobody yielded"
    return int(np.argmin(starts))


def test_two_arms_through_the_same_region_conflict_and_one_yields():
    inst, plan = crossing()
    blind = KinematicExecutor(conflicts=False).execute(inst, plan)
    assert blind.meta["contact_time"] > 0  # ignoring each other, the arms would collide
    res, trace = KinematicExecutor().run(inst, plan)
    assert res.success and res.meta["contact_time"] == 0.0
    assert res.n_yields >= 1
    # Both set off at t = 0 (a tie): arm 0 keeps going, arm 1 yields at the crossing.
    assert first_yield(trace) == 1
    assert res.yielding[1] > res.yielding[0]
    assert res.execution_time > blind.execution_time
    assert res.conflict_proportion > 0.0


def test_yielding_is_the_retreats_and_waits_and_the_way_back_is_busy():
    # The PyBullet executor's definition: a yielding arm's backing off and waiting count, its way
    # back to where it was going is busy (an arm that took no detour yields exactly its retreats
    # and waits).
    checked = way_back = 0
    for seed in (3, 4, 6):  # instances where an arm gives way without a detour
        inst = random_instance(n=8, density=0.3, overlap=1.0, seed=seed, goal="ordered")
        plan = MchsPlanner(time_limit=5).solve(inst).plan
        res, trace = KinematicExecutor().run(inst, plan)
        assert res.success
        for k in (0, 1):
            segs = trace.segments[k]
            way_back += sum(1 for s in segs if s[4] == "reapproach" and s[2] != s[3] and s[5] == "busy")
            assert not any(s[4] == "reapproach" and s[5] != "busy" for s in segs)
            if any(s[4] == "detour" for s in segs):
                continue
            waits = sum(s[1] - s[0] for s in segs if s[4] in ("retreat", "yield-wait"))
            assert res.yielding[k] == pytest.approx(waits, abs=1e-9)
            checked += waits > 0
    assert checked >= 2 and way_back >= 2


def test_an_arm_coming_back_from_giving_way_has_the_priority_of_a_motion_begun_then(monkeypatch):
    # A yielding PyBullet arm replans its move from where it gave way, a move that starts then; the
    # kinematic executor dates the way back the same, so an arm that set off while the other waited
    # keeps going against it (the way back does not keep the date of the action it set off for).
    seen = []
    resolve = kinematic._Simulation._resolve

    def recording(sim, arm, ph, t):
        out = resolve(sim, arm, ph, t)
        if ph.kind == "reapproach":
            other = sim.arms[1 - arm.k]
            seen.append((t, arm.motion_begin, other.motion_begin, out is None))
        return out

    monkeypatch.setattr(kinematic._Simulation, "_resolve", recording)
    ex = KinematicExecutor(fc=UR5E_TIMING, resume_time=0.2)
    for seed in (3, 4, 6):
        inst = random_instance(n=8, density=0.3, overlap=1.0, seed=seed, goal="ordered")
        assert ex.execute(inst, MchsPlanner(time_limit=5).solve(inst).plan).success
    assert len(seen) >= 5
    # Its date is when it came back: the start of its resume dwell, 0.2 s before the way back.
    assert all(t - 0.2 - 1e-9 <= begun <= t + 1e-9 for t, begun, _, _ in seen)
    # And some way back gave way to an arm whose motion began before it came back.
    assert any(gave and other < begun for _, begun, other, gave in seen)


def test_an_arm_with_no_clear_retreat_waits_where_it_is():
    # rho = 0.5, D = 0.3, n = 12, seed 5, Split, UR5e timing and conflict parameters: at t = 13.5 s
    # an arm must give way where every retreat, the rest point included, passes the other arm. It
    # waits where it is for the other arm's phase to end (driving to rest through the other arm, the
    # two would then give way to each other in turn until the execution stalled).
    inst = random_instance(n=12, density=0.3, overlap=0.5, seed=5, goal="ordered")
    plan = SplitPlanner(time_limit=10).solve(inst).plan
    res = KinematicExecutor(fc=UR5E_TIMING, **UR5E_CONFLICTS).execute(inst, plan)
    assert res.meta["unresolved_conflicts"] >= 1  # the case of no clear retreat did arise
    assert res.success and res.meta["contact_time"] == 0.0, res.message


def test_an_arm_with_no_way_out_past_the_other_is_let_out():
    # rho = 1, D = 0.3, n = 10, seed 18, MCHS, UR5e timing and conflict parameters: at t = 11.1 s
    # arm 1 holds its object above its goal, waiting for arm 0 to lift the object beside it, and
    # arm 0 coming for that pick finds arm 1 in the way. No retreat of arm 1 gets out past arm 0
    # where arm 0 is (every way to rest or aside sweeps through it), and arm 0 holding its pose
    # clears arm 1: the two gave way to each other in turn until the execution stalled. Arm 0 now
    # backs off to where arm 1 can get out, and both finish.
    inst = random_instance(n=10, density=0.3, overlap=1.0, seed=18, goal="ordered")
    plan = MchsPlanner(time_limit=10).solve(inst).plan
    res = KinematicExecutor(fc=UR5E_TIMING, **UR5E_CONFLICTS).execute(inst, plan)
    assert res.success and res.meta["contact_time"] == 0.0, res.message
    assert res.max_pose_error == 0.0  # every object placed


def test_the_audit_applies_the_handoff_exemption_of_the_checks():
    # rho = 0.5, D = 0.4, n = 10, seed 0, Split, UR5e timing: two arms pass the handoff point, one
    # just inside the exemption's radius at every check sample and just outside it at an audit
    # sample (the audit samples multiples of dt from 0, the checks from each motion's start).
    inst = random_instance(n=10, density=0.4, overlap=0.5, seed=0, goal="ordered")
    plan = SplitPlanner(time_limit=20).solve(inst).plan
    res = KinematicExecutor(fc=UR5E_TIMING).execute(inst, plan)
    assert res.success and res.meta["contact_time"] == 0.0, res.message


def test_the_arm_whose_motion_began_earlier_keeps_priority():
    # Arm 1 sets off at t = 0 for a far pick; arm 0 first makes a short move and sets off for its
    # second action (bottom right) at 1.17 s, across arm 1's path: arm 0, despite being arm 0, yields
    # (it waits, then takes a detour).
    inst = Instance(
        0.6,
        0.6,
        0.04,
        strip_reach(0.6, 1.0),
        [[0.1, 0.5], [0.1, 0.1], [0.5, 0.1]],
        [[0.1, 0.4], [0.5, 0.5], [0.1, 0.25]],
    ).checked()
    plan = Plan(
        "steps",
        (
            Action(0, (0,), (0.1, 0.5), (0.1, 0.4), 0, 1),
            Action(1, (1,), (0.1, 0.1), (0.5, 0.5), 0, 1),
            Action(2, (0,), (0.5, 0.1), (0.1, 0.25), 1, 2),
        ),
    )
    fc = FCParams(speed=0.5, t_grasp=0.2, t_release=0.2, t_handoff=0.2)
    res, trace = KinematicExecutor(fc=fc).run(inst, plan)
    assert res.success and res.meta["contact_time"] == 0.0
    assert res.n_yields >= 1 and first_yield(trace) == 0
    assert res.yielding[0] > 0.0 and res.yielding[1] == 0.0
    assert res.n_detours >= 1 and any(s[4] == "detour" for s in trace.segments[0])
    assert KinematicExecutor(fc=fc, conflicts=False).execute(inst, plan).meta["contact_time"] > 0


def test_clearance_geometry():
    # Two collinear arms 0.2 apart tip to tip with 0.05 tools: a 0.1 gap; crossing arms overlap.
    assert arm_clearance((0, 0), np.array([0.4, 0.0]), (1, 0), np.array([0.6, 0.0]), 0.05, 0.05) == pytest.approx(0.1)
    assert arm_clearance((0, 0), np.array([0.6, 0.6]), (1, 0), np.array([0.0, 0.6]), 0.02, 0.02) < 0
    # Parallel arms 0.3 apart in y: the links set the gap.
    gap = arm_clearance((0, 0), np.array([0.5, 0.0]), (1, 0.3), np.array([0.5, 0.3]), 0.05, 0.05)
    assert gap == pytest.approx(0.2)


# -- refusal and parameters -----------------------------------------------------------------------
def test_an_invalid_plan_is_refused_with_the_validators_message():
    inst, plan = crossing()
    bad = Plan("steps", (plan.actions[0],))  # object 1 never reaches its goal
    summary = validate_plan(inst, bad).summary()
    with pytest.raises(PlanRefused) as err:
        KinematicExecutor().execute(inst, bad)
    assert summary in str(err.value)


def test_bad_parameters_and_names():
    with pytest.raises(ExecutorError, match="dt"):
        KinematicExecutor(dt=0)
    with pytest.raises(ExecutorError, match="unknown executor 'nope'"):
        get_executor("nope")
    assert "kinematic" in executor_names() and get_executor("kinematic") is KinematicExecutor


def test_result_columns_are_the_schemas_execution_columns():
    res = KinematicExecutor().execute(*crossing())
    cols = result_columns(res)
    assert set(cols) == set(RESULT_COLUMNS) and set(RESULT_COLUMNS) <= set(RESULT_SCHEMA.names)
    assert cols["exec_time"] == res.execution_time and cols["n_yields"] == res.n_yields


# -- the run -----------------------------------------------------------------------------------------
def test_executor_none_leaves_the_execution_columns_null(compose_cfg, tmp_path):
    row = run_job(compose_cfg("instance.n=6", "planner=greedy"), tmp_path)
    assert all(row[c] is None for c in RESULT_COLUMNS)


def test_kinematic_run_writes_execution_figures_and_a_gif(compose_cfg, tmp_path):
    cfg = compose_cfg(
        "instance.n=6", "planner=greedy", "executor=kinematic", "executor.video=run.gif", "executor.video_frames=5"
    )
    executor = build(cfg.executor, "executor")
    assert isinstance(executor, KinematicExecutor) and executor.fc == build(cfg.fc, "fc")
    row = run_job(cfg, tmp_path)
    assert row["executor"] == "kinematic" and row["exec_success"] is True
    assert row["exec_time"] >= row["fc_makespan"] - 1e-9
    with Image.open(tmp_path / "run.gif") as gif:
        assert gif.format == "GIF" and gif.n_frames == 5
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".run.gif")]  # no temporary left


def test_cli_kinematic_adds_execution_figures_to_the_row(cli, tmp_path):
    proc, out = cli(tmp_path, "planner=greedy", "executor=kinematic", "instance.n=10")
    assert proc.returncode == 0, proc.stderr
    assert "kinematic" in proc.stdout and "conflict" in proc.stdout
    df = pd.read_parquet(out / "result.parquet")
    assert list(df.columns) == RESULT_SCHEMA.names
    row = df.iloc[0]
    assert bool(row.exec_success) and row.exec_time >= row.fc_makespan - 1e-9
    assert 0.0 <= row.conflict_proportion < 0.5 and row.max_pose_error == 0.0
    assert row.exec_busy0 + row.exec_yield0 + row.exec_idle0 == pytest.approx(row.exec_time)
    assert json.loads(row.config)["executor"]["conflicts"] is True


def test_planner_file_executes_a_plan_made_elsewhere(compose_cfg, tmp_path):
    inst = random_instance(n=6, density=0.3, overlap=0.5, seed=4)
    plan = GreedyPlanner(time_limit=20).solve(inst).plan
    save_instance(inst, tmp_path / "inst.json")
    save_plan(plan, tmp_path / "plan.json")
    cfg = compose_cfg(
        "instance=file",
        f"instance.path={tmp_path / 'inst.json'}",
        "planner=file",
        f"plan.path={tmp_path / 'plan.json'}",
        "executor=kinematic",
    )
    out = tmp_path / "job"
    row = run_job(cfg, out)
    assert row["planner"] == "file" and row["status"] == "success" and row["exec_success"] is True
    assert row["fc_makespan"] == fc_makespan(inst, plan)
    assert load_plan(out / "plan.json").actions == plan.actions


def test_cli_refuses_a_plan_invalid_for_its_instance(cli, tmp_path):
    inst, plan = crossing()
    save_instance(inst, tmp_path / "inst.json")
    bad = Plan("steps", (plan.actions[0],))
    save_plan(bad, tmp_path / "bad.json")
    proc, out = cli(
        tmp_path, "instance=file", "instance.path=inst.json", "planner=file", "plan.path=bad.json", "executor=kinematic"
    )
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in proc.stderr
    assert validate_plan(inst, bad).summary() in lines[0]
    written = {p.name for p in out.iterdir()} if out.exists() else set()
    assert not written & {"instance.json", "plan.json", "result.parquet", "run.gif"}


def test_planner_file_without_a_path_is_a_clean_error(cli, tmp_path):
    proc, out = cli(tmp_path, "planner=file")
    assert proc.returncode == 2 and "plan.path" in proc.stderr


# -- the animation without the CLI --------------------------------------------------------------------
def test_the_animation_shows_both_arm_bases_wherever_the_arms_stand():
    from cdar.viz.animate import view_extent

    for inst in (
        random_instance(n=6, density=0.3, overlap=0.5, seed=1),  # beside the left and right edges
        random_instance(n=6, density=0.3, overlap=1.0, seed=1, width=0.9, height=0.6),  # the long edges
    ):
        _, trace = KinematicExecutor().run(inst, MchsPlanner(time_limit=10).solve(inst).plan)
        x0, x1, y0, y1 = view_extent(trace)
        assert x0 < 0 < inst.width < x1 and y0 < 0 < inst.height < y1
        for bx, by in trace.bases:
            assert x0 + trace.arm_radius <= bx <= x1 - trace.arm_radius
            assert y0 + trace.arm_radius <= by <= y1 - trace.arm_radius


def test_animate_plan_writes_a_gif_with_several_frames(tmp_path):
    inst, plan = crossing()
    res = animate_plan(inst, plan, tmp_path / "x" / "crossing.gif", frames=6, fps=5)
    assert res.success and res.n_yields >= 1
    with Image.open(tmp_path / "x" / "crossing.gif") as gif:
        assert gif.n_frames == 6
        frames = []
        for j in (0, 3):
            gif.seek(j)
            frames.append(np.asarray(gif.convert("RGB"), dtype=int))
    assert np.abs(frames[0] - frames[1]).sum() > 0  # the picture moves


def test_an_empty_plan_and_a_stall_are_results_not_hangs():
    inst = Instance(0.6, 0.6, 0.04, strip_reach(0.6, 1.0), [[0.15, 0.15]], [[0.15, 0.15]]).checked()
    res = KinematicExecutor().execute(inst, Plan("steps", ()))
    assert res.success and res.execution_time == 0.0 and res.conflict_proportion == 0.0
    assert res.idle == (0.0, 0.0) and res.pose_errors == (0.0,)
    stalled = KinematicExecutor(max_events=3).execute(*crossing())
    assert not stalled.success and "stalled" in stalled.message
    assert stalled.max_pose_error > 0  # objects left where they were


def test_arms_trapped_just_outside_the_clearance_get_out_without_touching():
    # split's plan of this instance brings both arms, each holding an object, 1.5 mm outside the
    # clearance of each other at t = 9.84 s, where every retreat of either comes closer first; and
    # MCHS's of the second leaves both arms waiting for each other at one instant. Each used to give
    # way to the other in turn until the event cap.
    cases = [(random_instance(n=4, density=0.2, overlap=0.5, seed=0), SplitPlanner(time_limit=10))]
    cases.append((random_instance(n=25, density=0.3, overlap=1.0, seed=2), MchsPlanner(time_limit=30)))
    for inst, planner in cases:
        plan = planner.solve(inst).plan
        res = KinematicExecutor().execute(inst, plan)
        assert res.success and res.meta["contact_time"] == 0.0, res.message
        assert res.n_yields < 2 * kinematic.MAX_EVENTS_AT_AN_INSTANT


def test_arms_that_give_way_to_each_other_at_one_instant_without_end_stop_there(monkeypatch):
    monkeypatch.setattr(kinematic, "MAX_EVENTS_AT_AN_INSTANT", 1)  # two arms starting at t = 0 exceed it
    res = KinematicExecutor().execute(*crossing())
    assert not res.success and "t=0.00 s: the arms give way to each other" in res.message
