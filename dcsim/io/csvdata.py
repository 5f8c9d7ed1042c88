"""Measurement CSV files, and how well a fitted model reproduces them.

File layout (what dcsim writes and reads)::

    # SYNTHETIC data ...            <- leading '#' lines: free text, returned as `comments`
    # A_K: 50.27 cm2                <- '# key: value unit' lines double as metadata, see meta_value()
    v [m/s],F [kN],pA [bar]         <- header: comma separated 'name [unit]'; no brackets = dimensionless
    0.01,12.5,40.2
    ...

Any unit of the right dimension is accepted (pint via dcsim.io.units), values are returned in SI. An empty cell
is a missing value (NaN). Only the requested columns are parsed, so extra columns (even text) are allowed.
Every problem raises DataError naming the file, the column and what was expected.

The helpers shared by the three loss-model fits (pump map, friction, check valve) live here too: grouping points by
temperature, fit quality against measured columns (R^2, RMS, worst point with its operating values) and writing
the fitted parameter YAML under a comment header that names its data.
"""
from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import yaml

from dcsim.foundations.textfile import read_text
from dcsim.foundations.units import UnitError, display_unit, offset_aware_to_si, parse_header, same_dimension, to_si

# rows x columns read at most: a 10 ms record of 20 columns over 80 minutes; held as Python strings while parsed,
# that many cells take about 0.6 GB, so a larger (or hostile) file is refused before it is split
MAX_CELLS = 10_000_000
MAX_COLUMNS = 1000  # a data logger's export has tens to hundreds of channels


class DataError(ValueError):
    """Bad measurement data: the message names the file, the column and what was expected."""


def listing(names, limit: int = 12) -> str:
    """'a, b, c' of column names, the first `limit` and how many more (a file may have thousands)."""
    names = list(names)
    more = f", ... ({len(names)} in all)" if len(names) > limit else ""
    return ", ".join(str(n)[:60] for n in names[:limit]) + more


def _linear_map(unit: str, si_unit: str) -> tuple[float, float]:
    """(scale, offset) with value_si = scale * value + offset; offsets only occur for temperatures."""
    offset = offset_aware_to_si(0.0, unit, si_unit)
    return offset_aware_to_si(1.0, unit, si_unit) - offset, offset


def convert(values, unit: str, to_unit: str):
    """Convert values (absolute, offsets included: 40 degC -> 313.15 K) from `unit` to `to_unit`."""
    scale, offset = _linear_map(unit, to_unit)
    return np.asarray(values, dtype=float) * scale + offset


def read_table(path: Path, example_header: str):
    """The raw table of a measurement CSV: (comment lines, [(name, unit)], [names], [(line number, cells)]).

    The one reader of the format: a `#` comment block, a header row of 'name [unit]' columns, rows of cells;
    a row with the wrong number of cells is an error naming its line."""
    text = read_text(path, DataError, what="data file")
    lines = text.splitlines()
    comments, n = [], 0
    while n < len(lines) and (lines[n].lstrip().startswith("#") or not lines[n].strip()):
        if lines[n].lstrip().startswith("#"):
            comments.append(lines[n].lstrip()[1:].removeprefix(" "))
        n += 1
    if n == len(lines):
        raise DataError(f"{path}: no header row after the comment block (expected e.g. '{example_header}')")
    cells = (len(lines) - n) * (lines[n].count(",") + 1)
    if cells > MAX_CELLS:
        raise DataError(f"{path}: {len(lines) - n - 1} rows x {lines[n].count(',') + 1} columns, more than the "
                        f"{MAX_CELLS:,} cells dcsim reads; keep the columns used, or fewer rows")
    raw = lines[n].split(",")
    if len(raw) == 1 and (";" in lines[n] or "\t" in lines[n]):  # a spreadsheet's export in a comma-decimal locale
        sep = "';'" if ";" in lines[n] else "tab"
        raise DataError(f"{path}: line {n + 1}: the header is separated by {sep}, not ','; save the file as "
                        f"comma-separated values with '.' decimals (e.g. '{example_header}')")
    if len(raw) > MAX_COLUMNS:
        raise DataError(f"{path}: {len(raw):,} columns in the header (line {n + 1}), more than the {MAX_COLUMNS:,} "
                        f"dcsim reads; keep the columns used")
    header = [parse_header(c) for c in raw]
    names = [h[0] for h in header]
    for col, (text, (name, _)) in enumerate(zip(raw, header), start=1):
        if not name or "[" in name or "]" in name:
            what = "has no name" if not name else f"'{text.strip()[:40]}' is not 'name [unit]'"
            raise DataError(f"{path}: line {n + 1}, column {col} of the header {what} (expected 'name [unit]', "
                            f"e.g. '{example_header.split(',')[0]}')")
    dup = sorted({c for c in names if names.count(c) > 1})
    if dup:
        raise DataError(f"{path}: column '{dup[0]}' appears more than once in the header (line {n + 1})")
    body = [(i + 1, line.split(",")) for i, line in enumerate(lines[n + 1:], start=n + 1) if line.strip()]
    for lineno, cells in body:
        if len(cells) != len(names):
            raise DataError(f"{path}: line {lineno} has {len(cells)} cells, the header has {len(names)} columns")
    return comments, header, names, body


def column_values(path, label: str, body, col: int) -> np.ndarray:
    """The numbers of one column of read_table's body; an empty cell is NaN, text is an error naming the line."""
    values = np.empty(len(body))
    for row, (lineno, cells) in enumerate(body):
        cell = cells[col].strip()
        try:
            values[row] = float(cell) if cell else np.nan
        except ValueError:
            raise DataError(f"{path}: {label}, line {lineno}: '{cell}' is not a number") from None
    return values


def read_csv(path, required: dict[str, str], optional: dict[str, str] | None = None):
    """Read a measurement CSV. Returns ({name: numpy array in SI}, comments).

    required / optional: {column name: SI unit}, e.g. {'dp': 'Pa'} matches a header 'dp [bar]'. Optional columns
    are returned only when present. Raises DataError for a missing file or column, a unit of the wrong dimension,
    a non-numeric cell (with its line number) and NaN / empty values (with their count and first line).
    """
    path = Path(path)
    optional = optional or {}
    comments, header, names, body = read_table(path, "dp [bar],Q [L/min]")
    if not body:
        raise DataError(f"{path}: header row but no data rows")

    out = {}
    for name, si_unit in {**required, **optional}.items():
        if name not in names:
            if name in required:
                raise DataError(f"{path}: missing column '{name}' (expected in {si_unit} or a compatible unit); "
                                f"available columns: {listing(names)}")
            continue
        col = names.index(name)
        unit = header[col][1]
        label = f"column '{name} [{unit}]'"
        if not same_dimension(unit, si_unit):
            raise DataError(f"{path}: {label} has a unit that is unknown or not convertible to {si_unit}")
        values = column_values(path, label, body, col)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise DataError(f"{path}: {label} has {bad.size} missing, NaN or infinite values (first at line "
                            f"{body[bad[0]][0]}: {body[bad[0]][1][col]!r})")
        try:
            out[name] = convert(values, unit, si_unit)
        except UnitError as exc:
            raise DataError(f"{path}: {label}: {exc}") from exc
    return out, "\n".join(comments)


def write_csv(path, columns: dict, display_units: dict | None = None, comments: str = "") -> None:
    """Write {name: (array in SI, SI unit)} as a measurement CSV.

    display_units: {name: unit} for the file (default: dcsim's display unit of the SI unit, e.g. Pa -> bar).
    comments: text written as the leading '#' block (one '# ' per line).
    """
    display_units = display_units or {}
    names = list(columns)
    cols, header = [], []
    for name in names:
        values, si_unit = columns[name]
        unit = display_units.get(name) or display_unit(si_unit)
        cols.append(convert(values, si_unit, unit))
        header.append(f"{name} [{unit}]" if unit not in ("1", "-", "") else f"{name} [-]")
    lengths = {len(c) for c in cols}
    if len(lengths) != 1:
        raise ValueError(f"columns of different lengths: { {n: len(c) for n, c in zip(names, cols)} }")
    rows = [",".join(f"{v:.6g}" for v in row) for row in zip(*cols)]
    text = "".join(f"# {line}".rstrip() + "\n" for line in comments.splitlines())
    Path(path).write_text(text + ",".join(header) + "\n" + "\n".join(rows) + "\n")


def write_yaml(path, doc: dict, comment: str = "") -> None:
    """A parameter YAML file, `comment` as its leading '#' block (e.g. which data file and fit produced it)."""
    head = "".join(f"# {line}".rstrip() + "\n" for line in comment.splitlines())
    Path(path).write_text(head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=120))


_META = re.compile(r"^\s*([A-Za-z_][\w.]*)\s*:\s*(.+?)\s*$")


def metadata(comments: str) -> dict[str, str]:
    """'key: value' lines of a comment block, e.g. {'A_K': '50.27 cm2'} (later lines win)."""
    return {m.group(1): m.group(2) for m in map(_META.match, comments.splitlines()) if m}


def meta_value(comments: str, key: str, si_unit: str, path=None) -> float:
    """A quantity from a '# key: value unit' comment line, in SI; DataError if absent or unreadable."""
    where = f"{path}: " if path else ""
    meta = metadata(comments)
    if key not in meta:
        raise DataError(f"{where}missing comment line '# {key}: <value> <unit>' (a quantity in {si_unit})")
    try:
        return to_si(meta[key], si_unit)
    except UnitError as exc:
        raise DataError(f"{where}comment line '{key}: {meta[key]}': {exc}") from exc


def group_by_temperature(T, temperatures=None, tol: float = 5.0):
    """(nominal temperatures [K], index of each point's nominal temperature).

    Nominal temperatures default to the means of the points within 0.5 K of each other; given ones are used as
    they are. Points further than `tol` [K] from every nominal temperature are a DataError.
    """
    T = np.asarray(T, float)
    if temperatures is None:
        keys = np.round(T * 2.0) / 2.0
        nominal = np.array([T[keys == k].mean() for k in np.unique(keys)])
    else:
        nominal = np.sort(np.asarray(temperatures, float))
    idx = np.argmin(np.abs(T[:, None] - nominal[None, :]), axis=1)
    far = np.abs(T - nominal[idx]) > tol
    if np.any(far):
        raise DataError(f"{far.sum()} points are more than {tol} K from every nominal temperature "
                        f"{[round(t - 273.15, 2) for t in nominal]} degC (first: {T[far][0] - 273.15:.2f} degC)")
    return nominal, idx


def fit_quality(measured, fitted, points: dict) -> dict:
    """R^2, RMS and worst point of a fit; `points` = {name: array} of the operating values to report (SI)."""
    measured, fitted = np.asarray(measured, float), np.asarray(fitted, float)
    err = fitted - measured
    ss_tot = float(np.sum((measured - measured.mean()) ** 2))
    i = int(np.argmax(np.abs(err)))
    return {
        "R2": 1.0 - float(np.sum(err ** 2)) / ss_tot if ss_tot > 0 else float("nan"),
        "RMS": float(np.sqrt(np.mean(err ** 2))),
        "worst": {"measured": float(measured[i]), "fitted": float(fitted[i]), "error": float(err[i]),
                  "point": {k: float(np.broadcast_to(v, measured.shape)[i]) for k, v in points.items()}},
    }


# ------------------------------------------------------------------------------------------------ outliers
# One bad reading (a spike, a wrong unit, a dropped digit) is tens of sigma off; Gaussian sensor noise passes 5
# sigma once in 1.7 million samples. So a point more than OUTLIER_SIGMAS robust sigmas from the fit (or from its
# local median in a record) is an outlier, and a data set with more than OUTLIER_SHARE of them is not fitted at all:
# that many is a model or data problem, not a few bad readings.
OUTLIER_SIGMAS = 5.0
OUTLIER_SHARE = 0.05


def robust_sigma(r, floor: float = 0.0) -> float:
    """Standard deviation of the bulk of `r` from its median absolute deviation (1.4826 MAD: exact for Gaussian
    noise, blind to a few wild values); never below `floor` (a noise-free synthetic set has MAD 0)."""
    r = np.asarray(r, float)
    return max(1.4826 * float(np.median(np.abs(r - np.median(r)))) if r.size else 0.0, floor)


def data_lines(path) -> np.ndarray:
    """The file line number of every data row read_csv returns, in order (to name rows in messages)."""
    return np.array([lineno for lineno, _ in read_table(Path(path), "dp [bar],Q [L/min]")[3]], dtype=int)


def local_spikes(y, sigma_floor: float, window: int = 11, k: float = OUTLIER_SIGMAS) -> np.ndarray:
    """Indices of isolated bad samples of a time series: a sample that (1) lies more than k sigmas from the median
    of the `window` samples around it (a Hampel filter, sigma the window's robust spread 1.4826 MAD but at least
    `sigma_floor`, the sensor noise) and (2) stands alone: its departure from the line through its two neighbours
    is more than k times the typical such departure nearby (at least the noise's) and more than twice the change
    between those neighbours. A spike passes both; a step, a kink, a fast ramp or a physical pressure peak inside
    a ringing transient fails (2), since its neighbours move with it or the curvature around it is as large."""
    y = np.asarray(y, float)
    if np.isfinite(y).sum() < window:
        return np.array([], dtype=int)
    half = window // 2
    padded = np.pad(y, half, mode="edge")
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # an all-NaN window (missing samples): no verdict there
        windows = np.lib.stride_tricks.sliding_window_view(padded, window)
        local = np.nanmedian(windows, axis=1)
        spread = 1.4826 * np.nanmedian(np.abs(windows - local[:, None]), axis=1)
        hampel = np.abs(y - local) > k * np.fmax(spread, sigma_floor)
        if not hampel.any():
            return np.array([], dtype=int)
        # departure from the neighbours' line, and its typical size around each sample (the sample itself and
        # its neighbours left out: a spike also shows, halved, in its neighbours' departures)
        d2 = np.zeros_like(y)
        d2[1:-1] = y[1:-1] - 0.5 * (y[:-2] + y[2:])
        swing = np.zeros_like(y)
        swing[1:-1] = 0.5 * np.abs(y[2:] - y[:-2])
        wide = 2 * window
        abs_d2 = np.pad(np.abs(d2), wide, mode="edge")
        around = np.lib.stride_tricks.sliding_window_view(abs_d2, 2 * wide + 1).copy()
        around[:, wide - 1: wide + 2] = np.nan
        typical = 1.4826 * np.nanmedian(around, axis=1)
        alone = (np.abs(d2) > k * np.fmax(typical, sigma_floor * np.sqrt(1.5))) & (np.abs(d2) > 2 * swing)
    return np.flatnonzero(hampel & alone)
