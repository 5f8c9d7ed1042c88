"""The energy ledger: integrals of the power terms that components declare, grouped by role, kind and component.

The balance closes when every component's declared losses and stored power equal the net power through its ports:
    E_in = E_out + E_losses + E_stored.
"""
from __future__ import annotations


def ledger_from_terms(terms, gross_in: float) -> dict:
    """terms: [(PowerTerm, energy J)]. Returns totals, by label, by component, and the relative closure."""
    inputs, outputs, losses, stored, by_component = {}, {}, {}, {}, {}
    for pt, energy in terms:
        bucket = {"in": inputs, "out": outputs, "loss": losses, "stored": stored}[pt.role]
        bucket[pt.label] = bucket.get(pt.label, 0.0) + energy
        if pt.role == "loss":
            comp = by_component.setdefault(pt.where, {})
            comp[pt.label] = comp.get(pt.label, 0.0) + energy
    e_in, e_out = sum(inputs.values()), sum(outputs.values())
    e_loss, e_stored = sum(losses.values()), sum(stored.values())
    residual = e_in - e_out - e_loss - e_stored
    scale = max(gross_in, abs(e_out), 1e-12)
    return {
        "in": inputs, "out": outputs, "losses": losses, "stored_by": stored,
        "losses_by_component": by_component,
        "in_total": e_in, "out_total": e_out, "loss_total": e_loss, "stored": e_stored,
        "gross_in": gross_in, "residual": residual, "closure_rel": residual / scale,
    }
