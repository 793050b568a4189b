"""The state of one PyBullet execution that its parts share: the cell's heights and margins,
an arm's state and the steps of its script, and the two ways an execution stops early."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from cdar.errors import CdarError

#: Tool-point height above the table for carrying (m): a carried object's bottom clears the others'
#: tops by 3 cm at the default object height (at 1 cm, objects lagging in the grasp clipped neighbours).
CARRY_HEIGHT = 0.15
#: Tool-point height of the rest poses and the handoff pose (m).
REST_HEIGHT = 0.3
HANDOFF_HEIGHT = 0.25
#: Horizontal distance of the rest tool point from the base axis, sideways (m).
REST_OFFSET = 0.25
#: Longest time after an exchange in which the two arms move off without conflict checks (s).
SEPARATION = 1.0
#: Longest run of safety stops of the arm with priority before it gives way to the yielding arm that
#: cannot get out of its way (s): a normal back-off clears in a fraction of a second.
STALL = 1.0
#: How far an object may lie from where the plan picks it before the pick is called off (m).
PICK_SLACK = 0.02
#: Every so many physics steps, objects slower than STILL_SPEED (m/s; 10x that in rad/s) are put to sleep.
SLEEP_EVERY, STILL_SPEED = 24, 0.002
#: Spacing of the Cartesian waypoints of a straight move (m), and of a move near the objects (a descent
#: or an ascent): at 5 cm a held object set down strayed about 0.75 mm sideways between waypoints
#: (measured: n = 20, D = 0.3, rho = 1, seed 2), enough to touch a neighbour the plan clears by 0.2 mm;
#: the stray shrinks with the square of the spacing (at 2 cm that case touches nothing); 1 cm cost
#: about 5% of the simulation speed and left 11 grazes under 0.3 mm in 211 plans, against 12 at 2 cm.
WAYPOINT_SPACING = 0.05
LOW_WAYPOINT_SPACING = 0.02


class ExecutorConfigError(CdarError):
    """Executor settings that make no sense (a non-positive duration, tolerance, speed...)."""


class _Abort(Exception):
    """An execution that cannot go on (unreachable target, time limit): becomes a failed result."""


@dataclass
class _Op:
    """One step of an arm's script."""

    kind: str  # "move", "wait", "grip"
    action: Optional[int]
    label: str  # travel, carry, descend, ascend, return, wait, hold, pick, place, exchange
    target: Optional[Callable[[], np.ndarray]] = None  # move: world tool point (computed at start)
    ready: Optional[Callable[[], bool]] = None  # wait: condition
    on_done: Optional[Callable[[], None]] = None  # grip/move: effect at the end
    duration: float = 0.0  # grip
    low: bool = False  # move ends (or starts) low, near the objects


@dataclass
class _Arm:
    k: int
    body: int
    ghost: int
    base_pos: np.ndarray
    base_yaw: float
    aside: np.ndarray = field(default_factory=lambda: np.zeros(2))  # unit direction of the rest pose from the base
    ops: list = field(default_factory=list)
    q: np.ndarray = field(default_factory=lambda: np.zeros(6))
    path: Optional[np.ndarray] = None  # (m, 6) joint waypoints of the current move
    times: Optional[np.ndarray] = None  # (m,) cumulative times along it
    t_move: float = 0.0  # time into the current move
    move_start: float = 0.0  # when the current motion began (priority)
    grip_left: float = 0.0
    started: bool = False
    yielding: bool = False
    resume_high: bool = False  # after a yield: go back to carry height above the target first
    q_rest: Optional[np.ndarray] = None
    retreat_to: Optional[np.ndarray] = None  # yielding: joints straight up, when rest-wards closes the gap
    tool_q: Optional[np.ndarray] = None  # the joints of the last tool point computed, and the point
    tool_at: Optional[np.ndarray] = None
    ghost_object: int = -1  # the held object's stand-in in the collision-check world
    ghost_q: Optional[np.ndarray] = None  # the joints last sent to the collision-check world
    paused: bool = False  # safety stop until the next conflict check
    paused_since: Optional[float] = None  # when its current run of safety stops began
    retreat_up: Optional[np.ndarray] = None  # yielding from low: the joints straight above first
    op_t0: float = 0.0  # when the current op started, and where the tool was
    op_p0: Optional[np.ndarray] = None
    wait_pos: Optional[np.ndarray] = None  # where the last move ended (a wait resumes from there)
    holding: Optional[int] = None  # object index
    grasp: np.ndarray = field(default_factory=lambda: np.zeros(3))  # held: object position - tool point
    grasp_orn: tuple = (0.0, 0.0, 0.0, 1.0)  # held: the object's orientation, kept while held
    carried_at: np.ndarray = field(default_factory=lambda: np.zeros(3))  # held: where it was put last step
    offset: np.ndarray = field(default_factory=lambda: np.zeros(2))  # held: tool xy - object xy
    busy: float = 0.0
    yield_time: float = 0.0
    idle: float = 0.0

    @property
    def op(self) -> Optional[_Op]:
        return self.ops[0] if self.ops else None
