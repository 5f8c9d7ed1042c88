"""Fuel wasted by hydraulic losses, the paper's Eq. 14 and 15.

The system boundary lies between the pump shafts and the cylinder rods:

    P = 2 pi sum_j M_j n_j      (all pumps on one shaft: a motoring pump's power feeds the others)
    P_e = sum_i F_i xdot_i      (rod power)
    P_S* = P - P_e >= 0          Eq. 14, clipped at machine level only
    V_S = int P_S* dt / (eta_Diesel eta_mech H rho)          Eq. 15

P and P_e are read from the ledger's power terms labelled 'shaft_in' and 'actuator_out', so the same numbers feed
the energy balance and the fuel figure.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from dcsim.foundations.units import to_si


@dataclass
class FuelConstants:
    eta_diesel: float = 0.40  # paper: maximum diesel engine efficiency about 40 %
    eta_mech: float = 0.98  # paper: gearbox / mechanical devices about 98 %
    H: float = 42.5e6  # calorific value of diesel [J/kg] (paper)
    rho: float = 835.0  # density of diesel [kg/m3] (paper)

    @classmethod
    def from_mapping(cls, raw: dict | None) -> "FuelConstants":
        raw = raw or {}
        units = {"eta_diesel": "1", "eta_mech": "1", "H": "J/kg", "rho": "kg/m3"}
        unknown = set(raw) - set(units)
        if unknown:
            raise ValueError(f"fuel: unknown key(s) {sorted(unknown)}; valid: {', '.join(units)}")
        return cls(**{k: to_si(v, units[k]) for k, v in raw.items()})


def power_series(sol, label: str, role: str) -> np.ndarray:
    """Sum over all power terms with this role and label, as a time series [W]."""
    names = [pt.name for pt in sol.dae.powers if pt.role == role and pt.label == label]
    if not names:
        return np.zeros_like(sol.t)
    return np.sum([sol[n] for n in names], axis=0)


def fuel_figures(sol, constants: FuelConstants | None = None, eta_min_share: float = 0.05) -> dict:
    """Eq. 14/15 over a run: loss energy, fuel volume and the efficiency P_e / P over time."""
    c = constants or FuelConstants()
    P = power_series(sol, "shaft_in", "in")
    P_e = power_series(sol, "actuator_out", "out")
    P_S = np.maximum(P - P_e, 0.0)  # Eq. 14 (P_S* >= 0)
    E_loss = float(np.trapezoid(P_S, sol.t))
    V_S = E_loss / (c.eta_diesel * c.eta_mech * c.H * c.rho)  # Eq. 15 [m3]
    # efficiency where the machine draws a meaningful power (at P -> 0 the ratio has no meaning)
    active = P > eta_min_share * max(np.max(P), 1e-9)
    eta = np.full_like(P, np.nan)
    eta[active] = P_e[active] / P[active]
    return {
        "t": sol.t, "P": P, "P_e": P_e, "P_S": P_S, "eta": eta,
        "E_in_J": float(np.trapezoid(P, sol.t)),
        "E_out_J": float(np.trapezoid(P_e, sol.t)),
        "E_loss_J": E_loss,
        "V_S_ml": V_S * 1e6,
        "eta_max": float(np.nanmax(eta)) if np.any(active) else float("nan"),
        "constants": asdict(c),
    }
