"""Top-view geometry of the two arms: how far apart two arms' shapes are, where an arm is along
a polyline at a given speed, a quick bound on how far apart two point sets are, and the outline
of an arm's shape for pictures.

An arm seen from above is the capsule from its base to its end-effector plus a disc
at the end-effector, and optionally a disc at its wrist (:func:`arm_clearance`); the
kinematic executor (:mod:`cdar.executors.kinematic`) tests its conflicts with these.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from cdar.executors import ur5e
from cdar.model import Point


def point_seg2(px, py, ax, ay, bx, by) -> np.ndarray:
    """Squared distance from points ``(px, py)`` to segments ``(ax, ay)-(bx, by)`` (coordinates broadcast)."""
    dx, dy = bx - ax, by - ay
    qx, qy = px - ax, py - ay
    # A segment of length 0 has a numerator of 0 too: u = 0, its one point.
    u = np.minimum(np.maximum((qx * dx + qy * dy) / np.maximum(dx * dx + dy * dy, 1e-300), 0.0), 1.0)
    ex, ey = qx - u * dx, qy - u * dy
    return ex * ex + ey * ey


def wrist_points(base: Point, ee_x: np.ndarray, ee_y: np.ndarray, wrist: tuple[float, float]) -> tuple:
    """Top-view wrist points ``wrist = (back, side)`` from the end-effector: back towards the base, then to its right.

    Right of the direction from the base to the end-effector, seen from
    above. A UR5e working with its tool down and its elbow up holds its
    wrist there: the DH offset ``d4`` puts wrist 1 beside the plane of the
    upper arm and forearm (:mod:`cdar.executors.ur5e`).

    >>> [round(float(v), 9) for v in wrist_points((0, 0), np.array(1.0), np.array(0.0), (0.2, 0.1))]
    [0.8, -0.1]
    """
    ux, uy = ee_x - float(base[0]), ee_y - float(base[1])
    norm = np.hypot(ux, uy)
    norm = np.where(norm > 1e-12, norm, 1.0)
    ux, uy = ux / norm, uy / norm
    back, side = wrist
    return ee_x - back * ux + side * uy, ee_y - back * uy - side * ux


def arm_clearance(
    base_a: Point,
    ee_a: np.ndarray,
    base_b: Point,
    ee_b: np.ndarray,
    arm_radius: float,
    tool_radius: float,
    wrist: Optional[tuple[float, float]] = None,
    exact_below: Optional[float] = None,
    decided_below: Optional[float] = None,
) -> np.ndarray:
    """Gap between two arms' top-view shapes (negative: they overlap), broadcast over samples.

    Each arm is the capsule from its base to its end-effector (half-width
    ``arm_radius``) plus a disc of radius ``tool_radius`` at the end-effector;
    with ``wrist`` (:func:`wrist_points`) also a disc of radius ``arm_radius``
    at its wrist point. ``exact_below``: a gap of at least that much may be
    reported as any value at least that large (the wrists are then left out
    where they cannot bring it below); ``decided_below``: a gap below that
    may be reported as any value below it (the wrists, which only lower a
    gap, are left out where the capsules are that close already).

    >>> round(float(arm_clearance((0, 0), np.array([0.5, 0.0]), (1, 0), np.array([0.7, 0.0]), 0.05, 0.05)), 9)
    0.1
    >>> float(arm_clearance((0, 0), np.array([0.5, 0.5]), (1, 0), np.array([0.0, 0.5]), 0.05, 0.05)) < 0
    True
    >>> a, b = np.array([0.5, 0.0]), np.array([0.5, -0.3])  # arm b from below, its tip 0.3 m right of a's
    >>> round(float(arm_clearance((0, 0), a, (0.5, -1), b, 0.05, 0.05)), 9)
    0.2
    >>> round(float(arm_clearance((0, 0), a, (0.5, -1), b, 0.05, 0.05, wrist=(0.1, 0.15))), 3)  # a's wrist
    0.08
    """
    ee_a, ee_b = np.asarray(ee_a, dtype=float), np.asarray(ee_b, dtype=float)
    gap, tip, tools, axes = _capsule_clearance(base_a, ee_a, base_b, ee_b, arm_radius, tool_radius)
    if not wrist:
        return gap
    # A wrist point lies `reach` from its end-effector: bounds from the distances already known say
    # where a wrist cannot lower the gap, and only the rest is computed.
    back, side = wrist
    reach, r = math.hypot(*wrist), arm_radius
    low = np.minimum(np.minimum(tip - reach - 2.0 * r, tools - 2.0 * reach - 2.0 * r), tools - reach - r - tool_radius)
    # Where both end-effectors are at least `back` from their bases, each wrist point lies within
    # `side` of its arm's axis, so no nearer to the other arm than the two axes less `side`.
    (ax, ay), (bx, by) = map(float, base_a), map(float, base_b)
    out = np.minimum(np.hypot(ee_a[..., 0] - ax, ee_a[..., 1] - ay), np.hypot(ee_b[..., 0] - bx, ee_b[..., 1] - by))
    beside = axes - 2.0 * side - 2.0 * r, axes - side - r - tool_radius
    low = np.where(out >= back, np.maximum(low, np.minimum(*beside)), low)
    need = low < (gap if exact_below is None else np.minimum(gap, exact_below))
    if decided_below is not None:
        need &= gap >= decided_below
    if not need.any():
        return gap
    ex, ey, fx, fy = (c[need] for c in np.broadcast_arrays(ee_a[..., 0], ee_a[..., 1], ee_b[..., 0], ee_b[..., 1]))
    wax, way = wrist_points(base_a, ex, ey, wrist)
    wbx, wby = wrist_points(base_b, fx, fy, wrist)
    # Each wrist a disc of the arm's half-width: against the other arm's axis, wrist and tool.
    axis = np.minimum(point_seg2(wax, way, bx, by, fx, fy), point_seg2(wbx, wby, ax, ay, ex, ey))
    tools = np.minimum(np.hypot(wax - fx, way - fy), np.hypot(wbx - ex, wby - ey))
    wrists = np.minimum(np.minimum(np.sqrt(axis), np.hypot(wax - wbx, way - wby)) - 2.0 * r, tools - tool_radius - r)
    gap = np.array(gap, dtype=float)  # writable, of the broadcast shape
    gap[need] = np.minimum(gap[need], wrists)
    return gap


def _capsule_clearance(
    base_a: Point, ee_a: np.ndarray, base_b: Point, ee_b: np.ndarray, arm_radius: float, tool_radius: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`arm_clearance` of the base-to-end-effector capsules and the tool discs alone, with the
    least distance of either end-effector to the other arm's axis, the distance between the two
    end-effectors and the distance between the two axes (the base-to-end-effector segments)."""
    (ax, ay), (bx, by) = map(float, base_a), map(float, base_b)
    ex, ey, fx, fy = ee_a[..., 0], ee_a[..., 1], ee_b[..., 0], ee_b[..., 1]
    d_a0 = point_seg2(ax, ay, bx, by, fx, fy)  # base of a to arm b (squared)
    d_a1 = point_seg2(ex, ey, bx, by, fx, fy)  # end-effector of a to arm b
    d_b0 = point_seg2(bx, by, ax, ay, ex, ey)
    d_b1 = point_seg2(fx, fy, ax, ay, ex, ey)
    # The segments cross iff each one's end points lie strictly on both sides of the other.
    c1 = (ex - ax) * (by - ay) - (ey - ay) * (bx - ax)
    c2 = (ex - ax) * (fy - ay) - (ey - ay) * (fx - ax)
    c3 = (fx - bx) * (ay - by) - (fy - by) * (ax - bx)
    c4 = (fx - bx) * (ey - by) - (fy - by) * (ex - bx)
    tip2 = np.minimum(d_a1, d_b1)
    link2 = np.where((c1 * c2 < 0) & (c3 * c4 < 0), 0.0, np.minimum(np.minimum(d_a0, d_b0), tip2))
    axes = np.sqrt(link2)
    links = axes - 2.0 * arm_radius
    tip = np.sqrt(tip2)
    tips = tip - tool_radius - arm_radius
    between = np.hypot(ex - fx, ey - fy)
    tool = between - 2.0 * tool_radius
    return np.minimum(np.minimum(links, tips), tool), tip, between, axes


def path_positions(t0: float, points: np.ndarray, speed: float, times: np.ndarray) -> np.ndarray:
    """Positions at ``times`` of candidate polylines ``points`` (``(c, v, 2)``) driven from ``t0`` at ``speed``.

    Each candidate then holds its last point.

    >>> path_positions(0.0, np.array([[[0, 0], [1, 0], [1, 1]]]), 1.0, np.array([0.5, 1.5, 3.0])).tolist()
    [[[0.5, 0.0], [1.0, 0.5], [1.0, 1.0]]]
    """
    points = np.asarray(points, dtype=float)
    steps = np.diff(points, axis=1)  # (c, v-1, 2)
    legs = np.hypot(steps[..., 0], steps[..., 1]) / speed  # (c, v-1)
    starts = np.cumsum(legs, axis=1) - legs
    tau = np.asarray(times, dtype=float)[None, :, None] - t0  # (1, m, 1)
    frac = np.clip((tau - starts[:, None, :]) / np.where(legs > 0, legs, 1.0)[:, None, :], 0.0, 1.0)
    frac = np.where((legs > 0)[:, None, :], frac, 1.0)  # (c, m, v-1)
    return points[:, None, 0, :] + np.einsum("cml,cld->cmd", frac, steps)


def separation(p: np.ndarray, q: np.ndarray) -> float:
    """A lower bound on the distance between the convex hulls of point sets ``p`` and ``q``.

    The largest gap between their projections on the normals of every pair of
    points of either set (the separating-axis test); 0 or less if they may meet.

    >>> round(separation(np.array([[0, 0], [0, 1]]), np.array([[2, 0], [2, 1]])), 9)
    2.0
    """
    pts = np.concatenate([p, q])
    i, j = np.triu_indices(len(pts), k=1)
    d = pts[j] - pts[i]
    norm = np.hypot(d[:, 0], d[:, 1])
    keep = norm > 1e-12
    axes = np.stack([-d[keep, 1], d[keep, 0]], axis=1) / norm[keep, None]
    if not len(axes):
        return 0.0
    pp, qq = p @ axes.T, q @ axes.T
    gap = np.maximum(qq.min(axis=0) - pp.max(axis=0), pp.min(axis=0) - qq.max(axis=0))
    return float(gap.max())


def capsule_outline(base, tip, radius: float, n: int = 12) -> np.ndarray:
    """The outline of the capsule of ``radius`` around the segment ``base``-``tip`` (``(2n + 2, 2)``).

    >>> capsule_outline((0, 0), (1, 0), 0.1, n=2).round(3).tolist()[:2]
    [[1.0, -0.1], [1.1, 0.0]]
    """
    b, t = np.asarray(base, dtype=float), np.asarray(tip, dtype=float)
    d = t - b
    angle = np.arctan2(d[1], d[0]) if np.hypot(*d) > 0 else 0.0
    half = np.linspace(-np.pi / 2, np.pi / 2, n + 1)
    front = t + radius * np.stack([np.cos(angle + half), np.sin(angle + half)], axis=1)
    back = b + radius * np.stack([np.cos(angle + np.pi + half), np.sin(angle + np.pi + half)], axis=1)
    return np.concatenate([front, back])


#: Where wrist 1 is seen from above while the tool works on the table, ``(back, side)`` in metres:
#: back from the tool point towards the base, and to the right of the base-to-tool line.
#: :func:`wrist_offset` gives 0.12-0.14 m back and 0.09-0.12 m to the right for tool points
#: 0.4-0.85 m from the base axis at carry height; these are its rounded middle values. The
#: kinematic executor's wrist disc (``executor.wrist_back``, ``executor.wrist_side``) uses them.
TOP_VIEW_WRIST = (0.13, 0.10)


def wrist_offset(reach: float, height: float) -> tuple[float, float]:
    """Wrist 1's top-view offset ``(back, side)`` for the tool point ``reach`` m out and ``height`` m above the base.

    The PyBullet executor's posture (:func:`cdar.executors.ur5e.ik`: tool down, elbow up, from
    the elbow-up seed): ``back`` is how far wrist 1's joint origin lies
    behind the tool point along the line from the base axis to it, ``side``
    how far to the right of that line. The DH offset ``d4`` (0.1333 m) puts
    it beside the plane of the upper arm and forearm.

    >>> back, side = wrist_offset(0.6, 0.05)
    >>> 0.11 < back < 0.15, 0.08 < side < 0.13
    (True, True)
    """
    q, res = ur5e.ik([reach, 0.0, height], [math.pi, -1.2, 2.0, -2.4, -1.57, 0.0], iterations=1000)
    if res > 1e-3 or not ur5e.elbow_up(q):
        raise ValueError(f"no elbow-up tool-down pose {reach} m out at height {height} m (residual {res:.3g})")
    wrist = ur5e._frames(q, 0.0)[0][3]
    return float(reach - wrist[0]), float(-wrist[1])
