"""Energy flow diagram (the paper's Fig. 2) from the ledger, with matplotlib's Sankey.

Inputs (shaft, pressure sources) enter on the left; every loss kind leaves downwards; the useful output (rod work)
leaves on the right; energy still stored at the end leaves upwards. Loss kinds below `merge_share` of the input
(and every smaller one)
leave together as one arrow that names them, so that labels do not overlap.
"""
from __future__ import annotations

import logging
import textwrap

from dcsim.plots import finish, tight_layout, use_headless_backend

use_headless_backend()
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.sankey import Sankey  # noqa: E402

# ledger labels as a hydraulics engineer reads them
NAMES = {"shaft_in": "shaft (pump drive)", "actuator_out": "rod work", "pressure_source": "pressure source",
         "pump": "pumps", "relief": "relief valves", "check_valves": "check valves", "charge_pump": "charge pump",
         "shut_off": "shut-off valves", "lines": "lines and hoses", "cylinder": "cylinders", "valves": "valves"}


def pretty(label: str) -> str:
    return NAMES.get(label, label.replace("_", " "))


def sankey_plot(ledger: dict, path=None, title="Energy flow", min_share=0.003, merge_share=0.02):
    """The Sankey of one run's ledger; writes `path` (returns it) or returns the Figure when path is None."""
    inputs = {k: v for k, v in ledger["in"].items() if v > 0}
    gross = sum(inputs.values())
    if gross <= 0:
        return None
    flows, labels, orients, lengths = [], [], [], []

    def arrow(value, label, orient, length=0.5):
        flows.append(value), labels.append(label), orients.append(orient), lengths.append(length)

    for k, v in inputs.items():
        arrow(v, f"{pretty(k)}\n{v / 1e3:.2f} kJ", 0)
    negative_in = {k: -v for k, v in ledger["in"].items() if v < 0}  # recovered into a source (regeneration)
    outs = {**{pretty(k): v for k, v in ledger["out"].items()},
            **{f"returned to {pretty(k)}": v for k, v in negative_in.items()}}
    for k, v in outs.items():
        if v / gross >= min_share:
            arrow(-v, f"{k}\n{v / 1e3:.2f} kJ ({100 * v / gross:.1f} %)", 0)
    big = {k: v for k, v in ledger["losses"].items() if v / gross >= merge_share}
    small = {k: v for k, v in ledger["losses"].items() if k not in big and v > 0}
    # matplotlib draws the first downward arrow rightmost: the largest loss leaves next to the input, and
    # neighbouring arrows alternate between a long and a short path so that their labels do not overlap
    downs = sorted(big.items(), key=lambda kv: kv[1])
    if small:
        v_small = sum(small.values())
        names = ", ".join(pretty(k) for k, _ in sorted(small.items(), key=lambda kv: -kv[1]))
        downs.insert(0, (None, v_small, names))
    for j, item in enumerate(downs):
        if item[0] is None:
            _, v, names = item
            names = "\n".join(textwrap.wrap(f"({names})", 26))
            label = f"other losses\n{v / 1e3:.2f} kJ ({100 * v / gross:.1f} %)\n{names}"
        else:
            k, v = item
            label = f"{pretty(k)}\n{v / 1e3:.2f} kJ ({100 * v / gross:.1f} %)"
        arrow(-v, label, -1, 0.8 - 0.45 * (j % 2))
    stored = ledger["stored"]
    if abs(stored) / gross >= min_share:  # energy left in the accumulators and masses, or taken out of them
        label = "stored at the end" if stored > 0 else "taken from storage"
        arrow(-stored, f"{label}\n{abs(stored) / 1e3:.2f} kJ", 1, 0.35)
    rest = -sum(flows)
    if abs(rest) / gross >= min_share:  # what the small terms add up to, so the diagram closes
        arrow(rest, f"rest\n{-rest / 1e3:.2f} kJ", -1, 0.35)
    fig, ax = plt.subplots(figsize=(9.5, 6))
    ax.axis("off")
    sankey = Sankey(ax=ax, scale=1.0 / gross, unit=None, gap=0.55, format="%.0f")
    sankey.add(flows=flows, labels=labels, orientations=orients, pathlengths=lengths, trunklength=1.8,
               facecolor="#9ecae1", edgecolor="#3a6f95", linewidth=1.0)
    diagrams = sankey.finish()
    ax.set_adjustable("box")  # keep Sankey's equal aspect by the axes box: no note on fixed limits at draw time
    for text in diagrams[0].texts:
        text.set_fontsize(9)
        text.set_bbox({"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.0})
    place_labels(fig, ax, diagrams[0], orients)
    ax.set_title(f"{title}\nenergies over the cycle; ledger closure {ledger['closure_rel']:.1e}")
    axes_log = logging.getLogger("matplotlib.axes._base")
    level = axes_log.level
    axes_log.setLevel(logging.ERROR)  # Sankey fixes the aspect ratio; matplotlib's note about it is not for users
    try:
        tight_layout(fig)
        return finish(fig, path, dpi=100)
    finally:
        axes_log.setLevel(level)


def place_labels(fig, ax, diagram, orients, step=0.04, tries=60):
    """Move each label off its arrow: beyond the tip (left of an input, right of an output, below a loss, above
    the stored energy), then further out while it still covers the diagram or a label placed before it."""
    away = {0: None, -1: (0.0, -1.0), 1: (0.0, 1.0)}
    align = {-1: ("center", "top"), 1: ("center", "bottom")}
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    size = max(x1 - x0, y1 - y0)
    patch = diagram.patch
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    placed = []
    for k, (text, tip, orient) in enumerate(zip(diagram.texts, diagram.tips, orients)):
        if not text.get_text():
            continue
        direction = away[orient] or ((-1.0, 0.0) if diagram.flows[k] > 0 else (1.0, 0.0))  # input / output
        ha, va = align.get(orient, ("right" if direction[0] < 0 else "left", "center"))
        text.set_ha(ha), text.set_va(va)
        x, y = tip[0] + 0.5 * step * size * direction[0], tip[1] + 0.5 * step * size * direction[1]
        for _ in range(tries):
            text.set_position((x, y))
            box = text.get_window_extent(renderer).expanded(1.04, 1.08)
            data_box = box.transformed(ax.transData.inverted())
            if not patch.get_path().intersects_bbox(data_box, filled=True) and not any(box.overlaps(b) for b in placed):
                break
            x, y = x + step * size * direction[0], y + step * size * direction[1]
        if abs(x - tip[0]) + abs(y - tip[1]) > step * size:  # moved out: a thin leader back to its arrow
            ax.plot([tip[0], x], [tip[1], y], lw=0.6, color="0.55", zorder=0)
        placed.append(text.get_window_extent(renderer).expanded(1.04, 1.08))
    boxes = [t.get_window_extent(renderer).transformed(ax.transData.inverted()) for t in diagram.texts if t.get_text()]
    if boxes:  # the limits grow to hold the moved labels
        ax.set_xlim(min([x0] + [b.x0 for b in boxes]), max([x1] + [b.x1 for b in boxes]))
        ax.set_ylim(min([y0] + [b.y0 for b in boxes]), max([y1] + [b.y1 for b in boxes]))


def plot_sankey(sol, path=None, title=None):
    """The energy flow of a run (the paper's Fig. 2) from its ledger."""
    return sankey_plot(sol.ledger(), path, title=title or f"Energy flow: {sol.dae.name}")
