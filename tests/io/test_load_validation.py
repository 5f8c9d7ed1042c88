"""Validation at load: non-finite and non-positive parameters, cycles with a NaN duration, sections of the wrong
type; each refused with the file and the key."""
import re

import pytest

from dcsim.components.hydraulic.basic import Volume
from dcsim.components.hydraulic.cylinder import DifferentialCylinder
from dcsim.core.component import ModelError
from dcsim.cycles.cycle import Cycle
from dcsim.io.model_yaml import merged_model_dict


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_parameters_are_refused_by_name(value):
    with pytest.raises(ModelError, match=r"Volume 'v': parameter 'p0' = .* is not a finite number"):
        Volume("v", V=1e-3, beta=1.4e9, p0=value)


def test_physics_that_needs_positive_values_refuses_zero():
    with pytest.raises(ModelError, match="'beta' = 0"):
        Volume("v", V=1e-3, beta=0)
    with pytest.raises(ModelError, match="parameter 'stroke' = 0 must be positive"):
        DifferentialCylinder("cyl", d_K=0.08, d_R=0.05, stroke=0)


def test_cycle_with_non_finite_duration(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("duration: .nan\ndt: 1 ms\nsignals: {}\n")
    with pytest.raises(ModelError, match=r"c.yaml: duration: nan is not a finite number"):
        Cycle.from_yaml(path)


@pytest.mark.parametrize("section, text", [("components", "components:\n  - pump\n"),
                                           ("connections", "connections: {a: b}\n"),
                                           ("design", "design: [1, 2]\n")])
def test_sections_of_the_wrong_type_name_the_section(tmp_path, section, text):
    path = tmp_path / "m.yaml"
    path.write_text("name: m\n" + text)
    with pytest.raises(ModelError, match=rf"m.yaml: {section}: expected a"):
        merged_model_dict(path)


def test_a_file_that_is_not_utf8_names_the_file(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: b\u00e4gger\n".encode("latin-1"))
    with pytest.raises(ModelError, match="latin1.yaml: not a UTF-8 text file"):
        merged_model_dict(path)


def model_file(tmp_path, old=None, new=None):
    """The shipped test rig's model file (with one edit), copied beside its cycle."""
    from dcsim.foundations.resources import shipped_root

    text = (shipped_root() / "models" / "test_rig_dc.yaml").read_text()
    if old is not None:
        assert old in text
        text = text.replace(old, new, 1)
    path = tmp_path / "rig.yaml"
    path.write_text(text.replace("../cycles/test_rig_sine.yaml", str(shipped_root() / "cycles" / "test_rig_sine.yaml")))
    return path


@pytest.mark.parametrize("old, new, expected", [
    ("rtol: 1e-6", "rtol: -1e-6", r"run.rtol: -1e-6: expected a number between 0 and 1"),  # failed at t = 0
    ("rtol: 1e-6", "rtol: abc", r"run.rtol: abc: expected a number between 0 and 1"),  # was a bare ValueError
    ("atol: 1e-6", "atol: true", r"run.atol: True: expected a number between 0 and 1"),
    ("atol: 1e-6", "atol: 1e-6, max_step: 3 bar", r"run.max_step: "),
    ("atol: 1e-6", "atol: 1e-6, steady_start: 'no'", r"run.steady_start: 'no': expected true or false"),
    ("atol: 1e-6", "atol: 1e-6, chunk: 0", r"run.chunk: 0: expected a whole number"),
    ("name: test_rig_dc", "name: [a, b]", r"name: expected text, got a list"),
    ("d_R: 56 mm", "d_R: 90 mm", r"components.cyl: DifferentialCylinder 'cyl': rod d_R = 90 mm is not smaller than "
                                 r"the bore d_K = 80 mm"),
    ("  lp: {type: PressureSource, p: 20 bar}", "  lp: {type: PressureSource, p: 20 bar}\n  lp: {type: Tank}",
     r"not valid YAML at line 15, column 3: key 'lp' appears twice in this mapping \(first at line 14\)"),
    ("  pump: {type: ServoPump, V_max: 28 cm3/rev}", "  pump: [ServoPump]",
     r"components.pump: expected a mapping with a 'type' key, e.g. \{type: Volume, V: 1 L\}, got a list"),
])
def test_model_file_faults_name_the_file_and_key(tmp_path, old, new, expected):
    from dcsim.api import Model

    path = model_file(tmp_path, old, new)
    with pytest.raises(ModelError) as exc:
        Model.load(path)
    line = str(exc.value)
    assert "\n" not in line and line.startswith(str(path))
    assert re.search(expected, line), line


def test_a_model_without_connections_says_so(tmp_path):
    from dcsim.api import Model

    path = model_file(tmp_path)
    text = path.read_text()
    path.write_text(text[:text.index("connections:")] + text[text.index("# default_inputs"):])
    with pytest.raises(ModelError, match=r"rig.yaml: connections: missing or empty; 11 components need their ports"):
        Model.load(path)


def test_a_rod_set_wider_than_its_bore_is_refused():
    cyl = DifferentialCylinder("cyl", d_K=0.08, d_R=0.05, stroke=0.5)
    with pytest.raises(ModelError, match="rod d_R = 100 mm is not smaller than the bore d_K = 80 mm"):
        cyl.set("d_R", "100 mm")
    assert cyl.value("d_R") == 0.05  # the refused value was not kept


def test_a_rod_wider_than_its_bore_through_set_is_refused_too(tmp_path):
    from dcsim.api import Model

    params = Model.load(model_file(tmp_path)).default_parameters()
    with pytest.raises(ModelError, match=r"cyl.d_R=100 mm: DifferentialCylinder 'cyl': rod d_R = 100 mm is not "
                                         r"smaller than the bore d_K = 80 mm"):
        params.update({"cyl.d_R": "100 mm"})
    params.update({"cyl.d_K": "110 mm"}).update({"cyl.d_R": "100 mm"})  # a wider bore first: both fine
    assert params["cyl.d_R"] == pytest.approx(0.1)
    params.update({"cyl.d_K": "60 mm", "cyl.d_R": "40 mm"})  # checked together, whatever their order
    assert (params["cyl.d_K"], params["cyl.d_R"]) == pytest.approx((0.06, 0.04))


@pytest.mark.parametrize("dt", ["1e-12 s", "1 us"])
def test_a_cycle_of_more_output_steps_than_memory_holds_is_refused(tmp_path, dt):
    path = tmp_path / "c.yaml"
    path.write_text(f"duration: 100 s\ndt: {dt}\nsignals: {{}}\n")  # was a MemoryError (1e14 samples)
    with pytest.raises(ModelError, match=r"c.yaml: duration / dt = 100 s / 1e-\d+ s = 1e\+\d+ output steps, more "
                                         r"than the 2,000,000"):
        Cycle.from_yaml(path)
