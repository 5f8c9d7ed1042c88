"""Find any parameter: an unknown --set name gets the nearest of all names, ignoring case, and the message says
it came from --set (not from the model file)."""
from __future__ import annotations

import pytest

from dcsim.api import load_model
from dcsim.cli import main
from dcsim.core.component import ModelError, nearest

RIG = "models/test_rig_dc.yaml"


def test_nearest_ignores_case_and_keeps_the_real_spelling():
    assert nearest("d_k", ["d_K", "d_R"]) == " (did you mean 'd_K'?)"
    assert nearest("V_MAX", ["V_max", "n"]) == " (did you mean 'V_max'?)"
    assert nearest("zzz", ["d_K"]) == ""


@pytest.mark.parametrize("key, meant", [("cyl.d_k", "cyl.d_K"), ("cy.d_K", "cyl.d_K"), ("pump.v_max", "pump.V_max"),
                                        ("d_k", "cyl.d_K"), ("fluid.betta", "fluid.beta")])
def test_an_unknown_set_name_on_a_component_model(key, meant):
    with pytest.raises(ModelError) as err:
        load_model(RIG, {key: "90 mm"})
    text = str(err.value)
    assert text.startswith(f"--set {key}: ")  # blames the option, not a key of the file
    assert f"(did you mean '{meant}'?)" in text
    assert "components." not in text


def test_a_bad_set_value_names_the_option_and_the_unit():
    with pytest.raises(ModelError, match=r"^--set cyl.d_K=abc: expected a value in m"):
        load_model(RIG, {"cyl.d_K": "abc"})


def test_a_good_set_value_is_what_the_model_uses():
    assert load_model(RIG, {"cyl.d_K": "90 mm", "fluid.beta": "1.2e9 Pa"}).get("cyl.d_K") == pytest.approx(0.09)


def test_model_set_suggests_from_every_name():
    model = load_model(RIG)
    with pytest.raises(ModelError, match=r"did you mean 'cyl.d_K'"):
        model.set("CYL.D_K", "90 mm")
    assert "cyl.d_K" in model.settable_names() and "pump.V_max" in model.settable_names()


def test_a_machine_level_name_from_the_cli(capsys):
    """The issue's first experiment: --set payload.mass on the excavator gets a payload parameter suggested."""
    assert main(["run", "models/excavator.yaml", "--set", "payload.mass=1500 kg", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: --set payload.mass: no parameter 'payload.mass'")
    assert "did you mean '" in err and "payload" in err.split("did you mean")[1]
    assert len(err.splitlines()) == 1
