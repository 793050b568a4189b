"""The result of a PyBullet execution: each object's final pose error and what went
wrong, and the arms' busy, yielding and idle seconds."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from cdar.executors.base import ExecutionResult, conflict_proportion

if TYPE_CHECKING:
    from cdar.executors.pybullet_sim.sim import _Sim


def execution_result(sim: _Sim, message: str, wall: float) -> ExecutionResult:
    """What the execution measured, once it has stopped (``message``: why it stopped early, or "").

    Success is every object within ``tolerance`` of its goal, none knocked over,
    off the table or not resting on it; idle time is what busy and yielding leave.
    """
    p, inst, ex = sim.p, sim.inst, sim.ex
    errors, problems = [], []
    for i, b in enumerate(sim.objects):
        try:
            pos, orn = p.getBasePositionAndOrientation(b, physicsClientId=sim.cid)
        except p.error:  # the world is gone (GUI closed): nothing is known of the objects
            errors.append(math.inf)
            continue
        pos = np.array(pos)
        errors.append(float(np.hypot(*(pos[:2] - inst.goal[i]))))
        zaxis = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        if zaxis[2] < math.cos(math.radians(10)):
            problems.append((f"object {i} knocked over", i))
        elif not (0.0 <= pos[0] <= inst.width and 0.0 <= pos[1] <= inst.height):
            problems.append((f"object {i} off the table at ({pos[0]:.3f}, {pos[1]:.3f})", i))
        elif pos[2] < 0 or abs(pos[2] - ex.object_height / 2) > 0.01:
            problems.append((f"object {i} not resting on the table (z = {pos[2]:.3f} m)", i))
    if not message:
        far = [i for i, e in enumerate(errors) if e > ex.tolerance]
        if problems:
            message = f"{problems[0][0]}; {sim.touch_report(problems[0][1])}"
        elif far:
            worst = max(far, key=lambda i: errors[i])
            message = (
                f"{len(far)} object(s) off goal by more than {ex.tolerance * 1000:g} mm "
                f"(object {worst}: {errors[worst] * 1000:.1f} mm; {sim.touch_report(worst)})"
            )
    T = sim.t
    busy = tuple(a.busy for a in sim.arms)
    yld = tuple(a.yield_time for a in sim.arms)
    idle = tuple(max(0.0, T - b - y) for b, y in zip(busy, yld))
    return ExecutionResult(
        executor="pybullet",
        success=not message,
        message=message,
        execution_time=T,
        busy=busy,
        yielding=yld,
        idle=idle,
        conflict_proportion=conflict_proportion(yld, T),
        n_yields=sim.n_yields,
        n_detours=0,
        pose_errors=tuple(errors),
        wall_time=wall,
        meta={
            "fc_makespan": sim.tl.makespan,
            "arm_contact_time": sim.contact_time,
            "sim_steps": int(round(T / ex.dt)),
            "realtime_factor": (T / wall) if wall > 0 else None,
            "yields": sim.yield_log,
            "touches": [vars(t).copy() for t in sim.touches.values()],
            "op_log": [(k, lab, i, t0, t1, p0.tolist(), p1.tolist()) for k, lab, i, t0, t1, p0, p1 in sim.log],
        },
    )
