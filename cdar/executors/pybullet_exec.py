"""``executor=pybullet``: a plan carried out by two UR5e arms in a PyBullet simulation.

The scene (world frame: the table top is ``z = 0``, the table spans
``x in [0, W]``, ``y in [0, H]``, as in the instance):

* two UR5e arms (:mod:`cdar.executors.ur5e`) on
  :data:`~cdar.model.BASE_HEIGHT` (0.1 m) pedestals
  :data:`~cdar.model.BASE_OFFSET` (0.17 m) outside the table, where
  :func:`cdar.model.arm_mounts` stands them (the one placement the
  kinematic executor and the FC model use too): beside the left and right
  edges at mid height (paper, Fig. 1; for rho = 1 on the 0.6 x 0.6 table,
  Fig. 10) wherever the UR5e reaches its whole strip from there (on the
  0.9 x 0.6 table: rho <= 0.55), else beside the front and back edges at
  the middle of each strip (rho up to 1 on the 0.9 x 0.6 table). With the
  tool pointing down and the elbow up, IK reaches every object centre of
  either strip at grasp and carry height (``tests/test_pybullet.py``
  checks rho = 0, 0.25, 0.5, 0.75, 1); a target the arm cannot reach (a
  larger table) ends the execution as failed, with the IK residual in the
  message. Each arm rests with its tool turned aside along its edge, off
  the table (:data:`REST_OFFSET` from its base axis, :data:`REST_HEIGHT`
  up);
* each object a dynamic cylinder (the instance's radius, ``object_height``
  tall, ``object_mass``), upright at its start pose; the table collides as a
  plane and objects still for 0.1 s are put to sleep (they wake on contact),
  which makes the simulation fast; an object pushed beyond the table's edges
  is reported, not dropped;
* the arms are driven kinematically (joint positions reset every physics step
  along time-parametrised joint paths), the objects by physics; the wrist and
  the suction tool do not collide with objects (they touch tops by design),
  the other links do.

Actions, each arm in the order of the plan's FC timeline (:func:`cdar.timing.fc_timeline`),
each started as soon as its precedences allow (an object's previous action
placed it; a place waits until every object that must vacate its target has
been lifted; a handoff's exchange waits for both arms):

* pick: above the object at :data:`CARRY_HEIGHT`, straight down to its top
  (the object's *current* pose: the arm sees where it is; an object more than
  :data:`PICK_SLACK` or ``r/2`` from where the plan picks it fails the
  execution, naming what touched it), ``grip_time``, then the grasp holds it
  rigidly (its pose relative to the tool is kept every physics step, as a
  suction cup holds it: a grasp on a constraint let the object lag and tilt
  and push a neighbour it was set down a fraction of a millimetre from),
  straight up;
* place: above the target, down until the object's bottom is 2 mm above the
  table, release, up;
* handoff: the giver carries the object to the FC model's handoff point
  raised to :data:`HANDOFF_HEIGHT`; the receiver grasps its top beside the
  giver's tool (handoff grasps are ``r/2`` off centre, each towards the side
  its arm rests on, so the two tools fit on one top; other grasps are
  centred); ``grip_time`` later the giver lets go.

Motion: straight tool-point lines sampled every 5 cm (every 2 cm for descents
and ascents, near the objects), IK at each point (damped
least squares seeded from the previous one, :func:`cdar.executors.ur5e.ik`,
elbow up, constant tool heading, residual checked against ``ik_tolerance``),
joint-space interpolation between them, timed so that no joint exceeds the
UR5e's 180 deg/s and the tool point stays under ``tcp_speed``. Moves to and
from the rest pose are joint-space moves (a straight line could pass the base
axis, where the tool cannot point down).

Conflicts: every ``check_every`` steps the two arms' configurations now and
at three instants of the next ``lookahead`` seconds are placed in a second
(collision-only) PyBullet world, with a stand-in for each object an arm holds,
and ``getClosestPoints`` reports link (or held object) pairs closer than
``safety_margin``. Priority: an arm gripping cannot move; of two
moving arms the one whose current motion began earlier keeps going (ties:
arm 0); an arm waiting for a precedence gives way to a moving one (and a
yielding arm blocked by a waiting one swaps roles with it, so the two never
wait for each other). The other arm yields: it backs off towards its rest
pose (straight up instead, when the way to rest would close the gap) or waits
there, until its next motion is clear by 1.5 margins, then resumes via its
carry height (a giver yielding from the handoff pose takes the object along:
the receiver's exchange waits until it is back). The arm with priority stops
short of driving into a yielding arm that has not got out of the way yet
(that wait counts as yielding too); stopped so for :data:`STALL` seconds
(every way back of the yielding arm closes the gap), it gives way instead.
During a handoff's approach and exchange, and for up to :data:`SEPARATION`
seconds while the two arms move off it, the pair is not checked (the wrists
are meant to be side by side there). No detours are attempted (``n_detours``
is 0). ``meta["yields"]`` records each yield (when, which arm, both arms'
priority keys); ``meta["arm_contact_time"]`` is the checked time in which the
arms actually overlapped.

Result: simulated time until both arms are back at rest; per arm busy
(moving, gripping, handing over), yielding and idle time; each object's final
horizontal distance to its goal; success = every error <= ``tolerance``
(5 mm) and no object knocked over (tilted > 10 deg), lifted off or off the
table. A simulated-time limit (default: 3 x the FC makespan + 60 s) and a
wall-time limit turn a stuck execution into a failed one. ``meta["op_log"]``
lists every finished move and grip (what ``benchmarks/calibrate_executors.py``
measures). ``meta["touches"]`` lists every contact of an arm link or a held
object with a resting object (:mod:`cdar.executors.pybullet_sim.contacts`:
which object, what touched it, during which action and op, when, how deep),
and a failure's message names what touched the object that failed it.

``video=PATH`` renders ``video_fps`` frames per simulated second with
PyBullet's TinyRenderer (works headless) and writes the video atomically (by
default 640 x 480 at 10 frames per second: on the 2-core x86_64 machine a
13 s execution of 10 objects rendered in 10 s, 1.9 MB as a GIF, against 2 s
at 320 x 240 and 4 fps). ``storyboard=PATH`` writes a PNG of ``storyboard_frames`` of those
frames, evenly spaced from the start to the end, each with its clock and the goals marked;
``gui=true`` opens PyBullet's window and runs no faster than real time.

Example
-------
>>> from cdar.model import Instance, strip_reach
>>> from cdar.plan import Action, Plan
>>> inst = Instance(0.9, 0.6, 0.04, strip_reach(0.9, 0.5), [[0.2, 0.2]], [[0.3, 0.4]])
>>> res = PybulletExecutor().execute(inst, Plan("steps", (Action(0, (0,), (0.2, 0.2), (0.3, 0.4), 0, 1),)))
>>> res.success, res.pose_errors[0] < 0.005
(True, True)
"""

from __future__ import annotations

import math
import time
from typing import Any, Optional

from cdar.executors import ur5e
from cdar.executors.base import ExecutionResult, Executor, PlanRefused, register
from cdar.executors.pybullet_sim.sim import _Sim
from cdar.executors.pybullet_sim.state import (  # noqa: F401  (the cell's constants and parts, reached from here)
    CARRY_HEIGHT,
    HANDOFF_HEIGHT,
    REST_HEIGHT,
    REST_OFFSET,
    ExecutorConfigError,
    _Abort,
    _Arm,
    _Op,
)
from cdar.executors.pybullet_sim.video import write_storyboard, write_video
from cdar.model import Instance
from cdar.plan import Plan
from cdar.timing import FCParams


@register
class PybulletExecutor(Executor):
    """Two UR5e arms in PyBullet; see the module docstring for the scene and the rules."""

    name = "pybullet"

    def __init__(
        self,
        fc: Any = None,
        gui: bool = False,
        video: Optional[str] = None,
        video_fps: float = 10.0,
        video_width: int = 640,
        video_height: int = 480,
        storyboard: Optional[str] = None,
        storyboard_frames: int = 8,
        object_height: float = 0.06,
        object_mass: float = 0.1,
        tolerance: float = 0.005,
        physics_dt: float = 1.0 / 240.0,
        solver_iterations: int = 10,
        grip_time: float = 0.3,
        tcp_speed: float = ur5e.TCP_SPEED,
        joint_speed_deg: float = 180.0,
        check_every: int = 6,
        lookahead: float = 0.3,
        safety_margin: float = 0.03,
        ik_tolerance: float = 1e-3,
        time_limit: Optional[float] = None,
        wall_limit: float = 600.0,
    ):
        if isinstance(fc, FCParams) or fc is None:
            self.fc = fc or FCParams()
        else:
            self.fc = FCParams(
                **{k: (tuple(v) if isinstance(v, list) else v) for k, v in dict(fc).items() if k != "_target_"}
            )
        self.gui, self.video = bool(gui), video
        self.storyboard, self.storyboard_frames = storyboard, int(storyboard_frames)
        if self.storyboard_frames < 1:
            raise ExecutorConfigError(f"pybullet executor: storyboard_frames = {storyboard_frames!r} must be >= 1")
        self.video_fps, self.video_size = float(video_fps), (int(video_width), int(video_height))
        self.object_height, self.object_mass = float(object_height), float(object_mass)
        self.tolerance = float(tolerance)
        self.dt, self.solver_iterations = float(physics_dt), int(solver_iterations)
        self.grip_time, self.tcp_speed = float(grip_time), float(tcp_speed)
        self.joint_speed = math.radians(float(joint_speed_deg))
        self.check_every, self.lookahead, self.margin = int(check_every), float(lookahead), float(safety_margin)
        self.ik_tolerance = float(ik_tolerance)
        self.time_limit, self.wall_limit = time_limit, float(wall_limit)
        for nm in (
            "object_height",
            "object_mass",
            "tolerance",
            "dt",
            "grip_time",
            "tcp_speed",
            "joint_speed",
            "ik_tolerance",
            "wall_limit",
            "check_every",
            "lookahead",
            "margin",
            "video_fps",
            "solver_iterations",
        ):
            if not getattr(self, nm) > 0:
                raise ExecutorConfigError(f"pybullet executor: {nm} = {getattr(self, nm)!r} must be > 0")
        if time_limit is not None and not float(time_limit) > 0:
            raise ExecutorConfigError(f"pybullet executor: time_limit = {time_limit!r} must be > 0 (or null)")
        if min(self.video_size) < 16:
            raise ExecutorConfigError(f"pybullet executor: video size {self.video_size} must be at least 16 x 16")

    # -- the public entry ---------------------------------------------------------------
    def execute(self, instance: Instance, plan: Plan) -> ExecutionResult:
        """Validate ``plan`` (else :class:`PlanRefused`), then run it in PyBullet; see the module docstring."""
        from cdar.validate import validate_plan

        report = validate_plan(instance, plan)
        if not report.ok:
            raise PlanRefused(f"plan refused: {report.summary()}")
        wall0 = time.perf_counter()
        sim = _Sim(self, instance, plan)
        try:
            try:
                sim.build()
                sim.run()
                message = ""
            except _Abort as exc:
                message = str(exc)
            except sim.p.error as exc:  # e.g. the GUI window closed by the user mid-run
                message = f"PyBullet stopped: {exc}"
            res = sim.result(message, time.perf_counter() - wall0)
        finally:
            sim.close()
        if self.video and sim.frames:
            write_video(self.video, sim.frames, self.video_fps)
        if self.storyboard and sim.frames:
            write_storyboard(self.storyboard, sim.frames, self.video_fps, self.storyboard_frames)
        return res
