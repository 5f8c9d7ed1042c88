"""The sizing: section of a model: each value of the wrong kind or range is one line naming the file and the key,
before any optimal control is set up (a band with p_min above p_max was accepted and reported as '30 .. 24.5 bar')."""
from __future__ import annotations

import copy

import pytest

from dcsim.api import Model
from dcsim.core.component import ModelError
from dcsim.foundations.resources import shipped_root
from dcsim.studies.sizing.setup import SizingSetup

RIG = shipped_root() / "models" / "sizing_rig.yaml"


@pytest.fixture(scope="module")
def rig():
    return Model.load(RIG)


@pytest.mark.parametrize("change, expected", [
    ({"p_min": "30 bar"}, "sizing: p_min = 30 bar is not below p_max = 24.5 bar"),
    ({"p_min": "15 mm"}, "sizing.p_min: unit 'mm' is not convertible to 'Pa'"),
    ({"weights": [-1]}, "sizing.weights: -1: expected a value of at least 0 J/L"),
    ({"weights": 100}, "sizing.weights: expected a list of weights in J per litre"),
    ({"mesh_dt": "0 ms"}, "sizing.mesh_dt: 0 ms: expected a value above 0 s"),
    ({"accumulator": "acx"}, "sizing.accumulator: no component 'acx' in the model (did you mean 'acc'?)"),
    ({"degree": 0}, "sizing.degree: 0: expected a whole number >= 1"),
    ({"compression_ratio_max": 0.5}, "sizing.compression_ratio_max: 0.5: expected a value above 1"),
])
def test_a_sizing_value_out_of_kind_or_range_names_the_key(rig, change, expected):
    model = copy.copy(rig)
    model.data = {**rig.data, "sizing": {**rig.data["sizing"], **change}}
    with pytest.raises(ModelError) as exc:
        SizingSetup.from_model(model)
    assert str(exc.value).startswith(f"{RIG}: {expected}")


def test_the_shipped_sizing_section_reads_as_written(rig):
    setup = SizingSetup.from_model(rig)
    assert (setup.p_min, setup.p_max) == (15e5, 24.5e5) and setup.weights == [0.0, 100.0, 1000.0]
    assert setup.mesh_dt == pytest.approx(0.05)


def test_design_bounds_upside_down_are_refused(tmp_path):
    text = RIG.read_text().replace("acc.V0: [0.2 L, 10 L]", "acc.V0: [10 L, 0.2 L]")
    path = tmp_path / "rig.yaml"
    path.write_text(text.replace("../cycles/", f"{shipped_root() / 'cycles'}/"))
    with pytest.raises(ModelError, match=r"rig.yaml: design.acc.V0: Accumulator 'acc': design bounds of 'V0' "
                                         r"\[10 L, 0.2 L\]: expected \[lower, upper\] with lower < upper"):
        Model.load(path)
