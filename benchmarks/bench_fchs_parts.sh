#!/bin/sh
# The parts of the bench_fchs sweep experiment run for benchmarks/README.md, in the order run.
# Run from a checkout; OUT is the sweep folder, N_JOBS the workers (default 1: the machine is
# shared, and each run's 60 s budget is wall-clock time). Each part moves the rows of the other
# parts to OUT/stale.parquet (the sweep's rule for rows of another grid); analysis/bench_fchs.py
# reads both tables.
OUT=${OUT:-runs/sweeps/bench_fchs}
N_JOBS=${N_JOBS:-1}
part() {
    echo "== $1 $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
    python -m cdar.sweep experiment=bench_fchs n_jobs="$N_JOBS" progress=false out="$OUT" "experiment.grid=$2"
}
EXACT='planner:[fchs],planner.weight:[1.0],planner.anytime:[false]'
W11='planner:[fchs],planner.weight:[1.1],planner.anytime:[false]'
ANYTIME='planner:[fchs],planner.weight:[1.0],planner.anytime:[true]'
part "anytime n=40" "{$ANYTIME,instance:{n:[40]}}"
part "anytime n=15" "{$ANYTIME,instance:{n:[15]}}"
part "w1.1 n=20" "{$W11,instance:{n:[20]}}"
part "w1.1 n=30" "{$W11,instance:{n:[30]}}"
part "exact n=15" "{$EXACT,instance:{n:[15]}}"
part "exact n=10" "{$EXACT,instance:{n:[10]}}"
part "mchs n=10..40" '{planner:[mchs],planner.weight:[1.0],planner.anytime:[false]}'
echo "== done $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
