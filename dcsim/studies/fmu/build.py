"""The model's DAE as an ODE for an FMI 3.0 Model Exchange FMU, written with CasADi's DaeBuilder.

Plain FMI importers integrate x' = f(t, x, u, p) only: algebraic equations (which CasADi would put in the
fmi-ls-dae layered standard) are ignored, silently. So the algebraics z are solved inside the right-hand side by a
`fast_newton` rootfinder on g(t, x, z, u, p) = 0 (the only CasADi rootfinder whose generated C compiles), started
by continuation from the consistent steady start. fast_newton has no line search and reports success even after its last
iteration, so one more Newton step measures the distance to the solution (its 2-norm, relative to the nominal
values); above the tolerance, or for a derivative that is not finite, an assertion makes the FMU return fmi3Error
instead of a wrong derivative.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as cs
import numpy as np

from dcsim.core.component import ModelError, nearest

RESIDUAL_OUTPUT = "residual_norm"
DEFAULT_KINDS = ("Pa", "m", "m/s", "rad", "rad/s")  # states shown by default: pressures, positions, velocities


@dataclass
class FmuStart:
    """The consistent start the FMU's start values come from (SI): parameters, inputs at t0, scaled x and z."""

    p: np.ndarray
    u0: np.ndarray
    xs: np.ndarray
    zs: np.ndarray
    cycle: str = ""


@dataclass
class FmuLayout:
    """What the FMU holds, by dcsim name: for modelDescription.xml and the check."""

    name: str
    states: list[str]
    inputs: list[str]
    parameters: list[str]
    outputs: list[str]
    descriptions: dict = field(default_factory=dict)
    starts: dict = field(default_factory=dict)  # name -> SI start value, written in full precision


def consistent_start(model, cycle=None) -> FmuStart:
    """dcsim's steady start for the cycle's inputs at t = 0 (the model's default cycle, else zero inputs)."""
    dae, sim = model.dae, model.simulator
    cycle = model.resolve_cycle(cycle)
    p = dae.p_values({d.name: d.owner.values[d.name.rsplit(".", 1)[1]] for d in dae.p})
    u2 = np.zeros(2 * len(dae.u))
    if cycle is not None:
        units = dict(zip(dae.u_names, (d.unit for d in dae.u)))
        if model.machine is not None:
            cycle = model.machine.cycle_for(cycle, model.variant, units)
        u0 = sim.sample_inputs(np.array([0.0]), cycle.bind(units))[:, 0]
        u2[0::2] = u0  # held constant: offset = value, slope = 0
    steady = model.run_settings.get("steady_start", True)
    xs, zs = sim.start(p, 0.0, u2, bool(steady), None)
    return FmuStart(p, u2[0::2].copy(), xs, zs, cycle.source if cycle is not None else "")


def default_outputs(dae) -> list[str]:
    """Pressures, positions and velocities among the states, and the shaft and rod powers."""
    names = [d.name for d in dae.x if d.unit in DEFAULT_KINDS]
    return names + [pt.name for pt in dae.powers if pt.label in ("shaft_in", "actuator_out")]


def algebraic_solution(dae, start: FmuStart, max_iter: int = 30):
    """(zs(par), correction(zs, par), par symbol pieces): the rootfinder for the scaled algebraics and the size of
    the Newton step still left at its result, par = [t, xs, u2, p]."""
    nx, nz, nu, npar = len(dae.x), len(dae.z), len(dae.u), len(dae.p) + 1
    t, xs, zs = cs.MX.sym("t"), cs.MX.sym("xs", nx), cs.MX.sym("zs", nz)
    u2, p = cs.MX.sym("u2", 2 * nu), cs.MX.sym("p", npar)
    alg = dae.dae_fun(t, xs, zs, u2, p)[1]
    par = cs.vertcat(t, xs, u2, p)
    g = cs.Function("g_alg", [zs, par], [alg])
    solve = cs.rootfinder("z_solve", "fast_newton", g, {"max_iter": max_iter, "abstol": 1e-14,
                                                         "abstolStep": 1e-14})
    step = cs.rootfinder("z_step", "fast_newton", g, {"max_iter": 1, "abstol": 0.0, "abstolStep": 0.0})
    return solve, step


def describe(dae) -> dict:
    """A line for each state, algebraic, input and power term: what it is and whose it is."""
    text = {}
    for kind, decls in (("state", dae.x), ("algebraic", dae.z), ("input", dae.u)):
        for d in decls:
            text[d.name] = f"{kind} of {type(d.owner).__name__} '{d.owner.path}'"
    for pt in dae.powers:
        text[pt.name] = (f"power, role {pt.role} ({pt.label}{', ' + pt.part if pt.part else ''}) of "
                         f"{type(pt.owner).__name__} '{pt.owner.path}'")
    return text


def fmu_builder(dae, start: FmuStart, outputs: list[str] | None = None, name: str = "dcsim_model",
                tol: float = 1e-6, max_iter: int = 30, stages: int = 3):
    """(DaeBuilder, FmuLayout) of the model: states x (SI), inputs u, tunable parameters p, chosen outputs."""
    outputs = list(outputs or default_outputs(dae))
    for out in outputs:
        if out not in dae.y_names:
            raise ModelError(f"--outputs {out}: no variable '{out}' in the model{nearest(out, dae.y_names)}")
        if out in dae.u_names:
            raise ModelError(f"--outputs {out}: '{out}' is an input of the FMU already")
    db = cs.DaeBuilder(name)
    t = db.add("time", "independent")
    x_si = start.xs * dae.x_nom
    X = [db.add(d.name, {"unit": d.unit, "nominal": float(d.nominal), "start": float(x_si[i]), "initial": "exact"})
         for i, d in enumerate(dae.x)]
    U = [db.add(d.name, "input", {"unit": d.unit, "start": float(start.u0[k])}) for k, d in enumerate(dae.u)]
    P = [db.add(d.name, "parameter", "tunable", {"unit": d.unit, "start": float(start.p[i])})
         for i, d in enumerate(dae.p)]
    xs = cs.vertcat(*[X[i] / dae.x_nom[i] for i in range(len(X))])
    u2 = cs.vertcat(*[v for uk in U for v in (uk, 0)])  # each input held at its value: offset, zero slope
    p = cs.vertcat(*P, 0)  # t_offset = 0: the FMU's time is the model's time
    par = cs.vertcat(t, xs, u2, p)
    solve, step = algebraic_solution(dae, start, max_iter)
    # guess: continuation from the steady start, where the algebraics are known, to the point asked for, in
    # `stages` steps along the straight line of (t, x, u, p): Newton without line search stays in reach
    par0 = cs.DM(np.concatenate([[0.0], start.xs, np.ravel(np.column_stack([start.u0, 0 * start.u0])), start.p]))
    zs = cs.DM(start.zs)
    for k in range(1, stages + 1):
        zs = solve(zs, par0 + (k / stages) * (par - par0))
    # the 2-norm, not the largest entry: CasADi's generated norm_inf takes fmax over the entries, which skips NaN
    # (an all-NaN correction would read 0); a sum propagates NaN, and NaN < tol is false: an error too
    correction = cs.norm_2(step(zs, par) - zs)
    zs = zs.attachAssert(correction < tol, f"dcsim: algebraic equations not solved (Newton correction >= {tol})")
    ode = dae.dae_fun(t, xs, zs, u2, p)[0]
    # a NaN or infinite parameter can spoil the derivative without touching the algebraics (cyl.d_K enters the
    # chamber pressure derivative only): refuse that derivative as well
    ode = ode.attachAssert(cs.norm_2(ode) < cs.inf, "dcsim: state derivative not finite (a parameter or input "
                                                    "NaN or infinite?)")
    for i, d in enumerate(dae.x):
        db.eq(db.der(X[i]), ode[i] * d.nominal)
    y = dae.out_fun(t, xs, zs, u2, p)
    text = describe(dae)
    for out in outputs:
        k = dae.y_names.index(out)
        if out in dae.x_names:
            db.set_causality(out, "output")
        else:
            db.eq(db.add(out, "output", {"unit": dae.y_units[k]}), y[k])
    db.eq(db.add(RESIDUAL_OUTPUT, "output", {"unit": "1"}), correction)
    text[RESIDUAL_OUTPUT] = (f"Newton correction (2-norm) of the algebraic unknowns relative to their nominal "
                             f"values (fast_newton, {max_iter} iterations); at or above {tol} the FMU returns an error")
    layout = FmuLayout(name, dae.x_names, dae.u_names, dae.p_names, outputs + [RESIDUAL_OUTPUT], text,
                       {**dict(zip(dae.x_names, map(float, x_si))), **dict(zip(dae.u_names, map(float, start.u0))),
                        **dict(zip(dae.p_names, map(float, start.p)))})
    return db, layout
