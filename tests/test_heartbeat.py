"""The planners' heartbeat: a progress line on the ``cdar.planners`` logger about every 5 s of the budget's clock."""

from __future__ import annotations

import logging
import re

from cdar.generators import random_instance
from cdar.planners.base import HEARTBEAT_EVERY, Budget
from cdar.planners.mchs import MchsPlanner

LINE = re.compile(
    r"^planning (?P<t>[\d.]+) s: expanded (?P<expanded>\d+), f (?P<f>[\d.]+|none), "
    r"lower bound (?P<lb>[\d.]+|none), incumbent (?P<inc>\d+|none), (?P<left>[\d.]+) s left$"
)


class FakeClock:
    """Seconds that advance by ``step`` at every reading: a long search without waiting for it."""

    def __init__(self, step: float):
        self.now, self.step = 0.0, step

    def __call__(self) -> float:
        self.now += self.step
        return self.now


def test_a_long_search_logs_a_progress_line_at_most_every_five_seconds(caplog):
    inst = random_instance(n=40, density=0.4, overlap=0.5, seed=0, goal="ordered")
    clock = FakeClock(0.002)
    budget = Budget(60.0, clock=clock)
    with caplog.at_level(logging.INFO, logger="cdar.planners"):
        MchsPlanner(time_limit=60.0).solve(inst, budget=budget)
    beats = [LINE.match(r.getMessage()) for r in caplog.records if r.name == "cdar.planners"]
    assert len(beats) >= 5 and all(beats)
    times = [float(m["t"]) for m in beats]
    assert times[0] <= HEARTBEAT_EVERY + 0.01
    assert all(0 < b - a <= HEARTBEAT_EVERY + 0.01 for a, b in zip(times, times[1:]))
    # Each line counts up, says how long is left, and names the bound and (once there is one) the incumbent.
    assert [int(m["expanded"]) for m in beats] == sorted(int(m["expanded"]) for m in beats)
    assert all(abs(float(m["t"]) + float(m["left"]) - 60.0) < 0.2 for m in beats)
    assert all(m["lb"] != "none" and m["f"] != "none" for m in beats)
    assert any(m["inc"] != "none" for m in beats)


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
