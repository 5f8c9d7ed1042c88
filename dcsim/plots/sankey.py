"""Energy flow diagram (the paper's Fig. 2) from the ledger, with matplotlib's Sankey.

Inputs (shaft, pressure sources) enter on the left; every loss kind leaves downwards; the useful output (rod work)
leaves on the right; energy still stored at the end leaves upwards.
"""
from __future__ import annotations

import logging

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.sankey import Sankey  # noqa: E402


def sankey_plot(ledger: dict, path, title="Energy flow", min_share=0.003):
    inputs = {k: v for k, v in ledger["in"].items() if v > 0}
    gross = sum(inputs.values())
    if gross <= 0:
        return None
    flows, labels, orients = [], [], []
    for k, v in inputs.items():
        flows.append(v), labels.append(f"{k}\n{v / 1e3:.2f} kJ"), orients.append(0)
    negative_in = {k: -v for k, v in ledger["in"].items() if v < 0}  # recovered into a source (regeneration)
    outs = {**{f"out: {k}": v for k, v in ledger["out"].items()},
            **{f"returned: {k}": v for k, v in negative_in.items()}}
    for k, v in outs.items():
        if v / gross >= min_share:
            flows.append(-v), labels.append(f"{k}\n{v / 1e3:.2f} kJ"), orients.append(0)
    small = {}
    for k, v in sorted(ledger["losses"].items(), key=lambda kv: -kv[1]):
        if v / gross >= 0.05:
            flows.append(-v), labels.append(f"{k}\n{v / 1e3:.2f} kJ ({100 * v / gross:.1f} %)"), orients.append(-1)
        elif v / gross >= min_share:
            small[k] = v
    if small:  # one arrow for the small losses, their breakdown in a box: labels of thin arrows would overlap
        total = sum(small.values())
        flows.append(-total), labels.append(f"smaller losses\n{total / 1e3:.2f} kJ"), orients.append(-1)
    if abs(ledger["stored"]) / gross >= min_share:
        flows.append(-ledger["stored"]), labels.append(f"stored\n{ledger['stored'] / 1e3:.2f} kJ"), orients.append(1)
    rest = -sum(flows)
    if abs(rest) / gross >= min_share:  # what the small terms add up to, so the diagram closes
        flows.append(rest), labels.append(f"other\n{-rest / 1e3:.2f} kJ"), orients.append(-1)
    fig, ax = plt.subplots(figsize=(9, 5.5))
    ax.axis("off")
    Sankey(ax=ax, scale=1.0 / gross, unit=None, gap=0.4, format="%.0f").add(
        flows=flows, labels=labels, orientations=orients, trunklength=1.6).finish()
    ax.set_title(f"{title}\n(closure {ledger['closure_rel']:.1e}; energies over the cycle)")
    if small:
        text = "\n".join(f"{k}: {v / 1e3:.3f} kJ ({100 * v / gross:.1f} %)" for k, v in small.items())
        ax.text(0.01, 0.99, "smaller losses\n" + text, transform=ax.transAxes, ha="left", va="top", fontsize=8,
                bbox={"boxstyle": "round", "fc": "white", "ec": "0.7"})
    axes_log = logging.getLogger("matplotlib.axes._base")
    level = axes_log.level
    axes_log.setLevel(logging.ERROR)  # Sankey fixes the aspect ratio; matplotlib's note about it is not for users
    try:
        fig.tight_layout()
        fig.savefig(path, dpi=100)
    finally:
        axes_log.setLevel(level)
    plt.close(fig)
    return path
