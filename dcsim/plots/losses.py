"""Loss energy by kind for the LS and the DC system side by side, from their energy ledgers."""
from __future__ import annotations

from dcsim.plots import finish, tight_layout, use_headless_backend

use_headless_backend()
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dcsim.plots.sankey import pretty  # noqa: E402


def plot_losses_by_kind(losses: dict, path=None):
    """losses: {loss kind: {'ls': J, 'dc': J}} -> bars [kJ], two per kind; a Figure, or written to `path`."""
    kinds = list(losses)
    x = np.arange(len(kinds))
    fig, ax = plt.subplots(figsize=(9, 4.2))
    for j, (kind, colour) in enumerate((("ls", "#d62728"), ("dc", "#1f77b4"))):
        values = [losses[k][kind] / 1e3 for k in kinds]
        bars = ax.bar(x + (j - 0.5) * 0.38, values, 0.38, label=f"{kind.upper()} (total "
                      f"{sum(values):.1f} kJ)", color=colour)
        ax.bar_label(bars, labels=[f"{v:.1f}" if v >= 0.05 else "" for v in values], fontsize=7, padding=2)
    ax.set_xticks(x, [pretty(k) for k in kinds], rotation=20, ha="right")
    ax.set_ylabel("loss energy over the cycle [kJ]")
    ax.set_title("Where the energy goes: losses by kind, LS against DC (energy ledgers)")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend()
    tight_layout(fig)
    return finish(fig, path)
