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
        where = f"{model.source}: sizing"
        try:
            model.component(raw["accumulator"])
        except ModelError:
            raise ModelError(f"{where}.accumulator: no component '{raw['accumulator']}' in the model"
                             f"{nearest(str(raw['accumulator']), model.system.children)}") from None
        dt = quantity(raw, "mesh_dt", "s", where, lower=0.0) if raw["mesh_dt"] is not None else None
        p_min, p_max = (quantity(raw, k, "Pa", where, lower=0.0) for k in ("p_min", "p_max"))
        if not p_min < p_max:
            raise ModelError(f"{where}: p_min = {raw['p_min']} is not below p_max = {raw['p_max']} (the band the "
                             f"line pressure must stay in)")
        if not isinstance(raw["weights"], list) or not raw["weights"]:
            raise ModelError(f"{where}.weights: expected a list of weights in J per litre, e.g. [0, 200, 1000]")
        weights = [quantity({"weights": w}, "weights", "J/L", where, lower=0.0, strict=False) for w in raw["weights"]]
        r_max = quantity(raw, "compression_ratio_max", "1", where, lower=1.0)
        counts = {k: whole(raw, k, where) for k in ("degree", "max_iter", "outer_max")}
        source = list(raw["source"] or dict.fromkeys([raw["accumulator"], *raw["losses"]]))
        return cls(raw["line_pressure"], raw["accumulator"], list(raw["losses"]), p_min, p_max, r_max, weights, dt,
                   counts["degree"], counts["max_iter"], design, raw["method"], source,
                   raw["line_port"] or f"{raw['accumulator']}.A", counts["outer_max"],
                   quantity(raw, "outer_tol", "1", where, lower=0.0))


def quantity(raw: dict, key: str, unit: str, where: str, lower: float, strict: bool = True) -> float:
    """raw[key] in SI (a number or 'number unit'), finite and above `lower` (at least, when not `strict`)."""
    import math

    from dcsim.foundations.units import UnitError

    value = raw[key]
    try:
        si = float(to_si(value, unit)) if not isinstance(value, bool) else math.nan
    except (UnitError, TypeError, ValueError) as exc:
        raise ModelError(f"{where}.{key}: {exc}") from None
    if not (math.isfinite(si) and (si > lower if strict else si >= lower)):
        raise ModelError(f"{where}.{key}: {value}: expected a value {'above' if strict else 'of at least'} "
                         f"{lower:g}{'' if unit == '1' else ' ' + unit}")
    return si


def whole(raw: dict, key: str, where: str) -> int:
    value = raw[key]
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ModelError(f"{where}.{key}: {value!r}: expected a whole number >= 1")
    return value


def cycle_name(cycle) -> str:
    """How reports name a cycle: its name, its file, or the model's own."""
    return str(getattr(cycle, "name", None) or getattr(cycle, "source", None) or "the model's cycle")


def loss_terms(dae, owners) -> list[str]:
    """The loss power terms booked by the components the objective counts."""
    return [pt.name for pt in dae.powers if pt.role == "loss" and (pt.where in owners or pt.owner.path in owners)]
