"""The JSONL run log and job runner of ``fig7.py``, the one benchmark script whose grid is not yet a sweep.

Every other grid is an experiment run by ``python -m cdar.sweep`` (``benchmarks/README.md``).
``fig7.py`` appends one JSON record per finished run to ``benchmarks/out/fig7.jsonl`` and keys
runs by what they measured plus a fingerprint of the code, so a killed run resumes and runs of
other code are recomputed (``load`` drops them).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import time
from concurrent.futures import as_completed
from pathlib import Path
from typing import Callable

#: What a plan depends on: runs made by other versions of these files are recomputed.
PLANNING_CODE = ("model.py", "plan.py", "dependency.py", "generators.py", "timing.py", "validate.py", "planners")


def planning_revision() -> str:
    """A fingerprint of cdar's planning code (:data:`PLANNING_CODE`)."""
    import cdar

    root = Path(cdar.__file__).parent
    h = hashlib.sha256()
    for name in PLANNING_CODE:
        for path in sorted((root / name).rglob("*.py")) if (root / name).is_dir() else [root / name]:
            h.update(path.read_bytes())
    return h.hexdigest()[:12]


def load(path: Path, rev: str, key: Callable[[dict], tuple]) -> dict:
    """The records of ``path`` made by code ``rev``, by ``key`` (a line cut short by a kill is skipped)."""
    done = {}
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            if rec.get("rev") == rev:
                done[key(rec)] = rec
    return done


def stored(path: Path, key: Callable[[dict], tuple]) -> tuple[str, dict]:
    """``(rev, records)``: the current planning-code fingerprint and the records of ``path`` it made."""
    rev = planning_revision()
    return rev, load(path, rev, key)


def run_jobs(
    pool,
    run_one: Callable[[dict], dict],
    jobs: list,
    done: dict,
    key: Callable[[dict], tuple],
    fh,
    label: str,
    t0: float,
) -> None:
    """Run ``jobs`` on ``pool``, appending each record to ``fh`` as it finishes (with a progress line)."""
    futures = [pool.submit(run_one, j) for j in jobs]
    for i, fut in enumerate(as_completed(futures), 1):
        rec = fut.result()
        done[key(rec)] = rec
        fh.write(json.dumps(rec) + "\n")
        fh.flush()  # a killed run keeps every finished record
        print(
            f"\r[{time.perf_counter() - t0:7.0f} s] {label}: {i}/{len(jobs)} jobs", end="", file=sys.stderr, flush=True
        )
    print(file=sys.stderr)


def pct(values, q: float) -> float:
    """The ``q`` quantile of ``values`` (nearest rank; NaN when empty)."""
    values = sorted(values)
    if not values:
        return float("nan")
    return values[min(len(values) - 1, max(0, int(round(q * (len(values) - 1)))))]


def fmt(x, spec: str = ".2f") -> str:
    """A table cell: ``x`` formatted, or a dash for None and NaN."""
    return "—" if x is None or x != x else format(x, spec)


def main(doc: str, out: Path, run: Callable[[int], None], report: Callable[[], str]) -> None:
    """The command line of a benchmark script: run (resuming) then report, ``--report``, ``--fresh``."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--report", action="store_true", help="only print the report of stored runs")
    ap.add_argument("--fresh", action="store_true", help="forget stored runs first")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    if args.fresh and out.exists():
        out.unlink()
    if not args.report:
        run(args.workers)
    print(report())
