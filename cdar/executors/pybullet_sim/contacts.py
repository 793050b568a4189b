"""Who touched a resting object: contacts of the arms' links and of the objects they hold with
the objects resting on the table, recorded every physics step from PyBullet's contact points
(``getContactPoints``), so that a failed execution names what pushed the object that failed it.

A *touch* is a contact point at zero or negative distance (the two shapes meet or
interpenetrate) between a resting object and either an arm link that collides with objects
(the base, shoulder, upper arm and forearm: the wrist and the suction tool pass over the tops
and do not collide with objects) or an object an arm holds. Contacts between resting objects
are not recorded: a resting object pushed by a neighbour that was itself pushed is traced back
through that neighbour's touches (:meth:`_Contacts.touch_report`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

#: The UR5e's links by PyBullet link index (cdar.executors.ur5e's URDF: ``base_link`` is -1).
LINK_NAMES = {
    -1: "base",
    0: "shoulder",
    1: "upper arm",
    2: "forearm",
    3: "wrist 1",
    4: "wrist 2",
    5: "wrist 3",
    6: "flange",
    7: "suction tool",
}


@dataclass
class Touch:
    """Contacts of one toucher with one resting object while its arm served one action."""

    obj: int  # the resting object touched
    by: str  # "object 5 held by arm 0" or "arm 1 forearm"
    action: Optional[int]  # the action the toucher's arm was serving
    label: str  # the arm's op then (descend, carry, ...)
    first: float  # simulated time of the first and last contact (s)
    last: float
    depth: float = 0.0  # deepest interpenetration seen (m)

    def describe(self) -> str:
        during = f" ({self.label} of action {self.action})" if self.action is not None else f" ({self.label})"
        return f"{self.by}{during} at t = {self.first:.2f}-{self.last:.2f} s, {self.depth * 1000:.1f} mm deep"


class _Contacts:
    """The touch record of :class:`~cdar.executors.pybullet_sim.sim._Sim` (reads ``p``, ``cid``, ``objects``,
    ``arms``, ``t``; fills ``touches``)."""

    def _record_contacts(self) -> None:
        p, cid = self.p, self.cid
        held = {a.holding for a in self.arms if a.holding is not None}
        index = self._object_index()
        for arm in self.arms:
            op = arm.op
            sources = [(arm.body, None)]
            if arm.holding is not None:
                sources.append((self.objects[arm.holding], arm.holding))
            for body, obj in sources:
                for c in p.getContactPoints(bodyA=body, physicsClientId=cid):
                    j = index.get(c[2])
                    if j is None or j in held or c[8] > 0.0:
                        continue
                    by = f"object {obj} held by arm {arm.k}" if obj is not None else f"arm {arm.k} {LINK_NAMES[c[3]]}"
                    key = (j, by, op.action if op else None)
                    touch = self.touches.get(key)
                    if touch is None:
                        touch = self.touches[key] = Touch(j, by, key[2], op.label if op else "rest", self.t, self.t)
                    touch.last, touch.depth = self.t, max(touch.depth, -float(c[8]))

    def _object_index(self) -> dict[int, int]:
        if len(self._body_object) != len(self.objects):
            self._body_object = {b: i for i, b in enumerate(self.objects)}
        return self._body_object

    def touch_report(self, obj: int) -> str:
        """What touched resting object ``obj`` (or, if nothing did, the neighbours that touched it), in words."""
        mine = [t for t in self.touches.values() if t.obj == obj]
        if mine:
            return "touched by " + "; ".join(t.describe() for t in sorted(mine, key=lambda t: t.first))
        return "touched by no arm and no held object"

    def touched_by_arm(self) -> list[Touch]:
        """The touches of resting objects by an arm's own links (not by what it holds)."""
        return [t for t in self.touches.values() if " held by " not in t.by]
