"""A recipe (parameters.json) is a file a user may edit or receive: each value of the wrong kind is one line
naming the file and the key, before any model is built or solved."""
from __future__ import annotations

import json

import pytest

from dcsim.core.component import ModelError
from dcsim.simulation import Recipe, Solver

GOOD = {"format": 1, "model": "models/test_rig_dc.yaml", "system": None, "cycle": None, "set": {},
        "solver": {"rtol": 1e-6}, "t_end": None, "dt": None, "x0": {}}


@pytest.mark.parametrize("change, expected", [
    ({"dt": 0}, "dt: 0: expected a positive time in s"),  # was a ZeroDivisionError
    ({"t_end": -1}, "t_end: -1: expected a positive time in s"),
    ({"set": [1, 2]}, "set: expected a mapping, got list"),  # was an AttributeError
    ({"model": 3}, "model: expected text, got int"),
    ({"solver": {"rtol": -1}}, "solver: Solver rtol=-1: expected a number between 0 and 1"),  # failed at t = 0
    ({"solver": {"rtol": "abc"}}, "solver: Solver rtol='abc': expected a number between 0 and 1"),
    ({"solver": {"chunk": 0}}, "solver: Solver chunk=0: expected a whole number >= 1"),
    ({"solver": {"inputs": "cubic"}}, "solver: Solver inputs='cubic': expected 'spline' or 'linear'"),
    ({"parameters": {"cyl.d_K": 0.08}}, "parameters: expected a mapping name -> {value, unit, source, ...}"),
])
def test_a_recipe_value_of_the_wrong_kind_names_the_file_and_key(tmp_path, change, expected):
    path = tmp_path / "parameters.json"
    path.write_text(json.dumps({**GOOD, **change}))
    with pytest.raises(ModelError) as exc:
        Recipe.read(path)
    assert str(exc.value).startswith(f"{path}: {expected}")


def test_a_recipe_that_is_no_json_or_too_deep_names_the_file(tmp_path):
    path = tmp_path / "parameters.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ModelError, match=r"parameters.json: (nested too deeply|not valid JSON)"):
        Recipe.read(path)


def test_solver_settings_are_checked_where_they_are_made():
    assert Solver(rtol=1e-7, chunk=50, max_step=0.0).rtol == 1e-7
    with pytest.raises(ValueError, match=r"Solver atol=inf: expected a number between 0 and 1"):
        Solver(atol=float("inf"))
    with pytest.raises(ValueError, match=r"Solver compile='yes': expected true or false"):
        Solver(compile="yes")
