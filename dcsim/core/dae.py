"""The frozen DAE: one scaled CasADi function for the equations, one for all outputs, and the names to read them.

`freeze` is the last assembly pass: it scales every variable by its nominal value (x = x_nom * xs, z = z_nom * zs),
turns each input into (offset, slope) of a piecewise linear signal and builds the CasADi functions.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np

from dcsim.core.aliases import ZERO
from dcsim.core.component import Decl, ModelError, PowerTerm, nearest
from dcsim.core.nodes import FlatModel


@dataclass
class DAE:
    """A frozen, scaled semi-explicit DAE and everything needed to read its results by name.

    Scaled variables: x = x_nom * xs, z = z_nom * zs. Each input u_k is passed as (offset, slope) so that
    u_k(t) = offset + slope * (t + t_offset) is continuous and piecewise linear between output points; t_offset is
    the last parameter, so one integrator serves every chunk of a long run.
    """

    name: str
    x: list[Decl]
    z: list[Decl]
    u: list[Decl]
    p: list[Decl]
    powers: list[PowerTerm]
    aliases: dict
    dae_fun: cs.Function  # (t, xs, zs, u2, p) -> (ode_s, alg, quad)
    out_fun: cs.Function  # (t, xs, zs, u2, p) -> y
    start_fun: cs.Function  # (p) -> x start
    y_names: list[str]
    y_units: list[str]
    sym: dict  # symbolic pieces for reuse by other transcriptions (collocation)
    report: dict

    @property
    def x_names(self):
        return [d.name for d in self.x]

    @property
    def z_names(self):
        return [d.name for d in self.z]

    @property
    def p_names(self):
        return [d.name for d in self.p]

    @property
    def u_names(self):
        return [d.name for d in self.u]

    @property
    def x_nom(self):
        return np.array([d.nominal for d in self.x])

    @property
    def z_nom(self):
        return np.array([d.nominal for d in self.z])

    def p_values(self, overrides: dict | None = None) -> np.ndarray:
        """Parameter vector (SI) with overrides {dotted name: SI value}; the trailing t_offset is 0."""
        values = np.array([d.value for d in self.p] + [0.0])
        for name, v in (overrides or {}).items():
            if name not in self._p_index:
                raise ModelError(f"unknown parameter '{name}'{nearest(name, self._p_index)}")
            values[self._p_index[name]] = v
        return values

    def expression_function(self, exprs) -> cs.Function:
        """f(x, z, u, p) -> exprs, all SI: expressions of the components' own symbols (a port's flow, a
        parameter), evaluated after a run on its states, algebraics and inputs (Solution.evaluate)."""
        s = self.sym
        exprs = [cs.SX(e) for e in exprs]
        if s["alias_from"]:
            exprs = cs.substitute(exprs, s["alias_from"], s["alias_to"])
        args = [cs.vertcat(*v) if v else cs.SX(0, 1) for v in (s["x_sym"], s["z_sym"], s["u_sym"])]
        return cs.Function("probe", [*args, s["p"]], [cs.vertcat(*exprs) if exprs else cs.SX(0, 1)],
                           ["x", "z", "u", "p"], ["e"])

    def __post_init__(self):
        self._p_index = {d.name: i for i, d in enumerate(self.p)}
        self._y_index = {n: i for i, n in enumerate(self.y_names)}


def freeze(flat: FlatModel):
    """The last pass: scale, build the DAE, output and start functions, and the report."""
    x, z, u, p, powers = flat.x, flat.z, flat.u, flat.p, flat.powers
    g = [e for e, _, _ in flat.equations]
    f = flat.substitute([d.der for d in x])
    y_out = flat.substitute([d.expr for d in flat.outputs])
    y_pow = flat.substitute([pt.expr for pt in powers])

    t = cs.SX.sym("t")
    t_off = cs.SX.sym("t_offset")
    x_sym = [d.sym for d in x]
    xs = cs.SX.sym("xs", len(x))
    zs = cs.SX.sym("zs", len(z))
    u2 = cs.SX.sym("u2", 2 * len(u))
    p_sym = cs.vertcat(*[d.sym for d in p], t_off)
    x_nom = [d.nominal for d in x]
    z_nom = [d.nominal for d in z]
    old = x_sym + [d.sym for d in z] + [d.sym for d in u]
    new = [x_nom[i] * xs[i] for i in range(len(x))] + [z_nom[i] * zs[i] for i in range(len(z))] + \
          [u2[2 * k] + u2[2 * k + 1] * (t + t_off) for k in range(len(u))]

    def scaled(exprs):
        if not exprs:
            return cs.SX(0, 1)
        return cs.vertcat(*cs.substitute([cs.SX(e) for e in exprs], old, new))

    ode_s = scaled([f[i] / x_nom[i] for i in range(len(x))])
    alg = scaled(g)
    quad_terms = scaled(y_pow)
    abs_in = sum(cs.fabs(e) for e, pt in zip(cs.vertsplit(quad_terms) if powers else [], powers) if pt.role == "in")
    quad = cs.vertcat(quad_terms, abs_in if powers else 0)
    args = [t, xs, zs, u2, p_sym]
    arg_names = ["t", "xs", "zs", "u2", "p"]
    dae_fun = cs.Function("dae", args, [ode_s, alg, quad], arg_names, ["ode", "alg", "quad"])

    y_names, y_units, y_exprs = output_table(flat, y_out, y_pow)
    out_fun = cs.Function("out", args, [scaled(y_exprs)], arg_names, ["y"])
    start_exprs = [cs.SX(d.start) for d in x]
    start_fun = cs.Function("start", [p_sym], [cs.vertcat(*start_exprs) if x else cs.SX(0, 1)])

    report = {
        "states": len(x), "algebraics": len(z), "equations": len(g) + len(x), "inputs": len(u),
        "parameters": len(p), "aliases_removed": len(flat.aliases), "outputs": len(y_names),
        "power_terms": len(powers), **flat.report,
        "components": sum(1 for c in flat.components if not c.children),
    }
    flat.dae = DAE(flat.name, x, z, u, p, powers, flat.aliases, dae_fun, out_fun, start_fun, y_names, y_units,
                   {"t": t, "xs": xs, "zs": zs, "u2": u2, "p": p_sym, "ode": ode_s, "alg": alg, "quad": quad,
                    "x_sym": x_sym, "z_sym": [d.sym for d in z], "u_sym": [d.sym for d in u],
                    "alias_from": flat.alias_from, "alias_to": flat.alias_to},
                   report)


def output_table(flat: FlatModel, y_out, y_pow) -> tuple[list, list, list]:
    """(names, units, SI expressions) of everything a run reports: states, algebraics, removed aliases, inputs,
    outputs and power terms. A name declared twice is an error."""
    y_names, y_units, y_exprs = [], [], []
    for d in flat.x + flat.z:
        y_names.append(d.name), y_units.append(d.unit), y_exprs.append(d.sym)
    z_unit = {d.name: d.unit for d in flat.z_declared}
    syms = {d.name: d.sym for d in flat.x + flat.z_declared + flat.u + flat.p}
    for n, (sign, rep) in flat.aliases.items():
        y_names.append(n), y_units.append(z_unit[n]), y_exprs.append(sign * syms[rep] if rep != ZERO else cs.SX(0))
    for d in flat.u:
        y_names.append(d.name), y_units.append(d.unit), y_exprs.append(d.sym)
    for d, e in zip(flat.outputs, y_out):
        y_names.append(d.name), y_units.append(d.unit), y_exprs.append(e)
    for pt, e in zip(flat.powers, y_pow):
        y_names.append(pt.name), y_units.append("W"), y_exprs.append(e)
    dup = {n for n in y_names if y_names.count(n) > 1}
    if dup:
        raise ModelError(f"names declared twice: {sorted(dup)}")
    return y_names, y_units, y_exprs
