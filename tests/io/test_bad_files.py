"""Untrusted files: whatever a user's YAML or CSV holds (or is: a pipe, a device, a folder), reading it ends at once
with one line that names the file and what was wrong, never a hang, a full memory or a Python traceback."""
from __future__ import annotations

import os

import pytest

from dcsim.foundations.textfile import read_text
from dcsim.foundations.yamlfile import YamlFileError, load_yaml
from dcsim.io.csvdata import DataError, read_csv
from dcsim.io.measured import read_measured


def one_line(exc) -> str:
    text = str(exc.value)
    assert "\n" not in text and "Traceback" not in text and "<unicode string>" not in text
    return text


@pytest.mark.parametrize("make, expected", [
    (lambda p: os.mkfifo(p), "not a regular file"),  # reading a pipe blocks for ever
    (lambda p: p.mkdir(), "is a folder; expected a file"),
    (lambda p: None, "file not found"),
])
def test_what_is_not_a_regular_file_is_refused_without_reading(tmp_path, make, expected):
    path = tmp_path / "model.yaml"
    make(path)
    with pytest.raises(YamlFileError) as exc:
        load_yaml(path)
    assert one_line(exc).startswith(f"{path}: {expected}")
    with pytest.raises(DataError) as exc:  # the CSV reader: the same reader below it
        read_csv(path, {"dp": "Pa"})
    assert one_line(exc).startswith(f"{path}: {expected}")


def test_a_device_that_never_ends_is_refused():
    with pytest.raises(ValueError, match=r"^/dev/zero: not a regular file"):
        read_text("/dev/zero")


def test_a_file_larger_than_the_limit_is_refused_by_its_size(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as fh:
        fh.truncate(2**30)  # sparse: 1 GiB on paper, no disk used
    with pytest.raises(YamlFileError) as exc:
        load_yaml(path)
    assert one_line(exc) == f"{path}: 1024 MiB, larger than any YAML file dcsim reads (64 MiB at most); refused"


@pytest.mark.parametrize("data, expected", [
    (b"", "empty (no YAML content)"),
    (b"a: [1, 2\nb: {c\n", "not valid YAML at line 2, column 2: did not find expected ',' or ']'"),
    (b"name: x\x00y\n", "not valid YAML at line 1: character #x0000 is not allowed"),
    (b"a: " + b"[" * 5000 + b"]" * 5000 + b"\n", "not valid YAML at line 1, column 1003: exceeded maximum nesting"),
    (b"ok: 1\nname: caf\xe9\n", "not a UTF-8 text file (line 2, byte 15"),
])
def test_bad_yaml_text_is_one_line_with_the_line(tmp_path, data, expected):
    path = tmp_path / "cycle.yaml"
    path.write_bytes(data)
    with pytest.raises(YamlFileError) as exc:
        load_yaml(path)
    assert one_line(exc).startswith(f"{path}: {expected}")


def test_a_byte_order_mark_is_not_part_of_the_first_column(tmp_path):
    path = tmp_path / "excel.csv"  # a spreadsheet's "CSV UTF-8" starts with one
    path.write_bytes("\ufeffdp [bar],Q [L/min]\n100,20\n".encode("utf-8"))
    data, _ = read_csv(path, {"dp": "Pa", "Q": "m3/s"})
    assert data["dp"][0] == pytest.approx(100e5)


@pytest.mark.parametrize("header, expected", [
    ("dp [bar],dp [psi]", "column 'dp' appears more than once in the header (line 2)"),
    ("dp [bar], [L/min]", "line 2, column 2 of the header has no name"),
    ("dp [bar,Q [L/min]", "line 2, column 1 of the header 'dp [bar' is not 'name [unit]'"),
    ("dp [bar];Q [L/min]", "line 2: the header is separated by ';', not ','"),
])
def test_csv_header_faults_name_the_column(tmp_path, header, expected):
    path = tmp_path / "map.csv"
    path.write_text(f"# a map\n{header}\n100,20\n")
    with pytest.raises(DataError) as exc:
        read_csv(path, {"dp": "Pa"})
    assert one_line(exc).startswith(f"{path}: {expected}")


def test_a_csv_with_more_cells_than_the_limit_is_refused_before_it_is_split(tmp_path, monkeypatch):
    import dcsim.io.csvdata as csvdata

    monkeypatch.setattr(csvdata, "MAX_CELLS", 1000)
    path = tmp_path / "wide.csv"
    path.write_text(",".join(f"c{i} [bar]" for i in range(600)) + "\n" + ",".join("1" for _ in range(600)) + "\n")
    with pytest.raises(DataError) as exc:
        read_csv(path, {"c0": "Pa"})
    assert one_line(exc).startswith(f"{path}: 1 rows x 600 columns, more than the 1,000 cells")


def test_a_csv_with_more_columns_than_the_limit_is_refused(tmp_path):
    path = tmp_path / "wide.csv"  # 200 000 columns: every name compared with every other made diagnose hang
    path.write_text(",".join(f"c{i} [bar]" for i in range(200_000)) + "\n" + ",".join("1" * 200_000) + "\n")
    with pytest.raises(DataError) as exc:
        read_measured(path, warn=False)
    assert one_line(exc) == (f"{path}: 200,000 columns in the header (line 1), more than the 1,000 dcsim reads; "
                             f"keep the columns used")


@pytest.mark.parametrize("noise, expected", [
    ("-0.02 mm", "measurements.load.x.noise: -0.02 mm: expected the sensor's standard deviation, a positive value"),
    ("0 mm", "measurements.load.x.noise: 0 mm: expected the sensor's standard deviation"),
    ("0.02 bar", "measurements.load.x.noise: unit 'bar' is not convertible"),
])
def test_a_given_noise_that_is_no_noise_names_the_sidecar(tmp_path, noise, expected):
    csv = record(tmp_path, f"measurements: {{load.x: {{noise: {noise}}}}}\n".encode())
    with pytest.raises(DataError) as exc:  # a negative one was silently replaced by 1 % of the range
        read_measured(csv, warn=False)
    assert one_line(exc).startswith(f"{tmp_path / 'rec.yaml'}: {expected}")


def record(tmp_path, sidecar_text=None):
    csv = tmp_path / "rec.csv"
    csv.write_text("time [s],load.x [mm]\n" + "".join(f"{i * 0.01:.2f},{i}\n" for i in range(10)))
    if sidecar_text is not None:
        (tmp_path / "rec.yaml").write_bytes(sidecar_text)
    return csv


@pytest.mark.parametrize("text, expected", [
    (b"inputs: [\n", "not valid YAML at line 2"),
    (b"measurements: {load.x: {noise: 1 mm}}\ncase: " + b"[" * 3000 + b"]" * 3000, "exceeded maximum nesting"),
    (b'a: &a ["x","x","x","x","x","x","x","x","x"]\n'
     + b"".join(f"{c}: &{c} [{','.join([f'*{p}'] * 9)}]\n".encode() for p, c in zip("abcdefgh", "bcdefghi")),
     "refused as an alias bomb"),
    (b"", "empty (no YAML content)"),
    (b"\xff\xfe", "not a UTF-8 text file"),
])
def test_a_sidecar_is_read_by_the_bounded_reader(tmp_path, text, expected):
    csv = record(tmp_path, text)
    with pytest.raises(DataError) as exc:
        read_measured(csv, warn=False)
    line = one_line(exc)
    assert line.startswith(f"{tmp_path / 'rec.yaml'}: ") and expected in line


def test_a_sidecar_the_user_named_must_exist(tmp_path):
    csv = record(tmp_path)
    with pytest.raises(DataError) as exc:
        read_measured(csv, sidecar=tmp_path / "typo.yaml", warn=False)
    assert one_line(exc) == f"{tmp_path / 'typo.yaml'}: sidecar not found (given for {csv})"


def test_polynomial_orders_beyond_the_data_are_refused_before_any_array_is_made(tmp_path):
    """orders 10000,10000,10000 stand for 1e12 coefficients: refused from the counts alone (it allocated
    gigabytes first at orders 50), naming the temperature, the points and the orders."""
    import shutil

    from dcsim.foundations.resources import shipped_root
    from dcsim.studies.fitting.files import fit_pump_file

    csv = tmp_path / "map.csv"
    shutil.copyfile(shipped_root() / "data" / "pump_map_10cc.csv", csv)
    with pytest.raises(DataError) as exc:
        fit_pump_file(csv, tmp_path / "fit.yaml", orders=(10_000, 10_000, 10_000))
    assert one_line(exc).startswith(f"{csv}: at T = 40.0 degC: 360 points for 1000300030001 coefficients of orders "
                                    f"(q, r, s) = (10000, 10000, 10000)")
