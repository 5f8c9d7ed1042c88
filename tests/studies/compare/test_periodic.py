"""The periodic start of the comparison (issue 12, point 1): the secant that brings a charge state back."""
from __future__ import annotations

import numpy as np
import pytest

from dcsim.studies.compare.periodic import secant


def test_secant_finds_the_size_at_which_a_one_way_cycle_refills_its_line():
    """A line of capacitance C loses the net volume V_net over the cycle and a charge pump of size V refills
    n t V of it: the end equals the start at V = V_net / (n t), whatever the start."""
    C, V_net, n_t = 4e-9, 7e-3, 188.5 * 10.0

    class Run:
        def __init__(self, V):
            self.end = 23e5 + (float(np.ravel(V)[0]) * n_t - V_net) / C

    defect = lambda run: np.array([(run.end - 23e5) / 23e5])  # noqa: E731
    run, V, err, runs = secant(Run, 2.5e-6, 3.75e-6, defect, Run(2.5e-6), 1e-6, 8)
    assert float(np.ravel(V)[0]) == pytest.approx(V_net / n_t, rel=1e-6)  # linear: exact after one secant step
    assert err < 1e-6 and runs == 3
