"""How an arm of a PyBullet execution moves: IK in the world frame (elbow up, the tool
pointing down with a constant heading), straight tool-point lines sampled into joint
paths timed by the joint and tool speed limits, and the way back towards rest."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from cdar.executors import ur5e
from cdar.executors.pybullet_sim.state import CARRY_HEIGHT, LOW_WAYPOINT_SPACING, WAYPOINT_SPACING, _Abort, _Arm


class _Motion:
    """Joint paths of :class:`~cdar.executors.pybullet_sim.sim._Sim`'s arms (reads ``ex``, ``inst``)."""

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

    def _plan_move(self, arm: _Arm, target: np.ndarray, label: str, via_high: bool = False) -> None:
        """Joint path and times of a straight tool-point line from where ``arm`` is to ``target``."""
        start = self._tool(arm, arm.q)
        W, H = self.inst.width, self.inst.height
        what = f"{label} of action {arm.op.action}" if arm.op and arm.op.action is not None else label
        qs, pts = [arm.q.copy()], [start]
        if via_high:  # back to carry height above the target first (after a yield)
            above = np.array([target[0], target[1], max(CARRY_HEIGHT, target[2])])
            lift = np.array([start[0], start[1], max(CARRY_HEIGHT, start[2])])
            legs = [(start, lift), (lift, above), (above, target)]
        else:
            legs = [(start, target)]
        if not all(0.0 <= pt[0] <= W and 0.0 <= pt[1] <= H for pt in (start, target)):
            # To or from the rest pose beside the table (or a retreat towards it): a joint-space move
            # (a straight line could pass the base axis, where the tool cannot point down), both of
            # whose ends are above carry height; a descent after it is sampled like any other.
            first = legs[1][1] if via_high else target
            qs.append(self._ik(arm, first, arm.q, what))
            pts.append(first)
            legs = [(a, b) for a, b in legs[2:] if np.linalg.norm(b - a) > 0.0] if via_high else []
        # Near the objects (descents and ascents) the joint-space interpolation between waypoints must
        # not stray from the vertical line: a held object set down beside a neighbour clears it by mm.
        spacing = LOW_WAYPOINT_SPACING if arm.op is not None and arm.op.low else WAYPOINT_SPACING
        points = []
        for a, b in legs:
            n = max(1, int(math.ceil(np.linalg.norm(b - a) / spacing)))
            points += [a + (b - a) * (j / n) for j in range(1, n + 1)]
        q = qs[-1]
        for pt in points:
            q = self._ik(arm, pt, q, what)
            qs.append(q)
        self._set_path(arm, np.array(qs), np.array(pts + points))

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
