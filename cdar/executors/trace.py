"""What a kinematic execution did, in time: each arm's path and each object's moves.

The kinematic executor (:mod:`cdar.executors.kinematic`) makes a
:class:`KinematicTrace`; the pictures of an execution (:mod:`cdar.viz.animate`)
read one, so they need nothing else of the executor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from cdar.model import Instance, Point


@dataclass(frozen=True)
class KinematicTrace:
    """Everything the kinematic execution did: each arm's trajectory and each object's moves.

    ``segments[k]`` are arm ``k``'s contiguous stretches ``(t0, t1, p0, p1, kind, cat, action)`` (``cat``:
    busy, yield or idle; ``action``: the plan's action index the stretch serves, None for the return);
    ``objects[i]`` are object ``i``'s events ``(t, "lift"|"give"|"place", arm or point)``.
    """

    instance: Instance
    bases: tuple[Point, Point]
    segments: tuple[tuple, tuple]
    objects: tuple[tuple, ...]
    arm_radius: float
    tool_radius: float
    end_time: float
    handoff_point: Point
    #: The wrist disc's ``(back, side)`` offsets (:func:`cdar.executors.geometry.wrist_points`), None without one.
    wrist: Optional[tuple[float, float]] = None

    def arm_positions(self, k: int, times: np.ndarray) -> np.ndarray:
        """End-effector positions of arm ``k`` at ``times`` (``(m, 2)``)."""
        tb, pts = breakpoints(self.segments[k], self.bases[k])
        times = np.asarray(times, dtype=float)
        return np.stack([np.interp(times, tb, pts[:, 0]), np.interp(times, tb, pts[:, 1])], axis=-1)

    def yielding_at(self, k: int, t: float) -> bool:
        """Whether arm ``k`` is yielding at time ``t``."""
        return any(s[5] == "yield" and s[0] <= t < s[1] for s in self.segments[k])

    def object_positions(self, t: float) -> np.ndarray:
        """Every object's centre at time ``t`` (held objects at their arm's end-effector)."""
        out = np.array(self.instance.start, dtype=float)
        for i, events in enumerate(self.objects):
            for te, what, where in events:
                if te > t:
                    break
                if what == "place":
                    out[i] = where
                else:
                    out[i] = self.arm_positions(where, np.array([t]))[0]
        return out


def breakpoints(segments: Sequence, base: Point) -> tuple[np.ndarray, np.ndarray]:
    """The times and end-effector points where an arm's path of ``(t0, t1, p0, p1, ...)`` stretches bends.

    An arm with no stretch stays at ``base``.

    >>> t, p = breakpoints([(0.0, 1.0, (0.0, 0.0), (1.0, 0.0)), (1.0, 3.0, (1.0, 0.0), (1.0, 2.0))], (0.0, 0.0))
    >>> t.tolist(), p.tolist()
    ([0.0, 1.0, 3.0], [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    """
    if not segments:
        return np.array([0.0]), np.array([base], dtype=float)
    tb = [segments[0][0]] + [s[1] for s in segments]
    pts = [segments[0][2]] + [s[3] for s in segments]
    return np.asarray(tb, dtype=float), np.asarray(pts, dtype=float)
