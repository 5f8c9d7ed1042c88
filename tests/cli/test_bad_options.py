"""Options out of range and outputs that would destroy a user's file: one line `error: ...` naming the option or
the file, exit code 2, before any work (no solver runs here)."""
from __future__ import annotations

import shutil

import pytest

from dcsim.cli import main
from dcsim.foundations.resources import shipped_root


def last_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err and "usage:" not in err, err
    return lines[0]


@pytest.mark.parametrize("argv, expected", [
    (["run", "test_rig_dc", "--rtol", "-1"], "error: dcsim run: argument --rtol: --rtol -1: expected a positive "),
    (["run", "test_rig_dc", "--atol", "inf"], "error: dcsim run: argument --atol: --atol inf: expected a positive "),
    (["compare", "--processes", "0"], "error: dcsim compare: argument --processes: --processes 0: expected a whole "
                                      "number >= 1"),
    (["diagnose", "m.yaml", "--data", "d.csv", "--max-effects", "-1"], "error: dcsim diagnose: argument "
                                                                      "--max-effects: --max-effects -1: expected"),
    (["diagnose", "m.yaml", "--data", "d.csv", "--workers", "two"], "error: dcsim diagnose: argument --workers: "
                                                                   "--workers two: expected a whole number"),
    (["sweep", "s.yaml", "--workers", "-2"], "error: dcsim sweep: argument --workers: --workers -2: expected"),
    (["fmu", "m.yaml", "--out", "m.fmu", "--tol", "-1"], "error: dcsim fmu: argument --tol: --tol -1: expected a "
                                                          "positive number"),
    (["fmu", "m.yaml", "--out", "m.fmu", "--t-end", "0"], "error: dcsim fmu: argument --t-end: --t-end 0: expected"),
    (["run", "test_rig_dc", "--cylce", "c.yaml"], "error: dcsim: unrecognized arguments: --cylce c.yaml"),
    (["fit", "pumps", "d.csv", "--out", "x.yaml"], "error: dcsim fit: argument kind: invalid choice: 'pumps'"),
    (["rn"], "error: unknown command 'rn' (did you mean 'run'?)"),
])
def test_an_option_out_of_range_is_one_line_naming_it(argv, expected, capsys):
    try:
        code = main(argv)  # an unknown command returns its code
    except SystemExit as stop:  # the parser exits
        code = stop.code
    assert code == 2
    assert last_line(capsys).startswith(expected)


def test_negative_sizing_weights_are_refused_before_any_sizing(tmp_path, capsys):
    assert main(["size", "sizing_rig", "--weights=-1,5", "--out", str(tmp_path / "never")]) == 2
    assert last_line(capsys) == "error: --weights -1,5: expected weights of 0 or more, in J per litre of accumulator"
    assert not (tmp_path / "never").exists()


def data_copy(tmp_path):
    csv = tmp_path / "pump_map.csv"
    shutil.copyfile(shipped_root() / "data" / "pump_map_10cc.csv", csv)
    return csv


def test_fit_never_writes_over_its_data_or_a_users_file(tmp_path, capsys):
    csv = data_copy(tmp_path)
    before = csv.read_bytes()
    assert main(["fit", "pump", str(csv), "--out", str(csv)]) == 2
    assert last_line(capsys) == f"error: --out {csv}: is the input {csv}; give another file name"
    model = tmp_path / "my_model.yaml"  # a file dcsim did not write: a model, a note
    model.write_text("name: mine\n")
    assert main(["fit", "pump", str(csv), "--out", str(model)]) == 2
    assert last_line(capsys) == (f"error: --out {model}: exists and was not written by dcsim; give a new file "
                                 f"name, or delete it first")
    picture = tmp_path / "photo.png"
    picture.write_bytes(b"\x89PNG\r\n\x1a\n not matplotlib's")
    assert main(["fit", "pump", str(csv), "--out", str(tmp_path / "fit.yaml"), "--plot", str(picture)]) == 2
    assert "error: --plot" in last_line(capsys)
    assert csv.read_bytes() == before and model.read_text() == "name: mine\n"
    assert picture.read_bytes().endswith(b"not matplotlib's")


def test_run_into_a_folder_of_the_users_files_is_refused_before_solving(tmp_path, capsys, monkeypatch):
    models = tmp_path / "models"
    models.mkdir()
    mine = models / "rig.yaml"
    shutil.copyfile(shipped_root() / "models" / "test_rig_dc.yaml", mine)
    text = mine.read_text().replace("../cycles/", str(shipped_root() / "cycles") + "/")
    mine.write_text(text)
    monkeypatch.setenv("DCSIM_COMPILE", "0")
    assert main(["run", str(mine), "--out", str(models), "--quiet"]) == 2
    line = last_line(capsys)
    assert line.startswith(f"error: --out {models}: {models} holds 1 file(s) dcsim did not write there ('rig.yaml')")
    assert mine.read_text() == text and sorted(p.name for p in models.iterdir()) == ["rig.yaml"]
