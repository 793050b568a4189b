#!/bin/sh
# The parts of the bench_fchs sweep experiment run for benchmarks/README.md, in this order, one job
# at a time (the machine is shared). Run from a checkout: OUT is where results.parquet goes.
OUT=${OUT:-runs/sweeps/bench_fchs}
part() {
    echo "== $1 $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
    python -m cdar.sweep experiment=bench_fchs n_jobs=1 progress=false out="$OUT" "experiment.grid=$2"
}
part "mchs n=10..40" '{planner:[mchs],planner.weight:[1.0],planner.anytime:[false]}'
part "exact n=10" '{planner:[fchs],planner.weight:[1.0],planner.anytime:[false],instance:{n:[10]}}'
part "anytime n=15" '{planner:[fchs],planner.weight:[1.0],planner.anytime:[true],instance:{n:[15]}}'
part "w1.1 n=20" '{planner:[fchs],planner.weight:[1.1],planner.anytime:[false],instance:{n:[20]}}'
part "anytime n=40" '{planner:[fchs],planner.weight:[1.0],planner.anytime:[true],instance:{n:[40]}}'
part "exact n=15" '{planner:[fchs],planner.weight:[1.0],planner.anytime:[false],instance:{n:[15]}}'
part "w1.1 n=30" '{planner:[fchs],planner.weight:[1.1],planner.anytime:[false],instance:{n:[30]}}'
echo "== done $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
