"""Smooth primitives for equations that IDAS and IPOPT differentiate.

Every switch in a physical model (check valve opening, friction sign, end stop, relief cracking) goes through one of
these functions with an explicit, documented width, so that no ``if``, ``sign``, ``fabs`` or bare ``sqrt(|x|)`` ever
reaches a solver. Each function works on numpy arrays and on CasADi symbols alike, which lets the same expression be
used for fitting and plotting (numpy) and inside the DAE (CasADi SX).
"""
from __future__ import annotations

import casadi as cs
import numpy as np


def _is_symbolic(*args) -> bool:
    return any(isinstance(a, (cs.SX, cs.MX, cs.DM)) for a in args)


def _lib(*args):
    return cs if _is_symbolic(*args) else np


def tanh(x):
    return _lib(x).tanh(x)


def exp(x):
    return _lib(x).exp(x)


def sqrt(x):
    return _lib(x).sqrt(x)


def smooth_sign(x, gamma):
    """sign(x) -> tanh(gamma x), the paper's Eq. 5 replacement; 1/gamma is the transition width."""
    return tanh(gamma * x)


def smooth_abs(x, width):
    """|x| -> sqrt(x^2 + width^2) - width: exact 0 at 0, error below `width` everywhere, C-infinity."""
    return sqrt(x * x + width * width) - width


def smooth_abs_tanh(x, gamma):
    """|x| -> x tanh(gamma x), the paper's Eq. 5 replacement."""
    return x * tanh(gamma * x)


def smooth_max(a, b, width):
    """max(a, b) with a rounded corner of size `width` (same units as a and b)."""
    return 0.5 * (a + b + sqrt((a - b) * (a - b) + width * width))


def smooth_min(a, b, width):
    return 0.5 * (a + b - sqrt((a - b) * (a - b) + width * width))


def smooth_pos(x, width):
    """max(x, 0) as a softplus over `width`: width * log(1 + exp(x / width)).

    Its tail below zero decays exponentially (an algebraic tail would let a closed valve leak). Written as
    max(s, 0) + log1p(exp(-|s|)), which is the same smooth function without overflow; the derivative of that
    form is continuous at s = 0, so AD through fmax/fabs is exact here.
    """
    lib = _lib(x, width)
    s = x / width
    return width * (lib.fmax(s, 0) + lib.log1p(lib.exp(-lib.fabs(s))))


def smooth_step(x, width):
    """Heaviside step 0 -> 1 centred at 0, 10 %..90 % over about `width`."""
    return 0.5 * (1.0 + tanh(2.2 * x / width))


def reg_pow(x, n, width):
    """Signed power sign(x) |x|^n with a regular core of size `width` (n > 0): x / m^(1 - n), m = sqrt(x^2 + width^2).

    The exponent 1/2 (reg_sqrt, the orifice law) takes sqrt instead of a general power: exact and cheaper."""
    m = sqrt(x * x + width * width)
    return x / (sqrt(m) if n == 0.5 else m ** (1.0 - n))


def reg_sqrt(x, width):
    """Signed square root sign(x) sqrt(|x|) with a linear core of size `width` around 0: reg_pow with n = 1/2.

    For |x| >> width it equals sign(x) sqrt(|x|); near zero its slope is finite (1/sqrt(width)), which keeps the
    Jacobian of a turbulent orifice regular at zero pressure drop.
    """
    return reg_pow(x, 0.5, width)


def smooth_clip(x, lo, hi, width):
    """Clip x to [lo, hi] with rounded corners."""
    return smooth_min(smooth_max(x, lo, width), hi, width)
