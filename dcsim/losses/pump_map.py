"""Servo pump loss map: the paper's polynomial loss model (Eq. 1) in four quadrants, and its loss power (Eq. 2).

Conventions (fixed; the pump component relies on them)
    eps    signed displacement fraction in [-1, 1], V_i = eps * V_max (V_max in m3/rad, shown as cm3/rev)
    omega  shaft speed [rad/s] > 0; the ideal flow eps * V_max * omega leaves port A
    dp     p_A - p_B [Pa], signed: pumping eps*dp > 0, motoring eps*dp < 0
    T      oil temperature [K], a constant parameter (a number, never a symbol)
    flow_loss   -> Q_S [m3/s] >= 0, leakage out of the high-pressure side
    torque_loss -> M_S [Nm]   >= 0, opposing rotation

Normalisation (a reparametrisation of Eq. 1, for conditioning)
    The polynomial is evaluated in e = eps, w = omega / omega_ref, p = dp / dp_ref and scaled by
    Q_ref = V_max * omega_ref (flow) or M_ref = V_max * dp_ref (torque), so K is dimensionless and every basis
    function is O(1) on the measured range. For the basis functions that are plain Eq. 1 monomials,
    K_Eq1(i, j, k) = Q_ref * K(i, j, k) / (V_max^i omega_ref^j dp_ref^k)  (V_i in m3/rad, n in rad/s).

Basis: which and why
    ISO 4409 measurements exist for eps >= 0 only, pumping (dp > 0) and motoring (dp < 0). The paper extends them
    "to the missing two quadrants symmetrically": the pump swivelled over centre is the same pump with its ports
    swapped, Q_S(eps, w, dp) = Q_S(-eps, w, -dp). Mirroring a plain Eq. 1 polynomial in signed (eps, dp) leaves a
    jump or kink at eps = 0 unless the polynomial happens to be even there. So every basis function here is
    itself invariant under (e, p) -> (-e, -p) and smooth, built from three invariant pieces:
        |e|, |p|   magnitudes (smooth_abs, widths eps_width and dp_width): the same in pumping and motoring,
        e * p      positive when pumping, negative when motoring.
    With E_i(e) = e^i for even i and e^(i-1)|e| for odd i (P_k(p) likewise), index (i, j, k) is
        mode-independent  E_i(e) w^j P_k(p)               if i = 0 or k = 0 or i + k even,
        mode-dependent    e p E_(i-1)(e) w^j P_(k-1)(p)   if i, k >= 1 and i + k odd.
    In the pumping quadrant every basis function equals the Eq. 1 monomial eps^i w^j dp^k (up to the smoothing
    widths), so K is the paper's coefficient matrix there; the motoring quadrant uses the same K with the sign of
    the mode-dependent terms reversed. The split follows the physics of the dominant losses, which are
    magnitudes of low order: gap leakage ~ |dp| (0,0,1), compressibility ~ |eps| omega |dp| (1,1,1), Coulomb
    torque ~ (c + |eps|) |dp| (0,0,1) + (1,0,1), viscous torque ~ omega (0,1,0). Pumping/motoring differences
    enter from third order on (e.g. eps dp |dp| at (1,j,2)) and vanish at eps = 0 and dp = 0, as continuity
    demands. Terms with i + k even and both even are exact polynomials; all others are C-infinity through the
    smooth magnitudes. The symmetry holds exactly (bit for bit) by construction; no data are mirrored.
    The model values are finally passed through smooth_pos(., floor) so that a loss is never negative (the
    polynomial can dip a little below zero near dp = 0); the floor widths are ~1e-3 of Q_ref and M_ref.

Temperature: one K per measured temperature, linearly interpolated in T and clipped outside the range. The file
may name the oil it was measured with (`oil:`); a model then reads the map at the temperature where that oil has
the model fluid's viscosity (dcsim.losses.oil.map_temperature).

Scaling to another size (scaled()): the idea of geometric similarity with the linear scale
lambda = (V_new / V_ref)^(1/3) is Ivantysyn & Ivantysynova's (Hydrostatic Pumps and Motors, scaling laws); the
exponents below are this module's assumption, not theirs:
    speed range omega_ref ~ 1/lambda  (same sliding / circumferential speeds),  pressures unchanged;
    torque losses M_S ~ lambda^3      (forces ~ p * area ~ lambda^2 times lever arm ~ lambda, like the ideal torque,
                                        so the hydro-mechanical efficiency is kept);
    flow losses Q_S ~ lambda^1        (gap leakage ~ b h^3 dp / (mu l) with b/l fixed and gap heights growing
                                        slower than the size, h ~ lambda^(1/3): larger units leak relatively less,
                                        volumetric loss / ideal flow ~ 1/lambda at corresponding speeds).
    Each loss is the reference map's loss at the corresponding operating point (same eps and dp, omega / lambda).

The least-squares fit of K to measurements and the writing of the map's YAML are in dcsim.studies.fitting.pump.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from dcsim.core.smooth import smooth_abs, smooth_pos, sqrt
from dcsim.foundations.units import to_si
from dcsim.foundations.yamlfile import load_yaml
from dcsim.losses.oil import MapOil

EPS_WIDTH = 0.05  # smoothing of |eps|: 5 % of full displacement, half the smallest setting an ISO 4409 grid holds
DP_WIDTH = 5e5  # Pa, smoothing of |dp| (5 bar, a quarter of the lowest usual test pressure)
FLOOR = 1e-3  # floor widths relative to Q_ref and M_ref


def _mode_dependent(i: int, k: int) -> bool:
    return i >= 1 and k >= 1 and (i + k) % 2 == 1


def _even_powers(x, ax, n):
    """[X_0..X_n] with X_m = x^m (m even) or x^(m-1)|x| (m odd): even functions of x, C-infinity."""
    out, xx = [1.0], 1.0
    for m in range(1, n + 1):
        out.append(xx * ax if m % 2 else xx * x * x)
        if m % 2 == 0:
            xx = xx * x * x
    return out


@dataclasses.dataclass
class PumpLossMap:
    """Four-quadrant Eq. 1 loss map of a variable displacement pump (see module docstring)."""

    V_max: float  # m3/rad
    omega_ref: float  # rad/s
    dp_ref: float  # Pa
    temperatures: np.ndarray  # K, increasing
    K_Q: np.ndarray  # (n_T, q+1, r+1, s+1), dimensionless
    K_M: np.ndarray  # (n_T, q+1, r+1, s+1), dimensionless
    eps_width: float = EPS_WIDTH
    dp_width: float = DP_WIDTH
    floor_Q: float | None = None  # m3/s, default FLOOR * Q_ref
    floor_M: float | None = None  # Nm, default FLOOR * M_ref
    source: str = ""
    oil: MapOil | None = None  # the oil it was measured with (dcsim.losses.oil), None: the model's own oil

    def __post_init__(self):
        self.temperatures = np.atleast_1d(np.asarray(self.temperatures, float))
        self.K_Q, self.K_M = (np.asarray(K, float).reshape((len(self.temperatures),) + np.shape(K)[-3:])
                              for K in (self.K_Q, self.K_M))
        if self.K_Q.shape != self.K_M.shape:
            raise ValueError(f"K_Q {self.K_Q.shape} and K_M {self.K_M.shape} must have the same shape")
        if np.any(np.diff(self.temperatures) <= 0):
            raise ValueError("temperatures must be strictly increasing")
        self.floor_Q = FLOOR * self.Q_ref if self.floor_Q is None else self.floor_Q
        self.floor_M = FLOOR * self.M_ref if self.floor_M is None else self.floor_M

    @property
    def orders(self) -> tuple[int, int, int]:
        q, r, s = (n - 1 for n in self.K_Q.shape[1:])
        return q, r, s

    @property
    def Q_ref(self) -> float:
        return self.V_max * self.omega_ref

    @property
    def M_ref(self) -> float:
        return self.V_max * self.dp_ref

    def basis(self, eps, omega, dp) -> list:
        """Basis functions in K.ravel() order (numpy arrays or CasADi expressions)."""
        q, r, s = self.orders
        e, w, p = eps, omega / self.omega_ref, dp / self.dp_ref
        E = _even_powers(e, smooth_abs(e, self.eps_width), q)
        P = _even_powers(p, smooth_abs(p, self.dp_width / self.dp_ref), s)
        W = [w ** j for j in range(r + 1)]
        return [(e * p * E[i - 1] * P[k - 1] if _mode_dependent(i, k) else E[i] * P[k]) * W[j]
                for i in range(q + 1) for j in range(r + 1) for k in range(s + 1)]

    def design_matrix(self, eps, omega, dp) -> np.ndarray:
        """(n_points, n_coefficients) numpy matrix of the basis: normalised polynomial = A @ K.ravel()."""
        shape = np.broadcast(eps, omega, dp).shape
        return np.stack([np.broadcast_to(b, shape) for b in self.basis(eps, omega, dp)], axis=-1)

    def coefficients(self, K: np.ndarray, T):
        """K linearly interpolated at T (clipped to the measured range); flat, shape (..., n_coefficients)."""
        flat = K.reshape(len(self.temperatures), -1)
        if len(self.temperatures) == 1:
            return flat[0]
        hats = np.eye(len(self.temperatures))  # interpolating the identity gives the weights, clipping included
        weights = np.stack([np.interp(T, self.temperatures, h) for h in hats], axis=-1)
        return weights @ flat

    def _evaluate(self, K, ref, floor, eps, omega, dp, T, drag_factor=1.0):
        c = self.coefficients(K, T)
        c = [float(x) for x in c] if c.ndim == 1 else list(c.T)  # plain floats keep CasADi expressions clean
        basis = self.basis(eps, omega, dp)
        n_drag = self.n_displacement_independent
        drag = sum(cn * b for cn, b in zip(c[:n_drag], basis[:n_drag]))  # Eq. 1, the i = 0 terms
        rest = sum(cn * b for cn, b in zip(c[n_drag:], basis[n_drag:]))
        return smooth_pos(ref * (drag_factor * drag + rest), floor)

    @property
    def n_displacement_independent(self) -> int:
        """How many leading coefficients (K.ravel() order) are the i = 0 terms, those without eps: the
        zero-stroke (drag) part of the loss, M_S(eps = 0, omega, dp) up to the |eps| smoothing."""
        _, r, s = self.orders
        return (r + 1) * (s + 1)

    def flow_loss(self, eps, omega, dp, T):
        """Volumetric loss Q_S [m3/s] >= 0 (Eq. 1)."""
        return self._evaluate(self.K_Q, self.Q_ref, self.floor_Q, eps, omega, dp, T)

    def torque_loss(self, eps, omega, dp, T, drag_factor=1.0):
        """Torque loss M_S [Nm] >= 0 opposing rotation (Eq. 1); drag_factor (a number or a CasADi symbol) scales
        its displacement-independent (zero-stroke drag) terms, leaving the terms in eps as they are."""
        return self._evaluate(self.K_M, self.M_ref, self.floor_M, eps, omega, dp, T, drag_factor)

    def loss_power(self, eps, omega, dp, T):
        """Eq. 2 at an operating point [W]."""
        return loss_power(self.flow_loss(eps, omega, dp, T), self.torque_loss(eps, omega, dp, T), dp, omega)

    def scaled(self, V_max_new: float) -> "PumpLossMap":
        """The map of a geometrically similar pump of displacement V_max_new [m3/rad] (module docstring)."""
        lam = similarity_scale(V_max_new / self.V_max)
        # Q_ref scales with lambda^3 / lambda = lambda^2 and Q_S with lambda: K_Q / lambda; M_ref and M_S ~ lambda^3
        return dataclasses.replace(
            self, V_max=V_max_new, omega_ref=self.omega_ref / lam, K_Q=self.K_Q / lam, K_M=self.K_M.copy(),
            floor_Q=self.floor_Q * lam, floor_M=self.floor_M * lam ** 3,
            source=f"{self.source} | scaled by lambda = {lam:.4g} (Q_S ~ lambda, M_S ~ lambda^3, omega ~ 1/lambda)")

    @classmethod
    def from_yaml(cls, path) -> "PumpLossMap":
        """The map a fit wrote (dcsim.studies.fitting.write_pump_map_yaml)."""
        d = load_yaml(path)
        return cls(V_max=to_si(d["V_max"], "m3/rad"), omega_ref=to_si(d["omega_ref"], "rad/s"),
                   dp_ref=to_si(d["dp_ref"], "Pa"), temperatures=[to_si(T, "K") for T in d["temperatures"]],
                   K_Q=np.array(d["K_Q"], float), K_M=np.array(d["K_M"], float),
                   eps_width=float(d.get("eps_width", EPS_WIDTH)), dp_width=to_si(d.get("dp_width", DP_WIDTH), "Pa"),
                   floor_Q=to_si(d["floor_Q"], "m3/s") if "floor_Q" in d else None,
                   floor_M=to_si(d["floor_M"], "N*m") if "floor_M" in d else None,
                   source=str(d.get("source", "")), oil=MapOil.from_mapping(d.get("oil"), str(path)))


def loss_power(Q_S, M_S, dp, omega, dp_width: float = 1e3):
    """Eq. 2, P = Q_S |dp| + M_S omega [W]; |dp| regularised as sqrt(dp^2 + dp_width^2) (error < 0.01 bar)."""
    return Q_S * sqrt(dp * dp + dp_width * dp_width) + M_S * omega  # Eq. 2, with 2 pi n = omega


def similarity_scale(displacement_ratio):
    """Length scale lambda = (V / V_ref)^(1/3) of a geometrically similar pump (numbers or CasADi expressions).
    Gap leakage at the same pressure scales with lambda, loss torques with lambda^3 = V / V_ref."""
    return displacement_ratio ** (1.0 / 3.0)
