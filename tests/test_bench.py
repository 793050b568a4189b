"""The benchmark grids: each bench_* experiment composes to its grid, small subsets run end to end through
``cdar.sweep``, and ``analysis/bench.py`` reports their tables, refusing a table of mixed code."""

import runpy
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from cdar.sweeps import bench as B
from cdar.sweeps import cli as sweep
from cdar.sweeps import grid as gridlib

REPO = Path(__file__).resolve().parent.parent

# name -> (jobs, planners, time limit, anytime, instance target)
GRIDS = {
    "bench_mchs_ordered": (160, {"mchs"}, 60.0, False, "random_instance"),
    "bench_mchs_large": (20, {"mchs"}, 60.0, True, "random_instance"),
    "bench_mchs_trlb": (75, {"single"}, 30.0, True, "trlb_instance"),
    "bench_mchs_cell": (20, {"mchs"}, 60.0, False, "random_instance"),
    "bench_mchs_random300": (900, {"mchs", "greedy", "split"}, 30.0, False, "random_instance"),
    "bench_planners": (720, {"mchs", "split", "greedy"}, 60.0, False, "random_instance"),
    "bench_planners_trlb": (600, {"single", "mchs", "greedy"}, 60.0, False, "trlb_instance"),
}

# Small subsets of each grid: 2 seeds (or cases) of small instances, a 2 s budget.
SUBSETS = {
    "bench_mchs_ordered": ["experiment.grid.instance.n=[5]", "experiment.grid.instance.seed=range(0,2)"],
    "bench_mchs_large": ["experiment.grid.instance.n=[7]", "experiment.grid.instance.seed=range(0,2)"],
    "bench_mchs_trlb": [
        "experiment.grid.instance.n=[10]",
        "experiment.grid.instance.density=[0.3]",
        "experiment.grid.instance.k=[0,2]",
    ],
    "bench_mchs_cell": ["experiment.grid.instance.n=[6]", "experiment.grid.instance.seed=range(0,2)"],
    "bench_mchs_random300": [
        "experiment.grid.instance.cases=[{n:4,density:0.2,overlap:0.5,goal:ordered,seed:1},"
        "{n:5,density:0.3,overlap:1.0,goal:random,seed:2}]"
    ],
    "bench_planners": [
        "experiment.grid.instance.n=[5]",
        "experiment.grid.instance.density=[0.3]",
        "experiment.grid.instance.seed=range(0,2)",
    ],
    "bench_planners_trlb": [
        "experiment.grid.instance.n=[10]",
        "experiment.grid.instance.density=[0.3]",
        "experiment.grid.instance.k=[0,2]",
    ],
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(GRIDS))
def test_bench_experiments_compose_to_their_grids(name):
    jobs, planners, limit, anytime, target = GRIDS[name]
    plan = sweep.prepare([f"experiment={name}"])
    cols = [j.columns for j in plan.jobs]
    assert len(plan.jobs) == jobs and {j.choices["planner"] for j in plan.jobs} == planners
    assert {c["planner.time_limit"] for c in cols} == {limit} and {c["executor.name"] for c in cols} == {"none"}
    assert {c.get("planner.anytime") for c in cols if c["planner._target_"].endswith("MchsPlanner")} <= {anytime}
    assert {c["instance._target_"].rsplit(".", 1)[1] for c in cols} == {target}
    if name == "bench_mchs_random300":  # 300 distinct drawn cases, each planned by the three planners
        cases = {tuple(c[k] for k in B.CASE_KEY) for c in cols}
        assert len(cases) == 300 and {c["instance.n"] for c in cols} <= set(range(3, 26))
    if name == "bench_mchs_trlb":
        assert {(c["instance.density"], c["instance.n"], c["instance.k"]) for c in cols} == {
            (d, n, k) for d in (0.3, 0.4, 0.5) for n in (10, 20, 30, 40, 50) for k in (0, 2, 4, 6, 8)
        }
        assert {c["instance.overlap"] for c in cols} == {1.0}
    if name == "bench_planners_trlb":  # a points axis of (planner, rho) pairs, crossed with the cells
        pairs = {(j.choices["planner"], j.columns["instance.overlap"]) for j in plan.jobs}
        assert pairs == {("single", 1.0), ("mchs", 1.0), ("mchs", 0.5), ("greedy", 0.5)}
        assert {c["instance.k"] for c in cols} == set(range(0, 19, 2))


def test_a_bench_dry_run_counts_its_jobs_and_those_done(tmp_path, capsys):
    out = tmp_path / "s"
    assert sweep.main(["experiment=bench_mchs_ordered", f"out={out}", "dry_run=true"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"bench_mchs_ordered: 160 jobs, 0 already done -> {out / 'results.parquet'}"
    assert not out.exists()


def test_a_points_axis_is_listed_by_count_in_the_dry_run(tmp_path, capsys):
    argv = [
        "experiment=bench_mchs_random300",
        f"out={tmp_path / 's'}",
        "dry_run=true",
        *SUBSETS["bench_mchs_random300"],
    ]
    assert sweep.main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("bench_mchs_random300: 6 jobs, 0 already done")  # 2 points x 3 planners
    keys = "instance.n, instance.density, instance.overlap, instance.goal, instance.seed"
    assert lines[2].split() == ["instance.cases", "2", "points", "of", *keys.split()]


@pytest.mark.parametrize(
    "grid, says",
    [
        ({"instance": {"n": [4], "cases": [{"n": 5}]}}, "grid key 'instance.n' is set by two axes"),
        ({"instance": {"cases": [{"n": 5}, 6]}}, "mixes points (mappings) with plain values"),
        ({"instance": {"cases": [{}]}}, "point 0 sets no key"),
    ],
)
def test_a_bad_points_axis_is_a_grid_error(grid, says):
    with pytest.raises(gridlib.GridError, match=says.replace("(", r"\(").replace(")", r"\)")):
        gridlib.expand(gridlib.grid_axes(grid))


def test_a_key_below_a_points_axis_is_a_one_line_error(tmp_path, capsys):
    assert sweep.main(["experiment=bench_mchs_random300", f"out={tmp_path}", "experiment.grid.instance.cases.n=1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: bad sweep option") and len(err.strip().splitlines()) == 1


def test_the_random_cases_in_the_yaml_are_what_their_script_draws():
    proc = subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / "random300.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr


@pytest.fixture(scope="module")
def subsets(tmp_path_factory):
    """name -> results.parquet of a small subset of each bench grid, run through the sweep's command line."""
    root = tmp_path_factory.mktemp("bench")
    tables = {}
    for name, extra in SUBSETS.items():
        out = root / name
        argv = [f"experiment={name}", f"out={out}", "progress=false", "n_jobs=2", "planner.time_limit=2", *extra]
        assert sweep.main(argv) == 0
        tables[name] = out / "results.parquet"
    return tables


def report(results, out, capsys):
    old = sys.argv
    sys.argv = ["analysis/bench.py", str(results), str(out), str(REPO / "benchmarks" / "trlb_reference.json")]
    try:
        runpy.run_path(str(REPO / "analysis" / "bench.py"), run_name="__main__")
    finally:
        sys.argv = old
    return capsys.readouterr().out


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SUBSETS))
def test_a_small_subset_runs_through_the_sweep_and_the_report_prints_its_table(subsets, name, tmp_path, capsys):
    df = pd.read_parquet(subsets[name])
    assert (df.status == "success").all() and df.plan_cpu.notna().all() and (df.plan_cpu >= 0).all()
    text = report(subsets[name], tmp_path, capsys)
    assert (tmp_path / f"{name}.md").read_text().strip() == text.strip()
    assert f"rows from code `{gridlib.code_fingerprint()}`" in text and "the code of this checkout" in text
    if name.startswith("bench_planners"):
        rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| n |")]
        assert len(rows) == df.groupby(["instance.density", "instance.overlap", "instance.n", "planner"]).ngroups
        assert all(line.split(" | ")[2] == "2/2" for line in rows)
        mchs = next(line for line in rows if line.split(" | ")[1] == "mchs")
        assert "worse w/o fall-back" in mchs.split(" | ")[6]
        if name == "bench_planners_trlb":
            assert "vs TRLB 1.04" in text and "MCHS MC makespan / single-arm actions at rho = 1" in text
        return
    assert "Targets:" in text
    if name == "bench_mchs_random300":
        assert "Solved: mchs 2, greedy 2, split 2 of 2 instances." in text
        assert "mc_lower_bound at most every valid makespan: True." in text
        return
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| planner")]
    assert len(rows) == df.groupby(["instance.density", "instance.n"]).ngroups
    first = df.groupby(["instance.density", "instance.n"]).size().iloc[0]
    cells = rows[0].split(" | ")
    assert cells[3] == f"{first}/{first}" and float(cells[6]) >= 1.0  # no plan below its root bound
    if name == "bench_mchs_ordered":  # an exact plan that places its buffers is never below the geometry-free optimum
        above = rows[0].rsplit(" | ", 1)[1].rstrip(" |").split()
        assert "steps above geometry-free optimum" in text and float(above[0]) >= 0 and above[1] == f"({first})"
    if name == "bench_mchs_trlb":
        assert "Against TRLB (arc-l/TRLB" in text and "cdar `planner=single planner.anytime=True" in text
    if name == "bench_mchs_cell":
        assert "solved 2/2" in text and "median CPU" in text


@pytest.mark.slow
def test_the_report_refuses_a_table_of_two_code_versions(subsets, tmp_path, capsys):
    folder = tmp_path / "mixed"
    shutil.copytree(subsets["bench_mchs_ordered"].parent, folder)
    df = pd.read_parquet(folder / "results.parquet")
    df.loc[0, "code_hash"] = "0123456789ab"
    df.to_parquet(folder / "results.parquet")
    with pytest.raises(B.MixedRevisions, match="rows from 2 versions of the code"):
        report(folder / "results.parquet", tmp_path, capsys)


def test_rows_of_other_code_are_labelled_as_such():
    df = pd.DataFrame({"code_hash": ["a1"] * 2, "git_rev": ["c0ffee"] * 2})
    line, single = B.code_revisions(df, current="b2")
    assert single and "NOT the code of this checkout (`b2`)" in line


def test_the_report_is_a_jupytext_percent_file_with_a_parameters_cell():
    import jupytext

    nb = jupytext.read(REPO / "analysis" / "bench.py")
    tagged = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1 and "RESULTS" in tagged[0].source and "ALLOW_MIXED" in tagged[0].source
