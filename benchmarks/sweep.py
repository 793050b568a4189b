"""Sweep benchmark: the same grid with n_jobs=1 and n_jobs=2; speed-up and equal rows.

    python benchmarks/sweep.py            # run both sweeps afresh, print the markdown report
    python benchmarks/sweep.py --write    # also put the report under "## Sweeps" in benchmarks/README.md
    python benchmarks/sweep.py --fig8-seeds 1 --write   # add a planning-only sample of the paper-size fig8 grid

The grid is a fig8-like subset (rho = 0.5; MCHS, Split and Greedy; D in {0.3, 0.4};
n in {15, 20, 25}; 6 seeds: 108 jobs, executor none) with a deterministic node budget
(planner.max_nodes=2000, a time limit far above it), so both runs must give the same rows
apart from the timing columns (cdar.sweeps.cli.TIMING_COLUMNS). The sweeps run through the real
command line (`python -m cdar.sweep`), each into a fresh folder under benchmarks/out/.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

HERE = Path(__file__).resolve().parent
OUT = HERE / "out" / "sweep"
GRID = [
    "experiment=fig8_small",
    "executor=none",
    "progress=false",
    "experiment.grid.planner=[mchs,split,greedy]",
    "experiment.grid.instance.density=[0.3,0.4]",
    "experiment.grid.instance.n=[15,20,25]",
    "experiment.grid.instance.seed=range(0,6)",
    "planner.max_nodes=2000",
    "planner.time_limit=600",
]


def _burn(seconds: float) -> float:
    t, c = time.perf_counter(), time.process_time()
    while time.perf_counter() - t < seconds:
        pass
    return time.process_time() - c


def cpu_share(seconds: float = 3.0) -> tuple[float, float]:
    """Cores this benchmark gets: CPU seconds per wall second of one busy process, and of two together.

    On an idle 2-core machine about (1.0, 2.0); when other work shares the machine (and the
    scheduler groups this session's processes, as Linux autogroup does) the second number
    can be no larger than the first: then no n_jobs=2 speed-up can show.
    """
    from concurrent.futures import ProcessPoolExecutor

    shares = []
    for n in (1, 2):
        with ProcessPoolExecutor(n) as ex:
            shares.append(sum(ex.map(_burn, [seconds] * n)) / seconds)
    return shares[0], shares[1]


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)  # the sweep, its workers and their job children
    return r.ru_utime + r.ru_stime


def run(n_jobs: int) -> tuple[float, float, pd.DataFrame, tuple]:
    out = OUT / f"n_jobs_{n_jobs}"
    shutil.rmtree(out, ignore_errors=True)
    load0 = os.getloadavg()
    cpu0 = _cpu()
    t = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "cdar.sweep", *GRID, f"n_jobs={n_jobs}", f"out={out}"], capture_output=True, text=True
    )
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        sys.exit(f"sweep failed: {proc.stderr}")
    return wall, _cpu() - cpu0, pd.read_parquet(out / "results.parquet"), (load0, os.getloadavg())


def fig8_sample(seeds: int) -> list[str]:
    """Run the paper-size fig8 grid on ``seeds`` seeds without an executor; report lines."""
    out = OUT / "fig8_sample"
    shutil.rmtree(out, ignore_errors=True)
    load0 = os.getloadavg()[0]
    t = time.perf_counter()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "cdar.sweep",
            "experiment=fig8",
            "executor=none",
            "progress=false",
            f"experiment.grid.instance.seed=range(0,{seeds})",
            "n_jobs=2",
            f"out={out}",
        ],
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        sys.exit(f"sweep failed: {proc.stderr}")
    df = pd.read_parquet(out / "results.parquet")
    per = df.groupby("planner").wall_time.sum().round(1).to_dict()
    return [
        f"* fig8 at paper size, planning only (`executor=none`), sampled on {seeds} of the 20 seeds "
        f"({len(df)} of 900 jobs, 60 s budget, `n_jobs=2`, load average {load0:.1f} at the start): "
        f"{wall:.0f} s wall, {df.wall_time.sum():.0f} s of job time (per planner {per}; status "
        f"{df.status.value_counts().to_dict()}). Scaled to 20 seeds: about {wall * 20 / seeds / 60:.0f} min "
        "wall on this machine, before the kinematic executor's time; the job times are heavy-tailed (a few "
        "MCHS and Split jobs at n >= 25, D = 0.4 take most of it), so "
        "one seed is a rough sample.",
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="replace the Sweeps section of benchmarks/README.md")
    ap.add_argument("--repeat", type=int, default=2, help="pairs of runs (n_jobs=1 then 2), interleaved")
    ap.add_argument(
        "--fig8-seeds",
        type=int,
        default=0,
        help="also run the fig8 grid (executor none) on this many seeds and extrapolate to 20",
    )
    a = ap.parse_args()
    from cdar.sweeps.cli import TIMING_COLUMNS

    runs = []  # (pair, n_jobs, cores available (1 proc, 2 procs), wall, cpu, table, loads)
    for pair in range(a.repeat):
        for n_jobs in (1, 2):
            share = cpu_share()
            wall, cpu, table, loads = run(n_jobs)
            runs.append((pair, n_jobs, share, wall, cpu, table, loads))
    d1 = runs[0][5]
    drop = [c for c in TIMING_COLUMNS if c in d1.columns]
    tables = [r[5].drop(columns=drop).sort_values("job_key").reset_index(drop=True) for r in runs]
    same = all(t.equals(tables[0]) for t in tables[1:])
    diff_cols = [] if same else sorted({c for t in tables[1:] for c in t.columns if not t[c].equals(tables[0][c])})
    status = d1.status.value_counts().to_dict()
    lines = [
        "## Sweeps",
        "",
        "`python benchmarks/sweep.py`: one fig8-like grid (rho = 0.5; MCHS, Split, Greedy; "
        "D in {0.3, 0.4}; n in {15, 20, 25}; 6 seeds; 108 jobs; executor none) with a deterministic node "
        "budget (`planner.max_nodes=2000`), run by `python -m cdar.sweep` with `n_jobs=1` and `n_jobs=2`, "
        f"{a.repeat} interleaved pairs. Before each run a busy loop measures the cores this benchmark can get "
        "(CPU s per wall s of one busy process, and of two together: 1.0 and 2.0 on an idle 2-core machine).",
        "",
        "| pair | n_jobs | cores for 1 / 2 busy processes | wall (s) | CPU (s) | CPU / wall | load average (1 min) |",
        "|---|---|---|---|---|---|---|",
    ]
    for pair, n_jobs, share, wall, cpu, _, loads in runs:
        lines.append(
            f"| {pair + 1} | {n_jobs} | {share[0]:.2f} / {share[1]:.2f} | {wall:.1f} | {cpu:.1f} | "
            f"{cpu / wall:.2f} | {loads[0][0]:.1f} -> {loads[1][0]:.1f} |"
        )
    speedups = [runs[2 * p][3] / runs[2 * p + 1][3] for p in range(a.repeat)]
    bounds = [runs[2 * p + 1][2][1] / runs[2 * p][2][0] for p in range(a.repeat)]
    lines += [
        "",
        f"* speed-up n_jobs=2 over n_jobs=1 per pair: **{', '.join(f'{x:.2f}x' for x in speedups)}** (target 1.7x); "
        f"the cores measured before the runs allowed at most {', '.join(f'{b:.2f}x' for b in bounds)} "
        "(two busy processes before the n_jobs=2 run over one before the n_jobs=1 run). While other work "
        "shares the machine the share this session gets moves from minute to minute (Linux groups a "
        "session's processes, so a second worker does not double it), and a single pair says little.",
        f"* fixed cost of a sweep (start, composing {len(d1)} configs, writing): about "
        f"{runs[0][3] - d1.wall_time.sum():.1f} s of the first n_jobs=1 run (its jobs' own wall times add up to "
        f"{d1.wall_time.sum():.1f} s).",
        f"* rows equal apart from the timing columns ({', '.join(drop)}) in all {len(runs)} runs: "
        f"**{'yes' if same else 'NO: ' + ', '.join(diff_cols)}** ({len(d1)} rows each; status {status}).",
        f"* machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores,"
        f" Python {platform.python_version()}.",
        "* the fig8 grid at paper size (3 D x 5 n x 3 planners x 20 seeds = 900 jobs, kinematic executor, 60 s "
        "budget) is timed by running it: `python -m cdar.sweep experiment=fig8`.",
    ]
    if a.fig8_seeds:
        lines += fig8_sample(a.fig8_seeds)
    report = "\n".join(lines) + "\n"
    print(report)
    if a.write:
        readme = HERE / "README.md"
        text = readme.read_text() if readme.exists() else "# Benchmarks\n\n"
        text = re.sub(r"\n## Sweeps\n.*?(?=\n## |\Z)", "\n", text, flags=re.S).rstrip("\n") + "\n\n" + report
        readme.write_text(text)


if __name__ == "__main__":
    main()
