"""The core is a library of its own: importing and using it pulls none of the extras' packages."""

import json
import subprocess
import sys

# What the extras bring (cli, viz, sim, analysis, dask): the core must run without any of them.
EXTRAS_MODULES = ["hydra", "omegaconf", "pandas", "pyarrow", "joblib", "tqdm", "matplotlib", "PIL", "pybullet"]

CORE_USE = """
import json, sys
from cdar.formats import instance_from_dict, instance_to_dict
from cdar.generators import random_instance
from cdar.planners import get_planner
from cdar.timing import fc_makespan
from cdar.validate import validate_plan
import cdar.catalog, cdar.dependency

inst = instance_from_dict(instance_to_dict(random_instance(n=8, density=0.3, overlap=0.5, seed=1)))
for name in ("mchs", "greedy", "split"):
    result = get_planner(name)(time_limit=30).solve(inst)
    assert result.status == "success" and validate_plan(inst, result.plan).ok, name
fc_makespan(inst, result.plan)
print(json.dumps(sorted(m for m in MODULES if m in sys.modules)))
"""


def test_planning_and_validating_import_no_package_of_the_extras():
    code = f"MODULES = {EXTRAS_MODULES!r}\n" + CORE_USE
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == []


def _python(code, cwd=None):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=cwd)


def test_the_command_line_without_the_cli_extra_names_the_extra():
    for module in ("cdar.run", "cdar.sweeps.cli"):
        proc = _python(
            "import sys; sys.modules['hydra'] = None  # as if hydra-core were not installed\n"
            f"try:\n    import {module}\nexcept ImportError as exc:\n    print(type(exc).__name__, exc)\n"
        )
        assert proc.stdout.strip() == "MissingExtraError hydra is not installed: it comes with pip install 'cdar[cli]'"


def test_viz_without_the_viz_extra_is_a_one_line_error_that_writes_nothing(tmp_path):
    out = tmp_path / "out"
    proc = _python(
        "import sys; sys.modules['matplotlib'] = None  # as if matplotlib were not installed\n"
        f"sys.argv = ['cdar-run', 'viz=true', 'hydra.run.dir={out}']\n"
        "from cdar.run import main\nmain()\n",
        cwd=tmp_path,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == "error: matplotlib is not installed: it comes with pip install 'cdar[viz]'"
    assert not list(out.glob("*.json")) and not (out / "result.parquet").exists()
