"""Shared pump loss wiring: the `losses: none|map` option of every displacement machine on a shaft.

A pump component that declares the option `losses` ('none' | 'map'), the option `loss_map` (YAML file of a fitted
`dcsim.losses.pump_map.PumpLossMap`), the parameter `V_max` [m3/rad] and the parameter `T` [K] calls

    q_loss, m_loss = pump_loss_terms(self, eps, omega, dp)

and gets the volumetric loss Q_S [m3/s] >= 0 and the torque loss M_S [N*m] >= 0 of the paper's Eq. 1, with the
map scaled to the component's V_max (geometric similarity, PumpLossMap.scaled). eps is the signed displacement
fraction, omega the shaft speed [rad/s], dp = p_high_port - p_low_port in the pump's own convention (pumping when
eps * dp > 0). T is read as a number (the map's coefficients are interpolated in T when the equations are built),
so changing T needs a rebuild; V_max is read as a number for the same reason (the map's scaling is structural).

Used by ServoPump (pump.py) and LSPump (load_sensing.py).
"""
from __future__ import annotations

from dcsim.core.component import ModelError

_CACHE: dict = {}


def load_pump_map(path, V_max: float):
    """The PumpLossMap of file `path` scaled to V_max [m3/rad] (cached per file, modification time and size)."""
    from pathlib import Path

    from dcsim.losses.pump_map import PumpLossMap

    p = Path(path)
    if not p.exists():
        raise ModelError(f"pump loss map file '{path}' not found")
    key = (str(p.resolve()), p.stat().st_mtime_ns, float(V_max))
    if key not in _CACHE:
        _CACHE[key] = PumpLossMap.from_yaml(p).scaled(V_max)
    return _CACHE[key]


def pump_loss_terms(comp, eps, omega, dp):
    """(Q_S >= 0 [m3/s], M_S >= 0 [N*m]) of `comp`'s chosen loss model; (0, 0) for losses: none."""
    if comp.opt("losses") == "none":
        return 0.0, 0.0
    path = comp.opt("loss_map")
    if not path:
        raise ModelError(f"{comp.describe()}: losses: map needs the option loss_map (a fitted pump map YAML, "
                         f"e.g. data/pump_map_10cc.yaml)")
    loss_map = load_pump_map(path, comp.value("V_max"))
    T = comp.value("T")
    return loss_map.flow_loss(eps, omega, dp, T), loss_map.torque_loss(eps, omega, dp, T)
