"""Fitting the pump loss map (Eq. 1) to measured losses, and writing the fitted map's YAML file.

The map itself, its basis and its evaluation are dcsim.losses.pump_map; this module finds K by least squares.
"""
from __future__ import annotations

import numpy as np

from dcsim.io.csvdata import DataError, convert, fit_quality, group_by_temperature, write_yaml
from dcsim.losses.pump_map import DP_WIDTH, EPS_WIDTH, PumpLossMap


def fit_pump_map(eps, omega, dp, T, Q_S_meas, M_S_meas, orders=(3, 2, 2), temperatures=None, *, V_max,
                 omega_ref=None, dp_ref=None, eps_width=EPS_WIDTH, dp_width=DP_WIDTH, source=""):
    """Least-squares fit of the Eq. 1 map, one K per temperature (numpy lstsq). All inputs SI arrays.

    V_max [m3/rad] of the measured pump sets Q_ref, M_ref and the floors; omega_ref and dp_ref default to the largest
    measured speed and |dp|; temperatures [K] default to the distinct measured ones (csvdata.group_by_temperature).
    Returns (PumpLossMap, report); report = {n_points, n_params, R2, RMS, worst} with entries per 'Q_S' / 'M_S'.
    """
    eps, omega, dp, T, Q, M = np.broadcast_arrays(*(np.asarray(x, float) for x in
                                                    (eps, omega, dp, T, Q_S_meas, M_S_meas)))
    nominal, group = group_by_temperature(T, temperatures)
    shape = tuple(n + 1 for n in orders)
    n_coef = int(np.prod(shape))
    for m, T_m in enumerate(nominal):  # before any array of that shape: orders of 50 would make gigabytes
        if np.sum(group == m) < n_coef:
            raise DataError(f"at T = {T_m - 273.15:.1f} degC: {np.sum(group == m)} points for {n_coef} coefficients "
                            f"of orders (q, r, s) = {tuple(orders)}; lower the orders or add measurements")
    lmap = PumpLossMap(V_max=V_max, omega_ref=omega_ref or float(np.max(omega)),
                       dp_ref=dp_ref or float(np.max(np.abs(dp))), temperatures=nominal,
                       K_Q=np.zeros((len(nominal),) + shape), K_M=np.zeros((len(nominal),) + shape),
                       eps_width=eps_width, dp_width=dp_width, source=source)
    A = lmap.design_matrix(eps, omega, dp)
    for m, T_m in enumerate(nominal):
        sel = group == m
        where = f"at T = {T_m - 273.15:.1f} degC"
        for K, y, ref in ((lmap.K_Q, Q, lmap.Q_ref), (lmap.K_M, M, lmap.M_ref)):
            coef, _, rank, _ = np.linalg.lstsq(A[sel], y[sel] / ref, rcond=None)
            if rank < n_coef:
                raise DataError(f"{where}: the data determine only {rank} of {n_coef} coefficients; orders "
                                f"(q, r, s) = {tuple(orders)} need more than q distinct displacements, r speeds "
                                f"and s pressure levels")
            K[m] = coef.reshape(shape)
    points = {"eps": eps, "omega": omega, "dp": dp, "T": T}
    stats = {"Q_S": fit_quality(Q, lmap.flow_loss(eps, omega, dp, T), points),
             "M_S": fit_quality(M, lmap.torque_loss(eps, omega, dp, T), points)}
    report = {"model": "pump loss map (Eq. 1)", "n_points": int(eps.size), "n_params": 2 * n_coef * len(nominal),
              **{key: {q: st[key] for q, st in stats.items()} for key in ("R2", "RMS", "worst")},
              "units": {"Q_S": "m3/s", "M_S": "N*m", "eps": "1", "omega": "rad/s", "dp": "Pa", "T": "K"}}
    return lmap, report


def write_pump_map_yaml(lmap: PumpLossMap, path, comment: str = "") -> None:
    """The map's YAML file (PumpLossMap.from_yaml reads it), `comment` as its leading '#' block."""
    q, r, s = lmap.orders
    doc = {
        "model": "pump loss map, Eq. 1 of Rahmfeld & Ivantysynova, symmetric four-quadrant basis "
                 "(dcsim.losses.pump_map); K is dimensionless, normalised by Q_ref = V_max*omega_ref and "
                 "M_ref = V_max*dp_ref",
        "source": lmap.source,
        "V_max": _q(lmap.V_max, "m3/rad", "cm3/rev"),
        "omega_ref": _q(lmap.omega_ref, "rad/s", "rpm"),
        "dp_ref": _q(lmap.dp_ref, "Pa", "bar"),
        "orders": {"q": q, "r": r, "s": s},
        "eps_width": float(lmap.eps_width),
        "dp_width": _q(lmap.dp_width, "Pa", "bar"),
        "floor_Q": _q(lmap.floor_Q, "m3/s", "L/min"),
        "floor_M": _q(lmap.floor_M, "N*m", "N*m"),
        "temperatures": [_q(T, "K", "degC") for T in lmap.temperatures],
        "K_Q": _round(lmap.K_Q).tolist(),
        "K_M": _round(lmap.K_M).tolist(),
    }
    write_yaml(path, doc, comment)


def _q(value: float, si_unit: str, unit: str) -> str:
    return f"{float(convert(value, si_unit, unit)):.10g} {unit}"


def _round(a: np.ndarray) -> np.ndarray:
    return np.vectorize(lambda x: float(f"{x:.10g}"))(a) if a.size else a
