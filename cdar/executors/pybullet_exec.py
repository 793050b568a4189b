"""``executor=pybullet``: a plan carried out by two UR5e arms in a PyBullet simulation.

The scene (world frame: the table top is ``z = 0``, the table spans
``x in [0, W]``, ``y in [0, H]``, as in the instance):

* two UR5e arms (:mod:`cdar.executors.ur5e`) on ``base_height`` (0.1 m)
  pedestals beside the left and right table edges at mid height (paper,
  Fig. 1; for rho = 1 the same on the 0.6 x 0.6 table, Fig. 10),
  ``base_offset`` (0.17 m) outside the edge. Placement check (the reach
  study in ``benchmarks/README.md``): with the tool pointing down and the
  elbow up, IK reaches every centre of arm 0's strip ``x <= 0.70`` of the
  0.9 x 0.6 table (so rho <= 0.55) and the whole 0.6 x 0.6 table, at grasp
  and carry height; a target the arm cannot reach (e.g. rho = 0.75 on the
  0.9 m table) ends the execution as failed, with the IK residual in the
  message. Each arm rests with its tool turned aside, off the table
  (:data:`REST_OFFSET` from its base axis, :data:`REST_HEIGHT` up);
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
  execution), ``grip_time``, a fixed constraint attaches it, straight up;
* place: above the target, down until the object's bottom is 2 mm above the
  table, release, up;
* handoff: the giver carries the object to the FC model's handoff point
  raised to :data:`HANDOFF_HEIGHT`; the receiver grasps its top beside the
  giver's tool (handoff grasps are ``r/2`` off centre, arm 0 towards y = 0,
  arm 1 towards y = H, so the two tools fit on one top; other grasps are
  centred); ``grip_time`` later the giver lets go.

Motion: straight tool-point lines sampled every 5 cm, IK at each point (damped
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
(that wait counts as yielding too).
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
lists every finished move and grip (what ``benchmarks/calibrate_ur5e.py``
measures).

``video=PATH`` renders ``video_fps`` frames per simulated second with
PyBullet's TinyRenderer (works headless) and writes a GIF atomically;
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

import io
import math
import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Sequence

import numpy as np

from cdar.errors import CdarError
from cdar.executors import ur5e
from cdar.executors.base import ExecutionResult, Executor, PlanRefused, register
from cdar.model import Instance
from cdar.plan import Plan
from cdar.timing import FCParams, fc_timeline, plan_orders

#: Tool-point height above the table for carrying (m): a carried object's bottom clears the others'
#: tops by 3 cm at the default object height (at 1 cm, objects lagging in the grasp clipped neighbours).
CARRY_HEIGHT = 0.15
#: Tool-point height of the rest poses and the handoff pose (m).
REST_HEIGHT = 0.3
HANDOFF_HEIGHT = 0.25
#: Horizontal distance of the rest tool point from the base axis, sideways (m).
REST_OFFSET = 0.25
#: Longest time after an exchange in which the two arms move off without conflict checks (s).
SEPARATION = 1.0
#: How far an object may lie from where the plan picks it before the pick is called off (m).
PICK_SLACK = 0.02
#: Every so many physics steps, objects slower than STILL_SPEED (m/s; 10x that in rad/s) are put to sleep.
SLEEP_EVERY, STILL_SPEED = 24, 0.002
#: Spacing of the Cartesian waypoints of a straight move (m).
WAYPOINT_SPACING = 0.05


class ExecutorConfigError(CdarError):
    """Executor settings that make no sense (a non-positive duration, tolerance, speed...)."""


class _Abort(Exception):
    """An execution that cannot go on (unreachable target, time limit): becomes a failed result."""


@dataclass
class _Op:
    """One step of an arm's script."""

    kind: str  # "move", "wait", "grip"
    action: Optional[int]
    label: str  # travel, carry, descend, ascend, return, wait, hold, pick, place, exchange
    target: Optional[Callable[[], np.ndarray]] = None  # move: world tool point (computed at start)
    ready: Optional[Callable[[], bool]] = None  # wait: condition
    on_done: Optional[Callable[[], None]] = None  # grip/move: effect at the end
    duration: float = 0.0  # grip
    low: bool = False  # move ends (or starts) low, near the objects


@dataclass
class _Arm:
    k: int
    body: int
    ghost: int
    base_pos: np.ndarray
    base_yaw: float
    ops: list = field(default_factory=list)
    q: np.ndarray = field(default_factory=lambda: np.zeros(6))
    path: Optional[np.ndarray] = None  # (m, 6) joint waypoints of the current move
    times: Optional[np.ndarray] = None  # (m,) cumulative times along it
    t_move: float = 0.0  # time into the current move
    move_start: float = 0.0  # when the current motion began (priority)
    grip_left: float = 0.0
    started: bool = False
    yielding: bool = False
    resume_high: bool = False  # after a yield: go back to carry height above the target first
    q_rest: Optional[np.ndarray] = None
    retreat_to: Optional[np.ndarray] = None  # yielding: joints straight up, when rest-wards closes the gap
    tool_q: Optional[np.ndarray] = None  # the joints of the last tool point computed, and the point
    tool_at: Optional[np.ndarray] = None
    ghost_object: int = -1  # the held object's stand-in in the collision-check world
    ghost_q: Optional[np.ndarray] = None  # the joints last sent to the collision-check world
    paused: bool = False  # safety stop until the next conflict check
    retreat_up: Optional[np.ndarray] = None  # yielding from low: the joints straight above first
    op_t0: float = 0.0  # when the current op started, and where the tool was
    op_p0: Optional[np.ndarray] = None
    wait_pos: Optional[np.ndarray] = None  # where the last move ended (a wait resumes from there)
    holding: Optional[int] = None  # object index
    constraint: Optional[int] = None
    offset: np.ndarray = field(default_factory=lambda: np.zeros(2))  # held: tool xy - object xy
    busy: float = 0.0
    yield_time: float = 0.0
    idle: float = 0.0

    @property
    def op(self) -> Optional[_Op]:
        return self.ops[0] if self.ops else None


@register
class PybulletExecutor(Executor):
    """Two UR5e arms in PyBullet; see the module docstring for the scene and the rules."""

    name = "pybullet"

    def __init__(
        self,
        fc: Any = None,
        gui: bool = False,
        video: Optional[str] = None,
        video_fps: float = 4.0,
        video_width: int = 320,
        video_height: int = 240,
        object_height: float = 0.06,
        object_mass: float = 0.1,
        tolerance: float = 0.005,
        physics_dt: float = 1.0 / 240.0,
        solver_iterations: int = 10,
        base_offset: float = 0.17,
        base_height: float = 0.1,
        grip_time: float = 0.3,
        tcp_speed: float = ur5e.TCP_SPEED,
        joint_speed_deg: float = 180.0,
        check_every: int = 6,
        lookahead: float = 0.3,
        safety_margin: float = 0.03,
        ik_tolerance: float = 1e-3,
        time_limit: Optional[float] = None,
        wall_limit: float = 600.0,
        name: str = "pybullet",
    ):
        if isinstance(fc, FCParams) or fc is None:
            self.fc = fc or FCParams()
        else:
            self.fc = FCParams(
                **{k: (tuple(v) if isinstance(v, list) else v) for k, v in dict(fc).items() if k != "_target_"}
            )
        self.gui, self.video = bool(gui), video
        self.video_fps, self.video_size = float(video_fps), (int(video_width), int(video_height))
        self.object_height, self.object_mass = float(object_height), float(object_mass)
        self.tolerance = float(tolerance)
        self.dt, self.solver_iterations = float(physics_dt), int(solver_iterations)
        self.base_offset, self.base_height = float(base_offset), float(base_height)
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
            _write_gif(self.video, sim.frames, self.video_fps)
        return res


class _Sim:
    """One execution: the PyBullet worlds, the two arms' scripts and the clock."""

    def __init__(self, ex: PybulletExecutor, instance: Instance, plan: Plan):
        import pybullet as p

        self.p, self.ex, self.inst, self.plan = p, ex, instance, plan
        self.tl = fc_timeline(instance, plan, ex.fc)
        self.acts = plan.actions
        orders = plan_orders(instance, self.acts)
        self.prev_obj, self.vacates = orders.prev_obj, orders.vacates
        self.t = 0.0
        self.frames: list = []
        self.log: list = []  # finished moves and grips: (arm, label, action, t0, t1, tool at t0, tool at t1)
        self.n_yields = 0
        self.yield_log: list[dict] = []  # each yield: when, which arm, both arms' priority keys
        self.contact_time = 0.0
        self.separating: Optional[float] = None  # since when the arms leave a handoff, not yet a margin apart
        self.lifted: set[int] = set()
        self.placed: set[int] = set()
        self.at_hand: dict[int, set[int]] = {}
        self.exchanged: set[int] = set()
        if ex.gui and not os.environ.get("DISPLAY"):
            raise ExecutorConfigError(
                "pybullet executor: gui=true needs a display ($DISPLAY is not set); "
                "use video=PATH.gif to watch a headless run"
            )
        self.cid = p.connect(p.GUI if ex.gui else p.DIRECT)
        if self.cid < 0:
            raise ExecutorConfigError("pybullet executor: cannot open a PyBullet " + ("window" if ex.gui else "world"))
        self.gid = p.connect(p.DIRECT)  # collision-only world for the look-ahead checks
        self.objects: list[int] = []
        self.arms: list[_Arm] = []
        limit = ex.time_limit
        self.limit = float(limit) if limit is not None else 3.0 * self.tl.makespan + 60.0

    # -- scene ------------------------------------------------------------------------
    def build(self) -> None:
        p, ex, inst = self.p, self.ex, self.inst
        c = self.cid
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(fixedTimeStep=ex.dt, numSolverIterations=ex.solver_iterations, physicsClientId=c)
        W, H, r, h = inst.width, inst.height, inst.radius, ex.object_height
        # The table collides as a plane: resting cylinders on a box never fall asleep in Bullet
        # (measured: 0.39 ms a step for 20 of them, against 0.014 ms on a plane). An object
        # beyond the table's edges is caught by the final check instead of by falling.
        table = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        tvis = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[W / 2 + 0.05, H / 2 + 0.05, 0.02],
            visualFramePosition=[W / 2, H / 2, -0.02],
            rgbaColor=[0.85, 0.8, 0.7, 1],
            physicsClientId=c,
        )
        self.table = p.createMultiBody(0, table, tvis, [0, 0, 0], physicsClientId=c)
        shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h, physicsClientId=c)
        rng = np.random.default_rng(0)
        for x, y in inst.start:
            vis = p.createVisualShape(
                p.GEOM_CYLINDER,
                radius=r,
                length=h,
                rgbaColor=[*rng.uniform(0.15, 0.9, 3).tolist(), 1],
                physicsClientId=c,
            )
            b = p.createMultiBody(ex.object_mass, shape, vis, [float(x), float(y), h / 2], physicsClientId=c)
            # Resting objects may sleep (Bullet skips them until something touches them): most of
            # the table is still most of the time, and that is most of the simulation's cost.
            p.changeDynamics(
                b, -1, lateralFriction=0.6, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=c
            )
            self.objects.append(b)
        path = ur5e.urdf_path()
        for k in (0, 1):
            bx = -ex.base_offset if k == 0 else W + ex.base_offset
            yaw = math.pi if k == 0 else 0.0  # the DH arm stretches along -x of its base at q = 0
            pos = np.array([bx, H / 2, ex.base_height])
            orn = p.getQuaternionFromEuler([0, 0, yaw])
            body = p.loadURDF(path, pos.tolist(), orn, useFixedBase=True, physicsClientId=c)
            ghost = p.loadURDF(path, pos.tolist(), orn, useFixedBase=True, physicsClientId=self.gid)
            gshape = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h, physicsClientId=self.gid)
            ghost_object = p.createMultiBody(0, gshape, -1, [0, 0, -10], physicsClientId=self.gid)
            for b in self.objects:  # the wrist and the suction tool pass over and touch tops: no contacts
                for link in (4, 5, 6, 7):
                    p.setCollisionFilterPair(body, b, link, -1, 0, physicsClientId=c)
            self.arms.append(_Arm(k, body, ghost, pos, yaw, ghost_object=ghost_object))
            ped = p.createVisualShape(
                p.GEOM_CYLINDER,
                radius=0.08,
                length=ex.base_height + 0.02,
                rgbaColor=[0.2, 0.2, 0.25, 1],
                physicsClientId=c,
            )
            p.createMultiBody(0, -1, ped, [bx, H / 2, ex.base_height / 2 - 0.01], physicsClientId=c)
        # The arms are kinematic: no contacts between them in the physics world (conflicts are the
        # look-ahead checks' job).
        a0, a1 = self.arms[0].body, self.arms[1].body
        for i in range(-1, 8):
            for j in range(-1, 8):
                p.setCollisionFilterPair(a0, a1, i, j, 0, physicsClientId=c)
        fc = self.tl.fc
        for arm in self.arms:
            # Rest: the tool turned aside, off the table (arm 0 towards y = 0, arm 1 towards y = H),
            # REST_OFFSET from the base axis (the UR5e cannot point down within ~0.13 m of it).
            rest = arm.base_pos[:2] + np.array([0.0, -REST_OFFSET if arm.k == 0 else REST_OFFSET])
            rest = np.array([*rest, REST_HEIGHT])
            local = self._to_base(arm, rest)
            seed = np.array([math.atan2(-local[1], -local[0]), -2.0, 2.0, -1.57, -1.57, 0.0])
            arm.q_rest = self._ik(arm, rest, seed, "rest pose")
            arm.q = arm.q_rest.copy()
            self._set(arm.body, arm.q, c)
        self.hand = np.array([fc.handoff_point[0], fc.handoff_point[1]])
        for arm in self.arms:
            arm.ops = self._script(arm.k)

    def close(self) -> None:
        for cid in (self.cid, self.gid):
            try:
                self.p.disconnect(physicsClientId=cid)
            except Exception:  # already gone (a GUI window closed by the user)
                pass

    def _set(self, body: int, q: Sequence[float], cid: int) -> None:
        self.p.resetJointStatesMultiDof(body, range(6), [[float(v)] for v in q], physicsClientId=cid)

    def _to_base(self, arm: _Arm, point: np.ndarray) -> np.ndarray:
        d = point - arm.base_pos
        c, s = math.cos(arm.base_yaw), math.sin(arm.base_yaw)
        return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])

    def _tool(self, arm: _Arm, q: np.ndarray) -> np.ndarray:
        if q is arm.tool_q:  # joint arrays are replaced, never changed in place: the same q, the same point
            return arm.tool_at.copy()
        pt = ur5e.fk(q, ur5e.TOOL_LENGTH)[:3, 3]
        c, s = math.cos(arm.base_yaw), math.sin(arm.base_yaw)
        arm.tool_q, arm.tool_at = q, arm.base_pos + np.array([c * pt[0] - s * pt[1], s * pt[0] + c * pt[1], pt[2]])
        return arm.tool_at.copy()

    def _ik(self, arm: _Arm, point: np.ndarray, seed: np.ndarray, what: str) -> np.ndarray:
        local = self._to_base(arm, point)
        tol = self.ex.ik_tolerance / 10
        yaw = -arm.base_yaw  # the flange's x axis along world +x: the same heading all the time
        q, res = ur5e.ik(local, seed, tol=tol, yaw=yaw)
        if res > self.ex.ik_tolerance or not ur5e.elbow_up(q):
            # From a far seed the solver may land on the elbow-down branch (whose forearm sweeps the
            # table) or stall: start again from the elbow-up posture pointing at the target.
            turn = math.atan2(-local[1], -local[0])
            q2, res2 = ur5e.ik(local, [turn, -1.2, 2.0, -2.4, -1.57, seed[5]], tol=tol, iterations=1000, yaw=yaw)
            if res2 <= self.ex.ik_tolerance and ur5e.elbow_up(q2) or res2 < res:
                q, res = q2, res2
        if res > self.ex.ik_tolerance:
            raise _Abort(
                f"IK residual {res:.3f} m for arm {arm.k} at {what} "
                f"(target ({point[0]:.3f}, {point[1]:.3f}, {point[2]:.3f}))"
            )
        return q

    # -- scripts ----------------------------------------------------------------------
    def _obj_xy(self, i: int) -> np.ndarray:
        pos, _ = self.p.getBasePositionAndOrientation(self.objects[i], physicsClientId=self.cid)
        return np.array(pos[:2])

    def _side(self, k: int, i: int) -> np.ndarray:
        """Where arm ``k`` grasps the object of action ``i``, from the centre of its top.

        Centred, except in a handoff: there the two tools share one top, ``r/2`` off centre
        each, arm 0 towards y = 0 and arm 1 towards y = H (across the line between the
        bases, so that neither offset takes a tool nearer its own base, where reach ends).
        """
        if not self.acts[i].is_handoff:
            return np.zeros(2)
        return np.array([0.0, (-0.5 if k == 0 else 0.5) * self.inst.radius])

    def _script(self, k: int) -> list[_Op]:
        h, acts = self.ex.object_height, self.acts
        seq: list[int] = []
        for s in self.tl.segments[k]:
            if s.action is not None and (not seq or seq[-1] != s.action):
                seq.append(s.action)
        ops: list[_Op] = []
        arm = lambda: self.arms[k]  # noqa: E731  (the arms exist once the scripts run)

        def up(xy_fn, z):
            return lambda: np.array([*xy_fn(), z])

        for i in seq:
            a = acts[i]
            obj = a.object
            to = np.array(a.to, dtype=float)
            receiver = a.is_handoff and a.arms[1] == k
            if receiver:

                def grasp_at(obj: int = obj, i: int = i) -> np.ndarray:
                    return self._obj_xy(obj) + self._side(k, i)

                ops.append(
                    _Op(
                        "move",
                        i,
                        "travel",
                        target=up(lambda i=i: self.hand + self._side(k, i), HANDOFF_HEIGHT + h),
                        on_done=lambda i=i: self.at_hand.setdefault(i, set()).add(k),
                    )
                )
                ops.append(_Op("wait", i, "wait", ready=lambda i=i: a_giver_there(i)))
                ops.append(
                    _Op(
                        "move",
                        i,
                        "travel",
                        target=lambda obj=obj, grasp_at=grasp_at: np.array([*grasp_at(), self._obj_top(obj)]),
                    )
                )
                ops.append(
                    _Op(
                        "grip",
                        i,
                        "exchange",
                        duration=self.ex.grip_time,
                        on_done=lambda i=i, obj=obj: self._exchange(i, obj, k),
                    )
                )
            else:
                # Above where the plan picks (the object may not be there yet); the descent, after
                # the wait for it, aims at where it really is.
                ops.append(
                    _Op(
                        "move",
                        i,
                        "travel",
                        target=up(lambda i=i: np.asarray(acts[i].from_) + self._side(k, i), CARRY_HEIGHT),
                    )
                )
                if i in self.prev_obj:
                    ops.append(_Op("wait", i, "wait", ready=lambda d=self.prev_obj[i]: d in self.placed))
                ops.append(
                    _Op(
                        "move",
                        i,
                        "descend",
                        low=True,
                        target=lambda i=i: np.array([*(self._pick_xy(i) + self._side(k, i)), h]),
                    )
                )
                ops.append(
                    _Op("grip", i, "pick", duration=self.ex.grip_time, on_done=lambda obj=obj: self._attach(k, obj))
                )
                ops.append(
                    _Op(
                        "move",
                        i,
                        "ascend",
                        low=True,
                        target=lambda: np.array([*self._tool(arm(), arm().q)[:2], CARRY_HEIGHT]),
                        on_done=lambda i=i: self.lifted.add(i),
                    )
                )
                if a.is_handoff:
                    # The object's centre over the handoff point (the tool is off centre).
                    ops.append(_Op("move", i, "carry", target=up(lambda: self.hand + arm().offset, HANDOFF_HEIGHT + h)))
                    ops.append(_Op("wait", i, "hold", ready=lambda i=i: i in self.exchanged, on_done=None))
                    ops[-2].on_done = lambda i=i: self.at_hand.setdefault(i, set()).add(-1 - k)
                    continue
            # carry to the target and place
            ops.append(_Op("move", i, "carry", target=lambda to=to: np.array([*(to + arm().offset), CARRY_HEIGHT])))
            if self.vacates[i]:
                ops.append(
                    _Op("wait", i, "hold", ready=lambda ds=tuple(self.vacates[i]): all(d in self.lifted for d in ds))
                )
            ops.append(
                _Op("move", i, "descend", low=True, target=lambda to=to: np.array([*(to + arm().offset), h + 0.002]))
            )
            ops.append(_Op("grip", i, "place", duration=self.ex.grip_time, on_done=lambda i=i: self._release(k, i)))
            ops.append(
                _Op(
                    "move",
                    i,
                    "ascend",
                    low=True,
                    target=lambda: np.array([*self._tool(arm(), arm().q)[:2], CARRY_HEIGHT]),
                )
            )

        def a_giver_there(i: int) -> bool:
            return any(m < 0 for m in self.at_hand.get(i, ()))

        if seq:
            rest = self._tool(self.arms[k], self.arms[k].q_rest)
            ops.append(_Op("move", None, "return", target=lambda rest=rest: rest))
        return ops

    def _pick_xy(self, i: int) -> np.ndarray:
        """Where the object of action ``i`` is now; a failed execution if it is not where the plan left it."""
        a = self.acts[i]
        xy = self._obj_xy(a.object)
        off = float(np.hypot(*(xy - np.asarray(a.from_))))
        if off > max(PICK_SLACK, self.inst.radius / 2):
            raise _Abort(
                f"object {a.object} is {off * 1000:.0f} mm from ({a.from_[0]:g}, {a.from_[1]:g}), "
                f"where action {i} picks it (pushed by an arm or another object)"
            )
        return xy

    def _obj_top(self, obj: int) -> float:
        pos, _ = self.p.getBasePositionAndOrientation(self.objects[obj], physicsClientId=self.cid)
        return float(pos[2]) + self.ex.object_height / 2

    # -- grasping -------------------------------------------------------------------------
    def _attach(self, k: int, obj: int) -> None:
        p, arm = self.p, self.arms[k]
        tool = self._tool(arm, arm.q)
        p.changeDynamics(self.objects[obj], -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=self.cid)
        pos, orn = p.getBasePositionAndOrientation(self.objects[obj], physicsClientId=self.cid)
        ls = p.getLinkState(arm.body, 7, computeForwardKinematics=True, physicsClientId=self.cid)
        inv_pos, inv_orn = p.invertTransform(
            ls[0], ls[1]
        )  # constraint frames are relative to the link's centre of mass
        rel_pos, rel_orn = p.multiplyTransforms(inv_pos, inv_orn, pos, orn)
        arm.constraint = p.createConstraint(
            arm.body,
            7,
            self.objects[obj],
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            rel_pos,
            [0, 0, 0],
            rel_orn,
            physicsClientId=self.cid,
        )
        p.changeConstraint(arm.constraint, maxForce=200, physicsClientId=self.cid)
        arm.holding = obj
        arm.offset = tool[:2] - np.array(pos[:2])

    def _detach(self, k: int) -> None:
        arm = self.arms[k]
        if arm.constraint is not None:
            self.p.removeConstraint(arm.constraint, physicsClientId=self.cid)
        arm.constraint, arm.holding = None, None

    def _release(self, k: int, i: int) -> None:
        self._detach(k)
        self.placed.add(i)

    def _exchange(self, i: int, obj: int, k: int) -> None:
        giver = self.acts[i].arms[0]
        self._attach(k, obj)
        self._detach(giver)
        self.exchanged.add(i)

    # -- motion -----------------------------------------------------------------------------
    def _plan_move(self, arm: _Arm, target: np.ndarray, label: str, via_high: bool = False) -> None:
        """Joint path and times of a straight tool-point line from where ``arm`` is to ``target``."""
        start = self._tool(arm, arm.q)
        W = self.inst.width
        if not (0.0 <= start[0] <= W and 0.0 <= target[0] <= W):
            # To or from the rest pose beside the table: a joint-space move (a straight line could pass
            # the base axis, where the tool cannot point down); both ends are above carry height.
            what = f"{label} of action {arm.op.action}" if arm.op and arm.op.action is not None else label
            if via_high and target[2] < CARRY_HEIGHT:
                above = np.array([target[0], target[1], CARRY_HEIGHT])
                q1 = self._ik(arm, above, arm.q, what)
                q2 = self._ik(arm, target, q1, what)
                self._set_path(arm, np.array([arm.q, q1, q2]), np.array([start, above, target]))
            else:
                q1 = self._ik(arm, target, arm.q, what)
                self._set_path(arm, np.array([arm.q, q1]), np.array([start, target]))
            return
        points = []
        if via_high:  # back to carry height above the target first (after a yield)
            above = np.array([target[0], target[1], max(CARRY_HEIGHT, target[2])])
            lift = np.array([start[0], start[1], max(CARRY_HEIGHT, start[2])])
            legs = [(start, lift), (lift, above), (above, target)]
        else:
            legs = [(start, target)]
        for a, b in legs:
            n = max(1, int(math.ceil(np.linalg.norm(b - a) / WAYPOINT_SPACING)))
            points += [a + (b - a) * (j / n) for j in range(1, n + 1)]
        qs, q = [arm.q.copy()], arm.q.copy()
        what = f"{label} of action {arm.op.action}" if arm.op and arm.op.action is not None else label
        for pt in points:
            q = self._ik(arm, pt, q, what)
            qs.append(q)
        self._set_path(arm, np.array(qs), np.array([start] + points))

    def _set_path(self, arm: _Arm, qs: np.ndarray, pts: Optional[np.ndarray]) -> None:
        dq = np.abs(np.diff(qs, axis=0)).max(axis=1) / self.ex.joint_speed if len(qs) > 1 else np.zeros(0)
        if pts is not None and len(pts) > 1:
            dq = np.maximum(dq, np.linalg.norm(np.diff(pts, axis=0), axis=1) / self.ex.tcp_speed)
        arm.path, arm.times, arm.t_move = qs, np.concatenate([[0.0], np.cumsum(dq)]), 0.0

    def _q_at(self, arm: _Arm, t: float) -> np.ndarray:
        if arm.path is None:
            return arm.q
        times = arm.times
        if t >= times[-1]:
            return arm.path[-1]
        j = int(np.searchsorted(times, t, side="right")) - 1
        span = times[j + 1] - times[j]
        f = 0.0 if span <= 0 else (t - times[j]) / span
        return arm.path[j] + f * (arm.path[j + 1] - arm.path[j])

    def _pair_distance(self, arm: _Arm, q: np.ndarray, q_other: np.ndarray) -> float:
        return self._distance(*((q, q_other) if arm.k == 0 else (q_other, q)))

    def _retreat_q(self, arm: _Arm, dt: float, peek: bool = False) -> np.ndarray:
        if arm.retreat_to is not None and not peek:
            d = arm.retreat_to - arm.q
            step = float(np.abs(d).max())
            return arm.q if step <= 1e-9 else arm.q + d * min(1.0, self.ex.joint_speed * dt / step)
        if arm.retreat_up is not None:  # low near the objects: straight up first
            d = arm.retreat_up - arm.q
            step = float(np.abs(d).max())
            if step > 1e-9:
                return arm.q + d * min(1.0, self.ex.joint_speed * dt / step, 1.0)
            if not peek:
                arm.retreat_up = None
        d = arm.q_rest - arm.q
        step = float(np.abs(d).max())
        if step <= 1e-9:
            return arm.q
        return arm.q + d * min(1.0, self.ex.joint_speed * dt / step)

    # -- the loop ---------------------------------------------------------------------------
    def run(self) -> None:
        p, ex = self.p, self.ex
        dt = ex.dt
        frame_every = (1.0 / ex.video_fps) if ex.video else math.inf
        next_frame = 0.0
        wall0 = time.perf_counter()
        step = 0
        while any(a.ops for a in self.arms) or any(a.holding is not None for a in self.arms):
            if self.t > self.limit:
                raise _Abort(
                    f"simulated time limit of {self.limit:.1f} s reached at t = {self.t:.1f} s "
                    f"(arms stuck at {self._where()})"
                )
            if step % 256 == 0 and time.perf_counter() - wall0 > ex.wall_limit:
                raise _Abort(f"wall-time limit of {ex.wall_limit:g} s reached at simulated t = {self.t:.1f} s")
            for arm in self.arms:
                self._advance_ops(arm)
            if step % ex.check_every == 0:
                self._conflicts()
            if step % SLEEP_EVERY == 0:
                self._sleep_still()
            for arm in self.arms:
                self._step_arm(arm, dt)
                # Every step, even when q is unchanged: the reset also holds the arm against gravity.
                self._set(arm.body, arm.q, self.cid)
            p.stepSimulation(physicsClientId=self.cid)
            self.t += dt
            step += 1
            if ex.gui:  # watching: no faster than real time
                lag = self.t - (time.perf_counter() - wall0)
                if lag > 0.005:
                    time.sleep(lag)
            if self.t >= next_frame:
                self._frame()
                next_frame += frame_every
        if ex.video:
            self._frame()

    def _sleep_still(self) -> None:
        """Put resting objects to sleep now rather than after Bullet's fixed 2 s (they wake on contact)."""
        p, held = self.p, {a.holding for a in self.arms}
        for i, b in enumerate(self.objects):
            if i in held:
                continue
            v, w = p.getBaseVelocity(b, physicsClientId=self.cid)
            if max(map(abs, v)) < STILL_SPEED and max(map(abs, w)) < 10 * STILL_SPEED:
                p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=self.cid)

    def _where(self) -> str:
        return "; ".join(f"arm {a.k}: {a.op.label} of action {a.op.action}" for a in self.arms if a.op)

    def _advance_ops(self, arm: _Arm) -> None:
        """Start the arm's next op(s) when the current one is done; finish waits whose condition holds."""
        while arm.op is not None and not arm.yielding:
            op = arm.op
            if op.kind == "wait":
                if op.ready():
                    if op.on_done:
                        op.on_done()
                    arm.ops.pop(0)
                    arm.started = False
                    continue
                return
            if not arm.started:
                arm.started = True
                arm.op_t0, arm.op_p0 = self.t, self._tool(arm, arm.q)
                if op.kind == "move":
                    self._plan_move(arm, op.target(), op.label, via_high=arm.resume_high)
                    arm.resume_high = False
                    arm.move_start = self.t
                else:
                    arm.grip_left = op.duration
                return
            done = (arm.t_move >= arm.times[-1]) if op.kind == "move" else arm.grip_left <= 0
            if not done:
                return
            if op.on_done:
                op.on_done()
            self.log.append((arm.k, op.label, op.action, arm.op_t0, self.t, arm.op_p0, self._tool(arm, arm.q)))
            if op.kind == "move":
                arm.wait_pos = self._tool(arm, arm.q)
            arm.ops.pop(0)
            arm.started = False
            arm.path = None

    def _step_arm(self, arm: _Arm, dt: float) -> None:
        op = arm.op
        if arm.yielding:
            arm.q = self._retreat_q(arm, dt)
            arm.yield_time += dt
            return
        if op is None:
            arm.idle += dt
            return
        if op.kind == "move" and arm.started and arm.paused:
            arm.yield_time += dt
        elif op.kind == "move" and arm.started:
            arm.t_move += dt
            arm.q = self._q_at(arm, arm.t_move)
            arm.busy += dt
        elif op.kind == "grip" and arm.started:
            arm.grip_left -= dt
            arm.busy += dt
        elif (
            op.kind == "wait"
            and op.label == "hold"
            and op.action is not None
            and self.acts[op.action].is_handoff
            and op.action in self.at_hand
            and any(m >= 0 for m in self.at_hand[op.action])
        ):
            arm.busy += dt  # the giver holding while the receiver takes over: part of the handoff
        else:
            arm.idle += dt

    def _rank(self, arm: _Arm) -> tuple:
        """Priority key (smaller wins): gripping, then moving by motion start, then waiting / done."""
        op = arm.op
        if arm.yielding:
            return (3, arm.k)
        if op is None:
            return (2, 0.0, arm.k)
        if op.kind == "grip" and arm.started:
            return (0, 0.0, arm.k)
        if op.kind == "move" and arm.started:
            return (1, round(arm.move_start, 6), arm.k)  # starts within a microsecond tie: arm 0 first
        return (2, 0.0, arm.k)

    def _in_handoff(self, arm: _Arm) -> Optional[int]:
        op = arm.op
        if op is None or op.action is None or not self.acts[op.action].is_handoff:
            return None
        i = op.action
        if i in self.exchanged and self.acts[i].arms[1] == arm.k and op.label != "exchange":
            return None  # the receiver carrying on after the exchange
        if self.acts[i].arms[0] == arm.k and op.label not in ("carry", "hold"):
            return None  # the giver still picking
        return i

    def _distance(self, q0: np.ndarray, q1: np.ndarray) -> float:
        """Closest distance of the two arms at joints ``q0``, ``q1``, objects they hold included.

        (Beyond ``2 * safety_margin`` it reports infinity.) A held object hangs below the tool
        and is wider than it: two arms a margin apart can still knock their objects together.
        """
        p, g = self.p, self.gid
        parts = []
        for arm, q in zip(self.arms, (q0, q1)):
            if q is not arm.ghost_q:
                self._set(arm.ghost, q, g)
                arm.ghost_q = q
            bodies = [arm.ghost]
            if arm.holding is not None:
                tool = self._tool(arm, q)
                centre = [tool[0] - arm.offset[0], tool[1] - arm.offset[1], tool[2] - self.ex.object_height / 2]
                p.resetBasePositionAndOrientation(arm.ghost_object, centre, [0, 0, 0, 1], physicsClientId=g)
                bodies.append(arm.ghost_object)
            parts.append(bodies)
        reach = 2 * self.ex.margin
        if len(parts[0]) + len(parts[1]) == 2:
            pts = p.getClosestPoints(parts[0][0], parts[1][0], reach, physicsClientId=g)
            return min((c[8] for c in pts), default=math.inf)
        # A held object lies within 1.5 r + h of its tool tip: arms farther apart than that (per
        # object held) plus the reach cannot bring an object within the reach either.
        extent = (len(parts[0]) + len(parts[1]) - 2) * (1.5 * self.inst.radius + self.ex.object_height)
        pts = p.getClosestPoints(parts[0][0], parts[1][0], reach + extent, physicsClientId=g)
        d = min((c[8] for c in pts), default=math.inf)
        if d > reach + extent:
            return math.inf
        for b0 in parts[0]:
            for b1 in parts[1]:
                if b0 != parts[0][0] or b1 != parts[1][0]:
                    pts = p.getClosestPoints(b0, b1, reach, physicsClientId=g)
                    d = min([d] + [c[8] for c in pts])
        return d if d <= reach else math.inf

    def _ahead(self, arm: _Arm, fraction: float = 1.0) -> np.ndarray:
        op = arm.op
        if op is not None and op.kind == "move" and arm.started and not arm.yielding:
            return self._q_at(arm, arm.t_move + fraction * self.ex.lookahead)
        return arm.q

    def _conflicts(self) -> None:
        a0, a1 = self.arms
        h0, h1 = self._in_handoff(a0), self._in_handoff(a1)
        if h0 is not None and h0 == h1:
            for arm in self.arms:  # meeting for the handoff: whoever was yielding comes on
                if arm.yielding:
                    self._resume(arm)
            self.separating = self.t
            return
        now = self._distance(a0.q, a1.q)
        if self.separating is not None:
            # Just after an exchange the two wrists are still side by side over the object (the
            # tools share its top): both move off, unchecked, until they are a margin apart
            # (at most SEPARATION seconds).
            if now < self.ex.margin and self.t - self.separating < SEPARATION:
                return
            self.separating = None
        if now < 0:
            self.contact_time += self.ex.dt * self.ex.check_every
        for arm in self.arms:
            arm.paused = False
        yielder = next((a for a in self.arms if a.yielding), None)
        if yielder is not None:
            other = self.arms[1 - yielder.k]
            # Retreat only where it does not bring the arms closer: the joint-space way to rest
            # can swing into the other arm; then the yielding arm waits where it is.
            yielder.retreat_to = None
            if now < self.ex.margin:
                back = self._retreat_q(yielder, self.ex.lookahead / 3, peek=True)
                if self._pair_distance(yielder, back, other.q) < now:
                    # Straight up instead, if that opens the gap; else on towards rest all the same
                    # (holding still could leave both arms waiting for each other).
                    here = self._tool(yielder, yielder.q)
                    up = here + np.array([0.0, 0.0, self.ex.tcp_speed * self.ex.lookahead / 3])
                    q_up, res = ur5e.ik(self._to_base(yielder, up), yielder.q, yaw=-yielder.base_yaw)
                    if res < self.ex.ik_tolerance and self._pair_distance(yielder, q_up, other.q) > now:
                        yielder.retreat_to = q_up
            if self._rank(other)[0] == 1:
                # Safety stop: the arm with priority does not drive into the yielding one before
                # it has got out of the way (it waits, which counts as yielding).
                soon = self._q_at(other, other.t_move + self.ex.lookahead / 3)
                if self._pair_distance(yielder, yielder.q, soon) < 0:
                    other.paused = True
            probe = self._resume_probe(yielder)
            if (
                self._distance(*((probe, self._ahead(other)) if yielder.k == 0 else (self._ahead(other), probe)))
                > 1.5 * self.ex.margin
                and now > 1.5 * self.ex.margin
            ):
                self._resume(yielder)
            elif self._rank(other)[0] == 2 and (
                self._in_handoff(other) is None or self._in_handoff(other) != self._in_handoff(yielder)
            ):
                # The way is blocked by an arm that is not moving (waiting, perhaps for this one,
                # e.g. at the handoff pose for an object this arm has still to bring): it steps
                # aside instead, so the two cannot wait for each other for ever.
                self._resume(yielder)
                self._start_yield(other)
            return
        d = now
        for f in (1 / 3, 2 / 3, 1.0):  # the look-ahead window at three instants, not only its end
            if d < self.ex.margin:
                break
            d = min(d, self._distance(self._ahead(a0, f), self._ahead(a1, f)))
        if d >= self.ex.margin:
            return
        loser = max(self.arms, key=self._rank)
        if self._rank(loser)[0] == 0:  # both gripping: nothing can move (rare); let physics be
            return
        self._start_yield(loser)

    def _start_yield(self, arm: _Arm) -> None:
        other = self.arms[1 - arm.k]
        self.yield_log.append(
            {"t": self.t, "arm": arm.k, "rank": list(self._rank(arm)), "other_rank": list(self._rank(other))}
        )
        arm.yielding = True
        self.n_yields += 1
        mark = self._hand_mark(arm)
        if mark is not None:
            # It leaves the handoff pose (the giver with the object): the other arm must not come
            # for the exchange until it is back there (the travel back of _resume marks it again).
            self.at_hand.get(arm.op.action, set()).discard(mark)
        here = self._tool(arm, arm.q)
        arm.retreat_up = None
        if here[2] < CARRY_HEIGHT - 0.01 and 0 <= here[0] <= self.inst.width:
            q, res = ur5e.ik(self._to_base(arm, np.array([here[0], here[1], CARRY_HEIGHT])), arm.q, yaw=-arm.base_yaw)
            if res < self.ex.ik_tolerance:
                arm.retreat_up = q

    def _resume_probe(self, arm: _Arm) -> np.ndarray:
        """Where the yielding arm would be shortly after resuming: a step from here towards its target."""
        op = arm.op
        if op is None or op.kind not in ("move", "wait"):
            return arm.q
        target = op.target() if op.kind == "move" else self._wait_pos(arm)
        if op.low or op.kind == "wait":
            target = np.array([target[0], target[1], CARRY_HEIGHT])
        here = self._tool(arm, arm.q)
        d = target - here
        dist = float(np.linalg.norm(d))
        reach = min(dist, self.ex.tcp_speed * self.ex.lookahead * 2)
        pt = here if dist < 1e-9 else here + d * (reach / dist)
        q, res = ur5e.ik(self._to_base(arm, pt), arm.q, tol=1e-4, iterations=50)
        return q if res < 0.01 else arm.q

    def _resume(self, arm: _Arm) -> None:
        arm.yielding = False
        op = arm.op
        arm.path = None
        if op is not None and op.kind == "move":
            arm.started = False  # replanned from here on the next tick
            arm.resume_high = True
        elif op is not None and op.kind == "wait":
            # Back to where the wait was meant to happen (the end of the previous move); at the
            # handoff pose, there again for the other arm once it arrives.
            mark = self._hand_mark(arm)
            back = None if mark is None else (lambda i=op.action, m=mark: self.at_hand.setdefault(i, set()).add(m))
            wait_at = self._wait_pos(arm)
            arm.ops.insert(0, _Op("move", op.action, "travel", target=lambda pos=wait_at: pos, on_done=back))
            arm.started = False
            arm.resume_high = True

    def _hand_mark(self, arm: _Arm) -> Optional[int]:
        """The ``at_hand`` mark of ``arm`` if it is waiting at a handoff pose (giver ``-1 - k``, receiver ``k``)."""
        op = arm.op
        if op is None or op.kind != "wait" or op.action is None or not self.acts[op.action].is_handoff:
            return None
        giver, receiver = self.acts[op.action].arms
        if giver == arm.k and op.label == "hold":
            return -1 - arm.k
        if receiver == arm.k and op.label == "wait":
            return arm.k
        return None

    def _wait_pos(self, arm: _Arm) -> np.ndarray:
        return arm.wait_pos if arm.wait_pos is not None else self._tool(arm, arm.q_rest)

    # -- output -----------------------------------------------------------------------------
    def _frame(self) -> None:
        p, ex, inst = self.p, self.ex, self.inst
        w, h = ex.video_size
        target = [inst.width / 2, inst.height / 2 + 0.05, 0.25]
        view = p.computeViewMatrixFromYawPitchRoll(target, 1.1 + 0.6 * inst.width, 0, -40, 0, 2)
        proj = p.computeProjectionMatrixFOV(55, w / h, 0.05, 10)
        img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=self.cid)
        rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]
        self.frames.append(rgb)

    def result(self, message: str, wall: float) -> ExecutionResult:
        p, inst, ex = self.p, self.inst, self.ex
        errors, problems = [], []
        for i, b in enumerate(self.objects):
            try:
                pos, orn = p.getBasePositionAndOrientation(b, physicsClientId=self.cid)
            except p.error:  # the world is gone (GUI closed): nothing is known of the objects
                errors.append(math.inf)
                continue
            pos = np.array(pos)
            errors.append(float(np.hypot(*(pos[:2] - inst.goal[i]))))
            zaxis = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
            if zaxis[2] < math.cos(math.radians(10)):
                problems.append(f"object {i} knocked over")
            elif not (0.0 <= pos[0] <= inst.width and 0.0 <= pos[1] <= inst.height):
                problems.append(f"object {i} off the table at ({pos[0]:.3f}, {pos[1]:.3f})")
            elif pos[2] < 0 or abs(pos[2] - ex.object_height / 2) > 0.01:
                problems.append(f"object {i} not resting on the table (z = {pos[2]:.3f} m)")
        if not message:
            far = [i for i, e in enumerate(errors) if e > ex.tolerance]
            if problems:
                message = problems[0]
            elif far:
                worst = max(far, key=lambda i: errors[i])
                message = (
                    f"{len(far)} object(s) off goal by more than {ex.tolerance * 1000:g} mm "
                    f"(object {worst}: {errors[worst] * 1000:.1f} mm)"
                )
        T = self.t
        busy = tuple(a.busy for a in self.arms)
        yld = tuple(a.yield_time for a in self.arms)
        idle = tuple(max(0.0, T - b - y) for b, y in zip(busy, yld))
        return ExecutionResult(
            executor="pybullet",
            success=not message,
            message=message,
            execution_time=T,
            busy=busy,
            yielding=yld,
            idle=idle,
            conflict_proportion=(sum(yld) / (2 * T)) if T > 0 else 0.0,
            n_yields=self.n_yields,
            n_detours=0,
            pose_errors=tuple(errors),
            wall_time=wall,
            meta={
                "fc_makespan": self.tl.makespan,
                "arm_contact_time": self.contact_time,
                "sim_steps": int(round(T / ex.dt)),
                "realtime_factor": (T / wall) if wall > 0 else None,
                "yields": self.yield_log,
                "op_log": [(k, lab, i, t0, t1, p0.tolist(), p1.tolist()) for k, lab, i, t0, t1, p0, p1 in self.log],
            },
        )


def _write_gif(path: str, frames: list, fps: float) -> None:
    """Write ``frames`` (RGB arrays) as a looping GIF, atomically."""
    from PIL import Image

    from cdar.formats import atomic_write_bytes

    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    atomic_write_bytes(path, buf.getvalue())
