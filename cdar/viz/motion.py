"""What a replay shows of one plan, in seconds: where each arm and each object is at any instant.

A :class:`Motion` is read from one of two sources and answers the same questions for both:

* the plan's FC timeline (:func:`cdar.timing.fc_timeline`; a step plan is timed through it), where
  each arm's end-effector follows the FC model and no arm ever yields (:func:`motion_from_timeline`);
* a kinematic execution's trace (:class:`cdar.executors.trace.KinematicTrace`), where the arms
  also yield to each other (:func:`motion_from_trace`).

Each arm is a piecewise-linear path of its end-effector (the bends at its stretches' ends); each
object rests at its start until its first lift, is carried by the arm that holds it, and rests
where it was last set down. Nothing here draws: :mod:`cdar.viz.replay` turns a motion into a page.

Example
-------
>>> from cdar.catalog import load_instance_file
>>> from cdar.planners.mchs import MchsPlanner
>>> inst = load_instance_file("fig2_left")
>>> plan = MchsPlanner(time_limit=10).solve(inst).plan
>>> m = motion_from_timeline(inst, plan)
>>> a = m.plan.actions[0]
>>> bool(np.allclose(m.object_positions(a.end)[a.object], a.to)), m.source
(True, 'FC timeline')
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from cdar.executors.trace import KinematicTrace, breakpoints
from cdar.model import Instance, Point
from cdar.plan import Plan
from cdar.timing import FCParams, fc_timeline

#: Half-width of an arm's top-view capsule when the motion comes from the FC timeline (metres),
#: the kinematic executor's default, so both sources draw the arms alike.
FC_ARM_RADIUS = 0.045


@dataclass(frozen=True)
class Bar:
    """A stretch of one arm's time spent on one action (``action`` is the index in the plan's actions)."""

    arm: int
    t0: float
    t1: float
    action: int


@dataclass(frozen=True)
class Motion:
    """One plan carried out in time: the arms' paths, who holds what when, and the per-arm action bars.

    ``plan`` is timed in seconds on this motion's clock (its ``start`` is the lift, its ``end`` the
    set-down); ``holds[i]`` are object ``i``'s ``(t0, t1, arm)`` spans in a gripper and ``rests[i]``
    its ``(t, pose)`` set-downs; ``yields[k]`` the ``(t0, t1)`` spans in which arm ``k`` gives way.
    """

    instance: Instance
    plan: Plan
    source: str
    end_time: float
    bases: tuple[Point, Point]
    arm_radius: float
    paths: tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
    holds: tuple[tuple[tuple[float, float, int], ...], ...]
    rests: tuple[tuple[tuple[float, Point], ...], ...]
    bars: tuple[Bar, ...]
    yields: tuple[tuple[tuple[float, float], ...], tuple[tuple[float, float], ...]]

    def arm_position(self, k: int, t: float) -> np.ndarray:
        """Arm ``k``'s end-effector at ``t`` (at its rest point before it moves and after it is back)."""
        times, points = self.paths[k]
        return np.array([np.interp(t, times, points[:, 0]), np.interp(t, times, points[:, 1])])

    def yielding(self, k: int, t: float) -> bool:
        """Whether arm ``k`` is giving way to the other arm at ``t``."""
        return any(t0 <= t < t1 for t0, t1 in self.yields[k])

    def holder(self, i: int, t: float) -> Optional[int]:
        """The arm that holds object ``i`` at ``t``, None while it rests on the table."""
        return next((k for t0, t1, k in self.holds[i] if t0 <= t < t1), None)

    def resting_pose(self, i: int, t: float) -> Point:
        """Where object ``i`` last rested at or before ``t`` (its start before its first set-down)."""
        pose = tuple(self.instance.start[i])
        for te, p in self.rests[i]:
            if te > t:
                break
            pose = p
        return pose

    def object_positions(self, t: float) -> np.ndarray:
        """Every object's centre at ``t`` (``(n, 2)``): held ones at their arm's end-effector."""
        out = np.empty((self.instance.n, 2))
        for i in range(self.instance.n):
            k = self.holder(i, t)
            out[i] = self.arm_position(k, t) if k is not None else self.resting_pose(i, t)
        return out

    def event_times(self) -> list[float]:
        """Every instant where something changes: the arms' bends, lifts, hand-overs, set-downs, yields."""
        times = {0.0, float(self.end_time)}
        for tb, _ in self.paths:
            times.update(map(float, tb))
        for spans in self.holds:
            times.update(t for t0, t1, _ in spans for t in (t0, t1))
        for spans in self.yields:
            times.update(t for span in spans for t in span)
        return sorted(times)


def motion_from_timeline(instance: Instance, plan: Plan, fc: FCParams = FCParams()) -> Motion:
    """The motion of ``plan`` (either clock) on its FC timeline: both arms from rest, back to rest."""
    tl = fc_timeline(instance, plan, fc)
    timed = tl.plan
    holds: list[list[tuple[float, float, int]]] = [[] for _ in range(instance.n)]
    rests: list[list[tuple[float, Point]]] = [[] for _ in range(instance.n)]
    for a in timed.actions:
        if a.is_handoff:  # the giver holds it until the exchange ends, the receiver from then on
            ex1 = a.exchange[1] if a.exchange is not None else a.start
            holds[a.object] += [(a.start, ex1, a.arms[0]), (ex1, a.end, a.arms[1])]
        else:
            holds[a.object].append((a.start, a.end, a.arms[0]))
        rests[a.object].append((a.end, tuple(a.to)))
    segments = [[(s.t0, s.t1, s.p0, s.p1, s.kind, "busy", s.action) for s in tl.segments[k]] for k in (0, 1)]
    return _motion(
        instance, timed, "FC timeline", tl.makespan, tl.fc.rest_points, FC_ARM_RADIUS, segments, holds, rests
    )


def motion_from_trace(plan: Plan, trace: KinematicTrace) -> Motion:
    """The motion of a kinematic execution of ``plan`` (its ``trace``): yields included.

    The actions keep their order; each one's ``start`` and ``end`` become the execution's lift and set-down.
    """
    inst = trace.instance
    holds: list[list[tuple[float, float, int]]] = [[] for _ in range(inst.n)]
    rests: list[list[tuple[float, Point]]] = [[] for _ in range(inst.n)]
    lifts: list[list[float]] = [[] for _ in range(inst.n)]
    for i, events in enumerate(trace.objects):
        held_since, arm = None, None
        for t, what, where in events:
            if what == "lift":
                held_since, arm = t, where
                lifts[i].append(t)
            elif what == "give":  # ``where`` is the receiver, which holds it from now on
                holds[i].append((held_since, t, arm))
                held_since, arm = t, where
            else:
                holds[i].append((held_since, t, arm))
                rests[i].append((t, tuple(where)))
                held_since = None
    # The trace lists each object's moves in the plan's order of that object's actions.
    seen = [0] * inst.n
    times: dict[int, tuple[float, float]] = {}
    for i in sorted(range(len(plan.actions)), key=lambda i: (float(plan.actions[i].start), float(plan.actions[i].end))):
        o = plan.actions[i].object
        times[i] = (lifts[o][seen[o]], rests[o][seen[o]][0])
        seen[o] += 1
    timed = Plan("seconds", tuple(a.with_times(*times[i]) for i, a in enumerate(plan.actions)), dict(plan.meta))
    segments = [list(trace.segments[k]) for k in (0, 1)]
    return _motion(
        inst, timed, "kinematic execution", trace.end_time, trace.bases, trace.arm_radius, segments, holds, rests
    )


def _motion(
    instance: Instance,
    timed: Plan,
    source: str,
    end_time: float,
    bases: Sequence[Point],
    arm_radius: float,
    segments: list[list[tuple]],
    holds: list[list[tuple[float, float, int]]],
    rests: list[list[tuple[float, Point]]],
) -> Motion:
    """A :class:`Motion` from each arm's stretches ``(t0, t1, p0, p1, kind, cat, action)``."""
    bars: list[Bar] = []
    yields: list[tuple[tuple[float, float], ...]] = []
    for k in (0, 1):
        spans: dict[int, list[float]] = {}
        for s in segments[k]:
            if len(s) > 6 and s[6] is not None:
                span = spans.setdefault(int(s[6]), [s[0], s[1]])
                span[0], span[1] = min(span[0], s[0]), max(span[1], s[1])
        bars += [Bar(k, t0, t1, i) for i, (t0, t1) in sorted(spans.items(), key=lambda kv: kv[1][0])]
        yields.append(tuple((s[0], s[1]) for s in segments[k] if s[5] == "yield" and s[1] > s[0]))
    base_pts = (tuple(map(float, bases[0])), tuple(map(float, bases[1])))
    paths = tuple(breakpoints(segments[k], base_pts[k]) for k in (0, 1))
    return Motion(
        instance,
        timed,
        source,
        float(end_time),
        base_pts,
        float(arm_radius),
        (paths[0], paths[1]),
        tuple(tuple(h) for h in holds),
        tuple(tuple(r) for r in rests),
        tuple(bars),
        (yields[0], yields[1]),
    )
