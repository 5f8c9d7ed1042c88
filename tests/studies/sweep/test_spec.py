"""Sweep specs: every mistake is one line naming the file and the key; the designs (grid, Latin hypercube,
random) have the properties that define them; metric expressions evaluate like the numpy they stand for."""
from __future__ import annotations

import statistics
from pathlib import Path

import numpy as np
import pytest

from dcsim.studies.sweep.expressions import Expression
from dcsim.studies.sweep.spec import SpecError, load_spec

ROOT = Path(__file__).resolve().parents[3]
RIG = str(ROOT / "models/test_rig_dc.yaml")
CYCLE = str(ROOT / "cycles/test_rig_sine.yaml")


def spec(**kw):
    base = {"model": RIG, "cycles": [CYCLE], "parameters": {"load.m": {"values": ["800 kg", "1.5 t"]}},
            "metrics": ["E_loss_J"]}
    base.update(kw)
    return base


def test_every_mistake_is_one_line_with_file_and_key(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(f"model: {RIG}\ncycles: [nowhere.yaml]\nmethod: lhs\nsamples: 0\nsize: 3\n"
                    "parameters:\n  load.m: {range: [800 kg, 1500 kg], count: 3}\n"
                    "  acc.V0: {distribution: gamma, low: 1 L}\n"
                    "metrics: [E_loss_J, {peak: max(cyl.pA) + os.system(1)}, {f: 'sum(cyl.pA)'}]\n"
                    "tolerances: {rtol: -1}\n")
    with pytest.raises(SpecError) as err:
        load_spec(path)
    lines = str(err.value).splitlines()
    assert all(line.startswith(f"{path}: ") for line in lines), lines
    text = "\n".join(lines)
    for key in ("size: unknown key", "cycles[0]: nowhere.yaml: file not found", "samples: method lhs",
                "parameters.load.m.count: only for method grid", "parameters.acc.V0.distribution: 'gamma'",
                "metrics.f:", "tolerances.rtol: expected a positive number"):
        assert key in text, key
    assert len(lines) == 8  # os.system is a call it refuses too: metrics.peak


def test_names_the_model_does_not_have_are_refused_before_any_run(tmp_path):
    import dcsim

    bad = spec(parameters={"load.mass": {"values": ["800 kg"]}, "pump.V_max": {"values": ["20 bar"]}},
               metrics=["E_loss_J", {"p": "max(cyl.pAA)"}])
    with pytest.raises(SpecError) as err:
        dcsim.sweep(bad, out=tmp_path / "x", progress=False)
    text = str(err.value)
    assert "parameters.load.mass: no parameter 'load.mass' in " in text and "(did you mean 'load.m'?)" in text
    assert "metrics.p: no variable 'cyl.pAA' in the model (did you mean 'cyl.pA'" in text
    assert "parameters.pump.V_max: unit 'bar' is not convertible" in text
    assert not (tmp_path / "x").exists()


def test_grid_is_the_full_factorial_in_the_specs_units():
    s = load_spec(spec(parameters={"load.m": {"values": ["800 kg", "1.5 t"]},
                                   "p": {"range": ["24 cm3/rev", "36 cm3/rev"], "count": 3,
                                         "set": ["pump.V_max", "ctrl.V_max"]}}))
    design = s.design()
    assert [d["load.m"] for d in design] == [800, 800, 800, 1500, 1500, 1500]  # 1.5 t in the first value's unit
    assert [d["p"] for d in design] == [24, 30, 36] * 2
    assert s.parameters[1].names == ("pump.V_max", "ctrl.V_max") and s.parameters[1].unit == "cm3/rev"


def test_latin_hypercube_has_one_sample_per_stratum_and_is_reproducible():
    raw = spec(method="lhs", samples=50, seed=3, parameters={
        "load.m": {"range": ["500 kg", "1500 kg"]},
        "lp.p": {"distribution": "normal", "mean": "20 bar", "std": "1 bar"}})
    design = load_spec(raw).design()
    m = np.array([d["load.m"] for d in design])
    strata = np.floor((m - 500) / 1000 * 50).astype(int)
    assert sorted(strata) == list(range(50))  # each 20 kg stratum exactly once
    p = np.array([d["lp.p"] for d in design])
    u = np.array([statistics.NormalDist(20, 1).cdf(v) for v in p])
    assert sorted(np.floor(u * 50).astype(int)) == list(range(50))  # strata of equal probability
    assert load_spec(raw).design() == design  # same seed, same points
    assert load_spec({**raw, "seed": 4}).design() != design
    rnd = load_spec({**raw, "method": "random", "samples": 4000}).design()
    assert np.mean([d["lp.p"] for d in rnd]) == pytest.approx(20, abs=0.1)
    assert np.std([d["lp.p"] for d in rnd]) == pytest.approx(1, rel=0.05)


def test_expressions_evaluate_like_numpy():
    t = np.linspace(0, 2, 201)
    x = np.sin(np.pi * t)
    series = {"cyl.rod.x": x, "E_in_J": 4.0}
    value = Expression("integral(cyl.rod.x ** 2) / E_in_J + max(abs(cyl.rod.x)) - final(t)").evaluate(
        series.__getitem__, t)
    assert value == pytest.approx(np.trapezoid(x ** 2, t) / 4.0 + 1.0 - 2.0, rel=1e-12)
    # rms of a sine over whole half-periods: 1/sqrt(2), up to the end points' weight on 201 samples
    assert Expression("rms(cyl.rod.x)").evaluate(series.__getitem__, t) == pytest.approx(np.sqrt(100 / 201),
                                                                                         rel=1e-12)
    with pytest.raises(ValueError, match="time series"):
        Expression("cyl.rod.x * 2").evaluate(series.__getitem__, t)
    with pytest.raises(ValueError, match="not a function of one argument"):
        Expression("__import__('os')")
    with pytest.raises(ValueError, match="not allowed"):
        Expression("cyl.rod.x[0]")


@pytest.mark.parametrize("change, expected", [
    ({"t_end": "-2 s"}, "sweep spec: t_end: -2 s: expected a positive time"),  # every point failed on it
    ({"parameters": {"load.m": {"range": ["800 kg", "1500 kg"], "count": 100_000_000}}},
     "sweep spec: parameters: 100,000,000 points, more than the 100,000 a sweep runs"),  # was a MemoryError
    ({"method": "lhs", "samples": 200_000}, "sweep spec: parameters: 200,000 points, more than the 100,000"),
])
def test_a_sweep_too_large_or_with_a_negative_end_is_refused_at_once(change, expected):
    with pytest.raises(SpecError) as err:
        load_spec(spec(**change))
    assert any(line.startswith(expected) for line in str(err.value).splitlines()), str(err.value)


def test_a_scheduler_address_that_is_no_address_names_where_it_came_from(monkeypatch):
    from dcsim.foundations.parallel import SCHEDULER_ENV, scheduler_address

    assert scheduler_address("tls://[::1]:8786") == "tls://[::1]:8786"
    with pytest.raises(ValueError, match=r"^--scheduler notaurl: expected a scheduler address \[protocol://\]host:"):
        scheduler_address("notaurl")  # was dask's 'missing port number in address'
    monkeypatch.setenv(SCHEDULER_ENV, "tcp://host")
    with pytest.raises(ValueError, match=r"^\$DCSIM_SCHEDULER=tcp://host: expected"):
        scheduler_address()


@pytest.mark.parametrize("change, only", [
    ({"method": "gird", "parameters": {"load.m": {"range": ["800 kg", "1500 kg"], "count": 3}}},
     "sweep spec: method: 'gird' is not one of grid, lhs, random"),
    ({"metrics": ["E_los_J"], "plot": {"color": "E_loss_J"}}, "sweep spec: metrics.E_los_J: "),
])
def test_one_mistake_gives_one_line_not_its_consequences(change, only):
    with pytest.raises(SpecError) as err:
        load_spec(spec(**change))
    lines = str(err.value).splitlines()
    assert len(lines) == 1 and lines[0].startswith(only), lines
