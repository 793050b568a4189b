"""The Hydra edge: real configs compose, the CLI writes its files, bad input fails cleanly."""

import errno
import json
import os
import subprocess
import sys

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import assert_clean_failure
from hydra.errors import ConfigCompositionException
from omegaconf.errors import OmegaConfBaseException

from cdar.formats import load_instance, load_plan
from cdar.resources import INSTANCES_DIR
from cdar.results import RESULT_SCHEMA
from cdar.run import build, run_job
from cdar.validate import validate_plan


# -- composition of the real configs ------------------------------------------------------------
def test_default_config_composes_with_typed_nodes(compose_cfg):
    cfg = compose_cfg()
    assert cfg.instance.n == 10 and cfg.instance.density == 0.3 and cfg.instance.overlap == 0.5
    assert cfg.planner._target_.endswith("MchsPlanner") and cfg.executor.name == "none"


@pytest.mark.parametrize("override", ["instance.nn=3", "instance.n=ten", "planner.time_limt=3"])
def test_misspelt_keys_and_wrong_types_fail_at_composition(compose_cfg, override):
    with pytest.raises((ConfigCompositionException, OmegaConfBaseException)):
        compose_cfg(override)


def test_every_group_option_builds(compose_cfg):
    inst = build(compose_cfg("instance=trlb", "instance.n=10").instance, "instance")
    assert inst.n == 10 and inst.width == inst.height == 0.6
    inst = build(compose_cfg("instance=file", "instance.path=fig2_left").instance, "instance")
    assert inst.n == 3 and inst.overlap == pytest.approx(0.3)
    for name in ("mchs", "fchs", "single", "split", "greedy"):
        planner = build(compose_cfg(f"planner={name}", "planner.time_limit=5").planner, "planner")
        assert planner.name == name and planner.time_limit == 5


def test_run_job_in_process(compose_cfg, tmp_path):
    row = run_job(compose_cfg("instance.n=8", "instance.seed=3"), tmp_path)
    assert row["status"] == "success" and row["n"] == 8
    inst, plan = load_instance(tmp_path / "instance.json"), load_plan(tmp_path / "plan.json")
    assert validate_plan(inst, plan).ok
    df = pd.read_parquet(tmp_path / "result.parquet")
    assert list(df.columns) == RESULT_SCHEMA.names and len(df) == 1
    assert json.loads(df.config[0])["instance"]["seed"] == 3


# -- the command line --------------------------------------------------------------------------
def test_default_job_from_another_directory_writes_three_valid_files(cli, module_cli, tmp_path):
    proc, out = cli(tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "mchs: success" in proc.stdout and len(proc.stdout.strip().splitlines()) == 1
    assert {"instance.json", "plan.json", "result.parquet"} <= {p.name for p in out.iterdir()}
    check = module_cli("cdar.validate", str(out / "instance.json"), str(out / "plan.json"))
    assert check.returncode == 0, check.stdout + check.stderr


@pytest.mark.slow
def test_viz_writes_pictures(cli, tmp_path):
    proc, out = cli(tmp_path, "instance=file", "instance.path=fig2_left", "viz=true")
    assert proc.returncode == 0, proc.stderr
    for name in ("instance.png", "plan.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_relative_instance_path_is_read_from_the_working_directory(cli, tmp_path):
    src = INSTANCES_DIR / "fig5_top.json"
    (tmp_path / "mine.json").write_text(src.read_text())
    proc, out = cli(tmp_path, "instance=file", "instance.path=mine.json")
    assert proc.returncode == 0, proc.stderr
    assert load_instance(out / "instance.json").n == 3


def _bad_instance_file(tmp_path, mutate):
    doc = json.loads((INSTANCES_DIR / "fig2_left.json").read_text())
    mutate(doc)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc) if isinstance(doc, dict) else doc)
    return path


BAD_INPUTS = {
    "overlapping poses": (lambda d: d["start"].__setitem__(1, d["start"][0]), "overlap"),
    "pose off the table": (lambda d: d["goal"].__setitem__(0, [5.0, 0.3]), "not inside"),
    "start/goal lengths differ": (lambda d: d["goal"].pop(), "same length"),
    "schema failure": (lambda d: d.pop("radius"), "radius"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_instance_files_fail_with_one_line_and_no_outputs(cli, tmp_path, case):
    mutate, needle = BAD_INPUTS[case]
    path = _bad_instance_file(tmp_path, mutate)
    proc, out = cli(tmp_path, "instance=file", f"instance.path={path}")
    assert_clean_failure(proc, out, needle)


def test_malformed_json_fails_cleanly(cli, tmp_path):
    (tmp_path / "broken.json").write_text('{"format": "cdar-instance/1", ')
    proc, out = cli(tmp_path, "instance=file", f"instance.path={tmp_path / 'broken.json'}")
    assert_clean_failure(proc, out, "malformed JSON")


@pytest.mark.parametrize(
    "overrides, needle",
    [
        (["instance.overlap=1.5"], "rho=1.5"),
        (["instance.density=0"], "density"),
        (["instance.density=-0.2"], "density"),
        (["instance.n=0"], "n"),
        (["instance.n=10", "instance.density=0.95", "instance.goal=random"], "0.95"),
        (["instance.n=10", "instance.density=0.8"], "ordered"),
        (["planner.time_limit=0"], "time limit"),
        (["instance=trlb", "instance.k=19"], "k"),
    ],
)
def test_bad_parameters_fail_with_one_line_and_no_outputs(cli, tmp_path, overrides, needle):
    proc, out = cli(tmp_path, *overrides)
    assert_clean_failure(proc, out, needle)


@pytest.mark.parametrize(
    "overrides",
    [
        ["planner=greedy", "instance.n=30", "instance.density=0.4", "instance.overlap=0.5"],
        ["planner=greedy", "instance=trlb", "instance.density=0.4", "instance.n=20"],
        ["planner=mchs", "instance.n=20", "instance.density=0.4"],
    ],
)
def test_readme_commands_write_valid_plans(cli, tmp_path, overrides):
    proc, out = cli(tmp_path, *overrides)
    assert proc.returncode == 0, proc.stderr
    assert ": success" in proc.stdout, proc.stdout
    assert validate_plan(load_instance(out / "instance.json"), load_plan(out / "plan.json")).ok


def test_fchs_writes_a_valid_timed_plan_and_mchs_rows_carry_an_fc_makespan(cli, tmp_path):
    (tmp_path / "fchs").mkdir()
    (tmp_path / "mchs").mkdir()
    proc, out = cli(tmp_path / "fchs", "planner=fchs", "instance.n=8", "planner.time_limit=120")
    assert proc.returncode == 0, proc.stderr
    plan, inst = load_plan(out / "plan.json"), load_instance(out / "instance.json")
    assert plan.clock == "seconds" and validate_plan(inst, plan).ok
    row = pd.read_parquet(out / "result.parquet").iloc[0]
    assert row["planner"] == "fchs" and row["fc_makespan"] > 0 and pd.isna(row["mc_makespan"])
    assert row["fc_makespan"] == pytest.approx(plan.meta["fc"]["makespan"])
    proc, out = cli(tmp_path / "mchs", "planner=mchs", "instance.n=8")
    row = pd.read_parquet(out / "result.parquet").iloc[0]
    assert proc.returncode == 0 and row["fc_makespan"] > 0 and row["mc_makespan"] > 0


# -- the planner's certificate in result.parquet ------------------------------------------------
#: Small real jobs: a certified search, a run out of budget, a model-free planner, a timed plan.
CERT_JOBS = {
    "mchs": ["planner=mchs", "instance.n=6", "planner.time_limit=20"],
    "mchs-timeout": ["planner=mchs", "instance.n=12", "planner.max_nodes=1"],
    "split": ["planner=split", "instance.n=6", "planner.time_limit=20"],
    "fchs": ["planner=fchs", "instance.n=4", "planner.time_limit=20"],
    "greedy": ["planner=greedy", "instance.n=6"],
}
UNITS = {
    "plan_time": "s",
    "plan_cpu": "s",
    "mc_makespan": "steps",
    "fc_makespan": "s",
    "width": "m",
    "height": "m",
    "radius": "m",
    "exec_time": "s",
    "exec_busy0": "s",
    "exec_busy1": "s",
    "exec_yield0": "s",
    "exec_yield1": "s",
    "exec_idle0": "s",
    "exec_idle1": "s",
    "exec_wall_time": "s",
    "max_pose_error": "m",
    "mc_lower_bound": "steps",
    "model_lower_bound": "steps",
    "schedule_steps": "steps",
    "time_to_first": "s",
    "fc_lower_bound": "s",
}
CERT_TYPES = {
    "mc_lower_bound": pa.int64(),
    "gap": pa.float64(),
    "model_lower_bound": pa.int64(),
    "model_optimal": pa.bool_(),
    "bound_factor": pa.float64(),
    "schedule_steps": pa.int64(),
    "fallback_used": pa.bool_(),
    "repairs": pa.int64(),
    "generated": pa.int64(),
    "time_to_first": pa.float64(),
    "fc_lower_bound": pa.float64(),
    "incumbent_source": pa.string(),
}
MODEL_COLUMNS = [
    "model_lower_bound",
    "model_optimal",
    "bound_factor",
    "schedule_steps",
    "fallback_used",
    "repairs",
    "generated",
    "time_to_first",
]


@pytest.fixture(scope="module")
def cert_runs(cli, tmp_path_factory):
    """name -> (stdout of the job, its result.parquet read back with pyarrow) for each of CERT_JOBS."""
    runs = {}
    for name, overrides in CERT_JOBS.items():
        proc, out = cli(tmp_path_factory.mktemp(name), *overrides)
        assert proc.returncode == 0, proc.stderr
        runs[name] = proc.stdout, pq.read_table(out / "result.parquet")
    return runs


@pytest.mark.slow
def test_result_parquet_reads_back_with_its_types_and_units(cert_runs):
    for name, (_, table) in cert_runs.items():
        schema = table.schema
        assert schema.names == RESULT_SCHEMA.names and table.num_rows == 1
        for field in RESULT_SCHEMA:
            got = schema.field(field.name)
            assert got.type == field.type, (name, field.name)
            unit = (got.metadata or {}).get(b"unit")
            assert unit == (UNITS[field.name].encode() if field.name in UNITS else None), (name, field.name, unit)
        assert {k: schema.field(k).type for k in CERT_TYPES} == CERT_TYPES


def _cert_row(cert_runs, name):
    stdout, table = cert_runs[name]
    return stdout, table.to_pylist()[0]


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CERT_JOBS))
def test_certificate_columns_are_consistent(cert_runs, name):
    stdout, row = _cert_row(cert_runs, name)
    lb, makespan, gap = row["mc_lower_bound"], row["mc_makespan"], row["gap"]
    assert lb is not None  # every row: the bound is computed from the instance
    if lb and makespan is not None:
        assert gap == pytest.approx(makespan / lb) and gap >= 1  # the bound holds for every valid plan
    elif row["clock"] == "seconds" and row["fc_lower_bound"]:  # a timed plan: the FC gap against the FC bound
        assert gap == pytest.approx(row["fc_makespan"] / row["fc_lower_bound"])
    else:
        assert gap is None
    assert row["bound_factor"] is None or row["bound_factor"] >= 1
    assert row["plan_cpu"] is not None and row["plan_cpu"] >= 0  # measured by Planner.solve for every planner
    if row["model_optimal"]:
        assert row["bound_factor"] == 1
    if row["time_to_first"] is not None:
        assert 0 <= row["time_to_first"] <= row["plan_time"]
    assert ("gap=" in stdout) == (gap is not None)
    assert (" fallback " in stdout) == bool(row["fallback_used"])


@pytest.mark.slow
def test_mchs_rows_carry_their_model_certificate(cert_runs):
    _, row = _cert_row(cert_runs, "mchs")
    assert row["status"] == "success" and row["nodes"] >= 1 and row["stopped"] is False
    assert row["fallback_used"] is not None and row["repairs"] >= 0 and row["generated"] >= 1
    assert row["schedule_steps"] >= 1 and row["time_to_first"] is not None
    assert row["model_lower_bound"] is not None and row["model_optimal"] is not None
    if not row["fallback_used"]:  # the plan is in the model: its length is certified against the model's bound
        assert row["bound_factor"] == pytest.approx(row["mc_makespan"] / row["model_lower_bound"])
    assert row["mc_lower_bound"] is not None
    assert row["mc_lower_bound"] <= row["mc_makespan"] and row["gap"] >= 1


@pytest.mark.slow
def test_rows_without_a_model_certificate_leave_it_null(cert_runs):
    _, greedy = _cert_row(cert_runs, "greedy")
    assert greedy["status"] == "success" and all(greedy[c] is None for c in MODEL_COLUMNS)
    assert greedy["mc_lower_bound"] is not None and greedy["gap"] >= 1  # the bound is the instance's, any planner
    _, split = _cert_row(cert_runs, "split")  # a single-arm model: a bound on it, no optimality of the merged plan
    assert split["model_optimal"] is False and split["bound_factor"] is None and split["model_lower_bound"] >= 1
    _, timeout = _cert_row(cert_runs, "mchs-timeout")
    assert timeout["status"] == "timeout" and timeout["gap"] is None and timeout["stopped"] is True
    assert timeout["model_optimal"] is None and timeout["bound_factor"] is None
    _, fchs = _cert_row(cert_runs, "fchs")  # a timed plan: no MC makespan; its gap is on FC time
    assert fchs["clock"] == "seconds" and fchs["mc_makespan"] is None and fchs["model_lower_bound"] is None
    assert fchs["fc_lower_bound"] > 0 and fchs["gap"] == pytest.approx(fchs["fc_makespan"] / fchs["fc_lower_bound"])
    assert fchs["incumbent_source"] == "search" and fchs["bound_factor"] >= 1 and fchs["generated"] >= 1


def test_fchs_uses_the_runs_fc_model(compose_cfg, tmp_path):
    cfg = compose_cfg("planner=fchs", "fc.speed=0.25")
    planner = build(cfg.planner, "planner")
    assert planner.fc.speed == 0.25


@pytest.mark.parametrize(
    "overrides, needle",
    [
        (["planner=fchs", "fc.speed=0"], "speed"),
        (["planner=fchs", "fc.t_handoff=-1"], "t_handoff"),
        (["planner=fchs", "fc.handoff_point=[0.02,0.3]"], "handoff"),
    ],
)
def test_bad_fc_parameters_fail_at_start(cli, tmp_path, overrides, needle):
    proc, out = cli(tmp_path, *overrides)
    assert_clean_failure(proc, out, needle)


def test_single_on_a_partial_reach_instance_is_a_clean_error(cli, tmp_path):
    proc, out = cli(tmp_path, "planner=single", "instance.overlap=0.5")
    assert_clean_failure(proc, out, "rho = 1")


def test_unknown_planner_name_fails_with_hydra_message(cli, tmp_path):
    proc, out = cli(tmp_path, "planner=nosuch")
    assert proc.returncode != 0 and "Traceback" not in proc.stderr
    assert "nosuch" in proc.stderr and "greedy" in proc.stderr  # Hydra lists the available options
    assert not (out / "result.parquet").exists()


@pytest.mark.parametrize("refusal", ["ENOSPC", "EACCES"])
def test_a_job_folder_that_refuses_a_write_is_one_line_and_keeps_no_file(tmp_path, refusal):
    # The open of plan.json's temporary file fails (as on a full disk, or a read-only folder even for root);
    # instance.json, written before it, is removed again.
    out = tmp_path / "out"
    code = f"""
import builtins, errno, os, sys
real_open = builtins.open
def refusing_open(file, mode="r", *args, **kwargs):
    if isinstance(file, str) and os.path.basename(file).startswith(".plan.json.") and "w" in mode:
        raise OSError(errno.{refusal}, os.strerror(errno.{refusal}), file)
    return real_open(file, mode, *args, **kwargs)
builtins.open = refusing_open
sys.argv = ["cdar-run", "hydra.run.dir={out}", "planner=greedy"]
from cdar.run import main
main()
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    strerror = os.strerror(getattr(errno, refusal))
    assert_clean_failure(proc, out, f"cannot write to the job folder {out}: {strerror} (plan.json)")
