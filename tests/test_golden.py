"""The behaviour baseline (tests/golden_runs.py): every recorded job gives the same actions and metrics."""

import golden_runs
import pytest

GOLDEN = golden_runs.load()


def test_the_baseline_lists_every_run_and_only_those():
    assert sorted(GOLDEN) == sorted(golden_runs.RUNS)
    assert len(GOLDEN) >= 20
    planners = {o.split("=")[1] for run in GOLDEN.values() for o in run["overrides"] if o.startswith("planner=")}
    assert planners == {"mchs", "fchs", "single", "split", "greedy"}
    assert any("executor=kinematic" in run["overrides"] for run in GOLDEN.values())


@pytest.mark.parametrize("name", sorted(golden_runs.RUNS))
def test_run_is_unchanged(name):
    want = GOLDEN[name]
    assert want["overrides"] == list(golden_runs.RUNS[name])
    got = golden_runs.record(golden_runs.RUNS[name])
    assert got["row"] == want["row"]
    assert got["actions"] == want["actions"]
