"""Flatten a component tree into one semi-explicit index-1 DAE.

    x' = f(t, x, z, u, p),   0 = g(t, x, z, u, p)

Steps: build every component; resolve connections into nodes (across equal, through summing to zero, an unconnected
through is zero); remove signed aliases (a = +-b, a = 0); check balance (equations == algebraic unknowns) and the
structural index (dg/dz of full structural rank); scale by nominal values and freeze into CasADi functions.
Nothing here knows what a component is physically.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as cs
import numpy as np

from dcsim.core.component import Component, walk, Decl, ModelError, PowerTerm, nearest
from dcsim.core.ports import Port


# ------------------------------------------------------------------------------------------------ building
def _build_tree(comp: Component):
    for name in comp._built_children:  # children a previous build() added: build them anew
        comp.children.pop(name, None)
    before = set(comp.children)
    comp._reset_declarations()
    comp._building = True
    try:
        comp.build()
    finally:
        comp._building = False
    comp._built_children = [n for n in comp.children if n not in before]
    for child in comp.children.values():
        _build_tree(child)


def _resolve_port(scope: Component, ref) -> Port:
    if isinstance(ref, Port):
        return ref
    if not isinstance(ref, str) or "." not in ref:
        raise ModelError(f"connection in '{scope.path or 'model'}': '{ref}' is not a port name like 'pump.A'")
    comp_path, port_name = ref.rsplit(".", 1)
    comp = scope[comp_path]
    if port_name not in comp.ports:
        raise ModelError(f"connection in '{scope.path or 'model'}': {comp.describe()} has no port '{port_name}'"
                         f"{nearest(port_name, comp.ports)}; its ports: {', '.join(comp.ports) or 'none'}")
    return comp.ports[port_name]


def connection_nodes(components) -> tuple[list[list[Port]], list[Port]]:
    """Union-find over ports: the connection sets, and the ports connected to nothing."""
    parent: dict[str, str] = {}
    ports: dict[str, Port] = {}

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for comp in components:
        for port in comp.ports.values():
            parent[port.path] = port.path
            ports[port.path] = port
    for comp in components:
        for conn in comp.connections + comp._build_connections:
            resolved = [_resolve_port(comp, ref) for ref in conn]
            first = resolved[0]
            for other in resolved[1:]:
                if other.domain is not first.domain:
                    raise ModelError(
                        f"cannot connect {first.path} ({first.domain.name}) with {other.path} "
                        f"({other.domain.name}): ports of different kinds")
                parent[find(other.path)] = find(first.path)
    groups: dict[str, list[Port]] = {}
    for path in ports:
        groups.setdefault(find(path), []).append(ports[path])
    nodes = [g for g in groups.values() if len(g) > 1]
    loose = [g[0] for g in groups.values() if len(g) == 1]
    return nodes, loose


# ------------------------------------------------------------------------------------------ alias removal
def _alias_pair(residual):
    """(a, sign, b) when residual is a -/+ b, -a, or a with a, b symbols; b None means a = 0."""
    r = residual
    if r.is_symbolic():
        return r, 1.0, None
    if r.n_dep() == 1 and r.is_op(cs.OP_NEG) and r.dep(0).is_symbolic():
        return r.dep(0), 1.0, None
    if r.n_dep() == 2 and (r.is_op(cs.OP_SUB) or r.is_op(cs.OP_ADD)):
        a, b = r.dep(0), r.dep(1)
        if a.is_symbolic() and b.is_symbolic():
            return a, (1.0 if r.is_op(cs.OP_SUB) else -1.0), b
    return None


@dataclass
class _AliasSets:
    """Signed union-find: value(v) = sign(v) * value(root(v))."""

    parent: dict = field(default_factory=dict)
    sign: dict = field(default_factory=dict)

    def add(self, key):
        self.parent.setdefault(key, key)
        self.sign.setdefault(key, 1.0)

    def find(self, key):
        s = 1.0
        while self.parent[key] != key:
            s *= self.sign[key]
            key = self.parent[key]
        return key, s

    def union(self, a, b, sign) -> bool:
        """Record a = sign * b. False when they were already related (the equation is not an alias)."""
        ra, sa = self.find(a)
        rb, sb = self.find(b)
        if ra == rb:
            return False
        self.parent[ra] = rb
        self.sign[ra] = sign * sb / sa
        return True


ZERO = "<zero>"


def _eliminate_aliases(equations, kinds: dict[str, str], syms: dict[str, cs.SX]):
    """Return (kept equations, {eliminated name: (sign, representative name or ZERO)})."""
    sets = _AliasSets()
    kept = []
    for residual, owner, label in equations:
        pair = _alias_pair(residual)
        if pair is None:
            kept.append((residual, owner, label))
            continue
        a, sign, b = pair
        a_name = a.name()
        b_name = b.name() if b is not None else ZERO
        if kinds.get(a_name) != "z" and kinds.get(b_name) != "z":
            if kinds.get(a_name) == "x" and kinds.get(b_name, "x") == "x":
                other = f"state {b_name}" if b is not None else "zero"
                raise ModelError(
                    f"states {a_name}, {b_name} alias each other ({owner.describe()}, {label or 'equation'}): "
                    f"state {a_name} is tied to {other} algebraically (index > 1). Put a restriction (orifice, "
                    f"line) between two energy stores or merge them into one.")
            kept.append((residual, owner, label))  # no algebraic to remove: a real constraint
            continue
        sets.add(a_name)
        sets.add(b_name)
        if not sets.union(a_name, b_name, sign):
            kept.append((residual, owner, label))
    classes: dict[str, list[str]] = {}
    for key in sets.parent:
        classes.setdefault(sets.find(key)[0], []).append(key)
    rank = {"x": 0, "zero": 1, "u": 2, "p": 2, "z": 3}
    aliases = {}
    for members in classes.values():
        fixed = [m for m in members if m == ZERO or kinds[m] != "z"]
        states = [m for m in fixed if m != ZERO and kinds[m] == "x"]
        if len(fixed) > 1:
            what = ", ".join(fixed)
            if len(states) > 1:
                raise ModelError(f"states {what} alias each other through connections: two energy stores are "
                                 f"joined without a restriction between them (index > 1). Put a restriction "
                                 f"(orifice, line) between them or merge them into one volume.")
            raise ModelError(f"{what} are forced equal by connections; at most one of them may be a state, "
                             f"input, parameter or zero")
        rep = fixed[0] if fixed else min(members, key=lambda m: rank[kinds[m]])
        _, s_rep = sets.find(rep)
        for m in members:
            if m == rep or m == ZERO:
                continue
            _, s_m = sets.find(m)
            aliases[m] = (s_m / s_rep, rep)
    return kept, aliases


# ------------------------------------------------------------------------------------------ index check
def _max_matching(rows: list[list[int]], n_cols: int):
    """Bipartite maximum matching (augmenting paths). rows[i] = columns of row i. Returns col->row."""
    match_col = [-1] * n_cols
    for r0 in range(len(rows)):
        # iterative DFS for an augmenting path from row r0
        seen = set()
        stack = [(r0, iter(rows[r0]))]
        path = []
        found = False
        while stack:
            r, it = stack[-1]
            advanced = False
            for c in it:
                if c in seen:
                    continue
                seen.add(c)
                if match_col[c] == -1:
                    path.append((r, c))
                    found = True
                    break
                path.append((r, c))
                stack.append((match_col[c], iter(rows[match_col[c]])))
                advanced = True
                break
            if found:
                break
            if not advanced:
                stack.pop()
                if path:
                    path.pop()
        if found:
            for r, c in path:
                match_col[c] = r
    return match_col


# --------------------------------------------------------------------------------------------- the DAE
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


def assemble(root: Component, name: str | None = None) -> DAE:
    _build_tree(root)
    comps = list(walk(root))
    x, z, u, p, outputs, powers, equations = [], [], [], [], [], [], []
    for comp in comps:
        x += comp.states
        z += comp.algebraics
        u += comp.inputs
        p += list(comp.param_decls.values())
        outputs += comp.outputs
        powers += comp.powers
        equations += [(res, comp, label) for res, label in comp.equations]
        for d in comp.states:
            if d.der is None:
                raise ModelError(f"{comp.describe()}: state '{d.name}' has no derivative equation (use der())")
    nodes, loose = connection_nodes(comps)
    for node in nodes:
        first = node[0]
        for var in first.domain.across:
            for other in node[1:]:
                equations.append((first.across[var.name] - other.across[var.name], other.owner, "connect"))
        if first.domain.through is not None:
            equations.append((sum(port.through for port in node), first.owner, "connect"))
    for port in loose:
        if port.domain.through is not None:
            equations.append((port.through, port.owner, "unconnected"))

    kinds = {d.name: "x" for d in x} | {d.name: "z" for d in z} | {d.name: "u" for d in u} | \
        {d.name: "p" for d in p}
    syms = {d.name: d.sym for d in x + z + u + p}
    for d in x + z + u + p:
        if d.sym.name() != d.name:
            raise ModelError(f"internal: symbol {d.sym.name()} declared as {d.name}")
    equations, aliases = _eliminate_aliases(equations, kinds, syms)
    z_kept = [d for d in z if d.name not in aliases]
    by_name = {d.name: d for d in z}
    for removed, (sign, rep) in aliases.items():  # a removed unknown's start guess goes to its representative
        if rep in by_name and by_name[rep].start == 0.0 and by_name[removed].start != 0.0:
            by_name[rep].start = sign * by_name[removed].start
    alias_syms = [syms[n] for n in aliases]
    alias_repl = [sign * (syms[rep] if rep != ZERO else 0) for sign, rep in aliases.values()]

    def subst(exprs):
        exprs = [cs.SX(e) for e in exprs]
        if not exprs:
            return []
        if not alias_syms:
            return exprs
        return cs.substitute(exprs, alias_syms, alias_repl)

    g = subst([e for e, _, _ in equations])
    owners = [(c, label) for _, c, label in equations]
    f = subst([d.der for d in x])
    y_out = subst([d.expr for d in outputs])
    y_pow = subst([pt.expr for pt in powers])

    # balance
    if len(g) != len(z_kept):
        per_comp = []
        for comp in comps:
            n_eq = sum(1 for c, _ in owners if c is comp)
            n_z = sum(1 for d in z_kept if d.owner is comp)
            if n_eq != n_z:
                per_comp.append(f"{comp.describe()}: {n_eq} equations, {n_z} unknowns")
        hint = ("; components whose local counts differ (connections count at the first port of a node): "
                + "; ".join(per_comp[:8])) if per_comp else ""
        raise ModelError(f"unbalanced system: {len(g)} equations for {len(z_kept)} algebraic unknowns "
                         f"({'too many equations' if len(g) > len(z_kept) else 'too few equations'}){hint}")

    zs_sym = cs.vertcat(*[d.sym for d in z_kept]) if z_kept else cs.SX(0, 1)
    g_vec = cs.vertcat(*g) if g else cs.SX(0, 1)
    index_report = _check_index_one(g_vec, zs_sym, owners, z_kept)

    # scaling and freeze
    t = cs.SX.sym("t")
    t_off = cs.SX.sym("t_offset")
    x_sym = [d.sym for d in x]
    xs = cs.SX.sym("xs", len(x))
    zs = cs.SX.sym("zs", len(z_kept))
    u2 = cs.SX.sym("u2", 2 * len(u))
    p_sym = cs.vertcat(*[d.sym for d in p], t_off)
    x_nom = [d.nominal for d in x]
    z_nom = [d.nominal for d in z_kept]
    old = x_sym + [d.sym for d in z_kept] + [d.sym for d in u]
    new = [x_nom[i] * xs[i] for i in range(len(x))] + [z_nom[i] * zs[i] for i in range(len(z_kept))] + \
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

    y_names, y_units, y_exprs = [], [], []
    for d in x:
        y_names.append(d.name), y_units.append(d.unit), y_exprs.append(d.sym)
    for d in z_kept:
        y_names.append(d.name), y_units.append(d.unit), y_exprs.append(d.sym)
    z_unit = {d.name: d.unit for d in z}
    for n, (sign, rep) in aliases.items():
        y_names.append(n), y_units.append(z_unit[n]), y_exprs.append(sign * syms[rep] if rep != ZERO else cs.SX(0))
    for d in u:
        y_names.append(d.name), y_units.append(d.unit), y_exprs.append(d.sym)
    for d, e in zip(outputs, y_out):
        y_names.append(d.name), y_units.append(d.unit), y_exprs.append(e)
    for pt, e in zip(powers, y_pow):
        y_names.append(pt.name), y_units.append("W"), y_exprs.append(e)
    dup = {n for n in y_names if y_names.count(n) > 1}
    if dup:
        raise ModelError(f"names declared twice: {sorted(dup)}")
    out_fun = cs.Function("out", args, [scaled(y_exprs)], arg_names, ["y"])
    start_exprs = [cs.SX(d.start) for d in x]
    start_fun = cs.Function("start", [p_sym], [cs.vertcat(*start_exprs) if x else cs.SX(0, 1)])

    report = {
        "states": len(x), "algebraics": len(z_kept), "equations": len(g) + len(x), "inputs": len(u),
        "parameters": len(p), "aliases_removed": len(aliases), "outputs": len(y_names),
        "power_terms": len(powers), **index_report,
        "components": sum(1 for c in comps if not c.children),
    }
    return DAE(name or root.name, x, z_kept, u, p, powers, aliases, dae_fun, out_fun, start_fun, y_names, y_units,
               {"t": t, "xs": xs, "zs": zs, "u2": u2, "p": p_sym, "ode": ode_s, "alg": alg, "quad": quad,
                "x_sym": x_sym, "z_sym": [d.sym for d in z_kept], "u_sym": [d.sym for d in u],
                "alias_from": alias_syms, "alias_to": alias_repl},
               report)


def _check_index_one(g_vec, z_sym, owners, z_decls) -> dict:
    n = z_sym.numel()
    if n == 0:
        return {"index1": True, "structural_rank": 0}
    sp = cs.jacobian_sparsity(g_vec, z_sym)
    rank = cs.sprank(sp)
    if rank == n:
        return {"index1": True, "structural_rank": rank}
    rows = [[] for _ in range(n)]
    rr, cc = sp.get_triplet()
    for r, c in zip(rr, cc):
        rows[r].append(c)
    match_col = _max_matching(rows, n)
    matched_rows = {r for r in match_col if r != -1}
    bad_rows = [i for i in range(n) if i not in matched_rows]
    bad_cols = [j for j in range(n) if match_col[j] == -1]
    comps = sorted({owners[i][0].describe() for i in bad_rows} | {z_decls[j].owner.describe() for j in bad_cols})
    unknowns = [z_decls[j].name for j in bad_cols]
    raise ModelError(
        f"the algebraic equations are structurally singular (rank {rank} of {n}): the system is not index 1. "
        f"Unknowns no equation can determine: {unknowns[:10]}. Components involved: {comps[:10]}. Usually two "
        f"stiff parts are joined without a capacitance (volume) or conductance between them, or a state is "
        f"constrained algebraically.")
