"""An independent checker of every rule of the ``cdar-plan/1`` format.

:func:`validate_plan` judges a plan from the instance and the plan alone, as
``shared/formats.md`` promises any tool can: it uses the geometry of
:mod:`cdar.model` and the data of :mod:`cdar.plan`, and nothing from the
planners, so a planner bug cannot hide behind a shared helper.

The checks, each with a stable rule id (:data:`RULES`):

* per action: finite, non-negative times (integers on the step clock),
  ``start < end``, the exchange span,
  the arm list, the object index, the arms' reach of ``from`` and ``to``;
* per arm: busy intervals (:meth:`cdar.plan.Action.busy_interval`, half-open)
  must not overlap;
* the table timeline: lifts and set-downs are replayed in time order and, at
  one instant, every set-down before every lift, so a set-down may use the
  space of an object lifted *earlier*, never of one lifted at the same
  instant; each set-down must be inside the table and clear of every resting
  disc and of every disc set down at the same instant; each lift must find its
  object resting at ``from`` and not already held;
* after the last action every object must rest at its goal.

Every broken rule is reported, sorted so that the first violation is the
earliest broken rule: plan-level problems, then the timeline in time order
(action index, then rule order, on ties), then the final arrangement.

``python -m cdar.validate INSTANCE.json PLAN.json`` is the command line edge.

Example
-------
>>> from cdar.model import Instance, strip_reach
>>> from cdar.plan import Action, Plan
>>> inst = Instance(1.0, 1.0, 0.1, strip_reach(1.0, 0.5), [[0.3, 0.5], [0.7, 0.5]], [[0.7, 0.5], [0.3, 0.5]])
>>> swap = Plan("steps", (Action(0, (0,), (0.3, 0.5), (0.7, 0.5), 0, 1),
...                       Action(1, (1,), (0.7, 0.5), (0.3, 0.5), 0, 1)))
>>> validate_plan(inst, swap).ok
True
>>> late = Plan("steps", (Action(0, (0,), (0.3, 0.5), (0.7, 0.5), 1, 2),
...                       Action(1, (1,), (0.7, 0.5), (0.3, 0.5), 0, 1)))
>>> print(validate_plan(inst, late).violations[0])
rule to-collision at action 1 (object 1, t=1): set-down at (0.3, 0.5) overlaps object 0 resting at (0.3, 0.5)
"""

from __future__ import annotations

import argparse
import json
import math
import numbers
import operator
import sys
from dataclasses import dataclass
from typing import Any, Optional, Sequence, cast

import numpy as np

from cdar.errors import CdarError, report_error
from cdar.model import Instance, instance_problems
from cdar.plan import CLOCKS, Plan, PlanMetrics, plan_metrics

#: Rule id -> the ``shared/formats.md`` sentence it enforces. The order is the
#: tie-break between violations found at the same time on the same action.
RULES: dict[str, str] = {
    "instance": "The instance is valid: start and goal are feasible arrangements reached by an arm, "
    "and every point of [r, W - r] is reached by at least one arm.",
    "clock": 'The plan\'s clock is "steps" (the MC metric) or "seconds" (the FC metric).',
    "times-finite": "Every time, `exchange` included, is a finite number.",
    "times-non-negative": "Every time, `exchange` included, is non-negative: time 0 is the moment the plan begins.",
    "times-integer": 'clock: "steps" (the MC metric): all times, `exchange` included, are integers.',
    "start-before-end": "The object is lifted at time `start` and set down at time `end` (start < end).",
    "exchange-span": "`exchange: [a, b]` (start <= a <= b <= end) is optional, handoffs only.",
    "arms": "`arms: [k]` is a pick-n-place by arm k; `arms: [g, q]` (g != q) is a handoff (arms are 0 and 1).",
    "object-index": "Index i is the same object in start and goal: 0 <= object < n.",
    "reach-from": "`from` must be reached by k (pick-n-place) or by the giver g (handoff).",
    "reach-to": "`to` must be reached by k (pick-n-place) or by the receiver q (handoff).",
    "arm-busy": "An arm holds one object at a time: its busy intervals must not overlap.",
    "object-overlap-in-time": "An object is in at most one action at a time: "
    "its next action starts no earlier than the previous one ends.",
    "from-position": "`from` must be the object's current position (within tol = 1e-6 * max(W, H)).",
    "to-inside-table": "At its set-down, `to` must lie inside the table.",
    "to-collision": "At its set-down, `to` must not overlap any disc on the table at that instant "
    "(every set-down at t happens before every lift at t).",
    "simultaneous-set-down": "At its set-down, `to` must not overlap another disc set down at the same instant.",
    "final-goal": "After the last action every object is at its goal (within tol).",
}

_RULE_ORDER = {rule: k for k, rule in enumerate(RULES)}
_PLAN_LEVEL = ("instance", "clock")


@dataclass(frozen=True)
class Violation:
    """One broken rule: where (action index, object, time) and what (``detail``).

    ``message`` (also ``str(v)``) is the one-line report naming all of them.

    >>> print(Violation("to-collision", 3, 1, "set-down at (0.1, 0.2) overlaps object 5 at (0.12, 0.2)", object=2))
    rule to-collision at action 3 (object 2, t=1): set-down at (0.1, 0.2) overlaps object 5 at (0.12, 0.2)
    """

    rule: str
    action: Optional[int]
    time: Optional[float]
    detail: str
    object: Optional[int] = None

    @property
    def message(self) -> str:
        """The one-line report: rule, action, object, time, then the detail."""
        where = [f"object {self.object}"] if self.object is not None else []
        if self.time is not None:
            where.append(f"t={_fmt_num(self.time)}")
        head = f"rule {self.rule}" + (f" at action {self.action}" if self.action is not None else "")
        return head + (f" ({', '.join(where)})" if where else "") + f": {self.detail}"

    def __str__(self) -> str:
        return self.message

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields of this violation (non-finite times become ``None``)."""
        t = None if self.time is None or not math.isfinite(self.time) else _plain(self.time)
        return {"rule": self.rule, "action": self.action, "object": self.object, "time": t, "message": self.message}


@dataclass(frozen=True)
class ValidationReport:
    """The verdict on a plan: ``ok``, every violation (first = earliest broken rule), metrics if ok."""

    ok: bool
    violations: list[Violation]
    metrics: Optional[PlanMetrics] = None

    def summary(self, clock: Optional[str] = None) -> str:
        """One line: the metrics of a valid plan (on ``clock`` if given), or the first violation and how many more."""
        if self.ok:
            m = self.metrics
            head = "valid plan" + (f" ({clock} clock)" if clock else "")
            mc = f", MC makespan {m.mc_makespan}" if m is not None and m.mc_makespan is not None else ""
            counts = (
                ""
                if m is None
                else (
                    f", {_plural(m.n_actions, 'action')}, {_plural(m.buffer_moves, 'buffer move')}, "
                    f"{_plural(m.handoffs, 'handoff')}"
                )
            )
            return f"{head}{mc}{counts}"
        more = len(self.violations) - 1
        return str(self.violations[0]) + (f" ... and {_plural(more, 'more violation')}" if more else "")

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``ok``, ``violations`` (dicts) and ``metrics`` (dict or ``None``)."""
        return {
            "ok": self.ok,
            "violations": [v.as_dict() for v in self.violations],
            "metrics": self.metrics.as_dict() if self.metrics is not None else None,
        }


def validate_plan(instance: Instance, plan: Plan) -> ValidationReport:
    """Check ``plan`` against every rule of ``shared/formats.md`` on ``instance``.

    An invalid instance is reported (rule ``instance``) without judging the
    plan: every other rule presumes a feasible start. Otherwise all violations
    are collected, the earliest broken rule first; ``metrics`` are
    :func:`cdar.plan.plan_metrics` when the plan is valid.

    >>> from cdar.model import Instance, strip_reach
    >>> from cdar.plan import Action, Plan
    >>> inst = Instance(1.0, 1.0, 0.1, strip_reach(1.0, 0.5), [[0.2, 0.5]], [[0.8, 0.5]])
    >>> hand = Plan("steps", (Action(0, (0, 1), (0.2, 0.5), (0.8, 0.5), 0, 1),))
    >>> validate_plan(inst, hand).metrics
    PlanMetrics(mc_makespan=1, n_actions=1, buffer_moves=0, handoffs=1)
    >>> [v.rule for v in validate_plan(inst, Plan("steps", ())).violations]
    ['final-goal']
    >>> validate_plan(inst, None)
    Traceback (most recent call last):
    ...
    TypeError: validate_plan needs a Plan, got None (a planner's result has no plan unless it succeeded)
    """
    if not isinstance(plan, Plan):
        got = "None (a planner's result has no plan unless it succeeded)" if plan is None else type(plan).__name__
        raise TypeError(f"validate_plan needs a Plan, got {got}")
    problems = instance_problems(instance)
    if problems:
        return ValidationReport(False, [Violation("instance", None, None, p) for p in problems])
    found: list[Violation] = []
    if plan.clock not in CLOCKS:
        found.append(Violation("clock", None, None, f"clock {plan.clock!r} is neither 'steps' nor 'seconds'"))
    shape = _check_actions(instance, plan, found)
    _check_arms(plan, shape, found)
    _check_timeline(instance, plan, shape, found)
    found.sort(key=_order)
    ok = not found
    return ValidationReport(ok, found, plan_metrics(instance, plan) if ok else None)


# -- per-action rules -------------------------------------------------------------
@dataclass(frozen=True)
class _Shape:
    """What the per-action checks found, for the arm and timeline checks that follow."""

    timed: list[bool]  # start < end, both finite: the action has a place on the timeline
    indexed: list[bool]  # 0 <= object < n
    arms_ok: list[bool]  # arms is [k] or [g, q], g != q, in {0, 1}
    exchange_ok: list[bool]  # exchange absent, or a valid span of a handoff


def _check_actions(instance: Instance, plan: Plan, found: list[Violation]) -> _Shape:
    n = instance.n
    steps = plan.clock == "steps"
    shape = _Shape([], [], [], [])
    for i, a in enumerate(plan.actions):
        obj = _index(a.object)
        indexed = obj is not None and 0 <= obj < n
        t0, t1 = _time(a.start), _time(a.end)

        def report(
            rule: str, detail: str, t: Optional[float] = _finite_or_none(t0), i: int = i, obj: Optional[int] = obj
        ) -> None:
            found.append(Violation(rule, i, t, detail, obj))

        times = [("start", a.start), ("end", a.end)]
        if a.exchange is not None:
            times += [(f"exchange[{k}]", t) for k, t in enumerate(a.exchange)]
        # Each later check reads only finite times, so a NaN or inf is reported once, here.
        bad = [(name, t) for name, t in times if not math.isfinite(_time(t))]
        if bad:
            report("times-finite", "times must be finite numbers, got " + _fmt_fields(bad), None)
        finite = [(name, _time(t)) for name, t in times if math.isfinite(_time(t))]
        negative = [(name, t) for name, t in finite if t < 0]
        if negative:
            report(
                "times-non-negative",
                "times must be >= 0 (time 0 is the moment the plan begins), got " + _fmt_fields(negative),
                min(t for _, t in negative),
            )
        if steps:
            odd = [(name, t) for name, t in finite if not t.is_integer()]
            if odd:
                report("times-integer", "step-clock times must be integers, got " + _fmt_fields(odd))
        ends_finite = math.isfinite(t0) and math.isfinite(t1)
        timed = ends_finite and t0 < t1
        if ends_finite and not timed:
            report("start-before-end", f"start {_fmt_num(t0)} must be before end {_fmt_num(t1)}")

        arms = tuple(_index(k) for k in a.arms)
        arms_ok = (len(arms) == 1 and arms[0] in (0, 1)) or (len(arms) == 2 and set(arms) == {0, 1})
        if not arms_ok:
            report("arms", f"arms {list(a.arms)} is neither [k] nor [g, q] with g != q, arms being 0 and 1")

        exchange_ok = True
        if a.exchange is not None:
            ex = list(a.exchange)
            if len(arms) != 2:
                exchange_ok = False
                report(
                    "exchange-span",
                    f"exchange {_fmt_list(ex)} given on a pick-n-place (arms {list(a.arms)}): handoffs only",
                )
            elif not all(math.isfinite(_time(t)) for t in [a.start, a.end, *ex]):
                exchange_ok = False  # reported as times-finite
            elif len(ex) != 2 or not (t0 <= _time(ex[0]) <= _time(ex[1]) <= t1):
                exchange_ok = False
                report(
                    "exchange-span",
                    f"exchange {_fmt_list(ex)} must satisfy start <= a <= b <= end "
                    f"with start {_fmt_num(t0)}, end {_fmt_num(t1)}",
                )

        if not indexed:
            report("object-index", f"object {a.object} is not an index of the instance's {n} objects")

        if arms_ok:
            lifter, placer = cast(int, arms[0]), cast(int, arms[-1])  # arms_ok: each is 0 or 1
            if not instance.reaches(lifter, a.from_):
                report(
                    "reach-from",
                    f"arm {lifter} lifts at {_fmt_point(a.from_)} but reaches only "
                    f"x in {_fmt_list(instance.reach[lifter])}",
                )
            if not instance.reaches(placer, a.to):
                report(
                    "reach-to",
                    f"arm {placer} sets down at {_fmt_point(a.to)} but reaches only "
                    f"x in {_fmt_list(instance.reach[placer])}",
                    _finite_or_none(t1),
                )
        shape.timed.append(timed)
        shape.indexed.append(indexed)
        shape.arms_ok.append(arms_ok)
        shape.exchange_ok.append(exchange_ok)
    return shape


# -- arms -------------------------------------------------------------------------------
def _check_arms(plan: Plan, shape: _Shape, found: list[Violation]) -> None:
    """Each arm's busy intervals, half-open, must be pairwise disjoint (a sweep over sorted intervals)."""
    busy: dict[int, list[tuple[float, float, int]]] = {0: [], 1: []}
    for i, a in enumerate(plan.actions):
        if not (shape.timed[i] and shape.arms_ok[i]):
            continue  # already reported; its intervals mean nothing
        for given in a.arms:
            arm = cast(int, _index(given))  # arms_ok: 0 or 1
            t0, t1 = a.busy_interval(arm) if shape.exchange_ok[i] else (a.start, a.end)
            t0, t1 = _float(t0), _float(t1)
            if t0 < t1:  # an empty interval (exchange at the very end) holds nothing
                busy[arm].append((t0, t1, i))
    for arm, intervals in busy.items():
        holder: Optional[tuple[float, float, int]] = None  # the interval reaching furthest so far
        for t0, t1, i in sorted(intervals):
            if holder is not None and t0 < holder[1]:
                h0, h1, j = holder
                found.append(
                    Violation(
                        "arm-busy",
                        i,
                        t0,
                        f"arm {arm} is needed on [{_fmt_num(t0)}, {_fmt_num(t1)}) but holds action {j} "
                        f"(object {plan.actions[j].object}) on [{_fmt_num(h0)}, {_fmt_num(h1)})",
                        _index(plan.actions[i].object),
                    )
                )
            if holder is None or t1 > holder[1]:
                holder = (t0, t1, i)


# -- the table timeline ----------------------------------------------------------------
def _check_timeline(instance: Instance, plan: Plan, shape: _Shape, found: list[Violation]) -> None:
    """Replay lifts and set-downs (set-downs first at each instant); then check the goals.

    A set-down that breaks a rule still happens (the disc rests where the plan
    put it), and a lift from the wrong pose still lifts the object from where
    it really is: later checks then judge the plan's own consequences rather
    than repeat the first error. A lift of an object already held is dropped
    with its set-down, since the object cannot be in two actions.
    """
    actions = plan.actions
    n, r2, tol = instance.n, 2.0 * instance.radius, instance.tol
    limit = r2 - instance.eps  # centre distance below this overlaps; touching does not
    pos = np.array(instance.start, dtype=float)
    resting = np.ones(n, dtype=bool)
    held_by = [-1] * n
    placed_by: dict[int, int] = {}
    dropped: set[int] = set()

    # (time, 0 = set-down | 1 = lift, action index): sorting puts set-downs first at each instant.
    live = [i for i in range(len(actions)) if shape.timed[i] and shape.indexed[i]]
    events = sorted([(_float(actions[i].end), 0, i) for i in live] + [(_float(actions[i].start), 1, i) for i in live])
    k = 0
    while k < len(events):
        t = events[k][0]
        now: list[tuple[int, int]] = []
        while k < len(events) and events[k][0] == t:
            now.append(events[k][1:])
            k += 1
        landed: list[tuple[int, np.ndarray, int]] = []  # (object, to, action) set down at t so far
        for kind, i in now:
            if kind != 0 or i in dropped:
                continue
            a = actions[i]
            obj, to = cast(int, _index(a.object)), np.array(a.to, dtype=float)  # live: indexed
            if not instance.inside_table(to):
                found.append(
                    Violation(
                        "to-inside-table",
                        i,
                        t,
                        f"set-down at {_fmt_point(to)} is not inside the "
                        f"{instance.width:g} x {instance.height:g} table (radius {instance.radius:g})",
                        obj,
                    )
                )
            d = np.hypot(pos[:, 0] - to[0], pos[:, 1] - to[1])
            hit = np.flatnonzero(resting & (d < limit))
            if hit.size:
                j = int(hit[np.argmin(d[hit])])
                more = f" (and {_plural(hit.size - 1, 'more object')})" if hit.size > 1 else ""
                found.append(
                    Violation(
                        "to-collision",
                        i,
                        t,
                        f"set-down at {_fmt_point(to)} overlaps object {j} resting at {_fmt_point(pos[j])}{more}",
                        obj,
                    )
                )
            clash = [(o, p, h) for o, p, h in landed if math.hypot(p[0] - to[0], p[1] - to[1]) < limit]
            if clash:
                o, p, h = clash[0]
                more = f" (and {_plural(len(clash) - 1, 'more')})" if len(clash) > 1 else ""
                found.append(
                    Violation(
                        "simultaneous-set-down",
                        i,
                        t,
                        f"set-down at {_fmt_point(to)} overlaps object {o} "
                        f"set down at {_fmt_point(p)} by action {h} at the same instant{more}",
                        obj,
                    )
                )
            landed.append((obj, to, i))
        for obj, to, i in landed:
            pos[obj], resting[obj], held_by[obj], placed_by[obj] = to, True, -1, i
        for kind, i in now:
            if kind != 1:
                continue
            a = actions[i]
            obj = cast(int, _index(a.object))  # live: indexed
            if held_by[obj] >= 0:
                j = held_by[obj]
                found.append(
                    Violation(
                        "object-overlap-in-time",
                        i,
                        t,
                        f"object {obj} is still held by action {j} until t={_fmt_num(_float(actions[j].end))}",
                        obj,
                    )
                )
                dropped.add(i)
                continue
            gap = math.hypot(pos[obj][0] - a.from_[0], pos[obj][1] - a.from_[1])
            if gap > tol:
                found.append(
                    Violation(
                        "from-position",
                        i,
                        t,
                        f"lift at {_fmt_point(a.from_)} but object {obj} rests at "
                        f"{_fmt_point(pos[obj])} ({gap:.3g} away, tol {tol:.3g})",
                        obj,
                    )
                )
            resting[obj], held_by[obj] = False, i

    t_end = max((_float(actions[i].end) for i in live), default=0.0)
    goal = instance.goal
    off = np.hypot(pos[:, 0] - goal[:, 0], pos[:, 1] - goal[:, 1])
    for obj in np.flatnonzero(off > tol).tolist():
        found.append(
            Violation(
                "final-goal",
                placed_by.get(obj),
                t_end,
                f"object {obj} ends at {_fmt_point(pos[obj])} "
                f"but its goal is {_fmt_point(goal[obj])} ({off[obj]:.3g} away)",
                obj,
            )
        )


def _order(v: Violation) -> tuple[int, float, float, int, int]:
    """Sort key: plan-level rules, then the timeline by (time, action, rule), then the final arrangement."""
    phase = 0 if v.rule in _PLAN_LEVEL else 2 if v.rule == "final-goal" else 1
    t = -math.inf if v.time is None else (math.inf if math.isnan(v.time) else v.time)
    return (
        phase,
        t,
        math.inf if v.action is None else v.action,
        _RULE_ORDER.get(v.rule, len(RULES)),
        -1 if v.object is None else v.object,
    )


# -- small helpers -----------------------------------------------------------------------
def _index(v: Any) -> Optional[int]:
    """``v`` as an int if it is an integer (Python or numpy), else ``None``."""
    if isinstance(v, bool):
        return None
    try:
        return operator.index(v)
    except TypeError:
        return None


def _float(v: Any) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _time(v: Any) -> float:
    """``v`` as a float if it is a real number (not a bool, not a string), else NaN."""
    return float(v) if isinstance(v, numbers.Real) and not isinstance(v, bool) else math.nan


def _finite_or_none(t: float) -> Optional[float]:
    return t if math.isfinite(t) else None


def _plain(v: float) -> Any:
    f = float(v)
    return int(f) if f.is_integer() and abs(f) < 2**53 else f


def _fmt_num(v: Any) -> str:
    """``v`` short (6 significant digits) when that is exact, else with every digit it has: a message compares
    numbers, and two that differ must not print the same.

    >>> _fmt_num(3.0), _fmt_num(0.25), _fmt_num(0.5400000001), _fmt_num(float("nan"))
    ('3', '0.25', '0.5400000001', 'nan')
    """
    f = _float(v)
    if math.isfinite(f) and f.is_integer() and abs(f) < 1e15:
        return str(int(f))
    short = f"{f:.6g}"
    return short if not math.isfinite(f) or float(short) == f else repr(f)


def _fmt_fields(fields: Sequence[tuple[str, Any]]) -> str:
    """``start -1, exchange[0] nan``: each named time with its value (non-numbers as their repr)."""
    return ", ".join(
        f"{name} {_fmt_num(t) if isinstance(t, numbers.Real) and not isinstance(t, bool) else repr(t)}"
        for name, t in fields
    )


def _fmt_point(p: Sequence[float] | np.ndarray) -> str:
    return f"({_fmt_num(p[0])}, {_fmt_num(p[1])})" if len(p) == 2 else str(list(p))


def _fmt_list(xs: Sequence[Any]) -> str:
    return "[" + ", ".join(_fmt_num(x) for x in xs) + "]"


def _plural(count: int, noun: str) -> str:
    return f"{count} {noun}" + ("" if count == 1 else "s")


# -- command line -------------------------------------------------------------------------
def _parser() -> argparse.ArgumentParser:
    rules = "\n".join(f"  {rule:<23} {text}" for rule, text in RULES.items())
    return argparse.ArgumentParser(
        prog="python -m cdar.validate",
        description="Check a cdar-plan/1 plan against a cdar-instance/1 instance: every rule of the "
        "interchange formats (reach, busy arms, collisions at every instant, goals). "
        "Exit status: 0 valid plan, 1 invalid plan, 2 unreadable or invalid input file.",
        epilog="rules checked:\n" + rules,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command line: validate PLAN.json on INSTANCE.json; return the exit status (0, 1 or 2)."""
    parser = _parser()
    parser.add_argument("instance", help="instance file (cdar-instance/1 JSON)")
    parser.add_argument("plan", help="plan file (cdar-plan/1 JSON)")
    parser.add_argument("--all", action="store_true", help="print every violation, not only the first")
    parser.add_argument("--json", action="store_true", help="print the whole report as JSON")
    args = parser.parse_args(argv)
    from cdar.formats import load_instance, load_plan  # the CLI is the edge that reads files

    try:
        instance = load_instance(args.instance)
        plan = load_plan(args.plan)
    except CdarError as exc:
        return report_error(exc)
    report = validate_plan(instance, plan)
    if args.json:
        print(json.dumps(report.as_dict(), indent=1))
    elif report.ok or not args.all:
        print(report.summary(plan.clock))
    else:
        for v in report.violations:
            print(v)
    return 0 if report.ok else 1


if __name__ == "__main__":
    sys.exit(main())
