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

from dcsim.plots import use_headless_backend

use_headless_backend()  # Agg for the CLI, the inline backend left alone in Jupyter
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dcsim.io.csvdata import DataError, convert, meta_value, read_csv  # noqa: E402
from dcsim.losses.check_valve import fit_check_valve  # noqa: E402
from dcsim.losses.friction import fit_stribeck, friction_from_measurement, stribeck, stribeck_smooth  # noqa: E402
from dcsim.losses.pump_map import fit_pump_map  # noqa: E402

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


def _finish(report, csv_path, out_yaml, model, plot_png, plot, *plot_args):
    report["data"], report["yaml"] = str(csv_path), str(out_yaml)
    model.to_yaml(out_yaml, comment=f"Fitted by dcsim.losses.fitting from {csv_path}\n{format_report(report)}")
    if plot_png:
        fig = plot(*plot_args)
        fig.savefig(plot_png, dpi=100)
        plt.close(fig)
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
    return _finish(report, csv_path, out_yaml, lmap, plot_png, _plot_pump, lmap, eps, d["n"], dp, d["T"],
                   d["Q_S"], d["M_S"])


def _plot_pump(lmap, eps, omega, dp, T, Q_S, M_S):
    """Paper Fig. 3 analogue: losses vs displacement at the top speed, per temperature, plus a parity plot."""
    temps = lmap.temperatures
    fig, axes = plt.subplots(2, len(temps) + 1, figsize=(4.3 * (len(temps) + 1), 7.2), squeeze=False)
    w_top = omega.max()
    levels = np.unique(np.round(np.abs(dp[np.isclose(omega, w_top)]), -4))
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, len(levels)))
    e_line = np.linspace(-1.0, 1.0, 401)
    V_cc = lmap.V_max * convert(1.0, "m3/rad", "cm3/rev")
    rows = ((lmap.flow_loss, Q_S, "m3/s", "L/min", "volumetric loss Q_S"),
            (lmap.torque_loss, M_S, "N*m", "N*m", "torque loss M_S"))
    for r, (model, meas, si, unit, title) in enumerate(rows):
        k = convert(1.0, si, unit)
        for c, T_m in enumerate(temps):
            ax = axes[r, c]
            for level, color in zip(levels, colors):
                for sign, style in ((1.0, "-"), (-1.0, "--")):
                    ax.plot(e_line * V_cc, k * model(e_line, w_top, sign * level, T_m), style, color=color, lw=1.2)
                    pts = np.isclose(omega, w_top) & (np.abs(T - T_m) < 2.5) & np.isclose(dp, sign * level, atol=5e4)
                    mark = "o" if sign > 0 else "^"
                    ax.plot(eps[pts] * V_cc, k * meas[pts], mark, color=color, ms=4)
                    ax.plot(-eps[pts] * V_cc, k * meas[pts], mark, color=color, ms=4, mfc="none", alpha=0.5)
                ax.plot([], [], "-", color=color, label=f"|dp| = {convert(level, 'Pa', 'bar'):.0f} bar")
            ax.set_title(f"{title}, {convert(w_top, 'rad/s', 'rpm'):.0f} rpm, {convert(T_m, 'K', 'degC'):.0f} degC",
                         fontsize=9)
            ax.set_xlabel("displacement V_i [cm3/rev]")
            ax.set_ylabel(f"{title.split()[-1]} [{unit}]")
            ax.axvline(0.0, color="0.7", lw=0.6)
            ax.grid(alpha=0.3)
        ax = axes[r, -1]
        fit = model(eps, omega, dp, T)
        ax.plot(k * meas, k * fit, ".", ms=3)
        lim = [0.0, k * max(meas.max(), fit.max()) * 1.05]
        ax.plot(lim, lim, "k-", lw=0.8)
        ax.set_xlabel(f"measured [{unit}]")
        ax.set_ylabel(f"fitted [{unit}]")
        ax.set_title(f"{title}: all {eps.size} points", fontsize=9)
        ax.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    axes[0, -1].legend(handles, labels, fontsize=7, loc="lower right", title_fontsize=7,
                       title="solid: dp > 0, dashed: dp < 0\no pumping, ^ motoring data,\nhollow: mirrored to eps < 0")
    fig.suptitle(f"Four-quadrant pump loss map (Eq. 1), V_max = {V_cc:.3g} cm3/rev", fontsize=10)
    fig.tight_layout()
    return fig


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
    return _finish(report, csv_path, out_yaml, params, plot_png, _plot_friction, params, d["v"], F_R)


def _plot_friction(p, v, F_R):
    """Paper Fig. 4/5 analogue: measured friction, Eq. 4 fit and Eq. 5 for a few gammas (full range and zoom)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    for ax, vmax in zip(axes, (np.abs(v).max(), 0.06)):
        vv = np.linspace(-vmax, vmax, 2001)
        ax.plot(v, F_R / 1e3, ".", color="0.5", ms=4, label="measured (Eq. 3)")
        for side in (vv < 0, vv > 0):  # Eq. 4 jumps at v = 0: draw the branches apart
            ax.plot(vv[side], stribeck(vv[side], p.f_v, p.F_C, p.F_H, p.c_H) / 1e3, "k-", lw=1.6,
                    label="Eq. 4 fit" if side[-1] else None)
        for g in (p.gamma / 30, p.gamma / 5, p.gamma):
            ax.plot(vv, stribeck_smooth(vv, p.f_v, p.F_C, p.F_H, p.c_H, g) / 1e3, "--", lw=1,
                    label=f"Eq. 5, gamma = {g:.3g} s/m")
        ax.set_xlim(-vmax, vmax)
        ax.set_xlabel("cylinder velocity v [m/s]")
        ax.set_ylabel("friction force F_R [kN]")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"f_v = {p.f_v / 1e3:.3g} kN s/m, F_C = {p.F_C:.0f} N, F_H = {p.F_H:.0f} N, "
                      f"c_H = {p.c_H:.3g} s/m", fontsize=9)
    axes[1].set_title("zoom near v = 0", fontsize=9)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------------------- check valve
def fit_check_valve_file(csv_path, out_yaml, plot_png=None, p_open=None) -> dict:
    """p_open [Pa]: None fits the opening pressure, a number fixes it."""
    d, _ = read_csv(csv_path, required={"Q": "m3/s", "dp": "Pa", "direction": "1", "T": "K"})
    if not np.all(np.isin(d["direction"], (-1.0, 1.0))):
        raise DataError(f"{csv_path}: column 'direction' must be +1 (normal A_E -> B_E) or -1 (reverse)")
    curve, report = _in_file(csv_path, fit_check_valve, d["Q"], d["dp"], d["direction"], d["T"], p_open=p_open,
                             source=f"fitted to {csv_path}")
    return _finish(report, csv_path, out_yaml, curve, plot_png, _plot_check_valve, curve, d)


def _plot_check_valve(curve, d):
    """Paper Fig. 6 analogue: dp(Q) both directions; right: the smooth inverse flows used in the DAE."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    lmin, bar = convert(1.0, "m3/s", "L/min"), convert(1.0, "Pa", "bar")
    q = np.linspace(0.0, d["Q"].max() * 1.05, 200)
    dps = np.linspace(-1e5, d["dp"].max() * 1.05, 800)
    for T_m, color in zip(curve.temperatures, ("tab:blue", "tab:red", "tab:green", "tab:orange")):
        tc = f"{convert(T_m, 'K', 'degC'):.0f} degC"
        at = np.abs(d["T"] - T_m) < 2.5
        for dirn, model, inverse, mark, style, name in (
                (1, curve.dp_normal, curve.flow_normal, "o", "-", "A_E -> B_E"),
                (-1, curve.dp_reverse, curve.flow_reverse, "s", "--", "B_E -> A_E")):
            pts = at & (d["direction"] == dirn)
            axes[0].plot(d["Q"][pts] * lmin, d["dp"][pts] * bar, mark, color=color, ms=4, mfc="none")
            qq = q[q > 0] if dirn > 0 else q
            axes[0].plot(qq * lmin, model(qq, T_m) * bar, style, color=color, label=f"{name}, {tc}")
            axes[1].plot(dps * bar, inverse(dps, T_m) * lmin, style, color=color, label=f"{name}, {tc}")
    axes[0].set_xlabel("flow Q [L/min]")
    axes[0].set_ylabel("pressure drop dp [bar]")
    axes[0].set_title("pilot operated check valve: measured (markers) and fitted dp(Q)", fontsize=9)
    axes[1].set_xlabel("pressure drop dp [bar]")
    axes[1].set_ylabel("flow Q [L/min]")
    axes[1].set_title("smooth inverse for the DAE: flow_normal, flow_reverse", fontsize=9)
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
