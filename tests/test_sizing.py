"""Sizing the low-pressure source by collocation of the simulator's own DAE."""
import math
import textwrap

import pytest

from dcsim.analysis.sizing import SizingError, size
from dcsim.api import load_model

SWING_MODEL = """
name: swing
components:
  src: {type: FlowSource}
  acc: {type: Accumulator, V0: 4 L, p0: 10 bar, kappa: 1.0, p_init: 16 bar}
connections:
  - [src.A, acc.A]
design:
  acc.V0: [0.2 L, 10 L]
sizing:
  line_pressure: acc.p
  accumulator: acc
  losses: []
  p_min: %(p_min)s bar
  p_max: %(p_max)s bar
  weights: [1000]
  mesh_dt: 20 ms
run: {steady_start: false}
"""

SWING_CYCLE = """
duration: 2 s
dt: 20 ms
signals:
  src.Q: {type: sine, amplitude: %(Q0)s m3/s, frequency: 1 Hz}
"""


def _swing(tmp_path, p_min=12.0, p_max=20.0, Q0=0.25e-3 * math.pi):
    (tmp_path / "m.yaml").write_text(textwrap.dedent(SWING_MODEL % {"p_min": p_min, "p_max": p_max}))
    (tmp_path / "c.yaml").write_text(textwrap.dedent(SWING_CYCLE % {"Q0": Q0}))
    return load_model(tmp_path / "m.yaml"), tmp_path / "c.yaml"


def test_smallest_accumulator_for_a_volume_swing_matches_the_polytropic_law(tmp_path):
    Q0, w = 0.25e-3 * math.pi, 2 * math.pi
    model, cycle = _swing(tmp_path, Q0=Q0)
    report = size(model, cycle, tmp_path / "out", progress=None)
    dV = 2 * Q0 / w  # volume swing of the sine flow: 0.5 L
    P0, Pmin, Pmax = (p * 1e5 + 101325.0 for p in (10.0, 12.0, 20.0))  # the gas law is in absolute pressure
    V0_exact = dV / (P0 * (1 / Pmin - 1 / Pmax))  # isothermal: P V_gas = P0 V0 at both ends of the swing
    assert report["accumulator_volume_l"] * 1e-3 == pytest.approx(V0_exact, rel=0.02)
    # the IDAS re-simulation of the optimum keeps the band (the band is active at both ends)
    assert report["within_bounds"]
    assert report["p_lp_min_bar"] == pytest.approx(12.0, abs=0.3)
    assert report["p_lp_max_bar"] == pytest.approx(20.0, abs=0.3)
    assert (tmp_path / "out" / "sizing.json").exists() and (tmp_path / "out" / "lp_pressure.png").exists()


def test_an_infeasible_band_names_the_binding_constraint(tmp_path):
    # the largest accumulator allowed (10 L) cannot hold a 0.5 L swing within 0.3 bar
    model, cycle = _swing(tmp_path, p_min=15.0, p_max=15.3)
    with pytest.raises(SizingError, match=r"low-pressure line (below|above) .* bar at t = .* s") as info:
        size(model, cycle, tmp_path / "out", progress=None)
    assert "acc.V0 at its upper bound" in str(info.value)


@pytest.mark.slow
def test_sized_rig_keeps_its_line_in_the_band_when_resimulated_with_idas(tmp_path):
    model = load_model("models/sizing_rig.yaml")
    report = size(model, None, tmp_path, weights=[100.0], progress=None)
    assert report["ipopt_status"] == "Solve_Succeeded"
    assert report["within_bounds"]
    assert report["collocation_vs_idas_line_rel"] < 0.01  # the line pressure, what the sizing is about
    # the optimum loses less in the charge pump and relief than the initial design does
    assert report["loss_J"] < report["initial_losses_J"]
