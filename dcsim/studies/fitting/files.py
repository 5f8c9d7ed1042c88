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

from dcsim.io.csvdata import DataError, convert, data_lines, meta_value, read_csv
from dcsim.studies.fitting.check_valve import fit_check_valve, write_check_valve_yaml
from dcsim.studies.fitting.friction import fit_stribeck, friction_from_measurement, write_stribeck_yaml
from dcsim.studies.fitting.plots import plot_check_valve_fit, plot_friction_fit, plot_pump_fit, save_figure
from dcsim.studies.fitting.pump import fit_pump_map, write_pump_map_yaml
from dcsim.studies.fitting.robust import fit_without_outliers, outlier_line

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
    if outlier_line(report):
        lines.append(outlier_line(report))
    if "note" in report:
        lines.append(f"  note: {report['note']}")
    return "\n".join(lines)


def _in_file(path, func, *args, **kwargs):
    """Run a fit; its DataError gets the file name in front."""
    try:
        return func(*args, **kwargs)
    except DataError as exc:
        raise DataError(str(exc) if str(exc).startswith(str(path)) else f"{path}: {exc}") from exc


def non_finite(obj, where="") -> list[str]:
    """The keys of a report whose numbers are NaN or inf (R2 of a constant signal excepted: it has no variance)."""
    if isinstance(obj, dict):
        return [k for key, v in obj.items() if key != "R2" for k in non_finite(v, f"{where}{key}.")]
    if isinstance(obj, (list, tuple)):
        return [k for i, v in enumerate(obj) for k in non_finite(v, f"{where}{i}.")]
    if isinstance(obj, (float, np.floating)) and not np.isfinite(obj):
        return [where.rstrip(".")]
    return []


def _finish(report, csv_path, out_yaml, write, model, plot_png, plot, *plot_args):
    """Write the fitted model's YAML (`write(model, path, comment)`) and, with plot_png, its plot."""
    report["data"], report["yaml"] = str(csv_path), str(out_yaml)
    bad = non_finite(report)
    if bad:  # an outlier or a degenerate data set: nothing that is not a number is ever written
        raise DataError(f"{csv_path}: the fit gave non-finite {', '.join(bad[:4])}; {out_yaml} not written "
                        f"(check the data for outliers or too few distinct operating points)")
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
    cols = (eps, d["n"], dp, d["T"], d["Q_S"], d["M_S"])

    def fit(keep):
        return _in_file(csv_path, fit_pump_map, *(c[keep] for c in cols), orders=orders, V_max=V_max,
                        source=f"fitted to {csv_path}")

    def residuals(lmap):
        every = np.ones(eps.size, bool)
        return [("Q_S", d["Q_S"] - lmap.flow_loss(eps, d["n"], dp, d["T"]), d["Q_S"], every),
                ("M_S", d["M_S"] - lmap.torque_loss(eps, d["n"], dp, d["T"]), d["M_S"], every)]

    lmap, report, keep = fit_without_outliers(fit, residuals, eps.size, data_lines(csv_path), csv_path)
    return _finish(report, csv_path, out_yaml, write_pump_map_yaml, lmap, plot_png, plot_pump_fit,
                   lmap, *(c[keep] for c in cols))


# ---------------------------------------------------------------------------------------------------- friction
V_MIN = 1e-3  # m/s: below it the friction force is anywhere in the breakaway band (fit_stribeck)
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
    v = d["v"]

    def fit(keep):
        return _in_file(csv_path, fit_stribeck, v[keep], F_R[keep], v_min=V_MIN, source=f"fitted to {csv_path}")

    def residuals(params):  # standstill points are not part of the fit (fit_stribeck leaves them out)
        return [("F_R", F_R - params.force_exact(v), F_R, np.abs(v) >= V_MIN)]

    params, report, keep = fit_without_outliers(fit, residuals, v.size, data_lines(csv_path), csv_path)
    return _finish(report, csv_path, out_yaml, write_stribeck_yaml, params, plot_png, plot_friction_fit,
                   params, v[keep], F_R[keep])


# ---------------------------------------------------------------------------------------------------- check valve
def fit_check_valve_file(csv_path, out_yaml, plot_png=None, p_open=None) -> dict:
    """p_open [Pa]: None fits the opening pressure, a number fixes it."""
    d, _ = read_csv(csv_path, required={"Q": "m3/s", "dp": "Pa", "direction": "1", "T": "K"})
    if not np.all(np.isin(d["direction"], (-1.0, 1.0))):
        raise DataError(f"{csv_path}: column 'direction' must be +1 (normal A_E -> B_E) or -1 (reverse)")
    def fit(keep):
        return _in_file(csv_path, fit_check_valve, d["Q"][keep], d["dp"][keep], d["direction"][keep],
                        d["T"][keep], p_open=p_open, source=f"fitted to {csv_path}")

    def residuals(curve):  # per direction; a closed valve (normal, Q <= 0) is not part of the fit
        Q, dp, T = np.abs(d["Q"]), np.abs(d["dp"]), d["T"]
        normal, reverse = (d["direction"] > 0) & (Q > 0), d["direction"] < 0
        model = np.zeros_like(dp)
        model[normal] = [curve.dp_normal(q, t) for q, t in zip(Q[normal], T[normal])]
        model[reverse] = [curve.dp_reverse(q, t) for q, t in zip(Q[reverse], T[reverse])]
        return [(name, dp - model, dp, sel) for name, sel in (("dp_normal", normal), ("dp_reverse", reverse))]

    curve, report, keep = fit_without_outliers(fit, residuals, d["Q"].size, data_lines(csv_path), csv_path)
    return _finish(report, csv_path, out_yaml, write_check_valve_yaml, curve, plot_png,
                   plot_check_valve_fit, curve, {k: v[keep] for k, v in d.items()})
