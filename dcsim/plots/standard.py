"""The plots every run writes: pressures, flows, motion, power, and the energy flow (Sankey) from the ledger."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..io.units import to_display  # noqa: E402


def _by_unit(sol, unit, exclude=()):
    names = [n for n, u in zip(sol.dae.y_names, sol.dae.y_units) if u == unit]
    return [n for n in names if not any(e in n for e in exclude)]


def _plot_group(sol, names, path, title):
    if not names:
        return None
    fig, ax = plt.subplots(figsize=(9, 4))
    for n in names[:16]:
        v, u = to_display(sol[n], sol.unit(n))
        ax.plot(sol.t, v, label=n)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"[{u}]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def standard_plots(sol, out: Path) -> list[Path]:
    out = Path(out)
    made = []
    states_p = [d.name for d in sol.dae.x if d.unit == "Pa"]
    made.append(_plot_group(sol, states_p, out / "pressures.png", "Pressures (states)"))
    flows = [n for n in sol.dae.y_names if n.endswith((".Q", ".Q_A_out", ".Q_out"))
             and sol.unit(n) == "m3/s" and np.ptp(sol[n]) > 1e-9]
    made.append(_plot_group(sol, flows, out / "flows.png", "Flows"))
    motion = [d.name for d in sol.dae.x if d.unit == "m"] + [n for n in sol.dae.u_names if sol.unit(n) == "m"]
    made.append(_plot_group(sol, motion, out / "motion.png", "Positions and references"))
    powers = [n for n in sol.dae.y_names if ".P_in_" in n or ".P_out_" in n]
    made.append(_plot_group(sol, powers, out / "power.png", "Power in and out of the hydraulic system"))
    from .sankey import sankey_plot

    made.append(sankey_plot(sol.ledger(), out / "sankey.png", title=f"Energy flow: {sol.dae.name}"))
    return [m for m in made if m is not None]
