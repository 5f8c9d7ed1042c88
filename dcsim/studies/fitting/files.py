"""The three fit commands (`dcsim fit pump | friction | check-valve`): CSV in, YAML + plot out, report back.

Each command reads a measurement CSV (dcsim.io.csvdata: '#' comment block, 'name [unit]' header), fits the
loss model, writes the YAML that models include (its header comment names the data file and the fit quality),
optionally writes a plot of data against fit, and returns a report dict:
    {model, data, n_points, n_params, R2: {quantity: value}, RMS: {quantity: SI value},
     worst: {quantity: {measured, fitted, error, point: {name: SI value}}}, units: {name: SI unit}}
format_report(report) renders it in engineering units for the CLI.

CSV columns (any unit of the right dimension; the units shown are what dcsim writes):
  pump (ISO 4409):  'eps [-]' or 'V [cm3/rev]', 'n [rpm]', 'dp [bar]', 'T [degC]', 'Q_S [L/min]', 'M_S [N*m]',
                    optional 'mode [-]'; comment line '# V_max: 10.5 cm3/rev' (required).
                    Q_S, M_S are the measured loss magnitudes (ideal minus effective flow when pumping, effective
                    minus ideal when motoring; likewise torque). Without 'mode', dp is the signed p_A - p_B.
                    With 'mode' (+1 pumping, -1 motoring) dp may be given as a magnitude: the signed value is
                    mode * |dp| * sign(eps) (sign(0) = +1).
  friction:         'v [m/s]' and either the raw columns 'F [kN]', 'm [kg]', 'xdd [m/s2]', 'pA [bar]', 'pB [bar]'
                    with comment lines '# A_K: 50.27 cm2' and '# alpha: 0.51' (F_R then follows from Eq. 3), or a
                    ready 'F_R [kN]' column (used only when the raw columns are absent).
  check valve (ISO 4411): 'Q [L/min]', 'dp [bar]' (magnitudes), 'direction [-]' (+1 normal A_E -> B_E,
                    -1 reverse B_E -> A_E), 'T [degC]'.
"""
from __future__ import annotations

import numpy as np

from dcsim.io.csvdata import DataError, convert, meta_value, read_csv
from dcsim.studies.fitting.check_valve import fit_check_valve, write_check_valve_yaml
from dcsim.studies.fitting.friction import fit_stribeck, friction_from_measurement, write_stribeck_yaml
from dcsim.studies.fitting.plots import plot_check_valve_fit, plot_friction_fit, plot_pump_fit, save_figure
from dcsim.studies.fitting.pump import fit_pump_map, write_pump_map_yaml

# display units of reports and plots: what a hydraulics engineer reads
_SHOW = {"m3/s": "L/min", "Pa": "bar", "rad/s": "rpm", "K": "degC", "N": "kN", "N*m": "N*m", "m/s": "m/s",
         "m3/rad": "cm3/rev", "1": ""}


def _show(value, si_unit, difference=False):
    unit = _SHOW.get(si_unit, si_unit)
    if not unit:
        return f"{value:.4g}"
    x = convert(value, si_unit, unit) - (convert(0.0, si_unit, unit) if difference else 0.0)
    return f"{float(x):.4g} {unit}"


def format_report(report: dict) -> str:
    units = report["units"]
    lines = [f"{report['model']}" + (f" fitted to {report['data']}" if "data" in report else "")
             + f": {report['n_points']} points, {report['n_params']} parameters"]
    for q in report["R2"]:
        w = report["worst"][q]
        at = ", ".join(f"{k} = {_show(v, units[k])}" for k, v in w["point"].items())
        lines.append(f"  {q}: R2 = {report['R2'][q]:.5f}, RMS = {_show(report['RMS'][q], units[q], True)}, "
                     f"worst error {_show(w['error'], units[q], True)} (measured {_show(w['measured'], units[q])}) "
                     f"at {at}")
    if "note" in report:
        lines.append(f"  note: {report['note']}")
    return "\n".join(lines)


def _in_file(path, func, *args, **kwargs):
    """Run a fit; its DataError gets the file name in front."""
    try:
        return func(*args, **kwargs)
    except DataError as exc:
        raise DataError(str(exc) if str(exc).startswith(str(path)) else f"{path}: {exc}") from exc


def _finish(report, csv_path, out_yaml, write, model, plot_png, plot, *plot_args):
    """Write the fitted model's YAML (`write(model, path, comment)`) and, with plot_png, its plot."""
    report["data"], report["yaml"] = str(csv_path), str(out_yaml)
    write(model, out_yaml, comment=f"Fitted by dcsim.studies.fitting from {csv_path}\n{format_report(report)}")
    if plot_png:
        save_figure(plot(*plot_args), plot_png)
        report["plot"] = str(plot_png)
    return report


# ---------------------------------------------------------------------------------------------------- pump
def fit_pump_file(csv_path, out_yaml, plot_png=None, orders=(3, 2, 2)) -> dict:
    d, comments = read_csv(csv_path, required={"n": "rad/s", "dp": "Pa", "T": "K", "Q_S": "m3/s", "M_S": "N*m"},
                           optional={"eps": "1", "V": "m3/rad", "mode": "1"})
    V_max = meta_value(comments, "V_max", "m3/rad", csv_path)
    if "eps" in d:
        eps = d["eps"]
    elif "V" in d:
        eps = d["V"] / V_max
    else:
        raise DataError(f"{csv_path}: missing column 'eps [-]' or 'V [cm3/rev]' (the displacement setting)")
    dp = d["dp"]
    if "mode" in d:
        if not np.all(np.isin(d["mode"], (-1.0, 1.0))):
            raise DataError(f"{csv_path}: column 'mode' must be +1 (pumping) or -1 (motoring)")
        dp = d["mode"] * np.abs(dp) * np.where(eps < 0, -1.0, 1.0)
    lmap, report = _in_file(csv_path, fit_pump_map, eps, d["n"], dp, d["T"], d["Q_S"], d["M_S"],
                            orders=orders, V_max=V_max, source=f"fitted to {csv_path}")
    return _finish(report, csv_path, out_yaml, write_pump_map_yaml, lmap, plot_png, plot_pump_fit,
                   lmap, eps, d["n"], dp, d["T"], d["Q_S"], d["M_S"])


# ---------------------------------------------------------------------------------------------------- friction
_RAW = {"F": "N", "m": "kg", "xdd": "m/s2", "pA": "Pa", "pB": "Pa"}


def fit_friction_file(csv_path, out_yaml, plot_png=None) -> dict:
    d, comments = read_csv(csv_path, required={"v": "m/s"}, optional={**_RAW, "F_R": "N"})
    if all(n in d for n in _RAW):
        A_K = meta_value(comments, "A_K", "m2", csv_path)
        alpha = meta_value(comments, "alpha", "1", csv_path)
        F_R = friction_from_measurement(d["F"], d["m"], d["xdd"], d["pA"], d["pB"], A_K, alpha)  # Eq. 3
    elif "F_R" in d:
        F_R = d["F_R"]
    else:
        missing = [n for n in _RAW if n not in d]
        raise DataError(f"{csv_path}: missing column(s) {', '.join(missing)} for Eq. 3 (or give 'F_R [kN]')")
    params, report = _in_file(csv_path, fit_stribeck, d["v"], F_R, source=f"fitted to {csv_path}")
    return _finish(report, csv_path, out_yaml, write_stribeck_yaml, params, plot_png, plot_friction_fit,
                   params, d["v"], F_R)


# ---------------------------------------------------------------------------------------------------- check valve
def fit_check_valve_file(csv_path, out_yaml, plot_png=None, p_open=None) -> dict:
    """p_open [Pa]: None fits the opening pressure, a number fixes it."""
    d, _ = read_csv(csv_path, required={"Q": "m3/s", "dp": "Pa", "direction": "1", "T": "K"})
    if not np.all(np.isin(d["direction"], (-1.0, 1.0))):
        raise DataError(f"{csv_path}: column 'direction' must be +1 (normal A_E -> B_E) or -1 (reverse)")
    curve, report = _in_file(csv_path, fit_check_valve, d["Q"], d["dp"], d["direction"], d["T"], p_open=p_open,
                             source=f"fitted to {csv_path}")
    return _finish(report, csv_path, out_yaml, write_check_valve_yaml, curve, plot_png,
                   plot_check_valve_fit, curve, d)
