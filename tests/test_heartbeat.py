"""The planners' heartbeat: a progress line on the ``cdar.planners`` logger about every 5 s of the budget's clock."""

from __future__ import annotations

import logging
import re
import threading
import time

from cdar.generators import random_instance
from cdar.planners.base import FAILURE, HEARTBEAT_EVERY, Budget, Outcome, Planner
from cdar.planners.mchs import MchsPlanner

LINE = re.compile(
    r"^planning (?P<t>[\d.]+) s: expanded (?P<expanded>\d+), f (?P<f>[\d.]+|none), "
    r"lower bound (?P<lb>[\d.]+|none), incumbent (?P<inc>\d+|none), (?P<left>[\d.]+) s left"
    r"(?:; ended: (?P<ended>success|timeout|failure))?$"
)


class FakeClock:
    """Seconds that advance by ``step`` at every reading: a long search without waiting for it."""

    def __init__(self, step: float):
        self.now, self.step = 0.0, step

    def __call__(self) -> float:
        self.now += self.step
        return self.now


def heartbeat(caplog, planner, inst, clock) -> list[re.Match]:
    """The progress lines ``planner`` logs while solving ``inst`` on ``clock``, each matched by :data:`LINE`."""
    with caplog.at_level(logging.INFO, logger="cdar.planners"):
        result = planner.solve(inst, budget=Budget(planner.time_limit, clock=clock))
    beats = [LINE.match(r.getMessage()) for r in caplog.records if r.name == "cdar.planners"]
    assert all(beats), [r.getMessage() for r in caplog.records]
    # One line as planning starts, then at most every 5 s, the last one saying how planning ended.
    times = [float(m["t"]) for m in beats]
    assert times[0] <= 0.1 and planner.time_limit - float(beats[0]["left"]) <= 0.1  # two readings of the clock
    assert all(0 <= b - a <= HEARTBEAT_EVERY + 0.01 for a, b in zip(times, times[1:]))
    assert [m["ended"] for m in beats] == [None] * (len(beats) - 1) + [result.status]
    return beats


def test_a_long_search_logs_a_progress_line_at_most_every_five_seconds(caplog):
    inst = random_instance(n=40, density=0.4, overlap=0.5, seed=0, goal="ordered")
    beats = heartbeat(caplog, MchsPlanner(time_limit=60.0), inst, FakeClock(0.002))
    assert len(beats) >= 5
    # Each line counts up, says how long is left, and names the bound and (once there is one) the incumbent.
    assert [int(m["expanded"]) for m in beats] == sorted(int(m["expanded"]) for m in beats)
    assert all(abs(float(m["t"]) + float(m["left"]) - 60.0) < 0.2 for m in beats)
    assert all(m["lb"] != "none" for m in beats) and all(m["f"] != "none" for m in beats[1:])
    assert any(m["inc"] != "none" for m in beats)


def test_the_heartbeat_goes_on_through_placement_and_the_fall_back(caplog):
    from test_bidirectional import BlindMchs, dense  # MCHS whose buffers find no pose: placement fails, it falls back

    planner = BlindMchs(time_limit=600.0, weight=1.25)
    beats = heartbeat(caplog, planner, dense(0), FakeClock(0.05))
    assert planner.solve(dense(0)).stats["fallback_used"]
    assert beats[-1]["ended"] == "success" and float(beats[-1]["t"]) > 10 * HEARTBEAT_EVERY
    assert len(beats) > 10


def test_a_planner_that_ends_within_five_seconds_logs_its_start_and_its_end(caplog):
    inst = random_instance(n=6, density=0.2, overlap=0.5, seed=1)
    beats = heartbeat(caplog, MchsPlanner(time_limit=30.0), inst, FakeClock(1e-6))
    assert len(beats) == 2 and beats[1]["ended"] == "success" and beats[1]["inc"] != "none"


def test_no_line_before_five_seconds(caplog):
    budget = Budget(60.0, started=0.0, clock=lambda: 4.9)
    with caplog.at_level(logging.INFO, logger="cdar.planners"):
        budget.check_time()
        budget.tick()
    assert not caplog.records
    late = Budget(60.0, started=0.0, clock=lambda: 5.0)
    with caplog.at_level(logging.INFO, logger="cdar.planners"):
        late.check_time()
        late.check_time()  # the next line is due 5 s later, not at every check
    assert [r.getMessage() for r in caplog.records] == [
        "planning 5.0 s: expanded 0, f none, lower bound none, incumbent none, 55.0 s left"
    ]


class Silent(Planner):
    """A planner that never checks its budget: it waits until the heartbeat has logged three lines on its own."""

    name = "silent"

    def __init__(self, lines: list[str], **kw):
        super().__init__(**kw)
        self.lines = lines

    def _plan(self, instance, budget):
        deadline = time.monotonic() + 60  # a guard against a hang, not a measured time
        while len(self.lines) < 3 and time.monotonic() < deadline:
            time.sleep(0.01)
        return Outcome(plan=None, status=FAILURE, message=f"{len(self.lines)} lines while planning")


def test_on_the_real_clock_lines_come_while_the_work_checks_nothing(caplog):
    lines: list[str] = []

    class Collect(logging.Handler):
        def emit(self, record):
            lines.append(record.getMessage())

    handler = Collect(level=logging.INFO)
    logging.getLogger("cdar.planners").addHandler(handler)
    try:
        with caplog.at_level(logging.INFO, logger="cdar.planners"):
            inst = random_instance(n=6, density=0.2, overlap=0.5, seed=1)
            result = Silent(lines, time_limit=60.0).solve(inst, budget=Budget(60.0, heartbeat=0.05))
    finally:
        logging.getLogger("cdar.planners").removeHandler(handler)
    assert result.message == "3 lines while planning"  # the start line and two from the ticker thread
    assert all(LINE.match(line) for line in lines) and lines[-1].endswith("; ended: failure")
    assert not any(t.name == "cdar-heartbeat" for t in threading.enumerate())  # the ticker ended with planning
