"""Plots: time series in display units, the standard run plots, the Sankey (Fig. 2) and Fig. 7.

Every plot function returns its matplotlib Figure when called without a path (for Jupyter) and writes a PNG and
returns the path when given one (the CLI).
"""
from __future__ import annotations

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
