"""The structural passes: balance (as many algebraic equations as algebraic unknowns) and index 1 (dg/dz of full
structural rank). A failure names the unknowns and the components involved, since that is where the fix goes.
"""
from __future__ import annotations

import casadi as cs

from dcsim.core.component import ModelError
from dcsim.core.nodes import FlatModel, unconnected_text


def check_balance(flat: FlatModel):
    """Equations == algebraic unknowns, else an error listing the components whose own counts differ."""
    n_eq, n_z = len(flat.equations), len(flat.z)
    if n_eq == n_z:
        return
    per_comp = []
    for comp in flat.components:
        comp_eq = sum(1 for _, c, _ in flat.equations if c is comp)
        comp_z = sum(1 for d in flat.z if d.owner is comp)
        if comp_eq != comp_z:
            per_comp.append(f"{comp.describe()}: {comp_eq} equations, {comp_z} unknowns")
    hint = ("; components whose local counts differ (connections count at the first port of a node): "
            + "; ".join(per_comp[:8])) if per_comp else ""
    loose = unconnected_text(flat)
    lead = f"unconnected ports: {loose}; connect the one that should be (a signal input has no value open). " \
        if loose and n_eq < n_z else ""
    raise ModelError(f"{lead}unbalanced system: {n_eq} equations for {n_z} algebraic unknowns "
                     f"({'too many equations' if n_eq > n_z else 'too few equations'}){hint}")


def check_index_one(flat: FlatModel):
    """dg/dz must have full structural rank; the rank goes into the report."""
    z_sym = cs.vertcat(*[d.sym for d in flat.z]) if flat.z else cs.SX(0, 1)
    g_vec = cs.vertcat(*[e for e, _, _ in flat.equations]) if flat.equations else cs.SX(0, 1)
    try:
        flat.report.update(structural_index_report(g_vec, z_sym, [(c, label) for _, c, label in flat.equations],
                                                   flat.z))
    except ModelError as exc:
        loose = unconnected_text(flat)
        raise ModelError(f"unconnected ports: {loose}; {exc}" if loose else str(exc)) from None


def structural_index_report(g_vec, z_sym, owners, z_decls) -> dict:
    """{'index1': True, 'structural_rank': n}, or a ModelError naming what no equation can determine."""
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
    match_col = max_matching(rows, n)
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


def max_matching(rows: list[list[int]], n_cols: int):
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
