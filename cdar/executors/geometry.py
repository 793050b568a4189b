"""Top-view geometry of the two arms: how far apart two arms' shapes are, where an arm is along
a polyline at a given speed, a quick bound on how far apart two point sets are, and the outline
of an arm's shape for pictures.

An arm seen from above is the capsule from its base to its end-effector plus a disc
at the end-effector (:func:`arm_clearance`); the kinematic executor
(:mod:`cdar.executors.kinematic`) tests its conflicts with these.
"""

from __future__ import annotations

import numpy as np

from cdar.model import Point


def point_seg2(px, py, ax, ay, bx, by) -> np.ndarray:
    """Squared distance from points ``(px, py)`` to segments ``(ax, ay)-(bx, by)`` (coordinates broadcast)."""
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    u = np.clip(((px - ax) * dx + (py - ay) * dy) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    ex, ey = px - ax - u * dx, py - ay - u * dy
    return ex * ex + ey * ey


def arm_clearance(
    base_a: Point, ee_a: np.ndarray, base_b: Point, ee_b: np.ndarray, arm_radius: float, tool_radius: float
) -> np.ndarray:
    """Gap between two arms' top-view shapes (negative: they overlap), broadcast over samples.

    Each arm is the capsule from its base to its end-effector (half-width
    ``arm_radius``) plus a disc of radius ``tool_radius`` at the end-effector.

    >>> round(float(arm_clearance((0, 0), np.array([0.5, 0.0]), (1, 0), np.array([0.7, 0.0]), 0.05, 0.05)), 9)
    0.1
    >>> float(arm_clearance((0, 0), np.array([0.5, 0.5]), (1, 0), np.array([0.0, 0.5]), 0.05, 0.05)) < 0
    True
    """
    ee_a, ee_b = np.asarray(ee_a, dtype=float), np.asarray(ee_b, dtype=float)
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
    links = np.sqrt(link2) - 2.0 * arm_radius
    tips = np.sqrt(tip2) - tool_radius - arm_radius
    tool = np.hypot(ex - fx, ey - fy) - 2.0 * tool_radius
    return np.minimum(np.minimum(links, tips), tool)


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
