"""Plots an engineer reads: one panel per drive with physical names (no alias chains), each quantity once,
positions against their references, a Sankey whose labels leave the arrows alone, failed Pareto points marked."""
from __future__ import annotations

import numpy as np
import pytest

from dcsim.plots.drives import COMMON, group_by_drive, physical_label, reference_of
from dcsim.plots.sankey import plot_sankey
from dcsim.plots.sizing import plot_pareto
from dcsim.plots.standard import flow_names, plot_motion, pressure_names


def test_the_rig_is_one_drive_with_physical_names(rig_solution):
    groups = group_by_drive(rig_solution, flow_names(rig_solution))
    assert list(groups) == ["cyl"]
    labels = [label for label, _ in groups["cyl"]]
    assert "cylinder A (piston side)" in labels and "cylinder B (rod side)" in labels
    assert not any("=" in label or ".Q" in label for label in labels)  # no alias chains, no dotted names
    curves = [v for _, v in groups["cyl"]]
    for i, v in enumerate(curves):  # each quantity once: no curve repeats another (or its negative)
        for w in curves[:i]:
            assert min(np.max(np.abs(v - w)), np.max(np.abs(v + w))) > 1e-3 * np.max(np.abs(w))


def test_excavator_labels_per_drive_and_common_circuit():
    types = {"boom_left_cyl": "DifferentialCylinder", "boom_left_unit": "ServoPumpUnit",
             "boom_left_unit.pump": "ServoPump", "boom_left_unit.cv_a": "PilotCheckValve",
             "boom_left_unit.vol_b": "Volume", "boom_left_hose_a": "Line", "acc": "Accumulator",
             "boom_left_unit.charge_pump": "ChargePump"}
    assert physical_label("boom_left_unit.cv_a.A.Q", types, "boom_left")[0] == "check valve A"
    assert physical_label("boom_left_unit.pump.B.Q", types, "boom_left")[0] == "pump port B"
    assert physical_label("boom_left_cyl.pB", types, "boom_left")[0] == "cylinder B (rod side)"
    assert physical_label("boom_left_unit.vol_b.p", types, "boom_left")[0] == "pump side B"
    assert physical_label("boom_left_hose_a.A.Q", types, "boom_left")[0] == "hose A"
    assert physical_label("acc.A.Q", types, COMMON)[0] == "accumulator"
    # the cylinder's name wins over the hose's for the same flow
    assert physical_label("boom_left_cyl.A.Q", types, "boom_left")[1] < physical_label(
        "boom_left_hose_a.B.Q", types, "boom_left")[1]


class OpenLoopRun:
    """A run-like object: one cylinder under an LS spool, commanded at 0.1 m/s from 0.2 m."""

    class dae:
        u_names = ["boom_spool.v_ref"]

    def __init__(self):
        self.t = np.linspace(0.0, 2.0, 201)
        self.data = {"boom_spool.v_ref": np.full_like(self.t, 0.1), "boom_cyl.rod.x": 0.2 + 0.1 * self.t}

    def __getitem__(self, name):
        return self.data[name]


def test_an_open_loop_reference_is_the_integrated_velocity_command():
    run = OpenLoopRun()
    ref, how = reference_of(run, "boom", run["boom_cyl.rod.x"], single=False)
    assert how == "start + integral of v_ref"
    assert np.allclose(ref, 0.2 + 0.1 * run.t, atol=1e-12)  # analytic: x0 + v t


def test_motion_shows_position_against_reference_for_each_drive(rig_solution):
    fig = plot_motion(rig_solution)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 1
    labels = [line.get_label() for line in axes[0].get_lines()]
    assert labels[0] == "position" and labels[1].startswith("reference")
    assert "largest |error|" in axes[0].get_title()


def test_pressures_have_distinct_colours_and_the_legend_inside(rig_solution):
    from dcsim.plots.standard import plot_pressures

    fig = plot_pressures(rig_solution)
    for ax in (a for a in fig.axes if a.get_visible()):
        colours = [tuple(line.get_color()) if not isinstance(line.get_color(), str) else line.get_color()
                   for line in ax.get_lines()]
        assert len(set(colours)) == len(colours)
        legend = ax.get_legend()
        assert legend is not None and legend.get_bbox_to_anchor().bounds == ax.bbox.bounds  # inside the axes
    assert len(pressure_names(rig_solution)) >= 2


@pytest.fixture(scope="module")
def four_quadrant_run():
    from dcsim.api import load_model

    return load_model("models/test_rig_4q.yaml").simulate()


def test_sankey_labels_overlap_neither_the_arrows_nor_each_other(four_quadrant_run):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = plot_sankey(four_quadrant_run)
    ax = fig.axes[0]
    FigureCanvasAgg(fig).draw()  # the returned figure is detached from pyplot: give it a canvas to measure on
    renderer = fig.canvas.get_renderer()
    patch = ax.patches[0]
    boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_text()]
    assert len(boxes) >= 4
    for i, box in enumerate(boxes):
        assert not patch.get_path().intersects_bbox(box.transformed(ax.transData.inverted()), filled=True)
        assert not any(box.overlaps(other) for other in boxes[:i])


def test_pareto_marks_a_failed_point_instead_of_dropping_it():
    front = [{"success": True, "params": {"acc.V0": 2e-3}, "loss_J": 5e3, "weight_J_per_L": 100},
             {"success": False, "params": {"acc.V0": 6e-3}, "loss_J": 3e3, "weight_J_per_L": 1,
              "ipopt_status": "Maximum_Iterations_Exceeded"},
             {"success": False, "params": {}, "loss_J": None, "weight_J_per_L": 0.1,
              "ipopt_status": "Infeasible_Problem_Detected"}]
    fig = plot_pareto(front)
    ax = fig.axes[0]
    crosses = [line for line in ax.get_lines() if line.get_marker() == "x"]
    assert len(crosses) == 1 and list(crosses[0].get_xdata()) == [6.0]
    assert "1 of 3 weights solved" in ax.get_title()
    texts = " ".join(t.get_text() for t in fig.texts + ax.texts)
    assert "Maximum_Iterations_Exceeded" in texts and "Infeasible_Problem_Detected" in texts


def test_the_drive_panels_drawn_again_on_one_figure_give_the_files_of_separate_figures(rig_solution, tmp_path,
                                                                                       monkeypatch):
    """standard_plots draws pressures, flows and motion on one reused figure per panel count: each file must be,
    byte for byte, what its plot function writes on a figure of its own."""
    import matplotlib.pyplot as plt

    from dcsim.plots import standard

    made = []
    subplots = plt.subplots
    monkeypatch.setattr(standard.plt, "subplots", lambda *a, **k: made.append(1) or subplots(*a, **k))
    together = tmp_path / "together"
    together.mkdir()
    standard.standard_plots(rig_solution, together)
    figures_together = len(made)
    apart = tmp_path / "apart"
    apart.mkdir()
    for name, plot in (("pressures", standard.plot_pressures), ("flows", standard.plot_flows),
                       ("motion", standard.plot_motion), ("power", standard.plot_power_terms)):
        plot(rig_solution, path=apart / f"{name}.png")
        assert (together / f"{name}.png").read_bytes() == (apart / f"{name}.png").read_bytes(), name
    assert figures_together < len(made) - figures_together  # a figure was reused (the Sankey makes its own)
    assert not plt.get_fignums()  # and closed at the end
