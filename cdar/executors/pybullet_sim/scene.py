"""The scene of a PyBullet execution: the physics world, the collision-check world, the
table, the objects, the arms on their pedestals and their rest poses (see the module
docstring of :mod:`cdar.executors.pybullet_exec`)."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from cdar.executors import ur5e
from cdar.executors.pybullet_sim.state import REST_HEIGHT, REST_OFFSET, _Arm
from cdar.model import BASE_HEIGHT, arm_mounts


class _Scene:
    """Builds and closes the worlds of :class:`~cdar.executors.pybullet_sim.sim._Sim` (``p``, ``cid``, ``gid``),
    filling its ``objects``, ``arms``, ``table`` and ``hand`` (the handoff point), then the arms' scripts."""

    def build(self) -> None:
        p, ex, inst = self.p, self.ex, self.inst
        c = self.cid
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(fixedTimeStep=ex.dt, numSolverIterations=ex.solver_iterations, physicsClientId=c)
        W, H, r, h = inst.width, inst.height, inst.radius, ex.object_height
        # The table collides as a plane: resting cylinders on a box never fall asleep in Bullet
        # (measured: 0.39 ms a step for 20 of them, against 0.014 ms on a plane). An object
        # beyond the table's edges is caught by the final check instead of by falling.
        table = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        tvis = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[W / 2 + 0.05, H / 2 + 0.05, 0.02],
            visualFramePosition=[W / 2, H / 2, -0.02],
            rgbaColor=[0.85, 0.8, 0.7, 1],
            physicsClientId=c,
        )
        self.table = p.createMultiBody(0, table, tvis, [0, 0, 0], physicsClientId=c)
        shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h, physicsClientId=c)
        rng = np.random.default_rng(0)
        for x, y in inst.start:
            vis = p.createVisualShape(
                p.GEOM_CYLINDER,
                radius=r,
                length=h,
                rgbaColor=[*rng.uniform(0.15, 0.9, 3).tolist(), 1],
                physicsClientId=c,
            )
            b = p.createMultiBody(ex.object_mass, shape, vis, [float(x), float(y), h / 2], physicsClientId=c)
            # Resting objects may sleep (Bullet skips them until something touches them): most of
            # the table is still most of the time, and that is most of the simulation's cost.
            p.changeDynamics(
                b, -1, lateralFriction=0.6, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=c
            )
            self.objects.append(b)
        path = ur5e.urdf_path()
        for k, mount in enumerate(arm_mounts(inst)):
            bx, by = mount.base
            # The DH arm stretches along -x of its base at q = 0: turned so that this faces the table.
            yaw = math.atan2(mount.facing[1], mount.facing[0]) + math.pi
            pos = np.array([bx, by, BASE_HEIGHT])
            orn = p.getQuaternionFromEuler([0, 0, yaw])
            body = p.loadURDF(path, pos.tolist(), orn, useFixedBase=True, physicsClientId=c)
            ghost = p.loadURDF(path, pos.tolist(), orn, useFixedBase=True, physicsClientId=self.gid)
            gshape = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h, physicsClientId=self.gid)
            ghost_object = p.createMultiBody(0, gshape, -1, [0, 0, -10], physicsClientId=self.gid)
            for b in self.objects:  # the wrist and the suction tool pass over and touch tops: no contacts
                for link in (4, 5, 6, 7):
                    p.setCollisionFilterPair(body, b, link, -1, 0, physicsClientId=c)
            self.arms.append(_Arm(k, body, ghost, pos, yaw, ghost_object=ghost_object, aside=np.array(mount.aside)))
            ped = p.createVisualShape(
                p.GEOM_CYLINDER,
                radius=0.08,
                length=BASE_HEIGHT + 0.02,
                rgbaColor=[0.2, 0.2, 0.25, 1],
                physicsClientId=c,
            )
            p.createMultiBody(0, -1, ped, [bx, by, BASE_HEIGHT / 2 - 0.01], physicsClientId=c)
        # The arms are kinematic: no contacts between them in the physics world (conflicts are the
        # look-ahead checks' job).
        a0, a1 = self.arms[0].body, self.arms[1].body
        for i in range(-1, 8):
            for j in range(-1, 8):
                p.setCollisionFilterPair(a0, a1, i, j, 0, physicsClientId=c)
        fc = self.tl.fc
        for arm in self.arms:
            # Rest: the tool turned aside along the table edge, off the table (arm_mounts: ``aside``),
            # REST_OFFSET from the base axis (the UR5e cannot point down within ~0.13 m of it).
            rest = arm.base_pos[:2] + REST_OFFSET * arm.aside
            rest = np.array([*rest, REST_HEIGHT])
            local = self._to_base(arm, rest)
            seed = np.array([math.atan2(-local[1], -local[0]), -2.0, 2.0, -1.57, -1.57, 0.0])
            arm.q_rest = self._ik(arm, rest, seed, "rest pose")
            arm.q = arm.q_rest.copy()
            self._set(arm.body, arm.q, c)
        self.hand = np.array([fc.handoff_point[0], fc.handoff_point[1]])
        for arm in self.arms:
            arm.ops = self._script(arm.k)

    def close(self) -> None:
        for cid in (self.cid, self.gid):
            try:
                self.p.disconnect(physicsClientId=cid)
            except Exception:  # already gone (a GUI window closed by the user)
                pass

    def _set(self, body: int, q: Sequence[float], cid: int) -> None:
        self.p.resetJointStatesMultiDof(body, range(6), [[float(v)] for v in q], physicsClientId=cid)
