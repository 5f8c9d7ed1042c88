"""The four operating quadrants of a displacement-controlled differential cylinder, read from a run.

Quadrants of the force-velocity plane (F = hydraulic force p_A A_A - p_B A_B, v = rod velocity, + = extending):
    I   v > 0, F > 0   extending against a compressive load   pump pumping
    II  v < 0, F > 0   retracting with a compressive load      pump motoring (the load drives it)
    III v < 0, F < 0   retracting against a tensile load       pump pumping
    IV  v > 0, F < 0   extending with a tensile load           pump motoring

The cylinder's differential flow (1 - alpha) A_K xdot goes through the pilot operated check valve of the
low-pressure chamber (Fig. 1, item 3): into the circuit from the low-pressure line when extending (the piston side
takes more than the annulus gives), out to the low-pressure line when retracting. The accumulator gives that oil
when extending and takes it when retracting, less what the charge pump delivers. quadrant_table() finds the
segments of a run in which the cylinder moves in one quadrant and reports, per segment, the pump's mode (from the
sign of eps * dp, independent of the force), the valve that carries the differential volume and its direction, and
what the accumulator did.

Check valve flow is positive from its port A (the low-pressure line) to B (the pump-side node), the accumulator's
flow positive into it.
"""
from __future__ import annotations

import numpy as np

QUADRANTS = {(1, 1): "I", (-1, 1): "II", (-1, -1): "III", (1, -1): "IV"}


def _integral(y, t):
    return float(np.trapezoid(y, t)) if len(t) > 1 else 0.0


def _differential_flow(sol, cyl):
    if f"{cyl}.Q_diff" in sol:
        return sol[f"{cyl}.Q_diff"]
    A_A = np.pi / 4 * sol.param(f"{cyl}.d_K") ** 2
    return A_A * (1 - sol[f"{cyl}.alpha"]) * sol[f"{cyl}.rod.v"]


def quadrant_table(sol, pump="pump", cyl="cyl", cv_a="cv_a", cv_b="cv_b", acc="acc", v_min=None,
                   min_duration=0.2) -> list[dict]:
    """Rows, one per segment of steady quadrant, of a Solution of a Fig. 1 circuit.

    A sample belongs to a segment while |v| > v_min (default: 10 % of the run's peak speed) and neither the sign of
    v nor that of the hydraulic force changes; segments shorter than min_duration [s] are dropped. Volumes are
    integrals over the segment [m3]; 'valve' is the check valve that passed the larger volume, 'share' its volume
    over the differential volume (1 + the leakage make-up).
    """
    t = sol.t
    v = sol[f"{cyl}.rod.v"]
    force = sol[f"{cyl}.F_hyd"]
    mode = sol[f"{pump}.mode"]
    q_diff = _differential_flow(sol, cyl)
    q_a, q_b = sol[f"{cv_a}.Q"], sol[f"{cv_b}.Q"]
    q_acc = sol[f"{acc}.Q"] if acc and f"{acc}.Q" in sol else None
    p_acc = sol[f"{acc}.p"] if acc and f"{acc}.p" in sol else None
    v_min = 0.1 * float(np.max(np.abs(v))) if v_min is None else v_min
    key = np.where(np.abs(v) > v_min, np.sign(v) * 2 + np.sign(force), 0)  # 0: standing (or too slow)
    rows = []
    start = 0
    for k in range(1, len(t) + 1):
        if k < len(t) and key[k] == key[start]:
            continue
        seg = slice(start, k)
        start = k
        if key[seg.start] == 0 or t[seg.stop - 1] - t[seg.start] < min_duration:
            continue
        ts = t[seg]
        sv, sf = int(np.sign(v[seg.start])), int(np.sign(force[seg.start]))
        vol_diff = _integral(q_diff[seg], ts)
        vol_a, vol_b = _integral(q_a[seg], ts), _integral(q_b[seg], ts)
        carrier, vol_c = (cv_a, vol_a) if abs(vol_a) >= abs(vol_b) else (cv_b, vol_b)
        pumping = float(np.mean(mode[seg])) > 0
        row = {
            "t_start": float(ts[0]), "t_end": float(ts[-1]), "quadrant": QUADRANTS[(sv, sf)],
            "pump": "pumping" if pumping else "motoring",
            "motion": "extending" if sv > 0 else "retracting",
            "load": "compressive (p_A high)" if sf > 0 else "tensile (p_B high)",
            "V_diff": vol_diff, "V_cv_a": vol_a, "V_cv_b": vol_b,
            "valve": carrier, "V_valve": vol_c,
            "valve_direction": "low-pressure line -> circuit" if vol_c > 0 else "circuit -> low-pressure line",
            "share": vol_c / vol_diff if vol_diff != 0 else float("nan"),
            "pumping_power_sign_agrees": (sv * sf > 0) == pumping,  # I, III pump; II, IV motor
        }
        if q_acc is not None:
            vol_acc = _integral(q_acc[seg], ts)
            row.update({"V_acc": vol_acc, "accumulator": "takes" if vol_acc > 0 else "gives"})
        if p_acc is not None:
            row.update({"p_acc_min": float(np.min(p_acc[seg])), "p_acc_max": float(np.max(p_acc[seg]))})
        rows.append(row)
    return rows


def quadrant_text(rows) -> str:
    """The table as text, volumes in L and pressures in bar."""
    head = (f"{'t [s]':>13}  {'quadr.':6} {'pump':9} {'motion':11} {'load':23} {'(1-a)A_K dx [L]':>15}  "
            f"{'carried by':10} {'direction':29} {'V [L]':>7} {'share':>6}  {'accumulator':18} {'p_acc [bar]':>12}")
    lines = [head, "-" * len(head)]
    for r in rows:
        acc = f"{r['accumulator']} {abs(r['V_acc']) * 1e3:.3f} L" if "V_acc" in r else "-"
        pac = f"{r['p_acc_min'] / 1e5:.1f}..{r['p_acc_max'] / 1e5:.1f}" if "p_acc_min" in r else "-"
        lines.append(f"{r['t_start']:5.2f}-{r['t_end']:5.2f}  {r['quadrant']:6} {r['pump']:9} {r['motion']:11} "
                     f"{r['load']:23} {r['V_diff'] * 1e3:15.3f}  {r['valve']:10} {r['valve_direction']:29} "
                     f"{r['V_valve'] * 1e3:7.3f} {r['share']:6.3f}  {acc:18} {pac:>12}")
    return "\n".join(lines)
