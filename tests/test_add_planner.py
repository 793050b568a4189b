"""Adding a planner takes one module and one YAML file: a toy planner outside the package, run by cdar.run."""

import json
import sys
import textwrap

import pytest
from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException
from omegaconf.errors import OmegaConfBaseException

from cdar.config import register_configs
from cdar.planners.base import PLANNERS, get_planner
from cdar.run import CONF_DIR, run_job

MODULE = '''
from typing import Optional

from cdar.planners.base import Planner, register
from cdar.planners.greedy import GreedyPlanner


@register
class ToyPlanner(Planner):
    """The greedy baseline under another name, with two options of its own."""

    name = "toy"

    def __init__(self, time_limit: float = 300.0, max_nodes: Optional[int] = None, seed: int = 7, note: str = "code"):
        super().__init__(time_limit, max_nodes)
        self.seed, self.note = seed, note

    def _plan(self, instance, budget):
        outcome = GreedyPlanner(seed=self.seed)._plan(instance, budget)
        outcome.stats["note"] = self.note
        return outcome
'''

YAML = """
defaults:
  - base_toy

note: yaml
"""


@pytest.fixture
def toy(tmp_path, monkeypatch):
    """The toy module importable from a folder of its own, its YAML on Hydra's search path; both gone afterwards."""
    (tmp_path / "toy_planner.py").write_text(textwrap.dedent(MODULE))
    (tmp_path / "conf" / "planner").mkdir(parents=True)
    (tmp_path / "conf" / "planner" / "toy.yaml").write_text(YAML)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(PLANNERS, "_classes", dict(PLANNERS._classes))  # the registry forgets the toy afterwards
    monkeypatch.delitem(sys.modules, "toy_planner", raising=False)
    __import__("toy_planner")
    register_configs()
    return f"hydra.searchpath=[file://{tmp_path / 'conf'}]"


def _compose(*overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


def test_a_toy_planner_runs_through_cdar_run_with_its_constructor_defaults(toy, tmp_path):
    cfg = _compose(toy, "planner=toy", "instance.n=6", "instance.seed=2")
    row = run_job(cfg, tmp_path / "job")
    assert row["planner"] == "toy" and row["status"] == "success" and row["valid"]
    planner = json.loads(row["config"])["planner"]
    assert planner == {
        "_target_": "toy_planner.ToyPlanner",
        "time_limit": 300.0,
        "max_nodes": None,
        "seed": 7,
        "note": "yaml",
    }
    assert get_planner("toy").__module__ == "toy_planner"
    assert (tmp_path / "job" / "plan.json").is_file()


@pytest.mark.parametrize("override", ["planner.sed=1", "planner.seed=seven"])
def test_the_toy_planners_keys_and_types_are_checked_at_composition(toy, override):
    with pytest.raises((ConfigCompositionException, OmegaConfBaseException)):
        _compose(toy, "planner=toy", override)
