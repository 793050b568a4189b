"""The analysis notebooks run as scripts on a small real sweep and write their figures and tables."""

import runpy
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from cdar.sweeps import cli as sweep

REPO = Path(__file__).resolve().parent.parent
NOTEBOOKS = ["fig7", "fig8", "fig9", "fig11"]


@pytest.fixture(scope="module")
def fixture_sweep(tmp_path_factory):
    """A tiny real sweep with every planner of the figures at three overlaps (executor none)."""
    out = tmp_path_factory.mktemp("sweep")
    argv = [
        "experiment=fig8_small",
        "executor=none",
        "progress=false",
        f"out={out}",
        "n_jobs=2",
        "experiment.grid.planner=[mchs,split,greedy,fchs,single]",
        "experiment.grid.instance.overlap=[0.3,0.5,0.7,1.0]",
        "experiment.grid.instance.density=[0.3]",
        "experiment.grid.instance.n=[4,5]",
        "experiment.grid.instance.seed=[0]",
        "planner.time_limit=5",
    ]
    assert sweep.main(argv) == 0
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == 40 and (df[df.planner == "single"].status == "error").sum() == 6  # rho < 1
    return out / "results.parquet"


def run_notebook(name, results, out, capsys):
    old = sys.argv
    sys.argv = [f"analysis/{name}.py", str(results), str(out)]
    try:
        runpy.run_path(str(REPO / "analysis" / f"{name}.py"), run_name="__main__")
    finally:
        sys.argv = old
    return capsys.readouterr().out


@pytest.mark.slow
@pytest.mark.parametrize("name", NOTEBOOKS)
def test_figure_notebook_writes_its_png_and_names_what_is_missing(fixture_sweep, tmp_path, capsys, name):
    text = run_notebook(name, fixture_sweep, tmp_path, capsys)
    png = tmp_path / f"{name}.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    # executor=none: no execution time in the table, and the notebook says so
    assert "not in this table" in text and "exec_time" in text


@pytest.mark.slow
def test_the_fchs_modes_notebook_prints_its_table_and_writes_its_png(fixture_sweep, tmp_path, capsys):
    text = run_notebook("bench_fchs", fixture_sweep, tmp_path, capsys)
    assert (tmp_path / "bench_fchs.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = [line for line in text.splitlines() if line.startswith("| fchs exact |")]
    assert len(rows) == 2  # n = 4 and 5, with the FC gap of its plans against their proven bound
    assert all(float(r.split(" | ")[5]) >= 0.9 for r in rows)


@pytest.mark.slow
def test_claims_notebook_as_a_plain_script(fixture_sweep, tmp_path):
    proc = subprocess.run(
        [sys.executable, str(REPO / "analysis" / "claims.py"), str(fixture_sweep), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    claims = pd.read_csv(tmp_path / "claims.csv").set_index("claim")
    assert (tmp_path / "claims.md").read_text().startswith("| claim | paper | cdar | note |")
    steps = claims.loc["rho = 1, MCHS vs single-arm: fewer action steps"]
    assert steps.paper == "50%" and steps.cdar.endswith("%")  # computed from the fixture's rho = 1 runs
    assert claims.loc["rho = 1, MCHS: share of time an arm yields", "note"] == "needs conflict_proportion"
    assert claims.loc["D = 0.3: fc_makespan over rho", "cdar"] != "n/a"  # three rho < 1 in the fixture
    assert claims.loc["MCHS vs Split, rho = 0.5: less FC makespan (the stand-in)", "cdar"].endswith("%")


def test_notebooks_are_jupytext_percent_files_with_a_parameters_cell():
    import jupytext  # the analysis extra, pulled by the test extra: a missing one must fail, not skip

    for name in [*NOTEBOOKS, "claims", "bench_fchs"]:
        nb = jupytext.read(REPO / "analysis" / f"{name}.py")
        tagged = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
        assert len(tagged) == 1 and "RESULTS" in tagged[0].source and "OUT" in tagged[0].source


def test_each_notebook_defaults_to_its_quick_start_sweep():
    import jupytext

    for name in NOTEBOOKS:
        cells = jupytext.read(REPO / "analysis" / f"{name}.py").cells
        source = next(c.source for c in cells if "parameters" in c.metadata.get("tags", []))
        assert f'RESULTS = "runs/sweeps/{name}_small/results.parquet"' in source
    claims = jupytext.read(REPO / "analysis" / "claims.py")
    source = next(c.source for c in claims.cells if "parameters" in c.metadata.get("tags", []))
    assert all(f"runs/sweeps/{name}_small/results.parquet" in source for name in ("fig8", "fig9", "fig11"))


@pytest.mark.slow
def test_papermill_runs_a_notebook_in_a_kernel_with_the_results_path_as_a_parameter(fixture_sweep, tmp_path):
    import jupytext
    import papermill

    source = tmp_path / "fig8.ipynb"
    jupytext.write(jupytext.read(REPO / "analysis" / "fig8.py"), source)
    out = tmp_path / "figures"
    nb = papermill.execute_notebook(
        str(source),
        str(tmp_path / "ran.ipynb"),
        parameters={"RESULTS": str(fixture_sweep), "OUT": str(out)},
        kernel_name="python3",
        cwd=str(tmp_path),
        progress_bar=False,
    )
    injected = [c for c in nb.cells if "injected-parameters" in c.metadata.get("tags", [])]
    assert len(injected) == 1 and str(fixture_sweep) in injected[0].source
    printed = "".join(o.get("text", "") for c in nb.cells for o in c.get("outputs", []))
    assert "runs; D = [0.3]" in printed  # the fixture's table, not the default path's
    assert (out / "fig8.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
