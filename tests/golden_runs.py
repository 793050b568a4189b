"""The behaviour baseline: fixed (planner, instance) jobs whose actions and metrics must not change.

Each run composes the real configs (``conf/config.yaml``) with its overrides,
as ``python -m cdar.run`` would, and runs the job with :func:`cdar.run.run_job`.
Every search mode here is exact or greedy and bounded by ``planner.max_nodes``
under a time limit it never reaches, so a run gives the same answer on any
machine. What is recorded is what a change of structure must leave alone:
the status, message and node count, the plan's actions, the plan metrics, the
planner's certificate and the FC makespan (not wall-clock times).

``python tests/golden_runs.py`` rewrites ``tests/golden/runs.json``; do that
only when a change of planner behaviour is meant, and say so in the commit.
``tests/test_golden.py`` re-runs every entry and compares.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path
from typing import Any

from cdar.executors.base import RESULT_COLUMNS
from cdar.results import CERTIFICATE_KEYS, METRIC_KEYS

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "golden" / "runs.json"

#: Budget overrides of every run: the node budget binds, the time limit never does.
BUDGET = ("planner.time_limit=600", "planner.max_nodes=20000")

_NAMED = ("fig2_left", "fig2_right", "fig5_top", "small/n6_rho0.5_s0", "small/n6_rho0_s1", "small/n6_rho1_s0")
_FULL_REACH = ("fig2_right", "small/n6_rho1_s0", "small/n6_rho1_s1")


def _file(name: str) -> tuple[str, ...]:
    return ("instance=file", f"instance.path={name}")


def _generated(n: int, seed: int, overlap: float = 0.5, density: float = 0.3) -> tuple[str, ...]:
    return (f"instance.n={n}", f"instance.seed={seed}", f"instance.overlap={overlap}", f"instance.density={density}")


def _runs() -> dict[str, tuple[str, ...]]:
    runs: dict[str, tuple[str, ...]] = {}
    for planner in ("mchs", "fchs", "split", "greedy"):
        for name in _NAMED:
            runs[f"{planner}/{name}"] = (f"planner={planner}", *_file(name))
    for name in _FULL_REACH:
        runs[f"single/{name}"] = ("planner=single", *_file(name))
    for planner in ("mchs", "greedy", "split"):
        for seed in (0, 1):
            runs[f"{planner}/generated-n8-s{seed}"] = (f"planner={planner}", *_generated(8, seed))
    for seed in (0, 1):
        runs[f"fchs/generated-n6-s{seed}"] = ("planner=fchs", *_generated(6, seed))
    runs["single/generated-n8-rho1-s2"] = ("planner=single", *_generated(8, 2, overlap=1.0))
    runs["mchs/generated-n10-rho1-s3"] = ("planner=mchs", *_generated(10, 3, overlap=1.0, density=0.4))
    # Budgets that run out, and the modes beside the defaults.
    runs["mchs/generated-n12-s4-nodes3"] = ("planner=mchs", *_generated(12, 4, density=0.4), "planner.max_nodes=3")
    runs["fchs/generated-n8-s1-nodes300"] = ("planner=fchs", *_generated(8, 1), "planner.max_nodes=300")
    runs["greedy/generated-n12-s4-nodes3"] = ("planner=greedy", *_generated(12, 4, density=0.4), "planner.max_nodes=3")
    runs["mchs/fig5_top-nofallback"] = ("planner=mchs", *_file("fig5_top"), "planner.fallback=false")
    runs["fchs/generated-n6-s5-fc-ur5e"] = ("planner=fchs", *_generated(6, 5), "fc=ur5e")
    runs["mchs/generated-n14-s6-d0.45"] = ("planner=mchs", *_generated(14, 6, density=0.45))
    # The validated plans carried out by the kinematic executor (pure numpy, so the same on any machine).
    runs["kinematic/mchs/generated-n8-s0"] = ("planner=mchs", *_generated(8, 0), "executor=kinematic")
    runs["kinematic/fchs/fig2_left"] = ("planner=fchs", *_file("fig2_left"), "executor=kinematic")
    runs["kinematic/greedy/generated-n10-s3-ur5e"] = (
        "planner=greedy",
        *_generated(10, 3),
        "executor=kinematic",
        "fc=ur5e",
    )
    runs["kinematic/split/small/n6_rho1_s0-no-conflicts"] = (
        "planner=split",
        *_file("small/n6_rho1_s0"),
        "executor=kinematic",
        "executor.conflicts=false",
    )
    return runs


#: Run name -> the Hydra overrides of its job (after :data:`BUDGET`).
RUNS = _runs()

#: The result-row columns recorded: everything the planner decides, nothing the clock measures.
COLUMNS = (
    *("status", "message", "nodes", "valid", "clock", "fc_makespan", "gap", "n", "monotone", "n_cycles"),
    *METRIC_KEYS,
    *(key for key in CERTIFICATE_KEYS if key != "time_to_first"),
)


#: The execution columns recorded for a job with an executor: all but the wall clock.
EXECUTION = tuple(key for key in RESULT_COLUMNS if key != "exec_wall_time")


def record(overrides: tuple[str, ...]) -> dict[str, Any]:
    """The recorded outcome of one job: its row's columns of :data:`COLUMNS` (and :data:`EXECUTION` with
    an executor) and the plan's actions."""
    from hydra import compose, initialize_config_dir

    from cdar.run import CONF_DIR, run_job

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[*BUDGET, *overrides])
    with tempfile.TemporaryDirectory() as tmp:
        row = run_job(cfg, Path(tmp))
        plan_file = Path(tmp) / "plan.json"
        actions = json.loads(plan_file.read_text())["actions"] if plan_file.exists() else None
    keys = COLUMNS + (EXECUTION if row["executor"] != "none" else ())
    return {"row": {key: row[key] for key in keys}, "actions": actions}


def load() -> dict[str, Any]:
    """The committed baseline: run name -> ``{"overrides": [...], "row": {...}, "actions": [...] or None}``."""
    return json.loads(GOLDEN.read_text())


def main() -> None:
    import time

    out = {}
    for name, overrides in RUNS.items():
        started = time.perf_counter()
        out[name] = {"overrides": list(overrides), **record(overrides)}
        print(f"{name}: {out[name]['row']['status']} ({time.perf_counter() - started:.1f} s)", file=sys.stderr)
    GOLDEN.parent.mkdir(exist_ok=True)
    GOLDEN.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
