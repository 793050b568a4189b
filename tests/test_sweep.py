"""Sweeps: python -m cdar.sweep over real configs (executor=none), resuming, failures, bad input, multirun, Dask."""

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml

from cdar.formats import load_instance, plan_from_dict
from cdar.resources import CONF_DIR
from cdar.results import CERTIFICATE_KEYS, RESULT_SCHEMA, units
from cdar.sweeps import cli as sweep
from cdar.sweeps import grid as gridlib
from cdar.validate import validate_plan

# A small fig8-like grid: 2 planners x 2 n x 2 seeds = 8 jobs of well under a second each.
SMALL = [
    "experiment=fig8_small",
    "executor=none",
    "progress=false",
    "'experiment.grid.planner=[mchs,greedy]'",
    "'experiment.grid.instance.n=[5,7]'",
    "'experiment.grid.instance.density=[0.3]'",
    "experiment.grid.instance.seed=[0,1]",
]


def args(*extra, base=SMALL):
    return [a.strip("'") for a in (*base, *extra)]


def test_small_sweep_writes_one_typed_row_per_job_then_resumes(tmp_path, capsys):
    out = tmp_path / "s"
    assert sweep.main(args(f"out={out}", "n_jobs=2")) == 0
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == 8 and df.job_key.is_unique and (df.status == "success").all()
    assert set(RESULT_SCHEMA.names) <= set(df.columns)
    assert {"instance.n", "planner.time_limit", "executor.name", "fc.speed"} <= set(df.columns)
    assert sorted(df["instance.n"].unique()) == [5, 7] and set(df.planner) == {"mchs", "greedy"}
    assert (df.n == df["instance.n"]).all() and (df["planner.time_limit"] == 10.0).all()
    assert df.cdar_version.notna().all() and df.code_hash.eq(gridlib.code_fingerprint()).all()
    schema = pq.read_schema(out / "results.parquet")
    assert str(schema.field("instance.n").type) == "int64" and str(schema.field("wall_time").type) == "double"
    assert all(schema.field(f.name).equals(f, check_metadata=True) for f in RESULT_SCHEMA)  # types and units
    assert units(schema) == {**units(RESULT_SCHEMA), "wall_time": "s"}
    mchs = df[df.planner == "mchs"]
    assert mchs.model_lower_bound.notna().all() and mchs.fallback_used.notna().all()
    plans = pd.read_parquet(out / "plans.parquet")
    assert set(plans.job_key) == set(df.job_key) and plans.plan.str.contains("cdar-plan/1").all()
    key, text = plans.job_key[0], plans.plan[0]
    assert validate_plan(load_instance(out / "jobs" / key / "instance.json"), plan_from_dict(json.loads(text))).ok
    assert all((out / "jobs" / k / "instance.json").is_file() for k in df.job_key)
    first = df.set_index("job_key").created

    capsys.readouterr()
    assert sweep.main(args(f"out={out}")) == 0  # nothing to do: every job is done
    assert "(0 run, 8 already done)" in capsys.readouterr().out
    again = pd.read_parquet(out / "results.parquet").set_index("job_key")
    assert again.created.equals(first)

    # Grow the grid: only the new jobs run, the old rows stay as they were.
    assert sweep.main(args(f"out={out}", "experiment.grid.instance.seed=[0,1,2]")) == 0
    grown = pd.read_parquet(out / "results.parquet")
    assert len(grown) == 12 and grown.job_key.is_unique
    assert grown.set_index("job_key").created.loc[first.index].equals(first)


def test_other_code_recomputes_and_keeps_the_old_rows_as_stale(tmp_path, monkeypatch):
    out = tmp_path / "s"
    small = args(f"out={out}", "'experiment.grid.planner=[greedy]'", "n_jobs=1")
    assert sweep.main(small) == 0
    old = pd.read_parquet(out / "results.parquet")
    monkeypatch.setattr(gridlib, "code_fingerprint", lambda root=None: "0123456789ab")
    assert sweep.main(small) == 0
    new = pd.read_parquet(out / "results.parquet")
    assert len(new) == len(old) == 4 and not set(new.job_key) & set(old.job_key)
    assert (new.code_hash == "0123456789ab").all()
    stale = pd.read_parquet(out / "stale.parquet")
    assert set(stale.job_key) == set(old.job_key)


def test_a_table_without_the_certificate_columns_resumes_and_a_clashing_one_fails_clearly(tmp_path, capsys):
    out = tmp_path / "s"
    small = args(f"out={out}", "'experiment.grid.planner=[greedy]'", "n_jobs=1")
    assert sweep.main(small) == 0
    stored = pq.read_table(out / "results.parquet")
    new_columns = [*CERTIFICATE_KEYS, "gap"]
    # the same jobs, stored by a version whose rows had neither these columns nor units
    old = pa.table({n: stored.column(n) for n in stored.column_names if n not in new_columns})
    pq.write_table(old, out / "results.parquet")
    capsys.readouterr()
    assert sweep.main(small) == 0
    assert "(0 run, 4 already done)" in capsys.readouterr().out
    resumed = pq.read_table(out / "results.parquet")
    assert resumed.num_rows == 4 and set(new_columns) <= set(resumed.column_names)
    assert all(resumed.schema.field(f.name).equals(f, check_metadata=True) for f in RESULT_SCHEMA)
    assert resumed.column("created").to_pylist() == stored.column("created").to_pylist()
    # a stored column whose values cannot take this version's type: refused, the table left alone
    clash = old.append_column("gap", pa.array(["wide"] * old.num_rows))
    pq.write_table(clash, out / "results.parquet")
    data = (out / "results.parquet").read_bytes()
    assert sweep.main(small) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "column 'gap'" in err and "another out= folder" in err
    assert (out / "results.parquet").read_bytes() == data


def test_a_shrunk_grid_parks_rows_in_stale_and_a_regrown_one_takes_them_back(tmp_path, capsys):
    out = tmp_path / "s"
    full = args(f"out={out}", "'experiment.grid.planner=[greedy]'", "n_jobs=1")
    assert sweep.main(full) == 0
    first = pd.read_parquet(out / "results.parquet")
    assert sweep.main([*full, "experiment.grid.instance.seed=[0]"]) == 0
    assert len(pd.read_parquet(out / "results.parquet")) == 2 and len(pd.read_parquet(out / "stale.parquet")) == 2
    capsys.readouterr()
    assert sweep.main(full) == 0
    assert "(0 run, 4 already done)" in capsys.readouterr().out  # the stale rows came back, nothing re-ran
    back = pd.read_parquet(out / "results.parquet")
    assert back.set_index("job_key").created.sort_index().equals(first.set_index("job_key").created.sort_index())
    assert not (out / "stale.parquet").exists()


def test_two_sweeps_in_one_folder_at_once_is_refused(tmp_path, capsys):
    from cdar.sweeps.store import SweepStore

    out = tmp_path / "s"
    held = SweepStore(out).lock()
    try:
        assert sweep.main(args(f"out={out}")) == 2
        assert "another sweep is running" in capsys.readouterr().err
        assert not (out / "results.parquet").exists()
    finally:
        held.close()


@pytest.mark.slow
def test_raising_job_is_an_error_row_and_slow_job_a_watchdog_timeout(tmp_path, capsys):
    out = tmp_path / "s"
    # `single` on a rho = 0.5 table raises a PlannerError inside the job; FCHS at n = 12 runs for
    # many seconds (it would stop itself at its 10 s time limit), past the 2 s watchdog; MCHS
    # finishes in a fraction of a second. Nothing stops the sweep.
    rc = sweep.main(
        args(
            f"out={out}",
            "'experiment.grid.planner=[single,fchs,mchs]'",
            "'experiment.grid.instance.n=[12]'",
            "experiment.grid.instance.seed=[0]",
            "experiment.timeout=2.0",
            "n_jobs=1",
            "progress=true",
        )
    )
    assert rc == 0
    captured = capsys.readouterr()
    assert "error 1, success 1, timeout 1" in captured.out
    assert "3/3" in captured.err and "timeout 1, failed 1" in captured.err  # the progress bar: timeouts apart
    df = pd.read_parquet(out / "results.parquet").set_index("planner")
    assert df.loc["single", "status"] == "error" and "PlannerError" in df.loc["single", "message"]
    assert "rho = 1" in df.loc["single", "message"]
    assert df.loc["fchs", "status"] == "timeout" and df.loc["fchs", "message"].startswith("watchdog")
    assert 2.0 <= df.loc["fchs", "wall_time"] < 6 and df.loc["fchs", "n"] == 12
    assert df.loc["mchs", "status"] == "success"
    # the failed jobs count as done; retry_failed=true runs them again (here: `single`; FCHS leaves the grid)
    rows = pd.read_parquet(out / "results.parquet").set_index("planner")
    assert (
        sweep.main(
            args(
                f"out={out}",
                "'experiment.grid.planner=[single,mchs]'",
                "'experiment.grid.instance.n=[12]'",
                "experiment.grid.instance.seed=[0]",
                "experiment.timeout=2.0",
                "retry_failed=true",
                "n_jobs=1",
            )
        )
        == 0
    )
    again = pd.read_parquet(out / "results.parquet").set_index("planner")
    assert sorted(again.index) == ["mchs", "single"] and again.loc["single", "status"] == "error"
    assert again.loc["single", "wall_time"] != rows.loc["single", "wall_time"]  # ran again
    assert again.loc["mchs", "wall_time"] == rows.loc["mchs", "wall_time"]  # reused
    assert set(pd.read_parquet(out / "stale.parquet").planner) == {"fchs", "single"}


@pytest.mark.slow
def test_sigkill_mid_sweep_then_rerun_gives_exactly_one_row_per_job(module_cli, tmp_path):
    out = tmp_path / "s"
    # 16 jobs of about 0.1 s each on one worker, the table rewritten after every row.
    argv = args(
        f"out={out}",
        "'experiment.grid.instance.n=[8,10]'",
        "'experiment.grid.instance.seed=[0,1,2,3]'",
        "n_jobs=1",
        "flush_every=0",
    )
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "cdar.sweep", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,
    )
    results = out / "results.parquet"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if results.exists() and 1 <= pq.read_metadata(results).num_rows < 16:
            break
        time.sleep(0.01)
    assert proc.poll() is None, "the sweep ended before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    before = pd.read_parquet(results)  # the table left behind is whole, not torn
    assert 1 <= len(before) < 16
    rerun = module_cli("cdar.sweep", *argv)
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # anything of the killed sweep still running
    except ProcessLookupError:
        pass
    assert rerun.returncode == 0, rerun.stderr
    assert f"{16 - len(before)} run, {len(before)} already done" in rerun.stdout
    after = pd.read_parquet(results)
    assert len(after) == 16 and after.job_key.is_unique
    assert set(before.job_key) <= set(after.job_key)
    assert sorted(after.job_index) == sorted(set(after.job_index))
    assert not list(out.glob(".*.tmp"))  # no half-written file left beside the table


# -- bad input: one line, exit 2, nothing written ------------------------------------------------
@pytest.mark.parametrize(
    "args, needle", [(["experiment=nope"], "unknown experiment 'nope'"), ([], "no experiment given")]
)
def test_unknown_experiment_fails_with_one_line_and_exit_2(module_cli, tmp_path, args, needle):
    proc = module_cli("cdar.sweep", *args, f"out={tmp_path / 'a'}")
    assert proc.returncode == 2 and proc.stderr.startswith(f"error: {needle} (experiment options: bench_fchs, ")
    assert "fig8_small" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert proc.stdout == "" and not (tmp_path / "a").exists()


@pytest.mark.parametrize(
    "bad, says",
    [
        ("+experiment.grid.instance.nn=[1,2]", "bad grid key 'instance.nn'"),
        ("experiment.grid.instance.nn=[1,2]", "no such key"),
        ("instance.n=4", "both a grid axis and an override"),
        ("planner.time_limt=4", "experiment fig8_small: cannot compose"),
        ('experiment.grid.instance.seed="range(x)"', "cannot read 'range(x)'"),
        ("n_jobs=many", "bad sweep option"),
        ("n_jobs=0", "n_jobs must not be 0"),
        ("experiment.name=???", "incomplete sweep or experiment config"),
        ("--verbose", "is not of the form key=value"),
    ],
)
def test_bad_grid_or_option_fails_with_one_line(tmp_path, capsys, bad, says):
    assert sweep.main(args(f"out={tmp_path / 's'}", bad)) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and says in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "s").exists()


def test_a_results_path_that_is_not_a_cdar_table_is_left_alone(module_cli, tmp_path, capsys):
    out = tmp_path / "s"
    out.mkdir()
    (out / "results.parquet").write_bytes(b"not parquet at all")
    proc = module_cli("cdar.sweep", *args(f"out={out}"))
    assert proc.returncode == 2 and "is not a parquet file" in proc.stderr
    assert (out / "results.parquet").read_bytes() == b"not parquet at all"
    pd.DataFrame({"a": [1]}).to_parquet(out / "results.parquet")
    data = (out / "results.parquet").read_bytes()
    assert sweep.main(args(f"out={out}")) == 2
    assert "not a cdar sweep table" in capsys.readouterr().err
    assert (out / "results.parquet").read_bytes() == data and not (out / "jobs").exists()
    (out / "results.parquet").unlink()
    (tmp_path / "file").write_text("x")
    assert sweep.main(args(f"out={tmp_path / 'file'}")) == 2
    assert "is not a folder" in capsys.readouterr().err and (tmp_path / "file").read_text() == "x"


@pytest.mark.slow
def test_hydra_multirun_with_joblib_collects_one_table(tmp_path):
    sweep_dir = tmp_path / "mr"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "cdar.run",
            "-m",
            "hydra/launcher=joblib",
            "hydra.launcher.n_jobs=2",
            "planner=greedy,single",
            "instance.n=5",
            "instance.seed=range(0,2)",
            f"hydra.sweep.dir={sweep_dir}",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    df = pd.read_parquet(sweep_dir / "results.parquet")
    assert len(df) == 4 and sorted(df.job_num) == list(range(4))
    assert set(zip(df.planner, df["instance.n"], df["instance.seed"])) == {
        (p, 5, s) for p in ("greedy", "single") for s in (0, 1)
    }
    # `single` on a rho = 0.5 table is bad input: in a multirun an error row, and the other jobs go on
    assert (df[df.planner == "single"].status == "error").all() and (
        df[df.planner == "greedy"].status == "success"
    ).all()
    assert df[df.planner == "single"].message.str.contains("rho = 1").all()
    assert set(RESULT_SCHEMA.names) <= set(df.columns)
    assert units(pq.read_schema(sweep_dir / "results.parquet")) == units(RESULT_SCHEMA)


def test_dask_backend_on_a_local_cluster(tmp_path):
    import distributed  # the dask extra, pulled by the test extra: a missing one must fail, not skip

    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        out = tmp_path / "s"
        rc = sweep.main(args(f"out={out}", "backend=dask", f"scheduler={cluster.scheduler_address}"))
        assert rc == 0
        df = pd.read_parquet(out / "results.parquet")
        assert len(df) == 8 and (df.status == "success").all() and df.job_key.is_unique


def test_a_scheduler_that_does_not_answer_is_bad_input(tmp_path, capsys):
    assert (
        sweep.main(args(f"out={tmp_path / 's'}", "backend=dask", "scheduler=tcp://127.0.0.1:9", "scheduler_timeout=1"))
        == 2
    )
    err = capsys.readouterr().err
    assert err.startswith("error: the dask scheduler at tcp://127.0.0.1:9 does not answer")
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "s").exists()


@pytest.mark.parametrize(
    "name, planners, rhos, densities, ns",
    [
        ("fig7", {"fchs", "mchs"}, {0.5}, {0.3}, {10, 15, 20, 25, 30}),
        ("fig8", {"mchs", "split", "greedy"}, {0.5}, {0.2, 0.3, 0.4}, {10, 15, 20, 25, 30}),
        ("fig9", {"mchs"}, {0.0, 0.2, 0.35, 0.5, 0.65, 0.8, 1.0}, {0.3}, {10, 15, 20, 25, 30}),
        ("fig11", {"mchs", "single"}, {1.0}, {0.3}, {10, 15, 20, 25, 30}),
    ],
)
def test_paper_experiments_compose_to_their_grids(name, planners, rhos, densities, ns):
    # one seed here (the files have 20: checked on the small variant below); executor none until the executors land
    plan = sweep.prepare([f"experiment={name}", "executor=none", "experiment.grid.instance.seed=[0]"])
    cols = [j.columns for j in plan.jobs]
    assert len(plan.jobs) == len(planners) * len(rhos) * len(densities) * len(ns)
    assert {j.choices["planner"] for j in plan.jobs} == planners
    assert {c["instance.overlap"] for c in cols} == rhos and {c["instance.density"] for c in cols} == densities
    assert {c["instance.n"] for c in cols} == ns and {c["planner.time_limit"] for c in cols} == {60.0}
    small = sweep.prepare([f"experiment={name}_small", "executor=none"])
    assert {j.choices["planner"] for j in small.jobs} == planners
    assert {j.columns["instance.seed"] for j in small.jobs} == {0, 1, 2} and len(small.jobs) <= 54
    exp = (CONF_DIR / "experiment" / f"{name}.yaml").read_text()
    assert "seed: range(0, 20)" in exp and "executor=kinematic" in exp  # 20 instances per point, as in the paper


def test_an_experiment_from_another_folder_via_hydra_searchpath(tmp_path):
    exp = tmp_path / "conf" / "experiment"
    exp.mkdir(parents=True)
    (exp / "tiny.yaml").write_text(
        "defaults:\n  - base_experiment\nname: tiny\n"
        "overrides: [executor=none, planner.time_limit=5]\n"
        "grid:\n  planner: [greedy]\n  instance:\n    n: [4, 5]\n    goal: [ordered, random]\n"
    )
    out = tmp_path / "s"
    assert (
        sweep.main(
            [
                f"hydra.searchpath=[file://{tmp_path / 'conf'}]",
                "experiment=tiny",
                f"out={out}",
                "progress=false",
                "n_jobs=1",
            ]
        )
        == 0
    )
    df = pd.read_parquet(out / "results.parquet")
    assert sorted(zip(df["instance.n"], df["instance.goal"])) == [
        (4, "ordered"),
        (4, "random"),
        (5, "ordered"),
        (5, "random"),
    ]
    assert (df.experiment == "tiny").all() and (df["executor.name"] == "none").all()


def test_dry_run_counts_the_jobs_and_those_done_and_runs_nothing(tmp_path, capsys):
    out = tmp_path / "s"
    assert sweep.main(args(f"out={out}", "dry_run=true")) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"fig8_small: 8 jobs, 0 already done -> {out / 'results.parquet'}"
    assert any(line.split() == ["instance.n", "5,", "7"] for line in lines[1:])
    assert not out.exists() or not (out / "results.parquet").exists()
    assert sweep.main(args(f"out={out}", "experiment.grid.instance.seed=[0]")) == 0  # run half of it
    capsys.readouterr()
    assert sweep.main(args(f"out={out}", "dry_run=true")) == 0
    assert capsys.readouterr().out.splitlines()[0].startswith("fig8_small: 8 jobs, 4 already done")


def test_help_names_the_experiments_and_the_sweep_keys(capsys):
    assert sweep.main(["--help"]) == 0
    text = capsys.readouterr().out
    assert "Experiments (experiment=NAME): " in text and "fig8_small" in text
    assert "  dry_run=False" in text and "  n_jobs=-1" in text


def test_info_says_where_the_configs_come_from_what_every_job_gets_and_runs_nothing(tmp_path, capsys):
    out = tmp_path / "s"
    assert sweep.main([*args(f"out={out}"), "--info"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("configs: ") and "experiment/fig8_small.yaml" in lines[0]
    assert "fig8_small" in lines[1] and "executor=none" in lines[2]
    assert f"fig8_small: 8 jobs, 0 already done -> {out / 'results.parquet'}" in lines
    assert not out.exists()


def test_dask_backend_on_an_in_process_cluster_started_by_the_sweep(tmp_path):
    out = tmp_path / "s"
    assert sweep.main(args(f"out={out}", "backend=dask", "scheduler=local", "n_jobs=2")) == 0
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == 8 and (df.status == "success").all() and df.job_key.is_unique


def test_cfg_job_prints_the_first_composed_job_and_runs_nothing(tmp_path, capsys):
    out = tmp_path / "s"
    assert sweep.main(["--cfg", "job", *args(f"out={out}")]) == 0
    text = capsys.readouterr().out
    assert text.startswith("# fig8_small: job 1 of 8\n")
    cfg = yaml.safe_load(text)
    assert cfg["planner"]["_target_"].endswith("MchsPlanner") and cfg["instance"]["n"] == 5
    assert not out.exists()
    assert sweep.main(["--cfg", "sweep", *args(f"out={out}")]) == 0
    assert yaml.safe_load(capsys.readouterr().out)["jobs"] == 8
    assert sweep.main(["--cfg", "all", *args(f"out={out}")]) == 2


def test_submitit_backend_with_its_local_executor_runs_resumes_and_keeps_one_row_per_job(tmp_path, capsys):
    out = tmp_path / "s"
    assert sweep.main(args(f"out={out}", "backend=submitit", "cluster=local", "+slurm.timeout_min=5")) == 0
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == 8 and (df.status == "success").all() and df.job_key.is_unique
    assert df.wall_time.notna().all() and (out / "submitit").is_dir()
    capsys.readouterr()
    assert sweep.main(args(f"out={out}", "backend=submitit", "cluster=local")) == 0
    assert "(0 run, 8 already done)" in capsys.readouterr().out


def test_submitit_backend_with_a_bad_parameter_is_a_one_line_error(tmp_path, capsys):
    out = tmp_path / "s"
    assert sweep.main(args(f"out={out}", "backend=submitit", "cluster=local", "+slurm.no_such_parameter=1")) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: backend=submitit:") and "no_such_parameter" in err[0]
