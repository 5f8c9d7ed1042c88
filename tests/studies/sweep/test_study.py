"""A spec sweep into a folder: its rows equal sequential runs bit for bit (on dask workers and read back from
results.csv), a failing point is a failed row with its reason, and a rerun into the same folder resumes."""
from __future__ import annotations

import csv
from pathlib import Path

import pytest

import dcsim
from dcsim.studies.sweep.store import ResumeError

ROOT = Path(__file__).resolve().parents[3]
RIG = str(ROOT / "models/test_rig_dc.yaml")
CYCLE = str(ROOT / "cycles/test_rig_sine.yaml")
METRICS = ["E_loss_J", "E_in_J", "E_out_J", "V_S_ml", "p_max_bar", "p_lp_min_bar", "closure_rel",
           {"p_A_mean_bar": "mean(cyl.pA) / 1e5"}]


def spec(masses, t_end="1 s"):
    return {"model": RIG, "cycles": [CYCLE], "t_end": t_end, "metrics": METRICS,
            "parameters": {"load.m": {"values": masses}, "pump.V_max": {"values": ["28 cm3/rev", "36 cm3/rev"]}}}


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def sequential(masses_kg, sizes_cm3, t_end=1.0):
    """The same points run one after the other in this process, as a user would by hand."""
    model = dcsim.load_model(RIG)
    out = {}
    for m in masses_kg:
        for v in sizes_cm3:
            model.set("load.m", f"{m} kg")
            model.set("pump.V_max", f"{v} cm3/rev")
            sol = model.simulate(CYCLE, t_end=t_end)
            led = sol.ledger()
            out[(m, v)] = {"E_loss_J": led["loss_total"], "E_in_J": led["in_total"], "E_out_J": led["out_total"],
                           "closure_rel": led["closure_rel"], "p_A_mean_bar": float(sol["cyl.pA"].mean()) / 1e5}
    return out


def test_a_local_sweep_equals_the_sequential_runs_bit_for_bit(tmp_path, cluster_address):
    rows = dcsim.sweep(spec(["800 kg", "1500 kg"]), out=tmp_path, scheduler=cluster_address, progress=False)
    ref = sequential([800, 1500], [28, 36])
    table = read_csv(tmp_path / "results.csv")
    assert len(rows) == len(table) == 4
    for row, line in zip(rows, sorted(table, key=lambda r: int(r["point"]))):
        assert row["status"] == line["status"] == "ok", row["error"]
        want = ref[(row["load.m [kg]"], row["pump.V_max [cm3/rev]"])]
        for key, value in want.items():
            assert row[key] == value, key  # bit for bit, not approximately
            assert float(line[key]) == value, key  # and so is what results.csv holds
        assert row["p_lp_min_bar"] == 20.0  # the rig's low-pressure source is a constant 20 bar
        assert row["p_max_bar"] >= row["p_A_mean_bar"]
        assert float(line["wall_s"]) > 0 and line["cycle"] == "test_rig_sine"
    info = rows.info
    assert info["counts"] == {"points": 4, "cycles": 1, "rows": 4, "ok": 4, "failed": 0, "resumed": 0,
                              "run_now": 4}
    assert info["status"] == "finished" and info["spec"]["t_end"] == "1 s"
    assert (tmp_path / "sweep.json").exists() and (tmp_path / "design_space.png").stat().st_size > 1000


def test_a_rerun_resumes_and_a_failed_point_keeps_its_reason(tmp_path):
    raw = spec(["800 kg", "-5 kg"], t_end="0.3 s")  # a negative mass is refused by the model: a failed row
    first = dcsim.sweep(raw, out=tmp_path, processes=1, progress=False)
    failed = [r for r in first if r["status"] == "failed"]
    assert len(failed) == 2 and all("load" in r["error"] and "m" in r["error"] for r in failed), failed
    # lose the last two rows as a crash would (one of them half written), then run again
    path = tmp_path / "results.csv"
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:3]) + lines[3][: len(lines[3]) // 2])
    kept = {(int(r["point"]), r["cycle"]) for r in read_csv(path)[:2]}
    again = dcsim.sweep(raw, out=tmp_path, processes=1, progress=False)
    assert again.info["counts"]["resumed"] == 2 and again.info["counts"]["run_now"] == 2
    assert len(read_csv(path)) == 4 and {(r["point"], r["cycle"]) for r in again} >= kept
    for a, b in zip(first, again):
        assert (a["status"], a["E_loss_J"] if a["status"] == "ok" else a["error"]) == \
            (b["status"], b["E_loss_J"] if b["status"] == "ok" else b["error"])
    # a third run has nothing left to do; another spec into the same folder is refused
    assert dcsim.sweep(raw, out=tmp_path, processes=1, progress=False).info["counts"]["run_now"] == 0
    with pytest.raises(ResumeError, match="another sweep"):
        dcsim.sweep(spec(["900 kg"], t_end="0.3 s"), out=tmp_path, processes=1, progress=False)
