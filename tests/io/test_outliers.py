"""Outliers in fit data and in diagnosis records: detected by a robust criterion, the rows named (issue 13)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from dcsim.io.csvdata import DataError, data_lines, local_spikes, robust_sigma
from dcsim.studies.fitting import fit_check_valve_file, fit_friction_file, fit_pump_file

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"


def corrupt(src: Path, dst: Path, column_prefix: str, rows: dict) -> list[int]:
    """Copy a measurement CSV with some cells of one column replaced: {data row index: new cell}. Returns the
    file lines changed."""
    lines = src.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if line.strip() and not line.startswith("#"))
    col = [c.strip().split(" [")[0] for c in lines[head].split(",")].index(column_prefix)
    changed = []
    for row, cell in rows.items():
        i = head + 1 + row
        cells = lines[i].split(",")
        cells[col] = cell
        lines[i] = ",".join(cells)
        changed.append(i + 1)
    dst.write_text("\n".join(lines) + "\n")
    return changed


def numbers(path: Path) -> list[float]:
    """Every number of a fitted YAML (values with units), all must be finite."""
    out = []

    def walk(v):
        if isinstance(v, dict):
            for x in v.values():
                walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out.append(float(v))
        elif isinstance(v, str):
            try:
                out.append(float(v.split()[0]))
            except (ValueError, IndexError):
                pass
    walk(yaml.safe_load(path.read_text()))
    return out


def test_robust_sigma_ignores_wild_values_and_keeps_a_floor():
    rng = np.random.default_rng(1)
    r = rng.normal(0, 2.0, 2000)
    r[:5] = 1e30
    assert abs(robust_sigma(r) - 2.0) < 0.15
    assert robust_sigma(np.zeros(10), floor=0.5) == 0.5


def test_one_gross_outlier_in_friction_data_is_rejected_and_named(tmp_path):
    clean = fit_friction_file(DATA / "friction_cylinder_100kN.csv", tmp_path / "clean.yaml")
    bad_csv = tmp_path / "friction.csv"
    (line,) = corrupt(DATA / "friction_cylinder_100kN.csv", bad_csv, "F", {60: "-1e30"})  # a dropped exponent
    report = fit_friction_file(bad_csv, tmp_path / "fit.yaml")
    assert report["outliers"]["lines"] == [line] and report["n_points"] == clean["n_points"] - 1
    assert all(math.isfinite(x) for x in numbers(tmp_path / "fit.yaml"))
    fitted, ref = (yaml.safe_load((tmp_path / name).read_text()) for name in ("fit.yaml", "clean.yaml"))
    for key in ("F_C", "F_H", "f_v"):  # one point fewer of 200: the parameters barely move
        a, b = (float(d[key].split()[0]) for d in (fitted, ref))
        assert abs(a - b) < 0.05 * abs(b)
    assert f"line {line}" in (tmp_path / "fit.yaml").read_text()  # the YAML's header says what was left out


def test_a_moderate_outlier_in_pump_data_is_found_among_720_points(tmp_path):
    bad_csv = tmp_path / "pump.csv"
    lines = data_lines(DATA / "pump_map_10cc.csv")
    assert lines.size == 720
    text = (DATA / "pump_map_10cc.csv").read_text().splitlines()
    head = next(i for i, line in enumerate(text) if line.strip() and not line.startswith("#"))
    cells = text[head + 1 + 300].split(",")
    col = [c.strip().split(" [")[0] for c in text[head].split(",")].index("Q_S")
    cells[col] = repr(float(cells[col]) + 1.0)  # +1 L/min: about 35 times the fit's RMS of 0.028 L/min
    text[head + 1 + 300] = ",".join(cells)
    bad_csv.write_text("\n".join(text) + "\n")
    report = fit_pump_file(bad_csv, tmp_path / "fit.yaml")
    assert report["outliers"]["lines"] == [int(lines[300])]
    assert fit_pump_file(DATA / "pump_map_10cc.csv", tmp_path / "ref.yaml")["outliers"]["count"] == 0


def test_check_valve_outlier_rejected_and_too_many_refused(tmp_path):
    src = DATA / "check_valve_NG10.csv"
    one = tmp_path / "one.csv"
    (line,) = corrupt(src, one, "dp", {10: "80"})  # 80 bar on a curve of a few bar
    assert fit_check_valve_file(one, tmp_path / "one.yaml")["outliers"]["lines"] == [line]
    many = tmp_path / "many.csv"
    corrupt(src, many, "dp", {i: "80" for i in range(0, 60, 6)})  # 10 of 60 rows: a data problem, not strays
    with pytest.raises(DataError, match=r"many.csv: more than 3 of 60 rows \(5%\) lie more than 5 robust sigmas"):
        fit_check_valve_file(many, tmp_path / "many.yaml")
    assert not (tmp_path / "many.yaml").exists()


def test_local_spikes_find_a_spike_not_a_step_or_a_fast_ramp():
    t = np.arange(0, 10, 0.01)
    rng = np.random.default_rng(2)
    y = np.where(t < 5, 0.0, 1.0) + np.clip(t - 7, 0, None) * 50 + rng.normal(0, 0.01, t.size)
    assert local_spikes(y, 0.01, k=6).size == 0
    y[321] += 0.5  # 50 sigma
    assert list(local_spikes(y, 0.01, k=6)) == [321]


def test_a_spike_in_a_diagnosis_record_is_refused_with_its_line(tmp_path):
    from dcsim.io.measured import read_measured

    src = DATA / "diagnosis" / "record.csv"
    sidecar = (DATA / "diagnosis" / "record.yaml").read_text()
    (tmp_path / "record.yaml").write_text(sidecar.replace("../../models/", str(ROOT / "models") + "/"))
    read_measured(src, sidecar=DATA / "diagnosis" / "record.yaml", warn=False)  # the shipped record passes
    (line,) = corrupt(src, tmp_path / "record.csv", "cyl.pA", {400: "9.5"})  # one reading ~80 bar low
    with pytest.raises(DataError, match=rf"record.csv: column 'cyl.pA \[bar\]'.*line {line} \(9.5\)"):
        read_measured(tmp_path / "record.csv", sidecar=tmp_path / "record.yaml", warn=False)
