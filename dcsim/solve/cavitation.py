"""Did a run cavitate? The lowest absolute pressure of every oil volume, and when and where it fell below onset.

Every compressible oil volume (a Volume, a cylinder chamber, the accumulator, the LS pump's P line) owns its
pressure as a state in Pa (gauge). Their bulk modulus falls to zero at the oil's vapour pressure
(dcsim.components.fluid), so a drained volume settles there instead of going negative; this module reports it.
Onset: an absolute pressure below 0.1 bar, where the oil's dissolved air comes out and vapour cavities grow (a
pump inlet or a chamber there no longer delivers what the model's liquid would; assumption, an order of
magnitude below the 0.8 bar absolute that suction lines are usually designed for).
"""
from __future__ import annotations

import numpy as np

from dcsim.components.fluid import P_ATM

ONSET_ABS = 0.1e5  # Pa absolute


def pressure_states(sol) -> list[str]:
    """Names of the pressure states of a solution (unit Pa)."""
    return [d.name for d in sol.dae.x if d.unit == "Pa"]


def cavitation_report(sol, onset_abs: float = ONSET_ABS, p_atm: float = P_ATM) -> dict:
    """{"occurred", "t_first_s", "where", "p_min_abs_bar"} of a Solution: where is the volume with the lowest
    absolute pressure (or, when it occurred, the first to fall below onset); t_first_s is None without cavitation."""
    names = pressure_states(sol)
    if not names:
        return {"occurred": False, "t_first_s": None, "where": None, "p_min_abs_bar": None}
    p_abs = np.array([sol[n] for n in names]) + p_atm  # (volumes, times)
    lowest = int(np.argmin(np.min(p_abs, axis=1)))
    below = p_abs < onset_abs
    report = {"occurred": bool(below.any()), "t_first_s": None, "where": names[lowest],
              "p_min_abs_bar": float(p_abs[lowest].min() / 1e5)}
    if below.any():
        k = int(np.argmax(below.any(axis=0)))  # the first time any volume is below onset
        first = int(np.argmax(below[:, k]))
        report.update(t_first_s=float(sol.t[k]), where=names[first])
    return report


def cavitation_line(report: dict) -> str | None:
    """One console line when a run cavitated, else None."""
    if not report.get("occurred"):
        return None
    return (f"cavitation: {report['where']} fell below {ONSET_ABS / 1e5:g} bar absolute at t = "
            f"{report['t_first_s']:.3f} s (lowest {report['p_min_abs_bar']:.4f} bar abs); the oil's vapour "
            f"pressure holds it there, so flows and forces after that rest on a torn oil column")
