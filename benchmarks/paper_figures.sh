#!/bin/sh
# The paper's figures executed in PyBullet at the paper's protocol: 20 instances per point, a
# planning budget of 300 s (paper Sec. VI), every valid plan executed by two UR5e arms.
#
#   sh benchmarks/paper_figures.sh run fig11 fig9 fig8   # the sweeps (resumable: a re-run runs only
#                                                        # the jobs without a row)
#   sh benchmarks/paper_figures.sh report fig11 fig9 fig8  # figures, executions and claims
#
# Run from a checkout (the one whose code is measured); OUT holds the sweeps (default
# runs/sweeps/paper), DOCS the figures and reports (default docs/figures/paper). N_JOBS workers
# (default 2). Each sweep line and report states the machine's load before and after.
OUT=${OUT:-runs/sweeps/paper}
DOCS=${DOCS:-docs/figures/paper}
N_JOBS=${N_JOBS:-2}
load() { cut -d' ' -f1-3 /proc/loadavg; }
what=$1
shift
for e in "$@"; do
    case "$what" in
    run)
        echo "== $e start $(date -u +%H:%M:%S) load $(load)"
        python -m cdar.sweep "experiment=$e" executor=pybullet planner.time_limit=300 n_jobs="$N_JOBS" out="$OUT/$e" || exit
        echo "== $e end $(date -u +%H:%M:%S) load $(load)"
        ;;
    report)
        mkdir -p "$DOCS"
        python "analysis/$e.py" "$OUT/$e/results.parquet" "$DOCS" paper=true > "$DOCS/$e.txt" || exit
        python analysis/executions.py "$OUT/$e/results.parquet" "$DOCS" > /dev/null || exit
        ;;
    *)
        echo "usage: sh $0 run|report EXPERIMENT..." >&2
        exit 2
        ;;
    esac
done
if [ "$what" = report ]; then
    tables=$(for e in "$@"; do printf '%s,' "$OUT/$e/results.parquet"; done)
    python analysis/claims.py "${tables%,}" "$DOCS" > /dev/null
fi
