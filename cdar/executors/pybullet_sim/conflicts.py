"""The conflict policy of a PyBullet execution: look-ahead distance checks in the
collision-only world, the priority between the arms, and yielding and resuming
(the rules are in the module docstring of :mod:`cdar.executors.pybullet_exec`)."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from cdar.executors import ur5e
from cdar.executors.pybullet_sim.state import CARRY_HEIGHT, SEPARATION, STALL, _Arm, _Op


class _Conflicts:
    """Who yields to whom in :class:`~cdar.executors.pybullet_sim.sim._Sim` (counts ``n_yields``,
    ``contact_time`` and the ``yield_log``)."""

    def _pair_distance(self, arm: _Arm, q: np.ndarray, q_other: np.ndarray) -> float:
        return self._distance(*((q, q_other) if arm.k == 0 else (q_other, q)))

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
            self._yielding(yielder, now)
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

    def _yielding(self, yielder: _Arm, now: float) -> None:
        """One conflict check while ``yielder`` gives way (``now``: the arms' distance): how it backs
        off, whether the arm with priority stops short of it, and whether it resumes."""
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
        if not other.paused:
            other.paused_since = None
        elif other.paused_since is None:
            other.paused_since = self.t
        if other.paused and self.t - other.paused_since > STALL:
            # The yielding arm has not got out of the way in that time (every way back brings it
            # closer, and straight up does not open the gap): the stopped arm gives way instead.
            other.paused, other.paused_since = False, None
            self._resume(yielder)
            self._start_yield(other)
            return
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
