"""The paper's Fig. 7: LS system and LS pressure; P_e and P of the LS system; P_e and P of the DC system."""
from __future__ import annotations

from dcsim.plots import finish, tight_layout, use_headless_backend

use_headless_backend()
import matplotlib.pyplot as plt  # noqa: E402


def fig7(ls_sol, ls_series: dict, dc_series: dict, path=None, cycle_name: str = "lift_7m"):
    """The three panels of Fig. 7; writes `path` (and returns it) or returns the Figure when path is None."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    ax = axes[0]
    ax.plot(ls_sol.t, ls_sol["ls_pump.p_P"] / 1e5, label="LS system pressure (pump)")
    ax.plot(ls_sol.t, ls_sol["ls_pump.p_LS"] / 1e5, label="LS pressure (highest load)")
    ax.set_ylabel("pressure [bar]")
    ax.set_title("LS system: system and LS pressure")
    for ax, series, name in ((axes[1], ls_series, "LS"), (axes[2], dc_series, "DC")):
        ax.plot(series["t"], series["P"] / 1e3, label="P (pump shafts, Eq. 14)")
        ax.plot(series["t"], series["P_e"] / 1e3, label="P_e (cylinder rods)")
        ax.fill_between(series["t"], series["P_e"] / 1e3, series["P"] / 1e3, alpha=0.15, label="P_S* (losses)")
        ax.set_ylabel("power [kW]")
        ax.set_title(f"{name} system: required and effective power (V_S = {series['V_S_ml']:.2f} ml, "
                     f"max P_e/P = {series['eta_max']:.2f})")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"Cycle {cycle_name}: LS against displacement control (cf. paper Fig. 7)")
    tight_layout(fig)
    return finish(fig, path)
