"""Helpers the validation cases share (not a case itself: the runner skips names starting with '_')."""
from __future__ import annotations

import numpy as np


class Shifted:
    """A dcsim solution on Hopsan's clock: Hopsan's test models start before t = 0 (a settling run) and log from
    0; dcsim simulates from 0, so its times are shifted by -t_pre. Reads like a solution (`.t`, `[name]`)."""

    def __init__(self, sol, t_pre: float):
        self.sol, self.t = sol, np.asarray(sol.t) - t_pre

    def __getitem__(self, name):
        return np.asarray(self.sol[name])


def away_from(t: np.ndarray, instants, half_width: float) -> np.ndarray:
    """True where t is farther than half_width from every instant (switches the laws treat differently)."""
    keep = np.ones_like(t, dtype=bool)
    for ts in instants:
        keep &= np.abs(t - ts) > half_width
    return keep


def soft_step(t0: float, t1: float, y_a: float, n: int = 100):
    """Hopsan's SignalSoftStep from 0 by y_a: y_a / 2 (1 - cos(pi (t - t0) / (t1 - t0))) on t0..t1, as a dense
    piecewise-linear table (100 points: the chord error is below 7e-5 y_a)."""
    from dcsim.cycles.signals import Table

    t = np.linspace(t0, t1, n)
    return Table([0.0, *t], [0.0, *(0.5 * y_a * (1 - np.cos(np.pi * (t - t0) / (t1 - t0))))])


def add_closed_loop(s, machine: str, K_c: float = 3e-10, V: float = 1e-3, beta: float = 1e9, p0: float = 1e5):
    """Hopsan's loop of the pump and motor tests: the machine's port B (P2) feeds a volume, a laminar orifice K_c
    leads to an equal volume on its port A (P1). Oil is conserved, so p_A + p_B stays 2 p0."""
    from dcsim.components import LaminarOrifice, Volume

    s.add(Volume(f"{machine}_vB", V=V, beta=beta, p0=p0))
    s.add(Volume(f"{machine}_vA", V=V, beta=beta, p0=p0))
    s.add(LaminarOrifice(f"{machine}_orifice", K_c=K_c))
    s.connect(f"{machine}.B", f"{machine}_vB.A", f"{machine}_orifice.A")
    s.connect(f"{machine}_orifice.B", f"{machine}_vA.A", f"{machine}.A")


def add_valve_drain(s, machine: str, x_v: float = 1e-3, d: float = 0.01, f: float = 1.0, C_q: float = 0.67,
                    rho: float = 890.0, V: float = 1e-3, beta: float = 1e9, p_tank: float = 1e5):
    """Hopsan's motor load of the motor tests: port A (P1) on a volume drained to a tank through a 2/2 valve held
    at x_v (area f pi d x_v, turbulent Q = C_q area sqrt(2 dp / rho)); port B (P2) on the tank."""
    from dcsim.components import Orifice, PressureSource, Volume

    s.add(Volume(f"{machine}_vol", V=V, beta=beta, p0=p_tank))
    s.add(Orifice(f"{machine}_valve", A=f * np.pi * d * x_v, Cd=C_q, rho=rho, dp_lin=1e3))
    s.add(PressureSource(f"{machine}_tank", p=p_tank))
    s.add(PressureSource(f"{machine}_tank_B", p=p_tank))
    s.connect(f"{machine}.A", f"{machine}_vol.A", f"{machine}_valve.A")
    s.connect(f"{machine}_valve.B", f"{machine}_tank.A")
    s.connect(f"{machine}.B", f"{machine}_tank_B.A")


def clamp_idle(command: np.ndarray, q_per_unit: float, K_c: float = 3e-10, p_sum: float = 2e5) -> np.ndarray:
    """True where a machine's flow |command| q_per_unit stays below 97 % of what the loop's orifice passes at the
    largest pressure difference p_sum (both ports above Hopsan's 0 Pa clamp)."""
    return np.abs(command) * q_per_unit < 0.97 * K_c * p_sum
