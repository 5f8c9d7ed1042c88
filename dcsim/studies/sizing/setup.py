"""The `sizing:` and `design:` sections of a model, read and checked: the SizingSetup of a sizing.

The model says what to size in a `sizing:` section (defaults in SIZING_DEFAULTS):

    sizing:
      line_pressure: acc.p            # the low-pressure line's pressure state
      accumulator: acc                # its accumulator component
      losses: [cp, rv_lp]             # components whose losses the objective counts
      p_min: 15 bar
      p_max: 28 bar
      weights: [0, 200, 1000]         # J per litre of accumulator volume
      mesh_dt: 20 ms
      method: full                    # or staged (source, line_port, outer_max, outer_tol)

and marks the design variables (with their bounds) under `design:`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from dcsim.core.component import ModelError, nearest
from dcsim.foundations.units import to_si

SIZING_DEFAULTS = {
    "line_pressure": "acc.p",
    "accumulator": "acc",
    "losses": [],
    "p_min": "15 bar",
    "p_max": "28 bar",
    "compression_ratio_max": 4.0,
    "weights": [0.0, 200.0, 1000.0],
    "mesh_dt": None,
    "degree": 3,
    "max_iter": 200,
    "method": "full",      # full: collocation of the whole DAE (full.py); staged: the torn-out source
    "source": None,        # staged: the source's components (default: the accumulator and the loss owners)
    "line_port": None,     # staged: the port whose node is the line (default: <accumulator>.A)
    "outer_max": 4,        # staged: largest number of machine runs per weight
    "outer_tol": 0.01,     # staged: design change and line-pressure gap (relative) that end the iterations
}
METHODS = ("full", "staged")


class SizingError(RuntimeError):
    """The bounds cannot be met: the message says which constraint binds and where in the cycle."""

    def __init__(self, message, report: dict | None = None):
        super().__init__(message)
        self.report = report or {}


@dataclass
class SizingSetup:
    line_pressure: str
    accumulator: str
    loss_owners: list
    p_min: float
    p_max: float
    r_max: float
    weights: list
    mesh_dt: float | None
    degree: int
    max_iter: int
    design: dict = field(default_factory=dict)  # parameter name -> (lower, upper) SI
    method: str = "full"
    source: list = field(default_factory=list)
    line_port: str = ""
    outer_max: int = 4
    outer_tol: float = 0.01

    @classmethod
    def from_model(cls, model) -> "SizingSetup":
        raw = {**SIZING_DEFAULTS, **(model.data.get("sizing") or {})}
        unknown = set(raw) - set(SIZING_DEFAULTS)
        if unknown:
            key = sorted(unknown)[0]
            raise ModelError(f"{model.source}: sizing.{key}: unknown key{nearest(key, SIZING_DEFAULTS)}; valid: "
                             f"{', '.join(SIZING_DEFAULTS)}")
        dae = model.dae
        design = {d.name: d.design for d in dae.p if d.design is not None}
        if not design and model.data.get("design") and getattr(model, "variant", None) not in (None, "dc"):
            raise ModelError(f"{model.source}: the {model.variant} system has no low-pressure source to size; "
                             f"design: marks the DC machine's (drop --system {model.variant})")
        if not design:
            raise ModelError(f"{model.source}: no design variables: mark some under 'design:' (e.g. acc.V0: [1 L, "
                             f"20 L])")
        if raw["line_pressure"] not in dae.x_names:
            raise ModelError(f"{model.source}: sizing.line_pressure: '{raw['line_pressure']}' is not a state"
                             f"{nearest(raw['line_pressure'], dae.x_names)}")
        owners = {pt.where for pt in dae.powers}
        for o in raw["losses"]:
            if o not in owners:
                raise ModelError(f"{model.source}: sizing.losses: no losses booked by '{o}'{nearest(o, owners)}")
        if raw["method"] not in METHODS:
            raise ModelError(f"{model.source}: sizing.method: '{raw['method']}' is not one of {list(METHODS)}")
        dt = to_si(raw["mesh_dt"], "s") if raw["mesh_dt"] is not None else None
        source = list(raw["source"] or dict.fromkeys([raw["accumulator"], *raw["losses"]]))
        return cls(raw["line_pressure"], raw["accumulator"], list(raw["losses"]), to_si(raw["p_min"], "Pa"),
                   to_si(raw["p_max"], "Pa"), float(raw["compression_ratio_max"]),
                   [float(to_si(w, "J/L")) if isinstance(w, str) else float(w) for w in raw["weights"]], dt,
                   int(raw["degree"]), int(raw["max_iter"]), design, raw["method"], source,
                   raw["line_port"] or f"{raw['accumulator']}.A", int(raw["outer_max"]), float(raw["outer_tol"]))


def cycle_name(cycle) -> str:
    """How reports name a cycle: its name, its file, or the model's own."""
    return str(getattr(cycle, "name", None) or getattr(cycle, "source", None) or "the model's cycle")


def loss_terms(dae, owners) -> list[str]:
    """The loss power terms booked by the components the objective counts."""
    return [pt.name for pt in dae.powers if pt.role == "loss" and (pt.where in owners or pt.owner.path in owners)]
