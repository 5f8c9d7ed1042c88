"""Measured records for `dcsim diagnose`: a time-series CSV plus a sidecar YAML (or a header block) that says which
columns are inputs to replay and which are measurements to compare, with each sensor's noise level.

CSV (the layout of dcsim.io.csvdata)::

    # free text; 'key: value' lines may carry the declarations (see below)
    time [s],ctrl.x_ref [mm],ctrl.v_ref [mm/s],load.F_ext [kN],load.x [mm],cyl.pA [bar],...
    0,100,0,30,100.004,89.61,...

Columns are named like the model's variables ('dotted.name [unit]'); any unit of the right dimension is accepted and
converted to SI. The first column is the time (`time` or `t`, any time unit).

Sidecar `<record>.yaml` next to `<record>.csv` (it wins over a header block)::

    model: ../../models/diagnosis_rig.yaml      # optional, informational
    inputs: [ctrl.x_ref, ctrl.v_ref, load.F_ext] # replayed as the model's inputs (a cycle of Samples)
    measurements:                                # compared with the simulation
      load.x: {noise: 0.02 mm}                   # noise: the sensor's standard deviation, any unit
      cyl.pA: {noise: 0.2 bar}
      pump.eps: {}                               # noise unknown: estimated from the record (with a warning)
    ignore: [operator_note]                      # columns deliberately not used (no warning)

Header block alternative (in the CSV's leading comment lines)::

    # inputs: ctrl.x_ref, ctrl.v_ref, load.F_ext
    # measurements: load.x, cyl.pA, cyl.pB
    # noise.load.x: 0.02 mm
    # noise.cyl.pA: 0.2 bar

Without either, columns that are model inputs are replayed and columns that are model variables are compared
(with estimated noise), and a warning says so.

Checks. Errors (DataError, naming the file, the column and the line): a missing file, no time column, time not
strictly increasing, a NaN / empty / non-numeric cell in the time or an input column, a declared column missing from
the file, a name the model does not have, a unit of the wrong dimension. NaN in a measurement column is an error too
unless `allow_missing=True`, which masks those samples and says how many. Warnings (returned in `warnings` and
issued with the warnings module, never silent): columns that are neither declared nor used, model inputs no column
gives (held at zero), gaps in the time grid, noise levels that had to be estimated.
"""
from __future__ import annotations

import sys
import warnings as _warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from dcsim.core.component import nearest
from dcsim.foundations.units import UnitError, display_unit, same_dimension, to_si
from dcsim.foundations.yamlfile import load_yaml
from dcsim.io.csvdata import DataError, column_values, convert, listing, local_spikes, metadata, read_table


class MeasuredDataWarning(UserWarning):
    """Something in a measured record that dcsim used with a caveat (it is also listed in `warnings`)."""


@dataclass
class MeasuredData:
    path: Path
    t: np.ndarray  # SI seconds, strictly increasing
    inputs: dict  # name -> SI array
    measurements: dict  # name -> SI array (NaN where missing and allow_missing)
    units: dict  # name -> SI unit
    file_units: dict  # name -> unit as written in the file
    noise: dict  # measurement name -> SI standard deviation
    noise_source: dict  # measurement name -> 'given' | 'estimated'
    comments: str = ""
    spec: dict = field(default_factory=dict)  # the sidecar / header declarations as read
    warnings: list = field(default_factory=list)
    sidecar: Path | None = None

    @property
    def names(self) -> list[str]:
        return list(self.measurements)

    @property
    def dt(self) -> float:
        return float(np.median(np.diff(self.t)))

    def uniform(self, rtol: float = 1e-6) -> bool:
        d = np.diff(self.t)
        return bool(np.all(np.abs(d - self.dt) <= rtol * max(self.dt, 1e-12) + 1e-9))

    def mask(self, name) -> np.ndarray:
        return np.isfinite(self.measurements[name])


def sidecar_path(csv_path) -> Path:
    """`record.yaml` for `record.csv` (never `record.truth.yaml`: the truth of synthetic data is not read)."""
    p = Path(csv_path)
    return p.with_suffix(".yaml")


def estimate_noise(t, y) -> float:
    """Standard deviation of white sensor noise from the record itself: robust (MAD) scale of the second
    differences, which removes a smooth signal and leaves sqrt(6) sigma of white noise."""
    y = np.asarray(y, float)
    y = y[np.isfinite(y)]
    if len(y) < 5:
        return float("nan")
    d2 = y[2:] - 2 * y[1:-1] + y[:-2]
    mad = np.median(np.abs(d2 - np.median(d2)))
    return float(1.4826 * mad / np.sqrt(6.0))


def _list(value, where):
    if value is None:
        return []
    if isinstance(value, str):
        return [v.strip() for v in value.split(",") if v.strip()]
    if isinstance(value, (list, tuple)):
        return [str(v) for v in value]
    raise DataError(f"{where}: expected a list of column names, got {type(value).__name__}")


def _read_spec(csv_path: Path, comments: str, sidecar) -> tuple[dict, Path | None]:
    """{'inputs': [...], 'measurements': {name: noise string or None}, 'ignore': [...], 'model': ...}."""
    path = Path(sidecar) if sidecar else sidecar_path(csv_path)
    if sidecar and not path.exists():  # a sidecar the user named is never silently replaced by guesses
        raise DataError(f"{path}: sidecar not found (given for {csv_path})")
    if path.exists() and path.resolve() != csv_path.resolve():
        raw = load_yaml(path, DataError)
        unknown = set(raw) - {"inputs", "measurements", "ignore", "model", "description", "notes"}
        if unknown:
            key = sorted(unknown)[0]
            raise DataError(f"{path}: unknown key '{key}'"
                            f"{nearest(key, ['inputs', 'measurements', 'ignore', 'model'])}; valid: inputs, "
                            f"measurements, ignore, model, description, notes")
        meas = raw.get("measurements") or {}
        if isinstance(meas, (list, str)):
            meas = {name: None for name in _list(meas, f"{path}: measurements")}
        if not isinstance(meas, dict):
            raise DataError(f"{path}: measurements: expected a mapping name -> {{noise: ...}} or a list")
        out = {}
        for name, entry in meas.items():
            if entry is None or entry == {}:
                out[name] = None
            elif isinstance(entry, dict):
                extra = set(entry) - {"noise", "unit", "doc"}
                if extra:
                    raise DataError(f"{path}: measurements.{name}: unknown key '{sorted(extra)[0]}'; valid: noise")
                out[name] = entry.get("noise")
            else:
                out[name] = entry  # a bare noise value
        spec = {"inputs": _list(raw.get("inputs"), f"{path}: inputs"), "measurements": out,
                "ignore": _list(raw.get("ignore"), f"{path}: ignore"), "model": raw.get("model"),
                "source": str(path)}
        return spec, path
    meta = metadata(comments)
    if "inputs" in meta or "measurements" in meta:
        meas = {name: meta.get(f"noise.{name}") for name in _list(meta.get("measurements"), f"{csv_path}: header")}
        return {"inputs": _list(meta.get("inputs"), f"{csv_path}: header"), "measurements": meas,
                "ignore": _list(meta.get("ignore"), f"{csv_path}: header"), "model": meta.get("model"),
                "source": f"{csv_path} (header block)"}, None
    return {}, None


def read_measured(path, model_units: dict | None = None, model_inputs=None, sidecar=None,
                  allow_missing: bool = False, warn: bool = True) -> MeasuredData:
    """Read a measured record. model_units: {variable name: SI unit} of the model (its inputs included);
    model_inputs: the model's input names. Without them only the file's own consistency is checked."""
    path = Path(path)
    comments, header, names, body = read_table(path, "time [s],name [unit],...")
    if len(body) < 3:
        raise DataError(f"{path}: {len(body)} data rows; a record needs at least 3")
    comment_text = "\n".join(comments)
    spec, side = _read_spec(path, comment_text, sidecar)
    rec = _Record(path, header, names, body, warn)
    tname, t = _time_column(rec)
    model_inputs = list(model_inputs or [])
    inputs, meas_spec = _classify_columns(rec, spec, tname, model_units, model_inputs)

    units, file_units, inp, meas = {}, {}, {}, {}
    for c in inputs:
        si = model_units[c] if model_units else _si_of(header[names.index(c)][1])
        inp[c], file_units[c] = rec.column(c, si)
        units[c] = si
    for c in meas_spec:
        si = model_units[c] if model_units else _si_of(header[names.index(c)][1])
        meas[c], file_units[c] = rec.column(c, si, kind="measurement", nan_ok=allow_missing)
        units[c] = si
    noise, source = _noise_levels(rec, t, meas, meas_spec, units, spec.get("source"))
    refuse_spikes(path, header, names, body, meas, noise, source)
    return MeasuredData(path, t, inp, meas, units, file_units, noise, source, comment_text, spec, rec.notes, side)


# A record compares ~1e4 samples: at 6 sigma Gaussian noise raises a false alarm in about one record of 10^4; a bad
# reading (a spike, a dropped digit) is tens of sigma off
SPIKE_SIGMAS = 6.0


def refuse_spikes(path, header, names, body, meas: dict, noise: dict, source: dict):
    """A sample far from the median of its neighbours (more than SPIKE_SIGMAS sensor sigmas, or of the local
    spread where the signal moves) is a bad reading, not dynamics: refused with its line, since the fits of the
    diagnosis would bend every parameter towards it."""
    for name, y in meas.items():
        bad = local_spikes(y, noise[name], k=SPIKE_SIGMAS)
        if bad.size:
            col = names.index(name)
            shown = ", ".join(f"line {body[i][0]} ({body[i][1][col].strip()})" for i in bad[:5])
            raise DataError(f"{path}: column '{name} [{header[col][1]}]': {bad.size} sample(s) more than "
                            f"{SPIKE_SIGMAS:g} sigmas (of the local spread, at least the {source[name]} sensor noise) "
                            f"from the median of their neighbours: {shown}{' ...' if bad.size > 5 else ''}; fix or "
                            f"empty those cells (an empty cell is left out with --allow-missing)")


def _warn_the_caller(msg: str):
    """Issue a MeasuredDataWarning attributed to the first caller outside this module (the caller of
    read_measured), however deep in here it was found."""
    frame, level = sys._getframe(0), 1
    while frame is not None and frame.f_globals.get("__name__") == __name__:
        frame, level = frame.f_back, level + 1
    _warnings.warn(msg, MeasuredDataWarning, stacklevel=level)


class _Record:
    """The table of one record being read, and the warnings said about it so far."""

    def __init__(self, path: Path, header, names, body, warn: bool):
        self.path, self.header, self.names, self.body, self.warn = path, header, names, body, warn
        self.notes: list[str] = []

    def warning(self, msg: str):
        self.notes.append(msg)
        if self.warn:
            _warn_the_caller(msg)

    def column(self, name, si_unit, kind="input", nan_ok=False):
        """(SI values, file unit) of one column; kind ('time', 'input', 'measurement') words the errors."""
        path, body = self.path, self.body
        col = self.names.index(name)
        unit = self.header[col][1]
        label = f"column '{name} [{unit}]'"
        if not same_dimension(unit, si_unit):
            raise DataError(f"{path}: {label} has a unit that is unknown or not convertible to {si_unit} "
                            f"(the model's unit of {name})")
        values = column_values(path, label, body, col)
        infinite = np.flatnonzero(np.isinf(values))
        if infinite.size:  # a sensor that read "inf" did not give a missing sample but a wrong one
            raise DataError(f"{path}: {label} has {infinite.size} infinite values (first at line "
                            f"{body[infinite[0]][0]}: {body[infinite[0]][1][col].strip()!r}); a missing sample "
                            f"is an empty cell or NaN")
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size and not nan_ok:
            raise DataError(f"{path}: {label} has {bad.size} missing, NaN or infinite values (first at line "
                            f"{body[bad[0]][0]})" + ("; pass allow_missing (--allow-missing) to leave those "
                                                       "samples out of the comparison" if kind == "measurement"
                                                       else ("" if kind == "time" else
                                                             ": an input must be complete to be replayed")))
        if bad.size:
            self.warning(f"{path}: {label}: {bad.size} missing or NaN samples (first at line {body[bad[0]][0]}) "
                         f"are left out of the comparison")
        try:
            return convert(values, unit, si_unit), unit
        except UnitError as exc:
            raise DataError(f"{path}: {label}: {exc}") from exc


def _time_column(rec: _Record):
    """(name, SI values) of the time column, which must increase strictly; gaps in the grid are a warning."""
    path, names, body = rec.path, rec.names, rec.body
    tname = next((c for c in ("time", "t") if c in names), None)
    if tname is None:
        raise DataError(f"{path}: no time column (expected a column 'time [s]'); columns: {listing(names)}")
    t, _ = rec.column(tname, "s", kind="time")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise DataError(f"{path}: column '{tname}': time must increase strictly, but line {body[i + 1][0]} has "
                        f"t = {t[i + 1]:.6g} s after t = {t[i]:.6g} s on line {body[i][0]}")
    med = float(np.median(dt))
    gaps = np.flatnonzero(dt > 1.5 * med)
    if gaps.size:
        where = ", ".join(f"{t[i]:.4g}-{t[i + 1]:.4g} s" for i in gaps[:5])
        rec.warning(f"{path}: column '{tname}': {gaps.size} gap(s) in the time grid (median step {med:.4g} s): "
                    f"{where}{' ...' if gaps.size > 5 else ''}; inputs are interpolated linearly across a gap and "
                    f"no residuals are computed inside it")
    return tname, t


def _classify_columns(rec: _Record, spec: dict, tname: str, model_units: dict | None, model_inputs: list):
    """(input names, {measurement name: noise as given or None}) from the declarations, else from the model."""
    path, names = rec.path, rec.names
    others = [c for c in names if c != tname]
    if spec:
        inputs = spec["inputs"]
        meas_spec = spec["measurements"]
        ignore = set(spec["ignore"])
        src = spec["source"]
        for c in inputs + list(meas_spec):
            if c not in names:
                raise DataError(f"{path}: declared column '{c}' ({src}) is not in the file{nearest(c, others)}; "
                                f"columns: {listing(others)}")
        both = set(inputs) & set(meas_spec)
        if both:
            raise DataError(f"{path}: column '{sorted(both)[0]}' is declared both as input and as measurement ({src})")
        for c in others:
            if c not in inputs and c not in meas_spec and c not in ignore:
                rec.warning(f"{path}: column '{c}' is neither an input nor a measurement in {src}: not used "
                            f"(list it under 'ignore' to silence this)")
    else:
        if model_units is None:
            raise DataError(f"{path}: no sidecar {sidecar_path(path).name} and no '# inputs:' / '# measurements:' "
                            f"header lines: say which columns are inputs and which are measurements")
        inputs = [c for c in others if c in model_inputs]
        meas_spec = {c: None for c in others if c in model_units and c not in model_inputs}
        for c in others:
            if c not in inputs and c not in meas_spec:
                rec.warning(f"{path}: column '{c}' is not a variable of the model{nearest(c, model_units)}: not used")
        rec.warning(f"{path}: no sidecar {sidecar_path(path).name} and no header declarations: replaying "
                    f"{', '.join(inputs) or 'no inputs'}, comparing {', '.join(meas_spec) or 'nothing'}")
    if model_units is not None:
        for c in inputs:
            if c not in model_inputs:
                raise DataError(f"{path}: column '{c}' is declared as an input but the model has no input '{c}'"
                                f"{nearest(c, model_inputs)}; model inputs: {', '.join(model_inputs)}")
        for c in meas_spec:
            if c not in model_units:
                raise DataError(f"{path}: column '{c}' is declared as a measurement but the model has no variable "
                                f"'{c}'{nearest(c, model_units)}")
        for c in model_inputs:
            if c not in inputs:
                rec.warning(f"{path}: the model input '{c}' is not among the replayed columns: it is held at 0")
    if not meas_spec:
        raise DataError(f"{path}: no measurement columns to compare")
    return inputs, meas_spec


def _noise_levels(rec: _Record, t, meas: dict, meas_spec: dict, units: dict, where=None):
    """({name: noise std (SI)}, {name: 'given' | 'estimated' | 'range/100'}) of every measurement; `where` names
    the declarations (the sidecar, or the CSV's header block) in the error of a given noise that is no noise."""
    path = rec.path
    where = where or path
    noise, source = {}, {}
    estimated = []
    for c, raw in meas_spec.items():
        if raw is None:
            noise[c] = estimate_noise(t, meas[c])
            source[c] = "estimated"
            estimated.append(c)
        else:
            try:
                noise[c] = to_si(raw, units[c]) if not isinstance(raw, (int, float)) else float(raw)
            except UnitError as exc:
                raise DataError(f"{where}: measurements.{c}.noise: {exc} (expected a value in {units[c]} or a "
                                f"compatible unit)") from None
            if isinstance(raw, bool) or not (np.isfinite(noise[c]) and noise[c] > 0):  # never replaced silently
                raise DataError(f"{where}: measurements.{c}.noise: {raw}: expected the sensor's standard deviation, "
                                f"a positive value in {units[c]} (or leave it out to estimate it from the record)")
            source[c] = "given"
        if not np.isfinite(noise[c]) or noise[c] <= 0:
            rng = float(np.nanmax(meas[c]) - np.nanmin(meas[c]))
            noise[c] = rng / 100.0 if rng > 0 else 1.0
            source[c] = "range/100"
            rec.warning(f"{path}: column '{c}': noise level could not be estimated (a flat or quantised signal); "
                        f"using 1 % of its range, {noise[c]:.3g} {units[c]}")
    if estimated:
        rec.warning(f"{path}: noise of {', '.join(estimated)} not given: estimated from the record's second "
                    f"differences (give 'noise' in the sidecar for a calibrated comparison)")
    return noise, source


def _si_of(unit: str) -> str:
    """The SI unit for a file unit when no model is given (only the common ones of dcsim)."""
    for si in ("Pa", "m", "m/s", "N", "N*m", "m3/s", "rad/s", "1", "s", "K", "W"):
        if same_dimension(unit, si):
            return si
    return unit


def write_measured(path, t, inputs: dict, measurements: dict, units: dict, noise: dict | None = None,
                   comments: str = "", display_units: dict | None = None, model: str | None = None,
                   sidecar: bool = True) -> tuple[Path, Path | None]:
    """Write a record: CSV (time, inputs, measurements in display units) and its sidecar YAML.

    inputs / measurements: {name: SI array}; units: {name: SI unit}; noise: {name: SI std}."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    display_units = display_units or {}
    cols, header = [np.asarray(t, float)], ["time [s]"]
    file_unit = {}
    for name, values in list(inputs.items()) + list(measurements.items()):
        si = units[name]
        unit = display_units.get(name) or display_unit(si)
        file_unit[name] = unit
        cols.append(convert(values, si, unit))
        header.append(f"{name} [{unit if unit not in ('1', '') else '-'}]")
    rows = [",".join(_fmt(v) for v in row) for row in zip(*cols)]
    text = "".join(f"# {line}".rstrip() + "\n" for line in comments.splitlines())
    path.write_text(text + ",".join(header) + "\n" + "\n".join(rows) + "\n")
    side = None
    if sidecar:
        side = sidecar_path(path)
        meas = {}
        for name in measurements:
            if noise and name in noise and noise[name] is not None:
                unit = file_unit[name]
                value = float(convert(noise[name], units[name], unit)) if unit not in ("1", "-") else noise[name]
                meas[name] = {"noise": f"{value:.4g} {unit}" if unit not in ("1", "-", "") else float(f"{value:.4g}")}
            else:
                meas[name] = {}
        doc = {}
        if model:
            doc["model"] = model
        doc["inputs"] = list(inputs)
        doc["measurements"] = meas
        head = (f"# Which columns of {path.name} are replayed as model inputs and which are measurements to compare,\n"
                f"# with each sensor's noise (standard deviation). Read by dcsim diagnose.\n")
        side.write_text(head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=120))
    return path, side


def _fmt(v: float) -> str:
    if v == 0 or not np.isfinite(v):
        return "0" if v == 0 else ""
    return f"{v:.7g}"


__all__ = ["MeasuredData", "MeasuredDataWarning", "read_measured", "write_measured", "estimate_noise",
           "sidecar_path", "DataError"]
