"""A cycle file must drive every model input, unless the model lists the input in run.default_inputs (issue 13)."""
from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from dcsim.api import load_model
from dcsim.core.component import ModelError
from dcsim.cycles.coverage import check_coverage, default_inputs
from dcsim.cycles.cycle import Cycle

ROOT = Path(__file__).resolve().parents[2]


def write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text))
    return path


def test_a_cycle_file_lacking_an_input_is_refused_with_file_and_names(tmp_path):
    cyc = Cycle.from_yaml(write(tmp_path / "ramp_only.yaml", """\
        duration: 1 s
        dt: 10 ms
        signals:
          a.u: {type: constant, value: 1}
        """))
    with pytest.raises(ModelError) as err:
        check_coverage(cyc, ["a.u", "b.F", "c.ref"], set(), "m.yaml")
    msg = str(err.value)
    assert "ramp_only.yaml" in msg and "b.F, c.ref" in msg and "run.default_inputs" in msg
    check_coverage(cyc, ["a.u", "b.F", "c.ref"], {"b.F", "c.ref"}, "m.yaml")  # allowed on purpose: accepted
    with pytest.raises(ModelError, match="no cycle given"):
        check_coverage(None, ["a.u"], set(), "m.yaml")


def test_default_inputs_are_checked_names_or_per_variant_lists():
    assert default_inputs({"default_inputs": ["load.F_ext"]}, None, ["load.F_ext", "ctrl.x_ref"], "m") == {"load.F_ext"}
    assert default_inputs({"default_inputs": {"ls": ["x.F"]}}, "ls", ["x.F"], "m") == {"x.F"}
    assert default_inputs({"default_inputs": {"ls": ["x.F"]}}, "dc", ["x.F"], "m") == set()
    with pytest.raises(ModelError, match=r"run.default_inputs: 'load.Fext' is not an input.*load.F_ext"):
        default_inputs({"default_inputs": ["load.Fext"]}, None, ["load.F_ext"], "m")
    with pytest.raises(ModelError, match="expected a list of model input names"):
        default_inputs({"default_inputs": [3]}, None, ["load.F_ext"], "m")


def test_a_model_refuses_a_partial_cycle_file_but_not_a_cycle_built_in_code(tmp_path):
    model = load_model(ROOT / "models" / "test_rig_4q.yaml")  # no default_inputs: every input must be driven
    partial = write(tmp_path / "no_force.yaml", """\
        duration: 0.05 s
        dt: 10 ms
        signals:
          ctrl.x_ref: 150 mm
          ctrl.v_ref: 0 m/s
        """)
    with pytest.raises(ModelError, match=r"no_force.yaml.*load.F_ext.*test_rig_4q.yaml"):
        model.simulate(partial, steady_start=False)
    assert model.default_inputs() == set()


def test_every_shipped_model_covers_its_own_cycle():
    """The shipped models that leave an input at 0 on purpose say so (run.default_inputs); the machine builder's
    task-space cycles drive every drive input."""
    for path in sorted((ROOT / "models").glob("*.yaml")):
        if path.stem.endswith("mechanics"):
            continue
        for system in (("dc", "ls") if path.stem == "excavator" else (None,)):
            model = load_model(path, system=system)
            cycle, dae = model.resolve_cycle(None), model.dae
            if model.machine is not None:
                cycle = model.machine.cycle_for(cycle, system, dict(zip(dae.u_names, (d.unit for d in dae.u))))
            check_coverage(cycle, dae.u_names, model.default_inputs(), model.source)
