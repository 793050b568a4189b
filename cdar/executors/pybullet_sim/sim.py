"""One PyBullet execution: the loop that advances both arms' scripts, checks conflicts
every few steps and steps the physics, made of the parts of this package."""

from __future__ import annotations

import math
import os
import sys
import time
from typing import TYPE_CHECKING, Optional

from cdar.errors import MissingExtraError
from cdar.executors.base import ExecutionResult
from cdar.executors.pybullet_sim.conflicts import _Conflicts
from cdar.executors.pybullet_sim.contacts import Touch, _Contacts
from cdar.executors.pybullet_sim.motion import _Motion
from cdar.executors.pybullet_sim.scene import _Scene
from cdar.executors.pybullet_sim.script import _Script
from cdar.executors.pybullet_sim.state import SLEEP_EVERY, STILL_SPEED, ExecutorConfigError, _Abort, _Arm
from cdar.executors.pybullet_sim.stats import execution_result
from cdar.executors.pybullet_sim.video import render_frame
from cdar.model import Instance
from cdar.plan import Plan
from cdar.timing import fc_timeline, plan_orders

if TYPE_CHECKING:
    from cdar.executors.pybullet_exec import PybulletExecutor


def import_pybullet():
    """The ``pybullet`` module, its import's build banner (printed by its C code on stdout) discarded.

    The banner would otherwise land in every job's output and in a CLI's stdout, which scripts read.
    """
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            try:
                import pybullet
            except ModuleNotFoundError as exc:
                raise MissingExtraError(exc.name or "pybullet", "sim") from None
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    return pybullet


class _Sim(_Scene, _Motion, _Script, _Conflicts, _Contacts):
    """One execution: the PyBullet worlds, the two arms' scripts and the clock."""

    def __init__(self, ex: PybulletExecutor, instance: Instance, plan: Plan):
        p = import_pybullet()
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
        self.touches: dict[tuple, Touch] = {}  # (resting object, toucher, action) -> its contacts
        self._body_object: dict[int, int] = {}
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

    def run(self) -> None:
        p, ex = self.p, self.ex
        dt = ex.dt
        frame_every = (1.0 / ex.video_fps) if ex.video or ex.storyboard else math.inf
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
            self._carry(dt)
            p.stepSimulation(physicsClientId=self.cid)
            self._record_contacts()
            self.t += dt
            step += 1
            if ex.gui:  # watching: no faster than real time
                lag = self.t - (time.perf_counter() - wall0)
                if lag > 0.005:
                    time.sleep(lag)
            if self.t >= next_frame:
                self._frame()
                next_frame += frame_every
        if ex.video or ex.storyboard:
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

    # -- output -----------------------------------------------------------------------------
    def _frame(self) -> None:
        self.frames.append(render_frame(self.p, self.cid, self.inst, self.ex.video_size))

    def result(self, message: str, wall: float) -> ExecutionResult:
        return execution_result(self, message, wall)
