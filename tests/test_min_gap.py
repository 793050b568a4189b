"""``Instance.min_gap``: a typed field, carried in the file as ``meta.min_gap`` (cdar-instance/1 unchanged)."""

import pytest

from cdar import formats
from cdar.catalog import named_instances
from cdar.errors import InstanceError
from cdar.generators import random_instance, trlb_instance
from cdar.model import Instance, strip_reach


def _instance(**kw):
    return Instance(1.0, 0.6, 0.05, strip_reach(1.0, 0.5), [[0.2, 0.3]], [[0.8, 0.3]], **kw)


def test_min_gap_is_read_from_meta_and_zero_when_absent():
    assert _instance().min_gap == 0.0 and "min_gap" not in _instance().meta
    assert _instance(meta={"min_gap": 0.004}).min_gap == 0.004
    assert _instance(meta={"min_gap": None}).min_gap == 0.0
    assert isinstance(_instance(meta={"min_gap": 1}).min_gap, float)


def test_a_min_gap_given_to_the_instance_is_written_to_meta():
    inst = _instance(meta={"name": "x"}, min_gap=0.003)
    assert inst.min_gap == 0.003 and inst.meta == {"name": "x", "min_gap": 0.003}
    again = formats.instance_from_dict(formats.instance_to_dict(inst))
    assert again.min_gap == 0.003 and again.meta == inst.meta
    assert _instance(meta={"min_gap": 0.001}, min_gap=0.002).meta["min_gap"] == 0.002


def test_a_min_gap_that_is_not_a_number_is_bad_input():
    with pytest.raises(InstanceError, match="min_gap"):
        _instance(meta={"min_gap": "wide"})


@pytest.mark.parametrize("path", named_instances(), ids=lambda p: p.stem)
def test_named_instance_files_round_trip_byte_for_byte(path):
    inst = formats.load_instance(path)
    assert formats.json_bytes(formats.instance_to_dict(inst)) == path.read_bytes()


def test_generated_instances_keep_their_min_gap_in_meta():
    inst = random_instance(n=5, density=0.3, overlap=0.5, seed=2, min_gap=0.005)
    assert inst.min_gap == inst.meta["min_gap"] == 0.005
    assert trlb_instance(0.3, 10, 0).min_gap == 0.0
