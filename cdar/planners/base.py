"""The planner interface shared by every planner, its budget and its result.

A planner is a class with a ``name`` and a ``_plan(instance, budget)`` method
returning an :class:`Outcome`. Users call :meth:`Planner.solve`, which times
the search, enforces the budget and *validates* every plan before calling it a
success: a plan that breaks a rule of ``shared/formats.md`` is reported as
``status="failure"`` with the broken rule, never as a success.

Planners are found by name through :func:`get_planner` (registered with
:func:`register`); adding one is one module plus one ``cdar/conf/planner/*.yaml``.

Example
-------
>>> from cdar.planners import get_planner
>>> from cdar.generators import random_instance
>>> result = get_planner("greedy")().solve(random_instance(n=6, density=0.2, overlap=0.5, seed=1))
>>> result.status
'success'
"""

from __future__ import annotations

import logging
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Optional

from cdar.errors import PlannerError
from cdar.model import Instance
from cdar.plan import Plan, plan_metrics
from cdar.registry import Registry
from cdar.status import Status

log = logging.getLogger("cdar.planners")

#: Seconds between two progress lines of a running planner (INFO on the ``cdar.planners`` logger).
HEARTBEAT_EVERY = 5.0

SUCCESS, TIMEOUT, FAILURE = Status.SUCCESS, Status.TIMEOUT, Status.FAILURE
#: What a planner's result may say (a job that raised is a row with Status.ERROR instead).
STATUSES = (SUCCESS, TIMEOUT, FAILURE)


#: How the message of a success begins when a budget or the memory bound stopped the planner's
#: search and it returned the best plan it held (the rest of the message says what stopped it).
BEST_KEPT = "best plan kept: "

#: What follows :data:`BEST_KEPT` when a search returned the best schedule it held, unproved, because
#: the time limit neared (FCHS keeps a share of the budget for placing its buffers).
SETTLED = "the time limit neared, the search returned its best schedule"


class BudgetExceeded(Exception):
    """Raised inside a search when its time or node budget runs out."""

    def __init__(self, status: Status, message: str, stats: Optional[dict[str, Any]] = None):
        super().__init__(message)
        self.status = status
        self.stats = dict(stats or {})  # what the search knew when it stopped (kept in the result)


class NoPlanExists(Exception):
    """Raised when a search has expanded its whole model without reaching the goal: no plan exists there."""

    status = FAILURE

    def __init__(self, message: str, stats: Optional[dict[str, Any]] = None):
        super().__init__(message)
        self.stats = dict(stats or {})


class IncumbentProved(Exception):
    """Raised when a search asked for a plan below an incumbent has proved that incumbent within its factor.

    ``stats["model_lower_bound"]`` is the bound proved on the model's optimum; the
    incumbent's cost is at most the factor times it, so searching on is not needed.
    """

    def __init__(self, message: str, stats: Optional[dict[str, Any]] = None):
        super().__init__(message)
        self.stats = dict(stats or {})


@dataclass
class Budget:
    """A wall-clock limit (seconds) and a deterministic node limit.

    The node limit makes a result reproduce from a seed on any machine; the
    time limit keeps a run from hanging. Call :meth:`tick` once per expanded
    node (or step) and :meth:`check_time` between batches of any other long
    work; both read ``clock`` every time and raise :class:`BudgetExceeded`
    (status ``"timeout"``) as soon as the limit is passed, so a run overshoots
    its limit by at most the work between two checks. ``clock`` returns
    seconds (default :func:`time.perf_counter`); ``started`` is its reading
    when the budget was made.

    ``reserved``: seconds before the limit that a running search holds back
    for the work its stop leaves (freeing the nodes it stored takes seconds
    after a search of millions), so that the planner returns within its time
    limit; the checks raise once less than that is left, and :attr:`remaining`
    leaves it out. The search sets it as it grows and sets it back to 0 when
    it ends (:func:`cdar.planners.bestfirst.reserve_teardown`,
    :func:`~cdar.planners.bestfirst.free_search`).

    >>> readings = iter([0.0, 0.5, 1.5])          # a clock read three times
    >>> budget = Budget(time_limit=1.0, clock=lambda: next(readings))
    >>> budget.tick()                               # 0.5 s elapsed: within the limit
    >>> budget.tick()
    Traceback (most recent call last):
    ...
    cdar.planners.base.BudgetExceeded: time limit of 1 s exceeded
    """

    time_limit: float = 300.0
    max_nodes: Optional[int] = None
    nodes: int = 0
    # The default None stands for the clock's reading when the budget is made: __post_init__ sets it,
    # so every Budget holds a float here.
    started: float = None  # type: ignore[assignment]
    clock: Callable[[], float] = time.perf_counter
    #: What the running search reports for the heartbeat (``expanded``, ``f``, ``lower_bound``, ``incumbent``).
    progress: dict[str, Any] = field(default_factory=dict)
    heartbeat: float = HEARTBEAT_EVERY
    reserved: float = 0.0
    _next_beat: float = field(default=0.0, init=False, repr=False)
    # Held while a line is logged: the checks of the search and the ticker thread of ticking() both log due lines.
    _beat_lock: threading.Lock = field(default_factory=threading.Lock, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.time_limit > 0:
            raise PlannerError(f"time limit {self.time_limit} must be > 0 seconds")
        if self.max_nodes is not None and self.max_nodes < 1:
            raise PlannerError(f"node budget {self.max_nodes} must be >= 1")
        if self.started is None:
            self.started = self.clock()
        self._next_beat = self.started + self.heartbeat

    @property
    def elapsed(self) -> float:
        """Seconds since the budget was made, by its clock.

        >>> Budget(10.0, started=2.0, clock=lambda: 3.5).elapsed
        1.5
        """
        return self.clock() - self.started

    @property
    def remaining(self) -> float:
        """Seconds left before the time limit, ``reserved`` left out (0 once they have passed).

        >>> Budget(10.0, started=2.0, clock=lambda: 3.5).remaining
        8.5
        >>> Budget(10.0, started=2.0, clock=lambda: 3.5, reserved=0.5).remaining
        8.0
        """
        return max(0.0, self.time_limit - self.reserved - self.elapsed)

    def tick(self, count: int = 1) -> None:
        """Count ``count`` nodes, then check both limits.

        >>> budget = Budget(60.0, max_nodes=2)
        >>> budget.tick(2); budget.nodes
        2
        >>> budget.tick()
        Traceback (most recent call last):
        ...
        cdar.planners.base.BudgetExceeded: node budget of 2 exhausted
        """
        self.nodes += count
        if self.max_nodes is not None and self.nodes > self.max_nodes:
            raise BudgetExceeded(TIMEOUT, f"node budget of {self.max_nodes} exhausted")
        self.check_time()

    def check_time(self) -> None:
        """Raise :class:`BudgetExceeded` (``"timeout"``) if the time limit has passed; nodes are not counted.

        >>> Budget(1.0, started=0.0, clock=lambda: 1.25).check_time()
        Traceback (most recent call last):
        ...
        cdar.planners.base.BudgetExceeded: time limit of 1 s exceeded
        >>> Budget(1.0, started=0.0, clock=lambda: 0.9, reserved=0.2).check_time()
        Traceback (most recent call last):
        ...
        cdar.planners.base.BudgetExceeded: time limit of 1 s exceeded
        """
        now = self.clock()
        if now - self.started > self.time_limit - self.reserved:
            raise BudgetExceeded(TIMEOUT, f"time limit of {self.time_limit:g} s exceeded")
        if now >= self._next_beat:
            self.beat(now, due_only=True)

    def beat(self, now: Optional[float] = None, outcome: str = "", due_only: bool = False) -> None:
        """Log :meth:`progress_line` (INFO on ``cdar.planners``), ``outcome`` appended, and set the next line due.

        The next line is due at the first multiple of ``heartbeat`` (counted from ``started``) after ``now``,
        so lines stay on a fixed 5 s grid instead of drifting by the work between two checks. With
        ``due_only``, nothing is logged unless a line is due (another caller may just have logged it).

        >>> b = Budget(60.0, started=0.0, clock=lambda: 7.0)
        >>> b.beat(); b._next_beat
        10.0
        """
        with self._beat_lock:
            now = self.clock() if now is None else now
            if due_only and now < self._next_beat:
                return
            marks = int((now - self.started) // self.heartbeat) + 1
            self._next_beat = self.started + marks * self.heartbeat
            line = self.progress_line(now)
            log.info("%s", f"{line}; {outcome}" if outcome else line)

    @contextmanager
    def ticking(self) -> Iterator[None]:
        """While the block runs, a daemon thread logs each due line on time, whether or not the work checks the
        budget: a long stretch between two checks (a slow expansion, a placement, writing out) delays no line.

        Only on the real clock (:func:`time.perf_counter`), whose seconds the thread can wait for; on any other
        clock the lines come from :meth:`check_time` alone, as the clock's readings make them due.
        """
        if self.clock is not time.perf_counter:
            yield
            return
        stop = threading.Event()

        def tick() -> None:
            while not stop.wait(max(0.0, self._next_beat - self.clock())):
                self.beat(due_only=True)

        thread = threading.Thread(target=tick, name="cdar-heartbeat", daemon=True)
        thread.start()
        try:
            yield
        finally:
            stop.set()
            thread.join()

    def progress_line(self, now: Optional[float] = None) -> str:
        """One line on the run so far: time, ``progress`` as the search reported it, nodes and time left.

        >>> b = Budget(60.0, started=0.0, clock=lambda: 12.5)
        >>> b.progress.update(expanded=3100, f=13, lower_bound=13, incumbent=14)
        >>> b.progress_line()
        'planning 12.5 s: expanded 3100, f 13, lower bound 13, incumbent 14, 47.5 s left'
        """
        now = self.clock() if now is None else now
        p = self.progress
        parts = [f"expanded {p.get('expanded', self.nodes)}"]
        for key, label in (("f", "f"), ("lower_bound", "lower bound"), ("incumbent", "incumbent")):
            value = p.get(key)
            parts.append(f"{label} {'none' if value is None else f'{value:g}'}")
        left = max(0.0, self.time_limit - (now - self.started))
        return f"planning {now - self.started:.1f} s: {', '.join(parts)}, {left:.1f} s left"


@dataclass
class Outcome:
    """What a planner's ``_plan`` returns: a plan (or None) and why."""

    plan: Optional[Plan]
    status: Status = SUCCESS
    message: str = ""
    stats: dict[str, Any] = field(default_factory=dict)


@dataclass
class PlanResult:
    """A planner's answer on one instance: status, validated plan, metrics and timings."""

    planner: str
    status: Status
    message: str
    plan: Optional[Plan]
    plan_time: float
    nodes: int
    metrics: dict[str, Any] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    #: CPU seconds of this process over the same span as ``plan_time`` (None when not measured): on a
    #: shared machine the wall clock carries other work's load, the CPU time does not.
    plan_cpu: Optional[float] = None

    @property
    def success(self) -> bool:
        return self.status == SUCCESS


class Planner:
    """Base class of every planner: subclasses set ``name`` and implement ``_plan``."""

    name: str = "planner"
    #: Constructor parameters that the run configuration leaves out (see :func:`cdar.config.constructor_schema`).
    config_skip: tuple[str, ...] = ()

    def __init__(self, time_limit: float = 300.0, max_nodes: Optional[int] = None):
        Budget(time_limit, max_nodes)  # fail early on a bad budget
        self.time_limit = float(time_limit)
        self.max_nodes = max_nodes

    def _plan(self, instance: Instance, budget: Budget) -> Outcome:  # pragma: no cover - interface
        raise NotImplementedError

    def solve(self, instance: Instance, budget: Optional[Budget] = None) -> PlanResult:
        """Plan for ``instance`` within the budget; the plan is validated before success is reported.

        ``budget`` is a fresh :class:`Budget` to plan under instead of the one
        built from ``time_limit`` and ``max_nodes``, e.g. one with another
        clock; ``plan_time`` is read from its clock.

        >>> from cdar.generators import random_instance
        >>> from cdar.planners import get_planner
        >>> inst = random_instance(n=6, density=0.2, overlap=0.5, seed=1)
        >>> frozen = Budget(time_limit=5.0, clock=lambda: 0.0)    # time stands still
        >>> result = get_planner("greedy")().solve(inst, budget=frozen)
        >>> result.status, result.plan_time
        ('success', 0.0)
        """
        from cdar.planners.heuristic import mc_lower_bound
        from cdar.validate import validate_plan

        lower = mc_lower_bound(instance)  # before the clock starts: it is the row's, not the planner's
        if budget is None:
            budget = Budget(self.time_limit, self.max_nodes)
        budget.progress.setdefault("lower_bound", lower)
        # A line when planning starts and one when it ends: a run shorter than the 5 s grid still shows its
        # progress, and the log of a longer one has no silent first or last seconds.
        budget.beat()
        cpu_started = time.process_time()
        try:
            with budget.ticking():
                outcome = self._plan(instance, budget)
        except (BudgetExceeded, NoPlanExists) as exc:
            outcome = Outcome(plan=None, status=exc.status, message=str(exc), stats=exc.stats)
        plan_time = budget.elapsed
        plan_cpu = time.process_time() - cpu_started
        outcome.stats["mc_lower_bound"] = lower
        plan, status, message = outcome.plan, outcome.status, outcome.message
        metrics: dict[str, Any] = {}
        if status == SUCCESS:
            if plan is None:
                status, message = FAILURE, "planner reported success without a plan"
            else:
                report = validate_plan(instance, plan)
                if not report.ok:
                    status, message = FAILURE, f"planner produced an invalid plan: {report.violations[0]}"
                    plan = None
        if plan is not None and status == SUCCESS:
            metrics = plan_metrics(instance, plan).as_dict()
            plan = Plan(
                plan.clock, plan.actions, {**plan.meta, "planner": self.name, "plan_time": plan_time, **metrics}
            )
        else:
            plan = None
        if plan is not None:
            budget.progress["incumbent"] = plan.makespan  # the last line shows the plan that planning ended with
        budget.beat(outcome=f"ended: {status}")
        return PlanResult(
            planner=self.name,
            status=status,
            message=message,
            plan=plan,
            plan_time=plan_time,
            nodes=budget.nodes,
            metrics=metrics,
            stats=outcome.stats,
            plan_cpu=plan_cpu,
        )


#: The planners by name (the built-in ones are the modules imported by :mod:`cdar.planners`).
PLANNERS: Registry[type[Planner]] = Registry("planner", package="cdar.planners", error=PlannerError)
register = PLANNERS.register
get_planner = PLANNERS.get
planner_names = PLANNERS.names
