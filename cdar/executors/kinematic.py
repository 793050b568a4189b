"""The kinematic executor: a fast top-view model of two arms carrying out a plan.

Model
    Seen from above, an arm whose joints all turn in one vertical plane (the
    UR5e's shoulder, elbow and first wrist joints do) covers the segment from
    its base to its end-effector. Arm ``k`` is therefore a *capsule*: the
    segment from its base to its end-effector, ``arm_radius`` wide on each
    side, plus a disc of radius ``max(arm_radius, r)`` at the end-effector
    for the gripper and the object it holds. With ``wrist_back`` and
    ``wrist_side`` the arm also has a disc of radius ``arm_radius`` at its
    wrist: that far back from the end-effector towards the base and that far
    to the right of the base-to-end-effector line, seen from above, where a
    UR5e working tool-down with its elbow up holds wrist 1 (its DH offset
    ``d4`` puts the wrist beside the plane of the upper arm and forearm;
    :func:`cdar.executors.geometry.wrist_points`). The bases stand where the
    PyBullet executor's do (:func:`cdar.model.arm_mounts`, beside the left
    and right table edges, or beside the long edges for strips the UR5e
    cannot reach from there); at rest the end-effector is at the FC model's
    rest point in front of the base, and a yielding arm retreats towards it.

Motion
    The end-effector follows the FC model (:mod:`cdar.timing`): straight lines
    at ``fc.speed``, ``t_grasp`` / ``t_release`` / ``t_handoff`` for picks,
    places and exchanges, and the same orders (each arm's actions, each
    object's actions, occupying and vacating overlapping poses, the handoff
    rendezvous). Each arm starts every motion as soon as these allow. With
    ``conflicts=False`` the arms ignore each other and the execution time is
    exactly the FC makespan (:func:`cdar.timing.fc_makespan`).

Conflicts
    Before an arm starts a motion, its capsule is checked against the other
    arm's known motion (its current phase, then holding its last pose) at
    every ``dt`` seconds of the time both are known: a conflict is a
    clearance below ``clearance`` between the two shapes. Between two samples
    no point of either capsule moves more than ``speed * dt`` (a capsule is
    the segment from a fixed base to the end-effector), so with the defaults
    (``dt = 0.01`` s, ``0.5`` m/s, ``clearance = 0.01`` m) a contact cannot
    slip between samples: at the nearest sample the shapes are closer than
    ``speed * dt <= clearance``. A wrist disc turns with the arm about its
    base and can move faster than the end-effector, by up to the wrist's
    distance from the end-effector over the base's distance from the table
    (about twice as fast for the UR5e's wrist): then ``clearance`` should be
    at least ``2 * speed * dt``. The two arms of a handoff are not checked
    against each other while they meet (a partner waiting at the handoff
    point, or on its way there to wait, is not a conflict for the arm coming
    to it: the PyBullet executor does not check the pair either), nor, from then until
    their next handoff, while both end-effectors are near the handoff point
    (one leaving it, or placing or picking beside it, the other still there
    or waiting for the next exchange). An arm waiting at the handoff point
    that gives way is no longer there for its partner: the exchange waits
    until it is back.

Priority (paper, Sec. VI)
    The arm whose current motion (its current action, from the moment it set
    off for it; or its return to rest; or its way back after giving way, from
    the moment it came back: a yielding PyBullet arm replans its move from
    where it gave way, a move of its own) began earlier keeps going; ties go
    to arm 0. An arm that is waiting (for an event of the plan, or already
    yielding) always gives way, and an arm that is picking, placing or
    handing off is never interrupted. The other arm *yields*: it takes a
    detour (a via point of its reach strip, on a 7 x 5 grid, whose two
    straight legs clear the other arm's known motion) when one exists, else
    it retreats toward its rest point as far as needed (possibly not at all;
    if the straight way back itself passes the other arm, it steps aside to
    the nearest grid point that clears; if none clears, it stays where it
    is), waits there until the other arm's
    current phase ends, and then resumes (``resume_time`` seconds later: a
    yielding PyBullet arm waits until its way is clear by a margin and comes
    back via carry height). If the arm that must give way
    cannot clear in time, the other one waits for its retreat instead (both
    yield); where no retreat keeps the clearance (two arms just outside it,
    each about to pass through the other's pose), the arm giving way retreats
    inside it, never into contact, while the other waits; and where it has no
    way out past the other arm at all (every way to rest or aside sweeps
    through it), the other arm backs off instead, to the nearest point
    (inside the clearance if need be, never into contact) from which the
    first can get out. Two arms waiting for
    each other at one instant take turns to try their motions. Later motions
    shift accordingly; the plan's orders with the other arm's actions are
    kept, because every wait of the plan is on an event (a lift, a set-down,
    an arrival at the handoff point), not on a clock time.
    An execution that still has the arms touching (checked afterwards every
    ``dt`` over the whole run, ``meta["contact_time"]``, with the handoff
    exemptions of the checks: their radius about the handoff point widened by
    one step's travel, as the audit samples other instants than the checks)
    is reported as failed.

Figures
    Per arm, *yielding* is the time it gives way: retreating, waiting for
    the other arm's phase to end, and a detour beyond the straight-line time
    of the motion it replaces; *busy* is the time of the plan's motions and
    operations, the way back from a retreat to where the yielded motion was
    going and the resume dwell included (the PyBullet executor counts its
    yielding arm's way back as busy too, so the two executors' conflict
    proportions measure the same thing); *idle* the remainder of the
    execution time (waits of the plan itself, and time at rest). Final pose
    errors are 0 unless an object is not placed (a stalled execution).

Example
-------
>>> from cdar.catalog import load_instance_file
>>> from cdar.planners import get_planner
>>> inst = load_instance_file("fig2_left")
>>> plan = get_planner("mchs")(time_limit=10).solve(inst).plan
>>> res = KinematicExecutor(conflicts=False).execute(inst, plan)
>>> from cdar.timing import fc_makespan
>>> res.success, res.execution_time == fc_makespan(inst, plan)
(True, True)
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np

from cdar.executors.base import ExecutionResult, Executor, ExecutorError, check_plan, conflict_proportion, register
from cdar.executors.geometry import arm_clearance, path_positions, point_seg2, separation
from cdar.executors.trace import KinematicTrace, breakpoints
from cdar.model import Instance, Point, arm_mounts
from cdar.plan import Plan
from cdar.timing import FCParams, plan_orders  # the executor keeps exactly the FC model's orders

#: Default half-width of an arm's top-view capsule, metres. An assumed figure of the order of a
#: UR5e link's half-width (its links are tubes of roughly 0.06-0.09 m); a model parameter.
DEFAULT_ARM_RADIUS = 0.045
#: Default safety clearance between the arms' shapes, metres (>= speed * dt: see the module text).
DEFAULT_CLEARANCE = 0.01
#: Default sampling step of the conflict checks, seconds.
DEFAULT_DT = 0.01
#: Via-point grid of the detours (columns across the reach strip, rows across the table).
DETOUR_GRID = (7, 5)
#: Retreat candidates: fractions of the way from the end-effector to the rest point.
RETREAT_FRACTIONS = np.linspace(0.0, 1.0, 11)
#: Events at one simulated instant beyond which the arms are taken to give way to each other in
#: turn without end (an instant of a real execution has a handful: a phase ending, the next ones
#: of length 0, a yield).
MAX_EVENTS_AT_AN_INSTANT = 64
#: Stride of the first, coarse pass of a conflict check (in samples; see ``_Simulation._check``).
COARSE = 5

MOVES = ("travel", "carry", "return")
OPS = ("pick", "place", "handoff")
GATES = ("wait", "hold")
#: Phases the executor adds when an arm yields.
YIELD_KINDS = ("retreat", "yield-wait", "detour", "reapproach")
#: The yield phases whose time is yielding (a re-approach is busy: see the module docstring).
YIELDING = ("retreat", "yield-wait", "detour")
#: The dwell before a re-approach (``resume_time``): busy, like the motion it stands for.
RESUME = "resume"
#: What an interrupted arm does (``_Simulation._interrupt``): it clears the other arm's motion in
#: time; it retreats while the other arm waits; or it has no way out past the other arm, which then
#: backs off to where it can get out.
CLEARS, RETREATS, TRAPPED = "clears", "retreats", "trapped"


class KinematicError(ExecutorError):
    """Bad parameters of the kinematic executor."""


# -- phases and arms ---------------------------------------------------------------------
@dataclass
class _Phase:
    """One step of an arm's program: a move, an operation or a wait."""

    kind: str  # MOVES, OPS, GATES, or YIELD_KINDS
    action: Optional[int] = None
    target: Optional[Point] = None  # moves: where the end-effector goes
    dur: float = 0.0  # operations
    gate: tuple = ()  # waits: events that must have happened
    emits: tuple = ()  # events that happen when the phase ends
    via: tuple = ()  # detours: via points
    rdv: Optional[int] = None  # part of handoff action i's rendezvous
    dep: Optional[int] = None  # leaving handoff action i's handoff point
    begins: bool = False  # first phase of an action, the return, or a way back after a yield: a new motion
    base_kind: str = ""  # the plan phase a yield phase stands in for
    obj: Optional[int] = None
    closes: bool = False  # ends a yield window (arrives where the yielded phase was going)
    resumed: bool = False  # a re-approach whose resume dwell is done (or due to start now)


@dataclass
class _Seg:
    """A stretch of an arm's trajectory (``t1`` is None while an open wait lasts)."""

    t0: float
    t1: Optional[float]
    p0: Point
    p1: Point
    kind: str
    cat: str  # "busy", "yield" or "idle"
    action: Optional[int] = None
    rdv: Optional[int] = None
    dep: Optional[int] = None


@dataclass
class _Arm:
    k: int
    base: Point
    program: deque
    pos: Point
    rest: Point
    next_t: float = 0.0
    cur: Optional[_Phase] = None
    segs: list = field(default_factory=list)
    motion_begin: float = 0.0
    window: Optional[tuple[float, float]] = None  # yield window: (start, straight-line seconds still owed)
    credit: float = 0.0
    done: bool = False
    turn: int = 0  # the event count when the arm was last advanced

    @property
    def blocked(self) -> bool:
        return self.cur is not None and self.cur.kind in GATES and math.isinf(self.next_t)


@dataclass(frozen=True)
class _Known:
    """An arm's motion as far as it is known: breakpoints, until when, its phase and base."""

    tb: np.ndarray
    pts: np.ndarray
    horizon: float
    cur: Optional[_Phase]
    base: Point


# -- the executor ------------------------------------------------------------------------------
@register
class KinematicExecutor(Executor):
    """The top-view kinematic executor (see the module docstring for the model)."""

    name = "kinematic"
    #: Left out of the run configuration: a cap on simulated events, for tests of a stalled execution.
    config_skip = ("max_events",)

    def __init__(
        self,
        fc: Optional[FCParams] = None,
        conflicts: bool = True,
        dt: float = DEFAULT_DT,
        arm_radius: float = DEFAULT_ARM_RADIUS,
        clearance: float = DEFAULT_CLEARANCE,
        resume_time: float = 0.0,
        wrist_back: float = 0.0,
        wrist_side: float = 0.0,
        video: Optional[str] = None,
        video_frames: int = 120,
        video_fps: int = 10,
        max_events: Optional[int] = None,
    ):
        self.fc = fc if fc is not None else FCParams()
        if not isinstance(self.fc, FCParams):
            raise KinematicError(f"fc must be FC parameters (cdar.timing.FCParams), got {type(self.fc).__name__}")
        for key, value, low in (("dt", dt, 0.0), ("arm_radius", arm_radius, 0.0), ("clearance", clearance, -1.0)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > low):
                raise KinematicError(f"kinematic executor: {key} = {value!r} must be a finite number > {low:g}")
        if int(video_frames) < 1 or int(video_fps) < 1:
            raise KinematicError("kinematic executor: video_frames and video_fps must be >= 1")
        self.conflicts = bool(conflicts)
        self.dt = float(dt)
        self.arm_radius = float(arm_radius)
        self.clearance = float(clearance)
        for key, value in (("resume_time", resume_time), ("wrist_back", wrist_back), ("wrist_side", wrist_side)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise KinematicError(f"kinematic executor: {key} = {value!r} must be a finite number >= 0")
        self.resume_time = float(resume_time)
        self.wrist_back, self.wrist_side = float(wrist_back), float(wrist_side)
        self.video = video
        self.video_frames = int(video_frames)
        self.video_fps = int(video_fps)
        self.max_events = max_events

    @property
    def wrist(self) -> Optional[tuple[float, float]]:
        """The wrist disc's ``(back, side)`` (:func:`~cdar.executors.geometry.wrist_points`), None without one."""
        return (self.wrist_back, self.wrist_side) if self.wrist_back or self.wrist_side else None

    def execute(self, instance: Instance, plan: Plan) -> ExecutionResult:
        """Execute ``plan`` (validated first; :class:`~cdar.executors.base.PlanRefused` if invalid)."""
        result, trace = self.run(instance, plan)
        if self.video:
            from cdar.viz.animate import write_animation  # matplotlib only when a video is asked for

            write_animation(trace, self.video, frames=self.video_frames, fps=self.video_fps)
        return result

    def run(self, instance: Instance, plan: Plan) -> tuple[ExecutionResult, KinematicTrace]:
        """Execute ``plan`` and return the result and the :class:`KinematicTrace` (for pictures)."""
        check_plan(instance, plan)
        started = time.perf_counter()
        sim = _Simulation(self, instance, plan)
        message = sim.run()
        wall = time.perf_counter() - started
        return sim.result(message, wall), sim.trace()


def _rect_distance(p: Point, width: float, height: float) -> float:
    """Distance from point ``p`` to the table ``[0, width] x [0, height]`` (0 inside)."""
    dx = max(0.0, -p[0], p[0] - width)
    dy = max(0.0, -p[1], p[1] - height)
    return math.hypot(dx, dy)


def _way_back(ph: _Phase) -> _Phase:
    """The re-approach after a yield that gave ``ph`` up: straight to where ``ph`` was going, and a
    motion of its own for the priority (module docstring, "Priority")."""
    return replace(ph, kind="reapproach", base_kind=ph.base_kind or ph.kind, via=(), begins=True, closes=True)


def _order(arm: _Arm) -> tuple[float, bool, int, int]:
    """The event loop's order of arms ready at the same time (see :meth:`_Simulation.run`)."""
    waits = arm.cur is not None and arm.cur.kind == "yield-wait"
    return (arm.next_t, waits, arm.turn if waits else 0, arm.k)


class _Simulation:
    """One execution: two arms' programs advanced event by event, in time order."""

    def __init__(self, ex: KinematicExecutor, instance: Instance, plan: Plan):
        self.ex, self.inst, self.plan = ex, instance, plan
        self.fc = fc = ex.fc.resolve(instance)
        self.speed = fc.speed
        self.hand = fc.handoff_point
        self.tool_radius = max(ex.arm_radius, instance.radius)
        # Between two handoffs they share, the arms are not checked while both end-effectors are
        # this near the handoff point (one leaving it, placing or picking beside it, the other there).
        self.hand_radius = 2.0 * self.tool_radius + ex.clearance
        wrist = 0.0 if ex.wrist is None else math.hypot(*ex.wrist)
        # How fast a point of an arm's shape can move: the capsule's points no faster than the
        # end-effector, a wrist point (which turns with the arm about its base) by up to
        # wrist / (the end-effector's distance from the base) more, here taken at the table and the
        # rest point (a move to rest that passes right by the base turns the wrist faster still).
        near = min(
            min(_rect_distance(m.base, instance.width, instance.height), math.dist(m.base, rest))
            for m, rest in zip(arm_mounts(instance), fc.rest_points)
        )
        self.shape_speed = self.speed * (1.0 + wrist / max(near, 1e-9))
        self.events: dict[tuple, float] = {}
        self.obj_events: list[list] = [[] for _ in range(instance.n)]
        self.obj_pos = np.array(instance.start, dtype=float)
        self.n_yields = self.n_detours = self.unresolved = 0
        orders = plan_orders(instance, plan.actions)
        self.arms = [self._arm(k, orders) for k in (0, 1)]
        r, W, H = instance.radius, instance.width, instance.height
        self.via = []
        for a, b in instance.reach:
            xs = np.linspace(max(a, r), min(b, W - r), DETOUR_GRID[0])
            ys = np.linspace(r, H - r, DETOUR_GRID[1])
            self.via.append(np.array([(x, y) for x in xs for y in ys]))
        n_phases = sum(len(a.program) for a in self.arms)
        self.max_events = ex.max_events or 40 * n_phases + 1000

    # -- programs ----------------------------------------------------------------------
    def _arm(self, k: int, orders) -> _Arm:
        acts = self.plan.actions
        home = self.fc.rest_points[k]
        prog: deque = deque()
        # Every phase outside a handoff is tagged with the arm's last handoff (``dep``): both arms
        # took part in it, and until the next one they may come near each other at the handoff
        # point without a conflict (one leaving it, placing or picking beside it, the other
        # waiting there for the next exchange), as the two arms of an exchange do.
        dep = None
        for i in orders.arm_seq[k]:
            a = acts[i]
            frm, to = tuple(map(float, a.from_)), tuple(map(float, a.to))
            place_gate = tuple(("lift", d) for d in orders.vacates[i])
            if a.is_handoff and a.arms[1] == k:  # receiver
                prog += [
                    _Phase("travel", i, target=self.hand, emits=(("at_r", i),), rdv=i, dep=dep, begins=True),
                    _Phase("wait", i, gate=(("at_g", i),), rdv=i, dep=dep),
                    _Phase("handoff", i, dur=self.fc.t_handoff, emits=(("ex1", i),), rdv=i, obj=a.object),
                    _Phase("carry", i, target=to, dep=i, obj=a.object),
                    _Phase("hold", i, gate=place_gate, dep=i, obj=a.object),
                    _Phase("place", i, dur=self.fc.t_release, emits=(("end", i),), dep=i, obj=a.object),
                ]
                dep = i
                continue
            pick_gate = (("end", orders.prev_obj[i]),) if i in orders.prev_obj else ()
            prog += [
                _Phase("travel", i, target=frm, dep=dep, begins=True),
                _Phase("wait", i, gate=pick_gate, dep=dep),
                _Phase("pick", i, dur=self.fc.t_grasp, emits=(("lift", i),), dep=dep, obj=a.object),
            ]
            if a.is_handoff:  # giver
                prog += [
                    _Phase("carry", i, target=self.hand, emits=(("at_g", i),), rdv=i, obj=a.object),
                    _Phase("hold", i, gate=(("at_r", i),), rdv=i, obj=a.object),
                    _Phase("handoff", i, dur=self.fc.t_handoff, emits=(("ex1", i),), rdv=i, obj=a.object),
                ]
                dep = i
                continue
            prog += [
                _Phase("carry", i, target=to, dep=dep, obj=a.object),
                _Phase("hold", i, gate=place_gate, dep=dep, obj=a.object),
                _Phase("place", i, dur=self.fc.t_release, emits=(("end", i),), dep=dep, obj=a.object),
            ]
        if prog:
            prog.append(_Phase("return", None, target=home, dep=dep, begins=True))
        return _Arm(k, arm_mounts(self.inst)[k].base, prog, home, home)

    # -- the event loop ----------------------------------------------------------------
    def run(self) -> str:
        """Advance both arms to the end; return "" or the reason the execution stopped."""
        count = 0
        instant, at_instant = -math.inf, 0  # events at one simulated instant
        while True:
            live = [a for a in self.arms if not a.done]
            if not live:
                return ""
            ready = [a for a in live if math.isfinite(a.next_t)]
            if not ready:
                t = max(a.segs[-1].t0 for a in live if a.segs)
                return f"execution stalled at t={t:.2f} s: both arms wait for each other"
            # Earliest first; at a tie an arm that only waits for the other goes last, then arm 0; two
            # arms that both wait for each other take turns (the one advanced longer ago first), so
            # each tries its own motion.
            arm = min(ready, key=_order)
            count += 1
            arm.turn = count
            if count > self.max_events:
                return f"execution stalled at t={arm.next_t:.2f} s: more than {self.max_events} events"
            instant, at_instant = (instant, at_instant + 1) if arm.next_t == instant else (arm.next_t, 1)
            if at_instant > MAX_EVENTS_AT_AN_INSTANT:
                return (
                    f"execution stalled at t={instant:.2f} s: the arms give way to each other in turn "
                    "(no motion of either clears the other)"
                )
            self._advance(arm, arm.next_t)

    def _advance(self, arm: _Arm, t: float) -> None:
        """``arm``'s current phase ends at ``t``; start its next phases."""
        if arm.cur is not None:
            self._finish(arm, t)
        while True:
            if not arm.program:
                arm.done, arm.next_t, arm.cur = True, math.inf, None
                return
            ph = arm.program.popleft()
            if self._start(arm, ph, t):
                return

    def _finish(self, arm: _Arm, t: float) -> None:
        ph = arm.cur
        if arm.segs and arm.segs[-1].t1 is None:
            arm.segs[-1].t1 = t
        for e in ph.emits:
            self._emit(e, t)
        a = self.plan.actions[ph.action] if ph.action is not None else None
        if ph.kind == "pick":
            self.obj_events[a.object].append((t, "lift", arm.k))
        elif ph.kind == "handoff" and arm.k == a.arms[1]:
            self.obj_events[a.object].append((t, "give", arm.k))
        elif ph.kind == "place":
            self.obj_events[a.object].append((t, "place", tuple(map(float, a.to))))
            self.obj_pos[a.object] = a.to
        if ph.closes and arm.window is not None:
            if ph.kind == "detour":  # a re-approach is busy as a whole; a detour owes the straight line
                arm.credit += arm.window[1]
            arm.window = None
        arm.cur = None

    def _emit(self, e: tuple, t: float) -> None:
        self.events[e] = t
        for other in self.arms:
            if other.blocked and all(g in self.events for g in other.cur.gate):
                other.next_t = t

    def _add_seg(
        self,
        arm: _Arm,
        t0: float,
        t1: Optional[float],
        p0: Point,
        p1: Point,
        kind: str,
        cat: str,
        action: Optional[int],
        ph: Optional[_Phase] = None,
    ) -> None:
        arm.segs.append(
            _Seg(
                t0,
                t1,
                tuple(p0),
                tuple(p1),
                kind,
                cat,
                action,
                ph.rdv if ph is not None else None,
                ph.dep if ph is not None else None,
            )
        )

    def _start(self, arm: _Arm, ph: _Phase, t: float) -> bool:
        """Start ``ph`` at ``t``; False if it took no time (the next phase starts at once)."""
        if ph.begins:
            arm.motion_begin = t
        if ph.kind in GATES:
            if all(g in self.events for g in ph.gate):
                return False
            arm.cur, arm.next_t = ph, math.inf
            self._add_seg(arm, t, None, arm.pos, arm.pos, ph.kind, "idle", ph.action, ph)
            return True
        if ph.kind == "reapproach" and self.ex.resume_time > 0 and not ph.resumed and (ph.via or ph.target != arm.pos):
            arm.program.appendleft(replace(ph, resumed=True))
            ph = _Phase(RESUME, ph.action, dur=self.ex.resume_time, rdv=ph.rdv, dep=ph.dep, obj=ph.obj)
        if ph.kind in OPS or ph.kind == RESUME:
            arm.cur, arm.next_t = ph, t + ph.dur
            self._add_seg(arm, t, t + ph.dur, arm.pos, arm.pos, ph.kind, "busy", ph.action, ph)
            return True
        if ph.kind == "yield-wait":
            other = self.arms[1 - arm.k]
            if other.done or other.blocked or other.cur is None:
                return False  # nothing to wait for: try again at once
            # Until the other arm's current phase ends (at a tie the waiting arm goes second).
            arm.cur, arm.next_t = ph, max(t, other.next_t)
            self._add_seg(arm, t, arm.next_t, arm.pos, arm.pos, ph.kind, "yield", ph.action, ph)
            return True
        # A move (plan move, retreat, detour or re-approach).
        points = [arm.pos, *ph.via, ph.target]
        if ph.target == arm.pos and not ph.via:
            for e in ph.emits:  # a move of length 0 takes no time, as in the FC model
                self._emit(e, t)
            if ph.closes and arm.window is not None:
                arm.window = None
            return False
        if self.ex.conflicts and ph.kind in MOVES + ("reapproach",):
            ph = self._resolve(arm, ph, t)
            if ph is None:  # the arm yields: its yield phases are at the front of its program
                return self._start(arm, arm.program.popleft(), t)
            points = [arm.pos, *ph.via, ph.target]
        cat = "yield" if ph.kind in YIELDING else "busy"
        t0, p0 = t, arm.pos
        for p in points[1:]:
            t1 = t0 + self.fc.travel(p0, p)
            self._add_seg(arm, t0, t1, p0, p, ph.kind, cat, ph.action, ph)
            t0, p0 = t1, p
        arm.cur, arm.next_t, arm.pos = ph, t0, tuple(ph.target)
        return True

    # -- conflicts -----------------------------------------------------------------------
    def _known(self, arm: _Arm, t: float) -> "_Known":
        """``arm``'s known motion from ``t`` on (its current phase, then holding its last pose)."""
        if not arm.segs:
            return _Known(np.array([t]), np.array([arm.pos], dtype=float), t, arm.cur, arm.base)
        tb: list = []
        pts: list = []
        for s in reversed(arm.segs):
            end = s.t1 if s.t1 is not None else s.t0
            tb += [end, s.t0]
            pts += [s.p1, s.p0]
            if s.t0 <= t:
                break
        horizon = arm.next_t if math.isfinite(arm.next_t) else t
        return _Known(
            np.asarray(tb[::-1], dtype=float), np.asarray(pts[::-1], dtype=float), max(horizon, t), arm.cur, arm.base
        )

    def _proposed(self, arm: _Arm, ph: _Phase, t: float, t_start: float, path: np.ndarray) -> "_Known":
        """``arm`` holding its pose from ``t``, then driving ``path`` from ``t_start`` (as ``ph``)."""
        tb, pts, t0 = [t, t_start], [path[0], path[0]], t_start
        for p, q in zip(path[:-1], path[1:]):
            t0 += float(np.hypot(*(q - p))) / self.speed
            tb.append(t0)
            pts.append(q)
        return _Known(np.asarray(tb), np.asarray(pts, dtype=float), t0, ph, arm.base)

    def _sample_times(self, t: float, t_end: float) -> np.ndarray:
        m = int(math.ceil((t_end - t) / self.ex.dt))
        return np.append(t + self.ex.dt * np.arange(max(m, 1)), t_end)

    def _gaps(
        self,
        arm: _Arm,
        ph: _Phase,
        cand: np.ndarray,
        times: np.ndarray,
        other: "_Known",
        other_pos: np.ndarray,
        moving_until: np.ndarray,
        exact_below: float,
        decided_below: float,
    ) -> np.ndarray:
        """Gaps of candidate end-effector paths ``cand`` (``(c, m, 2)``) to ``other`` (``(m, 2)``), masked.

        ``moving_until`` (per candidate): when the candidate's move ends; the
        handoff exemptions last no longer than the candidate's move. Gaps of
        ``exact_below`` or more may be reported as any value at least that large,
        gaps below ``decided_below`` as any value below it.
        """
        gaps = arm_clearance(
            arm.base,
            cand,
            other.base,
            other_pos[None],
            self.ex.arm_radius,
            self.tool_radius,
            self.ex.wrist,
            exact_below,
            decided_below,
        )
        oph = other.cur
        if oph is None:
            return gaps
        shared = {x for x in (ph.rdv, ph.dep) if x is not None} & {x for x in (oph.rdv, oph.dep) if x is not None}
        if not shared:
            return gaps
        moving = times[None, :] <= moving_until[:, None]
        if ph.rdv is not None and ph.rdv == oph.rdv:
            # The two arms of a handoff meet by design. A partner waiting at the handoff point holds
            # its pose there until this arm arrives, and a partner on its way there then waits there:
            # exempt for all of this arm's move, not only the known part of the partner's phase.
            until = math.inf if oph.kind in GATES or oph.target == self.hand else other.horizon
            return np.where(moving & (times <= until)[None, :], np.inf, gaps)
        # Leaving a handoff: ignore contact while both are still at the handoff point (the other arm
        # holding its pose there after its phase too: it leaves, or waits there for the next handoff).
        near = self.hand_radius
        h = np.asarray(self.hand)
        both = (np.hypot(*np.moveaxis(cand - h, -1, 0)) < near) & (np.hypot(*np.moveaxis(other_pos - h, -1, 0)) < near)[
            None
        ]
        return np.where(both & moving, np.inf, gaps)

    def _check(
        self,
        arm: _Arm,
        ph: _Phase,
        t: float,
        paths: np.ndarray,
        durations: np.ndarray,
        known: Optional["_Known"] = None,
        limit: Optional[float] = None,
    ) -> np.ndarray:
        """Per candidate polyline (``(c, v, 2)``, from ``t``): whether it clears the other arm's known motion.

        Clearing means a gap of at least ``limit`` throughout (default: the executor's ``clearance``).
        """
        limit = self.ex.clearance if limit is None else limit
        other = known if known is not None else self._known(self.arms[1 - arm.k], t)
        t_end = max(t + float(np.max(durations)), other.horizon)
        times = self._sample_times(t, t_end)
        until = t + np.asarray(durations, dtype=float)
        ok = np.zeros(len(paths), dtype=bool)
        todo = np.arange(len(paths))
        if len(times) > 4 * COARSE and not self._masked(ph, other):
            # Every COARSE-th sample first: a candidate that fails there fails; one that clears
            # there by the distance the gap can change in half a stride (both arms at full speed)
            # clears everywhere; only the others are sampled finely, and only between coarse
            # samples where they do not clear by that much. Same answer, less work.
            coarse = np.append(times[::COARSE], times[-1])
            margin = limit + self.shape_speed * COARSE * self.ex.dt
            coarse_gaps = self._gaps(
                arm,
                ph,
                self._sample(t, paths, coarse),
                coarse,
                other,
                self._sample_other(other, coarse),
                until,
                margin,
                limit,
            )
            gaps = coarse_gaps.min(axis=1)
            sure = gaps >= margin
            ok[sure] = True
            todo = np.flatnonzero(~sure & (gaps >= limit))
            if len(todo):
                # A fine sample lies between coarse samples j // COARSE and the next one.
                close = (coarse_gaps[todo] < margin).any(axis=0)
                block = np.arange(len(times)) // COARSE
                times = times[close[block] | close[block + 1]]
        if len(todo) and not len(times):
            ok[todo] = True
        elif len(todo):
            gaps = self._gaps(
                arm,
                ph,
                self._sample(t, paths[todo], times),
                times,
                other,
                self._sample_other(other, times),
                until[todo],
                limit,
                limit,
            ).min(axis=1)
            ok[todo] = gaps >= limit
        return ok

    def _sample(self, t: float, paths: np.ndarray, times: np.ndarray) -> np.ndarray:
        return path_positions(t, paths, self.speed, times)

    @staticmethod
    def _sample_other(other: "_Known", times: np.ndarray) -> np.ndarray:
        return np.stack(
            [np.interp(times, other.tb, other.pts[:, 0]), np.interp(times, other.tb, other.pts[:, 1])], axis=-1
        )

    @staticmethod
    def _masked(ph: _Phase, other: "_Known") -> bool:
        """Whether the handoff exemptions may apply between ``ph`` and the other arm's phase."""
        oph = other.cur
        return oph is not None and bool(
            {x for x in (ph.rdv, ph.dep) if x is not None} & {x for x in (oph.rdv, oph.dep) if x is not None}
        )

    def _resolve(self, arm: _Arm, ph: _Phase, t: float) -> Optional[_Phase]:
        """Check ``arm``'s move ``ph`` from ``t``; return the phase to drive, or None if the arm yields."""
        other = self.arms[1 - arm.k]
        path = np.array([[arm.pos, *ph.via, ph.target]], dtype=float)
        dur = np.array([self._length(path[0]) / self.speed])
        known = self._known(other, t)
        # Each arm's shapes over the check stay within the hull of its base and its path points,
        # widened by how far a shape reaches out: far-apart hulls need no sampling.
        mine = np.concatenate([np.asarray([arm.base], dtype=float), path[0]])
        theirs = np.concatenate([np.asarray([other.base], dtype=float), known.pts])
        if separation(mine, theirs) >= self._reach_out(mine) + self._reach_out(theirs) + self.ex.clearance:
            return ph
        ok = self._check(arm, ph, t, path, dur, known)
        if ok[0]:
            return ph
        oph = other.cur
        if oph is None:  # the other arm starts a phase at this very time and will check it itself
            return ph
        if other.done:  # the other arm is at rest for good: nothing can give way
            self.unresolved += 1
            return ph
        if oph.kind in GATES or oph.kind in ("yield-wait", "retreat", RESUME):
            loser = other  # a waiting or yielding arm gives way
        elif oph.kind in OPS:
            loser = arm  # picks, places and exchanges are not interrupted
        else:
            keeps = arm if (arm.motion_begin, arm.k) < (other.motion_begin, other.k) else other
            loser = other if keeps is arm else arm
        self.n_yields += 1
        if loser is arm:
            self._yield_before(arm, ph, t)
            return None
        outcome = self._interrupt(other, t, arm, ph, path[0], float(dur[0]))
        if outcome == CLEARS:
            return ph
        # The other arm cannot clear in time while this one drives: it retreats first, this one
        # waits; or it cannot get out past this one at all, and this one backs off to let it out.
        self.n_yields += 1
        self._yield_before(arm, ph, t, free=other if outcome == TRAPPED else None)
        return None

    def _reach_out(self, hull: np.ndarray) -> float:
        """How far an arm's shape reaches beyond the hull of its base ``hull[0]`` and end-effector path ``hull[1:]``.

        The tool disc reaches ``tool_radius`` beyond the end-effector. A wrist
        point lies ``side`` from the line from the base to the end-effector and
        ``back`` behind the end-effector along it, so within ``side`` of that
        segment (inside the hull) when the end-effector is at least ``back``
        from the base; nearer, within ``hypot(back, side)`` of the end-effector.
        """
        if self.ex.wrist is None:
            return self.tool_radius
        back, side = self.ex.wrist
        base, line = hull[0], hull[1:]
        a, b = line[:-1], line[1:]
        if len(line) == 1:
            near = float(np.hypot(*(line[0] - base)))
        else:
            near = float(np.sqrt(point_seg2(base[0], base[1], a[:, 0], a[:, 1], b[:, 0], b[:, 1]).min()))
        reach = side if near >= back else math.hypot(back, side)
        return max(self.tool_radius, reach + self.ex.arm_radius)

    @staticmethod
    def _length(points: np.ndarray) -> float:
        return float(np.sum(np.hypot(*np.diff(points, axis=0).T)))

    def _yield_before(self, arm: _Arm, ph: _Phase, t: float, free: Optional[_Arm] = None) -> None:
        """``arm`` gives way before starting ``ph``: a detour, else a retreat and a wait.

        The retreat goes as far as clears the other arm. With ``free`` (the other arm, which has
        no way out past this one where it is) it goes to the nearest point that keeps the arms
        apart, if only inside the clearance, and from which ``free`` can retreat (``_way_out``):
        staying would leave it as trapped as before.
        """
        if arm.window is None:
            arm.window = (t, self.fc.travel(arm.pos, ph.target))
        detour = None if free is not None else self._detour(arm, ph, t)
        if detour is not None:
            self.n_detours += 1
            arm.program.appendleft(detour)
            return
        tags = dict(rdv=ph.rdv, dep=ph.dep)
        arm.program.appendleft(_way_back(ph))
        arm.program.appendleft(_Phase("yield-wait", ph.action, **tags))
        point = None
        if free is not None:
            q, ok, durations = self._retreat_points(arm, ph, t, limit=0.0, every=True)
            ok[0] = False  # staying where it is
            fph = _Phase("retreat", free.cur.action, rdv=free.cur.rdv, dep=free.cur.dep)
            fq, fd = self._retreat_candidates(free)
            for j in np.flatnonzero(ok):
                # From there, this arm's way back (which waits for it) must let `free` out.
                t1, back = t + float(durations[j]), np.array([q[j], *ph.via, ph.target], dtype=float)
                if self._way_out(free, fph, t1, fq, fd, arm, ph, back) is not None:
                    point = tuple(map(float, q[j]))
                    break
        if point is None:
            q, ok, _ = self._retreat_points(arm, ph, t)
            if not ok.any():
                # Not even the rest point clears in time: wait where it is for the other arm's
                # phase to end (a way back through the other arm would be a contact).
                self.unresolved += 1
                point = arm.pos
            else:
                point = tuple(map(float, q[int(np.argmax(ok))]))
        if point != arm.pos:
            arm.program.appendleft(_Phase("retreat", ph.action, target=point, **tags))

    def _detour(self, arm: _Arm, ph: _Phase, t: float) -> Optional[_Phase]:
        via = self.via[arm.k]
        p0, p1 = np.asarray(arm.pos), np.asarray(ph.target)
        far = (np.hypot(*(via - p0).T) > 1e-9) & (np.hypot(*(via - p1).T) > 1e-9)
        via = via[far]
        if not len(via):
            return None
        paths = np.stack([np.broadcast_to(p0, via.shape), via, np.broadcast_to(p1, via.shape)], axis=1)
        lengths = np.hypot(*(via - p0).T) + np.hypot(*(p1 - via).T)
        ok = self._check(arm, ph, t, paths, lengths / self.speed)
        if not ok.any():
            return None
        best = int(np.flatnonzero(ok)[np.argmin(lengths[ok])])
        return replace(
            ph,
            kind="detour",
            base_kind=ph.base_kind or ph.kind,
            via=(tuple(map(float, via[best])),),
            begins=False,
            closes=True,
        )

    def _retreat_candidates(self, arm: _Arm) -> tuple[np.ndarray, np.ndarray]:
        """Where ``arm`` may retreat to from where it is, and how long each retreat takes: the points
        on the way to rest (nearest first), then the via points of its reach strip (nearest first)."""
        p0, home = np.asarray(arm.pos), np.asarray(arm.rest)
        aside = self.via[arm.k][np.argsort(np.hypot(*(self.via[arm.k] - p0).T), kind="stable")]
        q = np.concatenate([p0[None] + RETREAT_FRACTIONS[:, None] * (home - p0)[None], aside])
        return q, np.hypot(*(q - p0).T) / self.speed

    def _retreat_points(
        self,
        arm: _Arm,
        ph: _Phase,
        t: float,
        known: Optional[_Known] = None,
        limit: Optional[float] = None,
        every: bool = False,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Retreat candidates, whether each clears the other arm (by ``limit``, default the
        clearance), their durations.

        First the points on the way to rest (nearest first); then, for when that
        line itself passes the other arm, the via points of the arm's reach strip
        (nearest first): stepping aside. The points aside are checked only when no
        point on the way to rest clears, unless ``every``.
        """
        q, durations = self._retreat_candidates(arm)
        paths = np.stack([np.broadcast_to(np.asarray(arm.pos), q.shape), q], axis=1)
        rph = _Phase("retreat", ph.action, rdv=ph.rdv, dep=ph.dep)
        # The callers take the first candidate that clears: the points towards rest are checked
        # first, and (unless every point is asked for) the points aside only when none of those clears.
        ok = np.zeros(len(q), dtype=bool)
        first = len(RETREAT_FRACTIONS)
        ok[:first] = self._check(arm, rph, t, paths[:first], durations[:first], known, limit)
        if every or not ok.any():
            ok[first:] = self._check(arm, rph, t, paths[first:], durations[first:], known, limit)
        return q, ok, durations

    def _way_out(
        self,
        arm: _Arm,
        rph: _Phase,
        t: float,
        q: np.ndarray,
        durations: np.ndarray,
        by: _Arm,
        by_ph: _Phase,
        by_path: np.ndarray,
    ) -> Optional[int]:
        """The first retreat candidate of ``q`` that gets ``arm`` out of ``by``'s way while ``by``
        waits for the retreat to end (``by`` then drives ``by_path`` as ``by_ph``); or None.

        First a retreat that keeps the clearance throughout. Failing that, one that comes inside
        the clearance, never into contact, while ``by`` holds its pose, to a point from which
        ``by``'s motion keeps the full clearance (not staying put): two arms left just outside the
        clearance of each other, each about to move through the other's pose, can have no
        retreat that keeps the clearance (the way to rest starts towards the other arm), and each
        would give way to the other in turn without end.
        """
        here = np.asarray(arm.pos)
        for j, d in enumerate(durations):  # nearest first; stop at the first that clears
            path = np.stack([here, q[j]])[None]
            if self._check(
                arm, rph, t, path, durations[j : j + 1], self._proposed(by, by_ph, t, t + float(d), by_path)
            )[0]:
                return j
        for j in range(1, len(q)):
            d = float(durations[j])
            path = np.stack([here, q[j]])[None]
            hold = self._proposed(by, by_ph, t, t + d, by_path[:1])
            if not self._check(arm, rph, t, path, durations[j : j + 1], hold, limit=0.0)[0]:
                continue
            still = np.stack([q[j], q[j]])[None]
            after = self._proposed(by, by_ph, t + d, t + d, by_path)
            if self._check(arm, rph, t + d, still, np.zeros(1), after)[0]:
                return j
        return None

    def _interrupt(self, arm: _Arm, t: float, by: _Arm, by_ph: _Phase, by_path: np.ndarray, by_dur: float) -> str:
        """``arm`` gives way at ``t`` to ``by``, which is about to drive ``by_ph`` along ``by_path``.

        Returns :data:`CLEARS` if ``arm`` clears ``by``'s motion in time;
        :data:`RETREATS` if ``by`` must wait for ``arm``'s retreat (which is then under
        way); :data:`TRAPPED` if no retreat gets ``arm`` out past ``by`` where it is
        (``arm`` stays, and ``by`` gives way to it instead).
        """
        ph = arm.cur
        while arm.segs and arm.segs[-1].t0 > t:  # cut the trajectory at t
            arm.segs.pop()
        if arm.segs:
            s = arm.segs[-1]
            end = s.t1 if s.t1 is not None else t
            u = 0.0 if end <= s.t0 else min(1.0, (t - s.t0) / (end - s.t0))
            arm.pos = (s.p0[0] + u * (s.p1[0] - s.p0[0]), s.p0[1] + u * (s.p1[1] - s.p0[1]))
            s.t1, s.p1 = t, arm.pos
        tags = dict(rdv=ph.rdv, dep=ph.dep)
        if ph.kind in GATES:
            if arm.window is None:
                arm.window = (t, 0.0)
            arm.program.appendleft(ph)  # wait again once back
            # Leaving the handoff point, the arm is no longer there for its partner: its arrival
            # counts again when it is back (else the partner would exchange with an absent arm).
            arrived = ()
            if ph.rdv is not None:
                e = ("at_r" if self.plan.actions[ph.rdv].arms[1] == arm.k else "at_g", ph.rdv)
                if self.events.pop(e, None) is not None:
                    arrived = (e,)
            arm.program.appendleft(
                _Phase(
                    "reapproach",
                    ph.action,
                    target=arm.pos,
                    emits=arrived,
                    base_kind="travel",
                    begins=True,
                    closes=True,
                    **tags,
                )
            )
        elif ph.kind in MOVES + ("reapproach", "detour"):
            if arm.window is None:
                arm.window = (t, self.fc.travel(arm.pos, ph.target))
            arm.program.appendleft(_way_back(ph))
        if ph.kind == "retreat":
            wait = arm.program.popleft()  # its yield-wait is queued already
        else:
            wait = _Phase("yield-wait", ph.action, **tags)
        # Retreat as little as clears `by`'s motion starting now; else as little as clears it
        # if `by` waits for the retreat to end.
        q, ok, durations = self._retreat_points(arm, ph, t, self._proposed(by, by_ph, t, t, by_path))
        cleared = bool(ok.any())
        if cleared:
            j = int(np.argmax(ok))
        else:
            late = self._way_out(arm, _Phase("retreat", ph.action, **tags), t, q, durations, by, by_ph, by_path)
            if late is None:
                # No way out while `by` comes: stay, and let `by` give way instead (it retries the
                # interrupted motion right after `by` has committed its yield).
                self._add_seg(arm, t, t, arm.pos, arm.pos, "yield-wait", "yield", ph.action, wait)
                arm.cur, arm.next_t = wait, t
                return TRAPPED
            j = late
        point = tuple(map(float, q[j]))
        if point != arm.pos:
            arm.program.appendleft(wait)
            retreat = _Phase("retreat", ph.action, target=point, **tags)
            self._add_seg(arm, t, t + float(durations[j]), arm.pos, point, "retreat", "yield", ph.action, retreat)
            arm.cur, arm.next_t, arm.pos = retreat, t + float(durations[j]), point
        else:
            until = t + by_dur
            self._add_seg(arm, t, until, arm.pos, arm.pos, "yield-wait", "yield", ph.action, wait)
            arm.cur, arm.next_t = wait, until
        return CLEARS if cleared else RETREATS

    # -- results -----------------------------------------------------------------------------
    def audit(self) -> tuple[float, float, float]:
        """(smallest gap, when, seconds in contact) of the two arms over the whole execution, every ``dt``.

        Contact is a gap below 0 (the clearance is a margin of the checks);
        the handoff exemptions of the checks apply.
        """
        segs = [a.segs for a in self.arms]
        T = max((s[-1].t1 or s[-1].t0) for s in segs if s) if any(segs) else 0.0
        if T <= 0:
            return math.inf, 0.0, 0.0
        times = np.arange(0.0, T + self.ex.dt, self.ex.dt)
        pos, rdv, dep = [], [], []
        for a in self.arms:
            tb, pts = breakpoints([(x.t0, x.t1 if x.t1 is not None else x.t0, x.p0, x.p1) for x in a.segs], a.base)
            pos.append(np.stack([np.interp(times, tb, pts[:, 0]), np.interp(times, tb, pts[:, 1])], axis=-1))
            if a.segs:
                idx = np.clip(np.searchsorted([x.t0 for x in a.segs], times, side="right") - 1, 0, len(a.segs) - 1)
                rdv.append(np.array([-1 if x.rdv is None else x.rdv for x in a.segs])[idx])
                dep.append(np.array([-1 if x.dep is None else x.dep for x in a.segs])[idx])
            else:
                rdv.append(np.full(len(times), -1))
                dep.append(np.full(len(times), -1))
        a0, a1 = self.arms
        gaps = arm_clearance(a0.base, pos[0], a1.base, pos[1], self.ex.arm_radius, self.tool_radius, self.ex.wrist)
        # The checks' handoff exemption, which they test at their own sample times: an end-effector
        # the audit samples within one step's travel outside its radius was inside it at a check's.
        near = self.hand_radius + self.speed * self.ex.dt
        h = np.asarray(self.hand)
        both_near = (np.hypot(*(pos[0] - h).T) < near) & (np.hypot(*(pos[1] - h).T) < near)
        meet = (rdv[0] >= 0) & (rdv[0] == rdv[1])
        leave = np.zeros(len(times), dtype=bool)
        for a0 in (rdv[0], dep[0]):
            for a1 in (rdv[1], dep[1]):
                leave |= (a0 >= 0) & (a0 == a1)
        gaps = np.where(meet | (leave & both_near), np.inf, gaps)
        i = int(np.argmin(gaps))
        return float(gaps[i]), float(times[i]), float(np.count_nonzero(gaps < 0) * self.ex.dt)

    def result(self, message: str, wall: float) -> ExecutionResult:
        T = max((a.segs[-1].t1 for a in self.arms if a.segs and a.segs[-1].t1 is not None), default=0.0)
        busy, yld = [], []
        for a in self.arms:
            b = sum(s.t1 - s.t0 for s in a.segs if s.cat == "busy" and s.t1 is not None)
            y = sum(s.t1 - s.t0 for s in a.segs if s.cat == "yield" and s.t1 is not None)
            busy.append(b + a.credit)
            yld.append(max(0.0, y - a.credit))
        idle = tuple(max(0.0, T - b - y) for b, y in zip(busy, yld))
        errors = tuple(float(np.hypot(*(self.obj_pos[i] - self.inst.goal[i]))) for i in range(self.inst.n))
        min_gap, min_gap_time, contact = self.audit()
        if not message and contact > 0 and self.ex.conflicts:  # without conflicts the arms ignore each other
            message = f"the arms touch for {contact:.2f} s (first closest at t={min_gap_time:.2f} s)"
        if not message and max(errors, default=0.0) > self.inst.tol:
            message = f"object {int(np.argmax(errors))} is {max(errors):.3g} m from its goal"
        yielding = (yld[0], yld[1])
        return ExecutionResult(
            executor="kinematic",
            success=not message,
            message=message,
            execution_time=T,
            busy=(busy[0], busy[1]),
            yielding=yielding,
            idle=idle,
            conflict_proportion=conflict_proportion(yielding, T),
            n_yields=self.n_yields,
            n_detours=self.n_detours,
            pose_errors=errors,
            wall_time=wall,
            meta={
                "conflicts": self.ex.conflicts,
                "dt": self.ex.dt,
                "arm_radius": self.ex.arm_radius,
                "clearance": self.ex.clearance,
                "resume_time": self.ex.resume_time,
                "wrist": None if self.ex.wrist is None else list(self.ex.wrist),
                "unresolved_conflicts": self.unresolved,
                "min_gap": min_gap if math.isfinite(min_gap) else None,
                "min_gap_time": min_gap_time,
                "contact_time": contact,
                "fc": self.fc.as_meta(),
            },
        )

    def trace(self) -> KinematicTrace:
        segs = tuple(
            tuple((s.t0, s.t1 if s.t1 is not None else s.t0, s.p0, s.p1, s.kind, s.cat, s.action) for s in a.segs)
            for a in self.arms
        )
        T = max((s[1] for arm in segs for s in arm), default=0.0)
        return KinematicTrace(
            self.inst,
            (self.arms[0].base, self.arms[1].base),
            (segs[0], segs[1]),
            tuple(tuple(e) for e in self.obj_events),
            self.ex.arm_radius,
            self.tool_radius,
            T,
            self.hand,
            self.ex.wrist,
        )
