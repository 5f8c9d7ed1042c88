"""One-dimensional minimisation shared by the fits (friction's c_H, a diagnosis effect's main parameter)."""
from __future__ import annotations

import math

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def golden_section(f, a: float, b: float, n: int):
    """Golden-section search of f on [a, b] with n evaluations (n >= 2). Returns (x, f(x)) of the best point
    evaluated; the bracket shrinks by 0.618 per evaluation, so f should be unimodal on [a, b]."""
    c, d = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(n - 2):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - GOLDEN * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + GOLDEN * (b - a)
            fd = f(d)
    return (c, fc) if fc < fd else (d, fd)
