"""dcsim.sweep with a grid: the test rig's points on a local dask cluster give the numbers of sequential runs, keep a
failing point's error in its row, and show the physics (a heavier load needs a higher holding pressure)."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import dcsim
from dcsim.core.component import ModelError

RIG = "models/test_rig_dc.yaml"
CYCLE = "cycles/test_rig_sine.yaml"
T_END = 2.0  # the first 2 s of the sine: the rod lifts the load from rest
GRID = {"load.m": ["800 kg", "1500 kg"], "pump.V_max": ["28 cm3/rev", "36 cm3/rev"]}


def rod_stroke(sol) -> float:
    """A user metric: top-level, so that worker processes can import it. Stroke travelled [m]."""
    x = sol["cyl.rod.x"]
    return float(x[-1] - x[0])


def broken_metric(sol) -> float:
    return sol["no.such_variable"]


METRICS = {"rod_stroke": rod_stroke, "mean:cyl.pA": "mean:cyl.pA", "p_max_bar": "p_max_bar",
           "x_end_mm": lambda sol: 1e3 * sol["cyl.rod.x"][-1]}  # a lambda travels to the workers (cloudpickle)


@pytest.fixture(scope="module")
def parallel(cluster_address):
    """The grid on two dask worker processes (the shared warm cluster; the embedded LocalCluster that
    processes=2 starts is tested by test_a_script_without_main_guard_can_sweep)."""
    return dcsim.sweep(RIG, CYCLE, GRID, metrics=METRICS, progress=False, t_end=T_END, scheduler=cluster_address)


def test_grid_order_and_values(parallel):
    assert [r["point"] for r in parallel] == [0, 1, 2, 3]
    assert all(r["error"] is None for r in parallel), [r["error"] for r in parallel]
    masses = [r["load.m"] for r in parallel]
    sizes = [r["pump.V_max"] * 2 * math.pi * 1e6 for r in parallel]  # SI m3/rad -> cm3/rev
    assert masses == pytest.approx([800, 800, 1500, 1500])
    assert sizes == pytest.approx([28, 36, 28, 36])
    assert parallel.params == ["load.m", "pump.V_max"]
    assert parallel.units["load.m"] == "kg" and parallel.units["mean:cyl.pA"] == "Pa"


def test_parallel_equals_sequential(parallel):
    model = dcsim.load_model(RIG)
    for row in parallel:
        model.set("load.m", row["load.m"])
        model.set("pump.V_max", row["pump.V_max"])
        sol = model.simulate(CYCLE, t_end=T_END)
        led = sol.ledger()
        assert row["E_in_J"] == pytest.approx(led["in_total"], rel=1e-9)
        assert row["E_out_J"] == pytest.approx(led["out_total"], rel=1e-9)
        assert row["loss_check_valves_J"] == pytest.approx(led["losses"]["check_valves"], rel=1e-9)
        assert row["mean:cyl.pA"] == pytest.approx(float(np.mean(sol["cyl.pA"])), rel=1e-9)
        assert row["rod_stroke"] == pytest.approx(rod_stroke(sol), rel=1e-9)
        assert row["x_end_mm"] == pytest.approx(1e3 * sol["cyl.rod.x"][-1], rel=1e-9)
        # p_max_bar: the highest node pressure; on this rig the cylinder's A side while it lifts
        assert row["p_max_bar"] == pytest.approx(max(sol["cyl.pA"].max(), sol["cyl.pB"].max()) / 1e5, rel=1e-9)
        assert abs(row["closure_rel"]) < 1e-6


def test_in_process_equals_parallel(parallel):
    here = dcsim.sweep(RIG, CYCLE, GRID, metrics=METRICS, processes=1, progress=False, t_end=T_END)
    for a, b in zip(here, parallel):
        for key in ("E_in_J", "E_out_J", "E_loss_J", "mean:cyl.pA", "rod_stroke"):
            assert a[key] == pytest.approx(b[key], rel=1e-9), key


def test_heavier_load_needs_higher_pressure_and_more_work(parallel):
    by = {(round(r["load.m"]), round(r["pump.V_max"] * 2e6 * math.pi)): r for r in parallel}
    for size in (28, 36):
        light, heavy = by[(800, size)], by[(1500, size)]
        # holding pressure p_A ~ (m g + p_B A_B) / A_A: 1500 kg needs about 14 bar more than 800 kg on 50 cm2
        dp_bar = (heavy["mean:cyl.pA"] - light["mean:cyl.pA"]) / 1e5
        assert dp_bar == pytest.approx(700 * 9.81 / (np.pi / 4 * 0.08 ** 2) / 1e5, rel=0.1)
        # the same stroke against a heavier load: more rod work, about in proportion to the mass
        assert heavy["rod_stroke"] == pytest.approx(light["rod_stroke"], rel=0.02)
        assert heavy["E_out_J"] / light["E_out_J"] == pytest.approx(1500 / 800, rel=0.05)


def test_failing_point_is_kept_in_its_row():
    rows = dcsim.sweep(RIG, CYCLE, {"load.m": ["1000 kg", "12 bar"]}, metrics=[broken_metric], processes=1,
                       progress=False, t_end=0.5)
    good, bad = rows
    assert "ModelError" in bad["error"] and "not convertible to 'kg'" in bad["error"]
    assert "E_in_J" not in bad and bad["status"] == "failed" and good["status"] == "ok"
    assert good["E_in_J"] > 0  # the other point ran
    assert "metric broken_metric" in good["error"] and math.isnan(good["broken_metric"])
    assert rows.errors == [good, bad]


def test_zip_mode_and_linked_parameters(tmp_path):
    rows = dcsim.sweep(RIG, CYCLE, {("pump.V_max", "ctrl.V_max"): ["24 cm3/rev", "32 cm3/rev"],
                                    "load.m": ["900 kg", "1100 kg"]},
                       mode="zip", processes=1, progress=False, t_end=0.5)
    assert len(rows) == 2 and all(r["error"] is None for r in rows)
    assert rows.linked["pump.V_max"] == ("pump.V_max", "ctrl.V_max")
    path = rows.to_csv(tmp_path / "sweep.csv")
    with open(path) as fh:
        table = list(csv.reader(fh))
    head = table[0]
    assert "pump.V_max [cm3/rev]" in head and "load.m [kg]" in head and "E_in [kJ]" in head
    assert float(table[2][head.index("pump.V_max [cm3/rev]")]) == pytest.approx(32.0)
    assert "<table>" in rows._repr_html_()


def test_mistakes_are_reported_before_any_run():
    with pytest.raises(ValueError, match="zip"):
        dcsim.sweep(RIG, CYCLE, {"load.m": [1, 2], "pump.V_max": [1]}, mode="zip")
    with pytest.raises(ValueError, match="not allowed"):
        dcsim.sweep(RIG, CYCLE, {"load.m": [900]}, metrics={"x": "max(cyl.pA) if 1 else 0"})
    with pytest.raises(ValueError, match="reduction"):
        dcsim.sweep(RIG, CYCLE, {"load.m": [900]}, metrics=["biggest:cyl.pA"])
    with pytest.raises(ValueError, match="empty"):
        dcsim.sweep(RIG, CYCLE, {})


def test_a_script_without_main_guard_can_sweep(tmp_path):
    """The embedded LocalCluster (processes=2): its spawned workers do not re-run the calling script (no
    `if __name__ == '__main__':` needed), and a metric function defined in the script still reaches them."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    script = tmp_path / "sweep_script.py"
    script.write_text("import dcsim\nprint('script body ran')\n"
                      "def stroke_mm(sol):\n    return 1e3 * (sol['cyl.rod.x'][-1] - sol['cyl.rod.x'][0])\n"
                      f"rows = dcsim.sweep({str(root / RIG)!r}, None, {{'load.m': ['800 kg', '1500 kg']}}, "
                      "metrics=[stroke_mm], processes=2, progress=False, t_end=0.3)\n"
                      "print('errors', [r['error'] for r in rows])\n"
                      "print('strokes', [r['stroke_mm'] > 0 for r in rows])\n")
    done = subprocess.run([sys.executable, str(script)], cwd=root, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("script body ran") == 1  # not again in the two workers
    assert "errors [None, None]" in done.stdout and "strokes [True, True]" in done.stdout


def test_options_set_on_the_model_reach_the_worker_processes(cluster_address):
    model = dcsim.load_model(RIG)
    model.set("pump.displacement", "first_order")  # an option: it changes the equations, not a parameter value
    rows = dcsim.sweep(model, CYCLE, {"load.m": ["800 kg", "1500 kg"]}, progress=False, t_end=T_END,
                       scheduler=cluster_address)
    ideal = dcsim.load_model(RIG)
    for row in rows:
        assert row["error"] is None, row["error"]
        model.set("load.m", row["load.m"])
        ideal.set("load.m", row["load.m"])
        with_lag = model.simulate(CYCLE, t_end=T_END).ledger()["in_total"]
        without = ideal.simulate(CYCLE, t_end=T_END).ledger()["in_total"]
        assert row["E_in_J"] == pytest.approx(with_lag, rel=1e-9)
        assert abs(with_lag - without) > 1e-6 * abs(without)  # the option does change the run
    with pytest.raises(ModelError, match=r"option 'displacement' = 'first_ordr' is not one of .*did you mean"):
        model.set("pump.displacement", "first_ordr")
