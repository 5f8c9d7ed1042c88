"""Plots of the low-pressure source sizing: the Pareto front and the line pressure, collocation against IDAS."""
from __future__ import annotations

import textwrap

from dcsim.plots import finish, tight_layout, use_headless_backend

use_headless_backend()
import matplotlib.pyplot as plt  # noqa: E402


def accumulator_litres(entry) -> float | None:
    """The entry's accumulator volume [L], None when it has none (a failed point may carry no design)."""
    params = entry.get("params") or {}
    v = next((v for k, v in params.items() if k.endswith(".V0")), None)
    return None if v is None else v * 1e3


def plot_pareto(front, path=None):
    """The losses against the accumulator size, one point per weight; a weight whose optimisation failed is
    marked (a red cross at its last iterate, or listed under the axis when it has none), never left out."""
    ok = [e for e in front if e.get("success")]
    failed = [e for e in front if not e.get("success")]
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    V = [accumulator_litres(e) for e in ok]
    E = [e["loss_J"] / 1e3 for e in ok]
    if ok:
        ax.plot(V, E, "o-", label="optimum (IPOPT converged, IDAS confirmed)")
    for e, v, l in zip(ok, V, E):
        ax.annotate(f"w = {e['weight_J_per_L']:g} J/L", (v, l), textcoords="offset points", xytext=(5, 5), fontsize=8)
    drawn = [e for e in failed if accumulator_litres(e) is not None and e.get("loss_J") is not None]
    if drawn:
        ax.plot([accumulator_litres(e) for e in drawn], [e["loss_J"] / 1e3 for e in drawn], "x", color="tab:red",
                ms=9, mew=2, label="failed: last iterate, not an optimum")
        for e in drawn:
            ax.annotate(f"w = {e['weight_J_per_L']:g} J/L: {e.get('ipopt_status', 'failed')}",
                        (accumulator_litres(e), e["loss_J"] / 1e3), textcoords="offset points", xytext=(-6, -12),
                        fontsize=7, color="tab:red", ha="right")
    unplaced = [e for e in failed if e not in drawn]
    if unplaced:
        text = "; ".join(f"w = {e['weight_J_per_L']:g} J/L {e.get('ipopt_status', 'failed')}" for e in unplaced)
        fig.text(0.01, 0.01, "\n".join(textwrap.wrap(f"failed, no design to draw: {text}", 95)), fontsize=7,
                 color="tab:red", va="bottom")
    ax.set_xlabel("accumulator nominal volume [L]")
    ax.set_ylabel("charge pump + low-pressure relief losses [kJ]")
    ax.set_title(f"Pareto front of the low-pressure source\n{len(ok)} of {len(front)} weights solved", fontsize=10)
    ax.margins(0.18)  # room for the point labels
    ax.grid(True, alpha=0.3)
    if ok or drawn:
        ax.legend(fontsize=8, loc="best")
    tight_layout(fig, rect=(0, 0.06 if unplaced else 0, 1, 1))
    return finish(fig, path)


def plot_lp_pressure(res, sol, base, setup, path=None, titles=None):
    """The line pressure of the initial design, of the optimum by collocation and of its IDAS run; res, sol and
    base may be lists (one panel per cycle of a joint sizing)."""
    res, sol, base = ([x] if not isinstance(x, (list, tuple)) else list(x) for x in (res, sol, base))
    name = setup.line_pressure
    staged = getattr(setup, "method", "full") == "staged"
    fig, axes = plt.subplots(len(res), 1, figsize=(8, 3.6 * len(res)), squeeze=False)
    for k, (r, s, b, ax) in enumerate(zip(res, sol, base, axes[:, 0])):
        ax.plot(b.t, b[name] / 1e5, color="0.6", lw=1, label="initial design (IDAS)")
        ax.plot(r.t, r[name] / 1e5, lw=2, label="optimum, collocation" + (" (torn-out source)" if staged else ""))
        ax.plot(s.t, s[name] / 1e5, "--", lw=1.5,
                label="optimum, IDAS run of the whole machine" if staged else "optimum, IDAS re-simulation")
        for p, label in ((setup.p_min, "p_min"), (setup.p_max, "p_max")):
            ax.axhline(p / 1e5, color="r", ls=":", lw=1)
            ax.text(b.t[0], p / 1e5, f" {label}", color="r", va="bottom", fontsize=8)
        # the axis shows the band, the optimum and the initial design unless that runs far off (a line run dry)
        b_lo, b_hi = float(b[name].min()) / 1e5, float(b[name].max()) / 1e5
        span = (setup.p_max - setup.p_min) / 1e5
        lo = min(setup.p_min, float(r[name].min()), float(s[name].min())) / 1e5
        hi = max(setup.p_max, float(r[name].max()), float(s[name].max())) / 1e5
        lo = min(lo, b_lo) if b_lo > lo - span else lo
        hi = max(hi, b_hi) if b_hi < hi + span else hi
        pad = 0.08 * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)
        if b_lo < lo - pad or b_hi > hi + pad:
            ax.text(0.99, 0.02, f"initial design off the axis: {b_lo:.1f} .. {b_hi:.1f} bar", transform=ax.transAxes,
                    ha="right", va="bottom", fontsize=8, color="0.4")
        ax.set_ylabel(f"{name} [bar]")
        title = "Low-pressure line: collocation against IDAS"
        if titles and len(res) > 1:
            title += f" - {titles[k]}"
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    tight_layout(fig)
    return finish(fig, path)
