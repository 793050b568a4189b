# ---
# jupyter:
#   jupytext:
#     formats: py:percent,ipynb
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The paper's claims (Sec. VI) beside cdar's figures
#
# Each claim of Figs. 7-11, read from the one experiment of its figure (`fig8`, `fig8_small`...)
# and checked per cell (each n, D and rho), never over experiments or cells pooled together:
# paired (over the instances both compared planners solved) and unpaired (each planner's own
# finished runs, as the figures plot them), each with its 95 % bootstrap interval and the success
# counts (`cdar.sweeps.claims`, `cdar.sweeps.stats`). Two experiments of one figure in the input,
# or one experiment's rows from two versions of the code, are refused with one line.
# Run as a script: `python analysis/claims.py RESULTS OUT_DIR` (RESULTS: one sweep table, or
# several joined with commas, at most one per figure). Writes `claims.md` (the experiments'
# protocol, one row per claim, then one row per cell) and `claims.csv` (the cells, with the
# intervals as numbers).

# %% tags=["parameters"]
# The quick-start sweeps (python -m cdar.sweep experiment=fig7_small, fig8_small, fig9_small, fig11_small).
RESULTS = (
    "runs/sweeps/fig7_small/results.parquet,runs/sweeps/fig8_small/results.parquet,"
    "runs/sweeps/fig9_small/results.parquet,runs/sweeps/fig11_small/results.parquet"
)
OUT = "analysis/out"

# %%
import sys
from pathlib import Path

from cdar.errors import CdarError
from cdar.formats import atomic_write_bytes
from cdar.sweeps import claims as C
from cdar.sweeps import figures as F
from cdar.sweeps.stats import CI_NOTE

RESULTS, OUT = F.script_args(RESULTS, OUT)
paths = [p for p in RESULTS.split(",") if p]
for p in paths:
    if not Path(p).exists():
        print(f"no table at {p}: its claims stay out")
try:
    by_figure, notes = C.experiments_by_figure({p: F.load(p) for p in paths if Path(p).exists()})
    cells = C.cell_table(by_figure)
except CdarError as e:  # bad input: one line, exit code 2, nothing written
    print(f"error: {e}", file=sys.stderr)
    raise SystemExit(2) from None
for note in notes:
    print(note)

# %%
protocol = [C.protocol_line(exp, df) for _, (exp, df) in sorted(by_figure.items())]
summary = C.summary(cells)
shown = ["claim", "cell", "metric", "paper", "compared", "solved", "pairs", "paired", "unpaired", "agreement", "cause"]
text = "\n".join(
    [
        "# The paper's claims (Sec. VI) and cdar's figures",
        "",
        *[f"* {line}" for line in protocol],
        "",
        f"Savings are `1 - mean(a) / mean(b)` (ratios `mean(a) / mean(b)`) with their {CI_NOTE}; "
        "*paired*: over the instances both a and b solved; *unpaired*: each over its own solved runs. "
        "Agreement is read from the paired interval: a claimed value (or range) agrees when the interval "
        "holds (or overlaps) it, a claimed direction when the interval lies on its side of zero "
        "(*not resolved*: it spans 0).",
        "",
        "## Per claim",
        "",
        F.markdown_table(summary),
        "",
        "## Per cell",
        "",
        F.markdown_table(cells[shown].astype({"pairs": "Int64"}).astype(object).fillna("")),
    ]
)
print(text)

# %%
out = Path(OUT)
atomic_write_bytes(out / "claims.md", (text + "\n").encode())
atomic_write_bytes(out / "claims.csv", cells.to_csv(index=False).encode())
print("wrote", out / "claims.md", "and", out / "claims.csv")
