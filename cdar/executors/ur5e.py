"""A Universal Robots UR5e arm: its DH table, forward kinematics and a generated URDF.

pybullet_data ships no UR5e, so cdar authors one from the numbers Universal
Robots publishes. Every link frame of the URDF *is* a standard-DH frame: link
``i`` is frame ``i-1`` turned by joint ``i`` about its z axis, and joint ``i+1``
sits at ``Trans(a_i, 0, d_i) * Rot_x(alpha_i)`` of it, so the URDF's tool
frame (``tool0``, the flange) equals :func:`fk` exactly (tests check it in
PyBullet). The collision shapes are primitives (capsules and cylinders along the
DH segments, not UR's meshes: the DH chain has no shoulder offset, so the
upper arm and forearm lie in one plane). A thin suction tool of
:data:`TOOL_LENGTH` hangs from the flange; its tip is the ``tcp`` link.

Example
-------
>>> import numpy as np
>>> T = fk(np.zeros(6))  # all joints at 0: the arm stretched along -x of its base
>>> np.round(T[:3, 3], 4).tolist()
[-0.8172, -0.2329, 0.0628]
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

# Universal Robots, "DH parameters for calculations of kinematics and dynamics", UR5e
# (standard DH convention; metres and radians).
DH_D = (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
DH_A = (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)
DH_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
# Same source, dynamics table: link masses in kg (base is not listed: 4 kg is ours, it is fixed anyway).
LINK_MASSES = (3.761, 8.058, 2.846, 1.37, 1.3, 0.365)

# Universal Robots, "UR5e technical specifications" (e-Series): working range +-360 degrees on
# every joint, maximum speed 180 degrees/s on every joint (base, shoulder, elbow, wrists 1-3),
# typical TCP speed 1 m/s; joint torques 150 N m (size-3 joints) and 28 N m (wrists).
JOINT_LIMIT = 2.0 * math.pi
JOINT_VELOCITY = (math.pi,) * 6  # rad/s (180 degrees/s)
JOINT_EFFORT = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
TCP_SPEED = 1.0  # m/s

JOINT_NAMES = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
#: Length of the suction tool from the flange to its tip (a project choice: long enough that the
#: wrist passes over 5-10 cm cylinders it does not touch).
TOOL_LENGTH = 0.12
#: Radius of the suction tool: thinner than half the smallest cylinder radius in use (about 3 cm),
#: so two tools fit side by side on one cylinder's top at a handoff.
TOOL_RADIUS = 0.012
# Collision radii of the segments (m): close to the UR5e's outer tube diameters, rounded.
_RADII = (0.065, 0.055, 0.045, 0.045, 0.045, 0.04)


_D, _A = np.array(DH_D), np.array(DH_A)
_CA, _SA = np.cos(DH_ALPHA), np.sin(DH_ALPHA)


def _link_transforms(q: Sequence[float]) -> np.ndarray:
    """The six standard-DH link transforms ``Rot_z(q_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)`` at ``q``, as one
    (6, 4, 4) array."""
    q = np.asarray(q, dtype=float)
    ct, st = np.cos(q), np.sin(q)
    M = np.zeros((6, 4, 4))
    M[:, 0, 0], M[:, 0, 1], M[:, 0, 2], M[:, 0, 3] = ct, -st * _CA, st * _SA, _A * ct
    M[:, 1, 0], M[:, 1, 1], M[:, 1, 2], M[:, 1, 3] = st, ct * _CA, -ct * _SA, _A * st
    M[:, 2, 1], M[:, 2, 2], M[:, 2, 3] = _SA, _CA, _D
    M[:, 3, 3] = 1.0
    return M


def fk(q: Sequence[float], tool: float = 0.0) -> np.ndarray:
    """The 4x4 pose of the flange (``tool0``) in the base frame at joint values ``q``.

    ``tool`` > 0 moves the point along the flange's z axis (``TOOL_LENGTH``: the tcp).

    >>> T = fk([0, -math.pi / 2, 0, -math.pi / 2, 0, 0])  # arm straight up
    >>> round(float(T[2, 3]), 4)
    1.0794
    """
    M = _link_transforms(q)
    T = M[0] @ M[1] @ M[2] @ M[3] @ M[4] @ M[5]
    if tool:
        T = T @ np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, tool], [0, 0, 0, 1.0]])
    return T


def _inertial(mass: float, xyz: tuple[float, float, float], radius: float, length: float) -> str:
    # A solid cylinder's inertia about its centre (axis along the segment, roughly).
    ixx = mass * (3 * radius**2 + length**2) / 12.0
    izz = mass * radius**2 / 2.0
    return (
        f'<inertial><origin xyz="{xyz[0]:.6f} {xyz[1]:.6f} {xyz[2]:.6f}"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx:.6f}" iyy="{ixx:.6f}" izz="{izz:.6f}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def _shape(kind: str, radius: float, length: float, xyz, rpy, rgba: str) -> str:
    geom = f'<{kind} radius="{radius}" length="{length:.6f}"/>'
    origin = f'<origin xyz="{xyz[0]:.6f} {xyz[1]:.6f} {xyz[2]:.6f}" rpy="{rpy[0]:.6f} {rpy[1]:.6f} {rpy[2]:.6f}"/>'
    return (
        f'<visual>{origin}<geometry>{geom}</geometry><material name="c{rgba.replace(" ", "_")}">'
        f'<color rgba="{rgba}"/></material></visual>'
        f"<collision>{origin}<geometry>{geom}</geometry></collision>"
    )


def urdf_text(color: str = "0.6 0.65 0.7 1") -> str:
    """The UR5e URDF (links ``base_link``, ``link1``..``link6``, ``tool0``, ``tcp``).

    >>> text = urdf_text()
    >>> text.count("<joint "), 'velocity="3.141593"' in text
    (8, True)
    """
    parts = [
        '<?xml version="1.0"?>',
        '<robot name="ur5e">',
        '<!-- Generated by cdar.executors.ur5e from Universal Robots, "DH parameters for calculations of '
        'kinematics and dynamics", UR5e, and "UR5e technical specifications" (joint limits). -->',
    ]
    parts.append(
        '<link name="base_link">'
        + _inertial(4.0, (0, 0, 0.04), 0.075, 0.08)
        + _shape("cylinder", 0.075, 0.08, (0, 0, 0.04), (0, 0, 0), "0.3 0.3 0.35 1")
        + "</link>"
    )
    # Segment of link i (in its own frame, which is DH frame i-1 turned by theta_i): from the
    # origin to the next joint at (a_i, 0, d_i), a capsule along x (a_i != 0) or z (d_i != 0).
    for i in range(6):
        d, a = DH_D[i], DH_A[i]
        length = abs(a) if a else d
        if a:
            xyz, rpy = (a / 2.0, 0.0, 0.0), (0.0, math.pi / 2, 0.0)
        else:
            xyz, rpy = (0.0, 0.0, d / 2.0), (0.0, 0.0, 0.0)
        kind = "cylinder" if i == 5 else "capsule"
        parts.append(
            f'<link name="link{i + 1}">'
            + _inertial(LINK_MASSES[i], xyz, _RADII[i], length)
            + _shape(kind, _RADII[i], length, xyz, rpy, color)
            + "</link>"
        )
    parts.append('<link name="tool0">' + _inertial(0.01, (0, 0, 0), 0.01, 0.01) + "</link>")
    parts.append(
        '<link name="tcp">'
        + _inertial(0.05, (0, 0, -TOOL_LENGTH / 2), TOOL_RADIUS, TOOL_LENGTH)
        + _shape("cylinder", TOOL_RADIUS, TOOL_LENGTH, (0, 0, -TOOL_LENGTH / 2), (0, 0, 0), "0.9 0.5 0.1 1")
        + "</link>"
    )
    parent, origin = "base_link", ((0.0, 0.0, 0.0), 0.0)
    for i in range(6):
        (x, y, z), roll = origin
        parts.append(
            f'<joint name="{JOINT_NAMES[i]}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{i + 1}"/><origin xyz="{x:.6f} {y:.6f} {z:.6f}" rpy="{roll:.6f} 0 0"/>'
            f'<axis xyz="0 0 1"/><limit lower="{-JOINT_LIMIT:.6f}" upper="{JOINT_LIMIT:.6f}" '
            f'effort="{JOINT_EFFORT[i]}" velocity="{JOINT_VELOCITY[i]:.6f}"/></joint>'
        )
        parent, origin = f"link{i + 1}", ((DH_A[i], 0.0, DH_D[i]), DH_ALPHA[i])
    (x, y, z), roll = origin
    parts.append(
        f'<joint name="flange" type="fixed"><parent link="link6"/><child link="tool0"/>'
        f'<origin xyz="{x:.6f} {y:.6f} {z:.6f}" rpy="{roll:.6f} 0 0"/></joint>'
    )
    parts.append(
        f'<joint name="tool" type="fixed"><parent link="tool0"/><child link="tcp"/>'
        f'<origin xyz="0 0 {TOOL_LENGTH:.6f}"/></joint>'
    )
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def urdf_path(color: str = "0.6 0.65 0.7 1") -> str:
    """Write :func:`urdf_text` to a file in the temporary folder (once per colour) and return its path."""
    folder = Path(tempfile.gettempdir()) / "cdar-ur5e"
    folder.mkdir(exist_ok=True)
    text = urdf_text(color)
    path = folder / f"ur5e-{hashlib.sha1(text.encode()).hexdigest()[:12]}.urdf"
    if not path.exists() or path.read_text() != text:
        # Written whole under a unique name, then renamed: concurrent runs never see half a file.
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".urdf.tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    return str(path)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of 3-vectors (rows), without np.cross's overhead on tiny arrays (IK calls it a lot)."""
    a, b = np.asarray(a), np.asarray(b)
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def _frames(q: Sequence[float], tool: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Joint origins and axes (base frame) of the 6 joints, and the tool point and z axis."""
    M = _link_transforms(q)
    T = np.eye(4)
    origins, axes = np.empty((6, 3)), np.empty((6, 3))
    for i in range(6):
        origins[i], axes[i] = T[:3, 3], T[:3, 2]
        T = T @ M[i]
    return origins, axes, T[:3, 3] + tool * T[:3, 2], T[:3, 2]


def ik(
    target: Sequence[float],
    seed: Sequence[float],
    tool: float = TOOL_LENGTH,
    down: bool = True,
    tol: float = 1e-4,
    iterations: int = 200,
    damping: float = 0.02,
    yaw: Optional[float] = None,
) -> tuple[np.ndarray, float]:
    """Joints that put the tool point at ``target`` (base frame), tool axis pointing down.

    Damped least squares from ``seed`` on the 5 task coordinates (position and
    tool axis; the rotation about the tool axis is free: the suction tool is
    round). Iterates until the position residual and the axis error are below
    ``tol`` (m, rad) or ``iterations`` run out; returns the joints and the
    final residual (position error plus axis error), which the caller checks.
    With ``yaw`` (and the tool down) wrist 3, which turns the tool about its
    own axis and nothing else, is then set so that the flange's x axis points
    at heading ``yaw`` in the base frame (the solution nearest the seed's wrist 3):
    a held object off the tool axis does not swing round it.

    Why not ``p.calculateInverseKinematics``: called repeatedly to a residual
    threshold with a fixed tool-down orientation, it left targets on the far
    half of the 0.9 m table unreached (residual > 1 mm from about 0.5 m out,
    in an early reach study with the base 0.16 m from the edge), where this
    solver with the tool's rotation left free reaches out to 0.70 m.

    >>> q, res = ik([0.45, 0.1, 0.05], [0.0, -1.5, 1.5, -1.57, -1.57, 0.0])
    >>> res < 1e-4, np.allclose(fk(q, TOOL_LENGTH)[:3, 3], [0.45, 0.1, 0.05], atol=1e-4)
    (True, True)
    >>> q, res = ik([0.45, 0.1, 0.05], [0.0, -1.5, 1.5, -1.57, -1.57, 0.0], yaw=0.5)
    >>> T = fk(q); round(math.atan2(T[1, 0], T[0, 0]), 6), bool(res < 1e-4)
    (0.5, True)
    """
    q = np.array(seed, dtype=float)
    goal = np.asarray(target, dtype=float)
    zd = np.array([0.0, 0.0, -1.0])
    res = math.inf
    for _ in range(iterations):
        origins, axes, p, z = _frames(q, tool)
        ep = goal - p
        eo = _cross(z, zd) if down else np.zeros(3)
        res = float(np.linalg.norm(ep) + (np.linalg.norm(eo) + (0.0 if not down or z @ zd > 0 else 2.0)))
        if res < tol:
            break
        J = np.vstack([_cross(axes, p - origins).T, axes.T])  # 6 x 6: linear, angular
        e = np.concatenate([ep, eo if down else np.zeros(3)])
        if not down:
            J = J[:3]
            e = e[:3]
        dq = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(len(e)), e)
        step = float(np.abs(dq).max())
        if step > 0.3:  # keep each step small: the linearisation holds and the branch is kept
            dq *= 0.3 / step
        q = q + dq
    if yaw is not None and down:
        T = fk(q)
        heading = math.atan2(T[1, 0], T[0, 0])
        # With the tool axis pointing down, turning wrist 3 by +t turns the heading by -t.
        q6 = q[5] + heading - yaw
        q[5] = q6 + 2 * math.pi * round((seed[5] - q6) / (2 * math.pi))
    return q, res


def elbow_up(q: Sequence[float], clearance: float = 0.05) -> bool:
    """Whether the elbow is at least ``clearance`` above the shoulder (the posture for table work).

    >>> elbow_up([0.0, -1.2, 2.0, -2.4, -1.57, 0.0]), elbow_up([0.0, 1.0, -2.0, -2.4, -1.57, 0.0])
    (True, False)
    """
    origins = _frames(q, 0.0)[0]
    return bool(origins[2, 2] > origins[1, 2] + clearance)
