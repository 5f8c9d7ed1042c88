"""Units at the edges: parse user strings like '20 bar' or '28 cm3/rev' to SI, and SI back to display units.

pint does the unit algebra (it knows bar, rpm, cSt, L/min, and checks dimensions), so dcsim does not keep its own
conversion table. Inside dcsim everything is SI: Pa, m3/s, m3/rad for displacement, rad/s, m, N, W, J.
"""
from __future__ import annotations

import functools
import math
import re

import pint


def _registry() -> pint.UnitRegistry:
    """pint's registry, its parsed definitions cached on disk (pint's own cache folder: 0.02 s instead of 0.3 s of
    every process's start); without a writable cache folder it parses them as before."""
    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except Exception:  # noqa: BLE001 - a read-only home, a pint without the cache
        return pint.UnitRegistry()


_ureg = _registry()
_ureg.define("rev = 2 * pi * radian = revolution")  # pint's default 'revolution' is the same; make 'rev' explicit
_ureg.define("cSt = 1e-6 m**2/s")
Q_ = _ureg.Quantity


class UnitError(ValueError):
    """A value whose unit does not parse or has the wrong dimension. The message says what was expected."""


# Display unit per SI unit, for CSV headers, plots and printed reports: what a hydraulics engineer reads.
DISPLAY = {
    "Pa": "bar",
    "m3/s": "L/min",
    "m3/rad": "cm3/rev",
    "rad/s": "rpm",
    "W": "kW",
    "J": "kJ",
    "m3": "L",
}


@functools.lru_cache(maxsize=None)
def _unit(unit: str):
    try:
        return _ureg.Unit(_normalise(unit))
    except Exception as exc:  # pint raises several types
        raise UnitError(f"unknown unit '{unit}'") from exc


def _normalise(unit: str) -> str:
    # allow 'cm3', 'm3', 'mm2' style powers and '1' for dimensionless
    u = unit.strip()
    if u in ("", "1", "-"):
        return "dimensionless"
    # 'Nm' / 'kNm' as engineers write torque (pint alone would read 'Nm' as nanometre)
    u = re.sub(r"(?<![A-Za-z])(k?)Nm(?![A-Za-z])", r"\1N*m", u)
    return re.sub(r"([a-zA-Z])(\d)", r"\1**\2", u)


def factor(unit: str, si_unit: str) -> float:
    """Multiply a number in `unit` by this factor to get `si_unit` (raises UnitError on dimension mismatch)."""
    try:
        return float(Q_(1.0, _unit(unit)).to(_unit(si_unit)).magnitude)
    except pint.DimensionalityError as exc:
        raise UnitError(f"unit '{unit}' is not convertible to '{si_unit}'") from exc


def offset_aware_to_si(value: float, unit: str, si_unit: str) -> float:
    """Convert with offsets (degC -> K)."""
    try:
        return float(Q_(value, _unit(unit)).to(_unit(si_unit)).magnitude)
    except pint.DimensionalityError as exc:
        raise UnitError(f"unit '{unit}' is not convertible to '{si_unit}'") from exc


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def to_si(value, si_unit: str) -> float:
    """'20 bar' -> 2e6 for si_unit 'Pa'. A bare number is taken as already SI. Raises UnitError with the reason."""
    if isinstance(value, bool):
        raise UnitError(f"expected a quantity in {si_unit}, got a boolean")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise UnitError(f"expected a number or a string like '1 {si_unit}', got {type(value).__name__}")
    m = re.fullmatch(rf"\s*({_NUM})\s*(.*?)\s*", value)
    if not m:
        raise UnitError(f"cannot read '{value}' as a number with a unit (expected e.g. '1 {si_unit}')")
    number, unit = float(m.group(1)), m.group(2)
    if not unit:
        return number
    return offset_aware_to_si(number, unit, si_unit)


def display_unit(si_unit: str) -> str:
    return DISPLAY.get(si_unit, si_unit)


def to_display(values, si_unit: str):
    """(values in display unit, display unit name)."""
    du = display_unit(si_unit)
    if du == si_unit:
        return values, si_unit
    return values * factor(si_unit, du), du


_HEADER = re.compile(r"^\s*(.*?)\s*\[(.*)\]\s*$")


def parse_header(column: str) -> tuple[str, str]:
    """'cyl.pA [bar]' -> ('cyl.pA', 'bar'); a column without brackets is dimensionless ('1')."""
    m = _HEADER.match(column)
    if not m:
        return column.strip(), "1"
    return m.group(1), m.group(2).strip() or "1"


def same_dimension(unit_a: str, unit_b: str) -> bool:
    try:
        return _unit(unit_a).dimensionality == _unit(unit_b).dimensionality
    except UnitError:
        return False


assert math.isclose(factor("cm3/rev", "m3/rad"), 1e-6 / (2 * math.pi))
