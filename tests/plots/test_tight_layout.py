"""dcsim.plots.tight_layout: the margins of matplotlib's fig.tight_layout(), with no layout engine left behind (a
figure with an engine is drawn twice by savefig) and the same PNG."""
from dcsim.plots import tight_layout, use_headless_backend

use_headless_backend()
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402


def panels():
    fig, axes = plt.subplots(3, 2, figsize=(9, 7), sharex=True)
    t = np.linspace(0.0, 10.0, 201)
    for k, ax in enumerate(axes.ravel()):
        ax.plot(t, 1e4 * (k + 1) * np.sin(t), label=f"drive {k}")
        ax.set_ylabel("pressure [bar]")
        ax.set_title(f"panel {k}")
        ax.legend(loc="best")
    fig.suptitle("six panels")
    return fig


@pytest.mark.parametrize("rect", [None, (0, 0.06, 1, 1)])
def test_same_margins_as_matplotlib_and_no_engine_left(rect):
    ours, theirs = panels(), panels()
    tight_layout(ours, rect=rect)
    theirs.tight_layout(rect=rect)
    assert vars(ours.subplotpars) == pytest.approx(vars(theirs.subplotpars), rel=0, abs=1e-12)
    assert ours.subplotpars.left > 0.05  # the tick labels and the y label moved the axes in
    assert ours.get_layout_engine() is None
    assert theirs.get_layout_engine() is not None  # what made savefig draw twice
    plt.close(ours), plt.close(theirs)


def test_the_saved_image_is_the_same(tmp_path):
    ours, theirs = panels(), panels()
    tight_layout(ours)
    theirs.tight_layout()
    ours.savefig(tmp_path / "ours.png", dpi=60)
    theirs.savefig(tmp_path / "theirs.png", dpi=60)
    assert (tmp_path / "ours.png").read_bytes() == (tmp_path / "theirs.png").read_bytes()
    plt.close(ours), plt.close(theirs)
