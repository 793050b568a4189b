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
    """A tiny real sweep with every planner of the figures at four overlaps (executor none)."""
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


#: Each figure's quick-start experiment cut to n in {5, 6} and 3 seeds, executed (kinematic).
FIXTURE_GRIDS = {
    "fig7": ["experiment.grid.instance.n=[5,6]"],
    "fig8": ["experiment.grid.instance.n=[5,6]", "experiment.grid.instance.density=[0.2,0.4]"],
    "fig9": ["experiment.grid.instance.n=[5,6]"],
    "fig11": ["experiment.grid.instance.n=[5,6]"],
}


@pytest.fixture(scope="module")
def figure_sweeps(tmp_path_factory):
    """{figure: results.parquet} of each figure's own tiny sweep (its experiment, kinematic executor)."""
    tables = {}
    for name, grid in FIXTURE_GRIDS.items():
        out = tmp_path_factory.mktemp(name)
        argv = [f"experiment={name}_small", "progress=false", f"out={out}", "n_jobs=2", "planner.time_limit=5"]
        assert sweep.main([*argv, *grid, "experiment.grid.instance.seed=range(0,3)"]) == 0
        tables[name] = out / "results.parquet"
    return tables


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
    assert all(r.rstrip(" |").split(" | ")[-1].isdigit() for r in rows)  # FC below MCHS's, counted


def test_the_fchs_modes_notebook_leaves_the_mchs_comparison_blank_without_mchs_runs(fixture_sweep, tmp_path, capsys):
    import pandas as pd

    fchs_only = tmp_path / "fchs_only.parquet"
    table = pd.read_parquet(fixture_sweep)
    table[table.planner == "fchs"].to_parquet(fchs_only)
    text = run_notebook("bench_fchs", fchs_only, tmp_path, capsys)
    rows = [line for line in text.splitlines() if line.startswith("| fchs exact |")]
    assert len(rows) == 2 and all(r.endswith("|  |") for r in rows)


def run_script(notebook, *args):
    """``python analysis/NOTEBOOK.py ARGS...`` in a process of its own, its output captured."""
    return subprocess.run(
        [sys.executable, str(REPO / "analysis" / f"{notebook}.py"), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def run_claims(tables, out):
    return run_script("claims", ",".join(map(str, tables)), out)


@pytest.mark.slow
@pytest.mark.parametrize("name", NOTEBOOKS)
def test_each_figure_notebook_on_its_own_sweep_draws_fixed_styles_and_the_paper_pdf(
    figure_sweeps, tmp_path, capsys, name
):
    text = run_notebook(name, figure_sweeps[name], tmp_path, capsys)
    assert "not in this table" not in text  # executed: every metric of the figure is there
    assert (tmp_path / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    sys.argv = [f"analysis/{name}.py", str(figure_sweeps[name]), str(tmp_path), "paper=true"]
    try:
        runpy.run_path(str(REPO / "analysis" / f"{name}.py"), run_name="__main__")
    finally:
        sys.argv = [sys.argv[0]]
    assert (tmp_path / f"{name}.pdf").read_bytes()[:5] == b"%PDF-"
    from PIL import Image

    with Image.open(tmp_path / f"{name}.png") as im:
        assert im.size[0] <= 1500  # a page-wide figure at 200 dpi, not a strip of panels


@pytest.mark.slow
def test_claims_are_read_per_figure_and_cell_with_counts_and_intervals(figure_sweeps, tmp_path):
    proc = run_claims(figure_sweeps.values(), tmp_path)
    assert proc.returncode == 0, proc.stderr
    cells = pd.read_csv(tmp_path / "claims.csv")
    assert set(cells.figure) == {"fig7", "fig8", "fig9", "fig11"}
    # every figure's claims come from that figure's experiment alone
    assert (cells.experiment == cells.figure + "_small").all()
    compared = cells[cells.compared.notna() & cells.solved.notna()]
    # one cell per row: a single D (and rho, and n) in each, with its success counts
    assert compared.cell.str.count("D = ").eq(1).all() and compared.cell.str.contains("n = ").all()
    assert compared.solved.str.fullmatch(r"\d+/3( vs \d+/3)?").all()
    paired = cells.dropna(subset=["paired_saving"])
    assert len(paired) and (paired.paired_lo <= paired.paired_hi).all()
    assert paired.paired.str.contains(r"\[").any() and paired.unpaired.str.contains(r"\[").any()
    text = (tmp_path / "claims.md").read_text()
    assert (
        text.startswith("# The paper's claims")
        and "| claim | figure | experiment | paper | cdar | agreement | cause |" in text
    )
    assert "instances per point (paper: 20)" in text  # the protocol's difference is named as a cause
    steps = cells[cells.claim.str.contains("50% of the single-arm")]
    assert len(steps) == 2 and steps.agreement.notna().all()  # n = 5 and 6 at rho = 1


def test_the_failure_claim_counts_fchs_searches_the_budget_stopped():
    from cdar.sweeps.claims import cell_table

    # The committed fig7 rows (PyBullet, 300 s): FCHS planned every instance; the searches that
    # ran into the budget are those with at least 270 s of planning time.
    df = pd.read_parquet(REPO / "benchmarks" / "results" / "fig7" / "results.parquet")
    rows = cell_table({"fig7": ("fig7", df)})
    failure = rows[rows.claim == "FCHS fails to plan more often than MCHS"].set_index("cell")
    fchs = df[df.planner == "fchs"]
    for n, g in fchs.groupby("n"):
        row = failure.loc[f"D = 0.3, rho = 0.5, n = {n}"]
        assert row.solved == "20/20 vs 20/20" and row.agreement == "no (FCHS fails no more)"
        stopped = int((g.plan_time >= 270).sum())
        assert (f"the budget or the memory bound stopped {stopped} of its 20 searches" in row.cause) == (stopped > 0)
    assert "stopped 13 of its 20" in failure.loc["D = 0.3, rho = 0.5, n = 15"].cause  # 7 finished
    assert failure.loc["D = 0.3, rho = 0.5, n = 10"].cause == ""  # every search finished
    # A run without a plan is a failure, and then no stopped-search note is added.
    lost = df.copy()
    lost.loc[lost.index[(lost.planner == "fchs") & (lost.n == 20)][:3], "status"] = "timeout"
    row = cell_table({"fig7": ("fig7", lost)}).set_index("cell").loc["D = 0.3, rho = 0.5, n = 20"]
    row = row[row.claim == "FCHS fails to plan more often than MCHS"].iloc[0]
    assert row.solved == "17/20 vs 20/20" and row.agreement == "yes" and row.cause == ""


@pytest.mark.slow
def test_claims_from_another_figure_s_experiment_do_not_enter_the_u_over_rho(figure_sweeps, tmp_path):
    # fig7's and fig8's sweeps hold MCHS at rho = 0.5, D = 0.3 too: the U reads fig9's rows alone
    proc = run_claims([figure_sweeps["fig7"], figure_sweeps["fig8"], figure_sweeps["fig9"]], tmp_path)
    assert proc.returncode == 0, proc.stderr
    cells = pd.read_csv(tmp_path / "claims.csv")
    assert set(cells[cells.figure == "fig9"].experiment) == {"fig9_small"}


@pytest.mark.slow
def test_claims_refuse_to_pool_two_experiments_of_one_figure(figure_sweeps, fixture_sweep, tmp_path):
    # fixture_sweep is of fig8_small too; a second fig8 experiment, renamed, is refused as well
    other = pd.read_parquet(figure_sweeps["fig8"]).assign(experiment="fig8")
    renamed = tmp_path / "fig8.parquet"
    other.to_parquet(renamed)
    for tables in ([figure_sweeps["fig8"], fixture_sweep], [figure_sweeps["fig8"], renamed]):
        proc = run_claims(tables, tmp_path / "out")
        assert proc.returncode == 2 and "Traceback" not in proc.stderr + proc.stdout
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: ") and "both fig8 experiments" in lines[0]
        assert not (tmp_path / "out" / "claims.md").exists()


@pytest.mark.slow
def test_claims_refuse_an_experiment_of_two_code_versions(figure_sweeps, tmp_path):
    df = pd.read_parquet(figure_sweeps["fig11"])
    df.loc[df.index[:2], "code_hash"] = "0123456789ab"
    mixed = tmp_path / "mixed.parquet"
    df.to_parquet(mixed)
    proc = run_claims([mixed], tmp_path / "out")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("error: ") and "2 versions of the code" in proc.stderr


@pytest.mark.slow
def test_the_executions_report_counts_each_point_and_lists_every_failed_execution(figure_sweeps, tmp_path, capsys):
    df = pd.read_parquet(figure_sweeps["fig11"])
    # one executed plan turned into a failed execution, with the executor's message
    i = df.index[(df.status == "success") & (df.exec_success == True)][0]  # noqa: E712
    df.loc[i, ["exec_success", "exec_message"]] = [False, "1 object(s) off goal by more than 5 mm (object 3: 7.0 mm)"]
    table = tmp_path / "fig11.parquet"
    df.to_parquet(table)
    run_notebook("executions", table, tmp_path, capsys)
    from cdar.sweeps import figures as F

    loaded = F.load(table)  # what every notebook reads: a failed execution has no execution time
    assert pd.isna(loaded.loc[i, "exec_time"]) and pd.isna(loaded.loc[i, "conflict_proportion"])
    assert loaded.loc[i, "exec_message"].startswith("1 object(s) off goal") and loaded.exec_time.notna().sum() > 0
    points = pd.read_csv(tmp_path / "fig11_small_executions.csv")
    assert points.jobs.sum() == len(df) and points.valid.sum() == (df.status == "success").sum()
    assert points.exec_failed.sum() == 1 and (points.executed + points.exec_failed == points.valid).all()
    text = (tmp_path / "fig11_small_executions.md").read_text()
    row = df.loc[i]
    assert f"seed {row.seed}: 1 object(s) off goal by more than 5 mm (object 3: 7.0 mm)" in text
    executed = int((df.exec_success == True).sum())  # noqa: E712
    assert f"{(df.status == 'success').sum()} valid plans, {executed} executed" in text


def test_notebooks_are_jupytext_percent_files_with_a_parameters_cell():
    import jupytext  # the analysis extra, pulled by the test extra: a missing one must fail, not skip

    for name in [*NOTEBOOKS, "claims", "bench_fchs", "durations", "executions"]:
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
    assert all(f"runs/sweeps/{name}_small/results.parquet" in source for name in NOTEBOOKS)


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


def test_the_durations_notebook_pairs_the_same_plans_under_each_timing(tmp_path, capsys):
    out = tmp_path / "sweep"
    argv = ["experiment=fig11_durations", "progress=false", f"out={out}", "n_jobs=2", "planner.time_limit=5"]
    assert sweep.main([*argv, "experiment.grid.instance.n=[5]", "experiment.grid.instance.seed=range(0,3)"]) == 0
    rows = pd.read_parquet(out / "results.parquet")
    assert len(rows) == 30 and set(rows.tag) == {"paper", "ur5e", "durations", "speed", "calibrated"}
    # the calibrated rows ran executor=kinematic_ur5e (its arms have a wrist disc), the others not
    wrist = rows.set_index("tag")["executor.wrist_back"]
    assert (wrist.loc["calibrated"] > 0).all() and (wrist.drop("calibrated") == 0).all()
    # the planners do not read the FC model: one plan per (planner, seed) under every timing
    assert (rows.groupby(["planner", "seed"]).mc_makespan.nunique() == 1).all()
    text = run_notebook("durations", out / "results.parquet", tmp_path, capsys)
    table = pd.read_csv(tmp_path / "durations.csv")
    assert list(table.timing) == ["paper", "durations", "speed", "ur5e", "calibrated"] and (table.vs == "single").all()
    assert (table.paired == "3/3").all() and (table.n == 5).all()
    # without conflicts the dual-arm plan of half the steps saves time under every timing
    assert all(float(v.split("%")[0]) > 0 for v in table["FC saving"])
    assert "durations.md" in text
    mixed = pd.concat([rows, rows.assign(experiment="fig11")])
    mixed.to_parquet(tmp_path / "mixed.parquet")
    done = run_script("durations", tmp_path / "mixed.parquet", tmp_path)
    assert done.returncode != 0 and done.stderr.strip().startswith("error:") and "Traceback" not in done.stderr
    # the claims read one run per planner and instance: five timings of each are refused, naming them
    proc = run_claims([out / "results.parquet"], tmp_path / "claims")
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and "more than once" in lines[0] and "tag" in lines[0]
    assert not (tmp_path / "claims" / "claims.md").exists()


@pytest.mark.parametrize(
    "notebook, table, words",
    [
        ("fig8", "missing.parquet", "no results table at"),
        ("bench_fchs", "missing.parquet", "no results table at"),
        ("fig7", "garbled.parquet", "is not a parquet file"),
    ],
)
def test_a_notebook_given_no_results_table_stops_with_one_error_line(tmp_path, notebook, table, words):
    (tmp_path / "garbled.parquet").write_text("not a table")
    proc = run_script(notebook, tmp_path / table, tmp_path / "out")
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and "Traceback" not in proc.stderr + proc.stdout
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0]
    assert not (tmp_path / "out").exists()
