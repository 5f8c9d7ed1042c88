"""The tornado chart of the uncertainty study: the ratio V_S,LS / V_S,DC at each assumption's low and high end."""
from __future__ import annotations

import math

from dcsim.plots import finish, tight_layout, use_headless_backend

use_headless_backend()
import matplotlib.pyplot as plt  # noqa: E402


def plot_tornado(u: dict, path=None, quantity: str = "ratio V_S,LS / V_S,DC [-]"):
    """u: the `uncertainty` section of comparison.json. One bar per factor from its low-end to its high-end
    ratio, the widest on top, around the central value; the band (joint extremes included) shaded."""
    factors = list(reversed(u["factors"]))  # sorted by span, the widest first: drawn on top
    central = u["ratio"]["central"]
    fig, ax = plt.subplots(figsize=(9, 0.45 * len(factors) + 2.0))
    ax.axvspan(u["ratio"]["low"], u["ratio"]["high"], color="0.92", label="band (one at a time and joint)")
    for i, f in enumerate(factors):
        for end, colour in (("low", "#1f77b4"), ("high", "#d62728")):
            r = f[f"ratio_{end}"]
            if r is None or not math.isfinite(r):  # a failed end (listed in the study's errors)
                continue
            ax.barh(i, r - central, left=central, color=colour, height=0.6,
                    label=f"factor at its {end} end" if i == 0 else None)
        ends = [r for r in (f["ratio_low"], f["ratio_high"]) if r is not None and math.isfinite(r)]
        label = " / ".join(f"{r:.3f}" if r is not None and math.isfinite(r) else "failed"
                           for r in (f["ratio_low"], f["ratio_high"]))
        ax.text(max(ends + [central]), i, f"  {label}", va="center", fontsize=7)
    ax.axvline(central, color="k", lw=1, label=f"central {central:.3f}")
    ax.set_yticks(range(len(factors)), [f["name"] for f in factors], fontsize=8)
    ax.set_xlabel(quantity)
    ax.set_title("Which assumption moves the comparison (each over its documented range)")
    ax.legend(loc="lower right", fontsize=7)
    ax.grid(True, axis="x", alpha=0.3)
    tight_layout(fig)
    return finish(fig, path)
