"""The shipped dig-lift-dump cycle: boom, stick and tool move together, on both systems, and the books close."""
import numpy as np
import pytest

import dcsim
from dcsim.foundations.resources import shipped

MACHINE = str(shipped("models/excavator.yaml"))
CYCLE = str(shipped("cycles/dig_lift_dump.yaml"))


@pytest.mark.parametrize("kind", ["dc", "ls"])
def test_dig_phase_moves_three_drives_and_the_energy_balance_closes(kind):
    sol = dcsim.load_model(MACHINE, system=kind).simulate(CYCLE, t_end=3.0, steady_start=False)
    moving = [d for d in ("boom_left", "stick", "tool") if np.ptp(sol[f"arm.x_{d}"]) > 0.02]
    assert moving == ["boom_left", "stick", "tool"]  # all three together in the dig phase
    # the cycle's own strokes are followed: the stick is in by about 0.25 m x (share of its ramp by 3 s)
    assert sol["arm.x_stick"][-1] - sol["arm.x_stick"][0] == pytest.approx(0.25 * 0.95, abs=0.04)
    led = sol.ledger()
    assert abs(led["closure_rel"]) < 1e-5
