"""Physical limits a finished run must have stayed within, declared by the components that know them.

A component may offer `travel_limits()`: [(variable, lower, upper, what to change)], a bound a number or the name of
a parameter. A cylinder without end stops declares its stroke: nothing in its equations stops the rod at an end, so
a run that leaves the stroke is not a valid result. It becomes a SimulationError naming the component and the time
the limit was first passed, with the run up to that point kept as its partial result.
"""
from __future__ import annotations

import numpy as np

from dcsim.core.component import walk
from dcsim.solve.simulate import SimulationError

# Passing a bound by more than this fraction of the allowed range counts; far above numerical noise at a parked end
# (atol x nominal ~ 1e-7 m on a stroke of 0.1-1 m), far below an excursion anyone would accept as 'at the end'.
RELATIVE_TOLERANCE = 1e-3


def declared_limits(system) -> list[tuple]:
    """(component, variable, lower, upper, hint) of every component under `system` that declares limits."""
    out = []
    for comp in walk(system):
        declare = getattr(comp, "travel_limits", None)
        if callable(declare):
            out += [(comp, *limit) for limit in declare()]
    return out


def check_travel(system, sol):
    """Raise a SimulationError at the first output time any declared limit is passed (the run before it kept)."""
    first = None
    for comp, name, lower, upper, hint in declared_limits(system):
        if name not in sol:
            continue
        lo, hi = (sol.param(b) if isinstance(b, str) else float(b) for b in (lower, upper))
        values = np.asarray(sol[name], float)
        tol = RELATIVE_TOLERANCE * max(hi - lo, 0.0)
        outside = np.flatnonzero((values < lo - tol) | (values > hi + tol))
        if outside.size and (first is None or outside[0] < first[0]):
            first = (int(outside[0]), comp, name, lo, hi, hint, values)
    if first is None:
        return
    k, comp, name, lo, hi, hint, values = first
    end = "lower end" if values[k] < lo else "upper end"
    worst = float(values.min() if values[k] < lo else values.max())
    raise SimulationError(
        f"{comp.describe()}: {name} = {values[k] * 1e3:.1f} mm at t = {sol.t[k]:.4g} s is past the {end} of its "
        f"travel {lo * 1e3:.0f} .. {hi * 1e3:.0f} mm (it would reach {worst * 1e3:.1f} mm) and nothing holds it; "
        f"{hint}; the run up to t = {sol.t[k]:.4g} s is kept as partial", partial=sol.head(k + 1))
