"""Plots: time series in display units, the standard run plots, the Sankey (Fig. 2) and Fig. 7.

Every plot function returns its matplotlib Figure when called without a path (for Jupyter) and writes a PNG and
returns the path when given one (the CLI).
"""
from __future__ import annotations

import contextlib
import os
import sys


def use_headless_backend() -> None:
    """Agg for the CLI and scripts, unless the user has chosen a backend.

    Left alone: inside IPython / Jupyter (the inline backend shows the figures the functions return), when
    MPLBACKEND is set, and when pyplot is already imported (switching would close the user's figures).
    """
    import matplotlib

    if os.environ.get("MPLBACKEND") or "matplotlib.pyplot" in sys.modules:
        return
    ipython = sys.modules.get("IPython")
    if ipython is not None and getattr(ipython, "get_ipython", lambda: None)() is not None:
        return
    matplotlib.use("Agg")


def tight_layout(fig, rect=None) -> None:
    """fig.tight_layout(rect=rect), the same margins at about half the cost.

    fig.tight_layout() leaves a placeholder layout engine on the figure, and savefig draws a figure with any engine
    twice (once only to lay it out); and without a rect it measures every axes twice (the second pass fits the
    box (0, 0, 1, 1) the first pass already filled, and gives the same margins). Here: one pass, no engine left.
    matplotlib's private single-pass function when it is there, else its public engine (the two passes)."""
    from matplotlib.layout_engine import TightLayoutEngine

    try:
        from matplotlib._tight_layout import get_subplotspec_list, get_tight_layout_figure

        renderer = fig._get_renderer()
    except (ImportError, AttributeError):  # another matplotlib: its public engine
        rect = rect or (0, 0, 1, 1)
    if rect is not None:
        TightLayoutEngine(rect=rect).execute(fig)
        return
    with getattr(renderer, "_draw_disabled", contextlib.nullcontext)():  # measures text, draws nothing
        margins = get_tight_layout_figure(fig, fig.axes, get_subplotspec_list(fig.axes), renderer, pad=1.08)
    if margins:
        fig.subplots_adjust(**margins)


def finish(fig, path, dpi=110):
    """Save and close (path given: returns the path) or detach from pyplot and return the figure (path None).

    A returned figure is closed in pyplot so that Jupyter shows it once, as the cell's value, not twice."""
    import matplotlib.pyplot as plt

    if path is not None:
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        return path
    plt.close(fig)
    return fig
