"""Physical limits a finished run must have stayed within, declared by the components that know them.

A component may offer `travel_limits()`: [(variable, lower, upper, what to change)], a bound a number or the name of
a parameter. A cylinder without end stops declares its stroke: nothing in its equations stops the rod at an end, so
a run that leaves the stroke is not a valid result. It becomes a SimulationError naming the component and the time
the limit was first passed, with the run up to that point kept as its partial result.
"""
from __future__ import annotations

import numpy as np

from dcsim.core.component import ModelError, walk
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


def check_start(system, dae, params: dict, x0: dict | None = None):
    """A start value outside a declared travel (a load's x0 past the cylinder's stroke) is a fault of the values:
    a ModelError before any solving (the steady-start search would fail on it with a misleading 'load cannot be
    held'). params: {DAE parameter: SI value} of the run; x0: start values given instead."""
    limits = declared_limits(system)
    if not limits:
        return
    p = dae.p_values(params)  # the run's vector: its values and the trailing time offset
    start = dict(zip(dae.x_names, np.asarray(dae.start_fun(p), float).ravel()))
    start.update(x0 or {})
    for comp, name, lower, upper, _ in limits:
        # the rod's x is the load's state, through the connection (an alias maps straight to its representative)
        sign, rep = dae.aliases.get(name, (1.0, name))
        if rep not in start:
            continue
        value = sign * start[rep]
        lo, hi = (params.get(b, comp.values.get(b.rsplit(".", 1)[-1], np.nan)) if isinstance(b, str) else float(b)
                  for b in (lower, upper))
        tol = RELATIVE_TOLERANCE * max(hi - lo, 0.0)
        if value < lo - tol or value > hi + tol:
            raise ModelError(f"{comp.describe()}: {name} starts at {value * 1e3:.1f} mm (the start value of {rep}), "
                             f"outside its travel {lo * 1e3:.0f} .. {hi * 1e3:.0f} mm; give a start position inside "
                             f"the stroke")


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
