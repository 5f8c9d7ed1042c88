"""The integrator's settings of one run (dcsim.Solver resolves to these against a model file's `run:` section)."""
from __future__ import annotations

import numbers
from dataclasses import asdict, dataclass, fields

TOLERANCE_EXPECTED = "a number between 0 and 1, e.g. 1e-6"


def is_tolerance(value) -> bool:
    """Whether `value` can be an rtol or atol: a number (not a bool) strictly between 0 and 1."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and 0 < value < 1


@dataclass
class SolverOptions:
    rtol: float = 1e-6
    atol: float = 1e-6  # on the scaled variables: atol * nominal in SI
    max_step: float = 0.0  # 0: IDAS chooses
    chunk: int = 100  # output points per integrator call
    max_num_steps: int = 50000
    # False: IDAS's local error test on the states only (in an index-1 DAE the algebraics follow from them). On the
    # excavator lift that takes 2.7x fewer steps with V_S unchanged to 1e-4, but the algebraics between steps (the
    # flows and powers written out) are about 10x less accurate, so the accurate test is the default
    algebraic_error_test: bool = True
    # "spline": the inputs as a C2 spline of time inside the DAE (solve/inputs.py; no restart at output points);
    # "linear": piecewise linear between output points, IDAS restarted at each (the path before issue 14)
    inputs: str = "spline"
    compile: bool = True  # the DAE functions compiled to C through the on-disk cache (solve/compiled.py)
    # the algebraics at the output times put back on g = 0 (solve/polish.py); False keeps IDAS's interpolated
    # values, within its tolerance (a diagnosis replay compared with sensor noise needs no more)
    polish_outputs: bool = True
    # False: the power terms' energy integrals (IDAS quadratures) are not computed and the run's energy ledger is
    # NaN, on the piecewise-linear path (the spline path computes them regardless). They are outside IDAS's error
    # test, so the trajectory is the same to the bit; a diagnosis replay compares outputs only, and on its
    # restarted path they cost a quarter of the run
    quadratures: bool = True

    def key(self):
        return (self.rtol, self.atol, self.max_step, self.max_num_steps, self.algebraic_error_test, self.inputs,
                self.compile, self.quadratures)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> SolverOptions:
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise ValueError(f"solver options: unknown key(s) {', '.join(sorted(unknown))}; valid: "
                             f"{', '.join(sorted(names))}")
        return cls(**d)


def per_variant(value, variant):
    """A run setting given per system variant ({dc: false, ls: true}) or once for all."""
    return bool(value.get(variant, True)) if isinstance(value, dict) else bool(value)
