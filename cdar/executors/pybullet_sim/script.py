"""A plan turned into each arm's script of a PyBullet execution, and grasping.

Each arm works through its actions in the order of the plan's FC timeline:
travel above the object, wait for its precedences, descend, grip, ascend, carry,
wait until the target is vacated, descend, release, ascend; a handoff's giver
carries to the handoff point and holds, its receiver meets it there and takes
the object over. A grasp is rigid: from the grip on, the held object keeps its
pose relative to the tool (:meth:`_Script._carry`, every physics step), as a
suction cup holds it, instead of hanging from the tool on a constraint that lets
it lag and tilt into its neighbours when it is set down beside them."""

from __future__ import annotations

from typing import Optional

import numpy as np

from cdar.executors.pybullet_sim.state import CARRY_HEIGHT, HANDOFF_HEIGHT, PICK_SLACK, _Abort, _Arm, _Op


class _Script:
    """The arms' scripts and grasps of :class:`~cdar.executors.pybullet_sim.sim._Sim`
    (reads ``acts``, ``tl``, ``prev_obj``, ``vacates``; marks ``lifted``, ``placed``, ``at_hand``, ``exchanged``)."""

    def _obj_xy(self, i: int) -> np.ndarray:
        pos, _ = self.p.getBasePositionAndOrientation(self.objects[i], physicsClientId=self.cid)
        return np.array(pos[:2])

    def _side(self, k: int, i: int) -> np.ndarray:
        """Where arm ``k`` grasps the object of action ``i``, from the centre of its top.

        Centred, except in a handoff: there the two tools share one top, ``r/2`` off centre
        each, towards the side the arm rests on (``aside`` of :func:`cdar.model.arm_mounts`:
        with the arms beside the left and right edges arm 0 towards y = 0 and arm 1 towards
        y = H), across the line between the bases, so that neither offset takes a tool
        nearer its own base, where reach ends.
        """
        if not self.acts[i].is_handoff:
            return np.zeros(2)
        return 0.5 * self.inst.radius * self.arms[k].aside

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

        def ascend(i, on_done=None):  # straight up from wherever the tool is, to carry height
            return _Op(
                "move",
                i,
                "ascend",
                low=True,
                target=lambda: np.array([*self._tool(arm(), arm().q)[:2], CARRY_HEIGHT]),
                on_done=on_done,
            )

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
                ops.append(ascend(i, on_done=lambda i=i: self.lifted.add(i)))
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
            ops.append(ascend(i))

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
                f"where action {i} picks it ({self.touch_report(a.object)})"
            )
        return xy

    def _obj_top(self, obj: int) -> float:
        pos, _ = self.p.getBasePositionAndOrientation(self.objects[obj], physicsClientId=self.cid)
        return float(pos[2]) + self.ex.object_height / 2

    def _attach(self, k: int, obj: int) -> None:
        p, arm = self.p, self.arms[k]
        tool = self._tool(arm, arm.q)
        b = self.objects[obj]
        p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=self.cid)
        pos, orn = p.getBasePositionAndOrientation(b, physicsClientId=self.cid)
        arm.holding = obj
        arm.grasp, arm.grasp_orn, arm.carried_at = np.array(pos) - tool, orn, np.array(pos)
        arm.offset = tool[:2] - np.array(pos[:2])

    def _hold(self, arm: _Arm, dt: Optional[float]) -> None:
        """Put ``arm``'s held object where its grasp holds it, moving as the tool has moved over the last
        ``dt`` seconds (for the contacts it makes), or at rest (``dt`` None)."""
        b = self.objects[arm.holding]  # type: ignore[index]  # called only while holding
        pos = self._tool(arm, arm.q) + arm.grasp
        velocity = [0.0] * 3 if dt is None else ((pos - arm.carried_at) / dt).tolist()
        arm.carried_at = pos
        self.p.resetBasePositionAndOrientation(b, pos.tolist(), arm.grasp_orn, physicsClientId=self.cid)
        self.p.resetBaseVelocity(b, velocity, [0.0, 0.0, 0.0], physicsClientId=self.cid)

    def _carry(self, dt: float) -> None:
        """Put each held object where its grasp holds it, moving as the tool moves (every physics step)."""
        for arm in self.arms:
            if arm.holding is not None:
                self._hold(arm, dt)

    def _detach(self, k: int) -> None:
        arm = self.arms[k]
        if arm.holding is not None:  # let go at rest where the grasp holds it: it drops its 2 mm straight down
            self._hold(arm, None)
        arm.holding = None

    def _release(self, k: int, i: int) -> None:
        self._detach(k)
        self.placed.add(i)

    def _exchange(self, i: int, obj: int, k: int) -> None:
        giver = self.acts[i].arms[0]
        self._attach(k, obj)
        self._detach(giver)
        self.exchanged.add(i)
