"""The problem model: a rectangular table, uniform cylinders, two arms' reach strips.

Everything here is pure: numpy arrays in, numbers and booleans out, no file I/O.
Geometry follows ``shared/formats.md`` (``cdar-instance/1``):

* the table is ``x in [0, W]``, ``y in [0, H]``;
* arm ``k`` reaches an object iff ``reach[k][0] <= centre.x <= reach[k][1]``;
* an arrangement is feasible when every disc lies inside the table and no two
  discs overlap (centre distance ``>= 2r``), comparisons with tolerance
  ``eps = 1e-9 * max(W, H)`` so that touching discs do not overlap.

Arm sets are small bitmasks throughout cdar (``ARM0 = 1``, ``ARM1 = 2``,
``BOTH = 3``): they are what the search code keys on, so they stay ints.

Example
-------
>>> import numpy as np
>>> inst = Instance(width=0.9, height=0.6, radius=0.05, reach=strip_reach(0.9, 0.5),
...                 start=np.array([[0.1, 0.1], [0.8, 0.5]]),
...                 goal=np.array([[0.8, 0.1], [0.1, 0.5]]))
>>> inst.n, inst.arms_reaching((0.1, 0.1)), inst.arms_reaching((0.45, 0.3))
(2, 1, 3)
>>> round(inst.overlap, 12)
0.5
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence

import numpy as np

from cdar.errors import InstanceError

#: A point of the table plane, (x, y) in metres.
Point = tuple[float, float]

ARM0 = 1
ARM1 = 2
BOTH = ARM0 | ARM1
NO_ARM = 0

#: Relative tolerance of the overlap comparisons (``eps`` in formats.md).
EPS_REL = 1e-9
#: Relative tolerance of "is this the same pose" (``tol`` in formats.md).
TOL_REL = 1e-6


def strip_reach(width: float, overlap: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """Reach strips of the usual layout: arm 0 beside x = 0, arm 1 beside x = W.

    Arm 0 reaches centres with ``x <= W(1+rho)/2``, arm 1 those with
    ``x >= W(1-rho)/2``; the shared strip is ``rho * W`` wide.

    >>> strip_reach(1.0, 0.5)
    ((0.0, 0.75), (0.25, 1.0))
    """
    if not 0.0 <= overlap <= 1.0:
        raise InstanceError(f"overlap ratio rho={overlap} is outside [0, 1]")
    return ((0.0, width * (1.0 + overlap) / 2.0), (width * (1.0 - overlap) / 2.0, width))


@dataclass(frozen=True, eq=False)
class Instance:
    """One CDAR problem: table, radius, reach strips, start and goal centres.

    ``start`` and ``goal`` are read-only ``(n, 2)`` float arrays; object ``i``
    is row ``i`` of both. ``meta`` is free-form provenance (generator, seed...);
    ``min_gap`` is the clearance between discs, kept in ``meta.min_gap``.
    Construction checks shapes only; :func:`instance_problems` checks the
    geometry (use :meth:`checked` to raise on the first problem).
    """

    width: float
    height: float
    radius: float
    reach: tuple[tuple[float, float], tuple[float, float]]
    start: np.ndarray
    goal: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)
    #: Clearance, in metres, that the arrangements keep between discs (centre distance >= 2r + min_gap),
    #: so that a physics engine does not push neighbours apart; buffers keep it too. The
    #: ``cdar-instance/1`` file carries it as ``meta.min_gap`` (absent: 0): a gap given here is
    #: written there (and wins over it), none given (0) is read from there.
    min_gap: float = 0.0

    def __post_init__(self) -> None:
        gap: Any = self.min_gap if self.min_gap else self.meta.get("min_gap")
        try:
            gap = float(gap or 0.0)
        except (TypeError, ValueError):
            raise InstanceError(f"min_gap={gap!r} must be a number of metres") from None
        if gap and self.meta.get("min_gap") != gap:
            object.__setattr__(self, "meta", {**self.meta, "min_gap": gap})
        object.__setattr__(self, "min_gap", gap)
        start = np.array(self.start, dtype=float).reshape(-1, 2) if len(self.start) else np.zeros((0, 2))
        goal = np.array(self.goal, dtype=float).reshape(-1, 2) if len(self.goal) else np.zeros((0, 2))
        if start.shape != goal.shape:
            raise InstanceError(f"start has {len(start)} poses but goal has {len(goal)}: they must be the same length")
        start.setflags(write=False)
        goal.setflags(write=False)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "goal", goal)
        reach = tuple((float(a), float(b)) for a, b in self.reach)
        if len(reach) != 2:
            raise InstanceError(f"reach must give exactly two arms' [a, b] intervals, got {len(reach)}")
        object.__setattr__(self, "reach", reach)
        for name in ("width", "height", "radius"):
            object.__setattr__(self, name, float(getattr(self, name)))

    # -- sizes and tolerances -------------------------------------------------
    @property
    def n(self) -> int:
        """Number of objects."""
        return len(self.start)

    @property
    def eps(self) -> float:
        """Overlap tolerance ``1e-9 * max(W, H)``."""
        return EPS_REL * max(self.width, self.height)

    @property
    def tol(self) -> float:
        """Same-pose tolerance ``1e-6 * max(W, H)``."""
        return TOL_REL * max(self.width, self.height)

    @property
    def overlap(self) -> float:
        """Overlap ratio ``rho = (b0 - a1) / W`` of the strip layout (clipped at 0)."""
        return max(0.0, (self.reach[0][1] - self.reach[1][0]) / self.width)

    # -- reach ----------------------------------------------------------------
    def arms_reaching(self, point: Sequence[float]) -> int:
        """Bitmask of the arms that reach a disc centred at ``point``."""
        x = float(point[0])
        mask = NO_ARM
        for k, (a, b) in enumerate(self.reach):
            if a - self.eps <= x <= b + self.eps:
                mask |= 1 << k
        return mask

    def reaches(self, arm: int, point: Sequence[float]) -> bool:
        """Whether arm ``arm`` (0 or 1) reaches a disc centred at ``point``."""
        return bool(self.arms_reaching(point) >> arm & 1)

    def reach_masks(self, points: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`arms_reaching` over an ``(m, 2)`` array (``int8``)."""
        x = np.asarray(points, dtype=float).reshape(-1, 2)[:, 0]
        masks = np.zeros(len(x), dtype=np.int8)
        for k, (a, b) in enumerate(self.reach):
            masks |= ((x >= a - self.eps) & (x <= b + self.eps)).astype(np.int8) << k
        return masks

    # -- geometry ------------------------------------------------------------
    def inside_table(self, point: Sequence[float] | np.ndarray) -> bool:
        """Whether a disc centred at ``point`` lies inside the table."""
        x, y = float(point[0]), float(point[1])
        r, e = self.radius, self.eps
        return r - e <= x <= self.width - r + e and r - e <= y <= self.height - r + e

    def checked(self) -> "Instance":
        """Return ``self`` after :func:`instance_problems`; raise :class:`InstanceError` on the first."""
        problems = instance_problems(self)
        if problems:
            raise InstanceError(problems[0])
        return self


def overlapping_pairs(points: np.ndarray, radius: float, eps: float = 0.0, gap: float = 0.0) -> list[tuple[int, int]]:
    """All pairs ``i < j`` of discs closer than ``2r + gap - eps`` (centre to centre).

    >>> overlapping_pairs(np.array([[0, 0], [1, 0], [1.5, 0]]), radius=0.3)
    [(1, 2)]
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        return []
    diff = pts[:, None, :] - pts[None, :, :]
    dist = np.hypot(diff[..., 0], diff[..., 1])
    i, j = np.nonzero(np.triu(dist < 2.0 * radius + gap - eps, k=1))
    return list(zip(i.tolist(), j.tolist()))


def outside_table(points: np.ndarray, width: float, height: float, radius: float, eps: float = 0.0) -> list[int]:
    """Indices of discs that do not lie inside the ``width x height`` table."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    lo, hi_x, hi_y = radius - eps, width - radius + eps, height - radius + eps
    bad = (pts[:, 0] < lo) | (pts[:, 0] > hi_x) | (pts[:, 1] < lo) | (pts[:, 1] > hi_y)
    return [int(i) for i in np.nonzero(bad)[0]]


def arrangement_problems(points: np.ndarray, instance: Instance, label: str = "arrangement") -> list[str]:
    """Why ``points`` is not a feasible arrangement on ``instance``'s table (empty if it is)."""
    problems = []
    for i in outside_table(points, instance.width, instance.height, instance.radius, instance.eps):
        x, y = points[i]
        problems.append(
            f"{label} pose {i} at ({x:g}, {y:g}) is not inside the {instance.width:g} x {instance.height:g} table"
            f" (radius {instance.radius:g})"
        )
    for i, j in overlapping_pairs(points, instance.radius, instance.eps):
        d = float(np.hypot(*(points[i] - points[j])))
        problems.append(f"{label} poses {i} and {j} overlap: centre distance {d:g} < 2r = {2 * instance.radius:g}")
    return problems


def instance_problems(instance: Instance) -> list[str]:
    """Every reason ``instance`` is not a valid CDAR problem (empty when valid).

    Checks: positive sizes, reach intervals covering ``[r, W - r]``, feasible
    start and goal, and every start and goal reached by some arm.
    """
    problems: list[str] = []
    W, H, r = instance.width, instance.height, instance.radius
    if not (W > 0 and H > 0):
        return [f"workspace {W:g} x {H:g} must have positive width and height"]
    if not r > 0:
        return [f"radius {r:g} must be positive"]
    if 2 * r > min(W, H):
        return [f"radius {r:g} is too large for a {W:g} x {H:g} table"]
    (a0, b0), (a1, b1) = instance.reach
    if a0 > b0 or a1 > b1:
        problems.append(f"reach intervals {instance.reach} must have a <= b")
    # Coverage of [r, W - r]: the union of the two intervals must contain it.
    lo, hi = r, W - r
    (s0, e0), (s1, e1) = sorted([(a0, b0), (a1, b1)])
    e = instance.eps
    covered = s0 <= lo + e and (e0 >= hi - e or (s1 <= e0 + e and e1 >= hi - e))
    if not covered:
        problems.append(f"reach intervals {list(map(list, instance.reach))} do not cover [r, W - r] = [{lo:g}, {hi:g}]")
    if instance.n < 1:
        problems.append("the instance has no objects (n < 1)")
    problems += arrangement_problems(instance.start, instance, "start")
    problems += arrangement_problems(instance.goal, instance, "goal")
    for label, pts in (("start", instance.start), ("goal", instance.goal)):
        for i in np.nonzero(instance.reach_masks(pts) == NO_ARM)[0].tolist():
            problems.append(f"{label} pose {i} at x = {pts[i][0]:g} is reached by no arm")
    return problems


def distance(p: Iterable[float], q: Iterable[float]) -> float:
    """Euclidean distance of two points."""
    (px, py), (qx, qy) = p, q
    return float(np.hypot(px - qx, py - qy))


# -- the robot cell: where the arms stand, rest and hand over ------------------------
#: Horizontal distance of an arm's base axis outside the table edge it stands beside, metres (a
#: project choice: the UR5e's base, 7.5 cm in radius, stands clear of the table, and object
#: centres next to that edge, BASE_OFFSET + r from the axis, stay beyond ARM_REACH[0]).
BASE_OFFSET = 0.17
#: Height of an arm's base (the top of its pedestal) above the table top, metres (a project choice).
BASE_HEIGHT = 0.1
#: Horizontal distances from the base axis at which a UR5e on that pedestal puts its tool point,
#: pointing down with the elbow up, at grasp and at carry height (0.06 and 0.15 m), metres:
#: measured with :func:`cdar.executors.ur5e.ik` (the UR5e's published DH table and cdar's 0.12 m
#: suction tool) in 5 mm steps from the elbow-up posture (at carry height from 0.15 m on).
#: ``tests/test_pybullet.py`` checks the cells this module places against the IK itself.
ARM_REACH = (0.185, 0.92)
#: Default distance of the FC model's rest points beyond the table edge an arm stands beside,
#: metres (the greedy baseline's end-effectors start there too).
DEFAULT_REST_MARGIN = 0.1


@dataclass(frozen=True)
class ArmMount:
    """Where one arm stands, seen from above: the single definition every executor and the FC model use.

    ``edge`` is the point of the table edge the base stands beside, ``facing``
    the unit normal of that edge into the table (the arm faces the table
    along it), ``aside`` the unit direction along the edge in which the arm
    turns its tool off the table to rest. The base axis stands
    :data:`BASE_OFFSET` outside the edge (:attr:`base`); the FC model's rest
    point lies ``margin`` outside it (:meth:`rest`).
    """

    edge: Point
    facing: Point
    aside: Point

    @property
    def base(self) -> Point:
        """(x, y) of the base axis."""
        return (self.edge[0] - BASE_OFFSET * self.facing[0], self.edge[1] - BASE_OFFSET * self.facing[1])

    def rest(self, margin: float = DEFAULT_REST_MARGIN) -> Point:
        """The FC model's rest point: ``margin`` outside the table, between the edge and the base."""
        return (self.edge[0] - margin * self.facing[0], self.edge[1] - margin * self.facing[1])

    def farthest(self, strip: tuple[float, float], height: float) -> float:
        """Horizontal distance from the base axis to the farthest corner of ``x in strip``, ``y in [0, height]``."""
        bx, by = self.base
        return max(float(np.hypot(x - bx, y - by)) for x in strip for y in (0.0, height))


def arm_mounts(instance: Instance) -> tuple[ArmMount, ArmMount]:
    """Where the two arms stand: beside the left and right edges where that reaches, else beside the long edges.

    By default arm 0 stands beside the left edge (``x = 0``) and arm 1 beside
    the right edge (``x = W``), both at mid height (paper, Fig. 1 and Fig. 10),
    resting with the tool turned towards ``y = 0`` and ``y = H``. From there a
    UR5e reaches a strip ``[0, b]`` of a table ``H`` deep only while the far
    corners lie within :data:`ARM_REACH` (on the 0.9 x 0.6 m table: rho up to
    0.55). An arm whose strip lies beyond that stands instead beside the front
    edge (arm 0, ``y = 0``) or the back edge (arm 1, ``y = H``), at the middle
    of its strip, so that it reaches the whole strip up to the 0.9 x 0.6 m
    table's full width; it rests with its tool turned along that edge,
    towards ``x = 0`` (arm 0) or ``x = W`` (arm 1). The instance is not
    changed: where the arms stand follows from its table and reach strips.

    >>> side = arm_mounts(Instance(0.9, 0.6, 0.05, strip_reach(0.9, 0.5), [[0.1, 0.1]], [[0.2, 0.1]]))
    >>> [m.base for m in side], [m.rest() for m in side]
    ([(-0.17, 0.3), (1.07, 0.3)], [(-0.1, 0.3), (1.0, 0.3)])
    >>> wide = arm_mounts(Instance(0.9, 0.6, 0.05, strip_reach(0.9, 1.0), [[0.1, 0.1]], [[0.2, 0.1]]))
    >>> [tuple(round(c, 9) for c in m.base) for m in wide], [tuple(round(c, 9) for c in m.rest()) for m in wide]
    ([(0.45, -0.17), (0.45, 0.77)], [(0.45, -0.1), (0.45, 0.7)])
    """
    W, H = instance.width, instance.height
    mounts = []
    for k, strip in enumerate(instance.reach):
        if k == 0:
            side = ArmMount((0.0, H / 2.0), (1.0, 0.0), (0.0, -1.0))
            long = ArmMount(((strip[0] + strip[1]) / 2.0, 0.0), (0.0, 1.0), (-1.0, 0.0))
        else:
            side = ArmMount((W, H / 2.0), (-1.0, 0.0), (0.0, 1.0))
            long = ArmMount(((strip[0] + strip[1]) / 2.0, H), (0.0, -1.0), (1.0, 0.0))
        far_side, far_long = side.farthest(strip, H), long.farthest(strip, H)
        mounts.append(side if far_side <= ARM_REACH[1] or far_side <= far_long else long)
    return (mounts[0], mounts[1])


def rest_points(instance: Instance, margin: float = DEFAULT_REST_MARGIN) -> tuple[Point, Point]:
    """The FC model's rest points of the two arms: ``margin`` outside the table, in front of each base.

    >>> rest_points(Instance(0.9, 0.6, 0.05, strip_reach(0.9, 0.5), [[0.1, 0.1]], [[0.2, 0.1]]))
    ((-0.1, 0.3), (1.0, 0.3))
    """
    m0, m1 = arm_mounts(instance)
    return (m0.rest(float(margin)), m1.rest(float(margin)))


def default_handoff_point(instance: Instance) -> Point:
    """Centre of the shared strip (the intersection of the reach intervals) at mid height.

    For rho = 0 the strip is the dividing line, so the point is ``(reach[0][1], H/2)``.

    >>> default_handoff_point(Instance(1.0, 0.6, 0.05, strip_reach(1.0, 0.5), [[0.1, 0.1]], [[0.2, 0.1]]))
    (0.5, 0.3)
    >>> default_handoff_point(Instance(0.9, 0.6, 0.05, strip_reach(0.9, 0.0), [[0.1, 0.1]], [[0.2, 0.1]]))
    (0.45, 0.3)
    """
    (a0, b0), (a1, b1) = instance.reach
    return ((max(a0, a1) + min(b0, b1)) / 2.0, instance.height / 2.0)
