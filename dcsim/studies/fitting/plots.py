"""Plots of measured data against a fitted loss model (paper Fig. 3-6 analogues), for `dcsim fit`."""
from __future__ import annotations

from dcsim.plots import use_headless_backend

use_headless_backend()  # Agg for the CLI, the inline backend left alone in Jupyter
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dcsim.io.csvdata import convert  # noqa: E402
from dcsim.losses.friction import stribeck, stribeck_smooth  # noqa: E402


def save_figure(fig, path) -> None:
    """Write a figure as PNG and release it (the CLI makes many in one process)."""
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_pump_fit(lmap, eps, omega, dp, T, Q_S, M_S):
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


def plot_friction_fit(p, v, F_R):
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


def plot_check_valve_fit(curve, d):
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
