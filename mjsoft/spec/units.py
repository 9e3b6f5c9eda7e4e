"""Units at the edges: parse "80 mm" or "12 psi" into SI, by unit name.

Inside mjsoft every quantity is SI (m, kg, s, Pa, N). Human-facing inputs (TOML files, CLI
flags) may carry a unit; this module is the only place that converts them, and it refuses a
unit of the wrong kind (a length given in psi) with an error naming the field.
"""

from __future__ import annotations

import re

from mjsoft.errors import MjsoftError

GRAVITY = 9.80665  # m/s^2, standard gravity
PSI = 6894.757293168361  # Pa per psi (exact by definition of the pound-force and inch)

# SI base unit of each dimension, and the factor of every accepted unit into it.
SI_UNIT = {
    "length": "m",
    "area": "m^2",
    "volume": "m^3",
    "mass": "kg",
    "time": "s",
    "pressure": "Pa",
    "force": "N",
    "density": "kg/m^3",
    "linear_density": "kg/m",
    "velocity": "m/s",
    "frequency": "Hz",
    "angle": "rad",
    "stiffness": "N",
    "viscosity": "Pa s",
    "bending_stiffness": "N m^2",
    "damping": "N s",
    "curvature": "1/m",
}

_FACTORS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "in": 0.0254},
    "area": {"m^2": 1.0, "m2": 1.0, "cm^2": 1e-4, "cm2": 1e-4, "mm^2": 1e-6, "mm2": 1e-6},
    "volume": {"m^3": 1.0, "m3": 1.0, "cm^3": 1e-6, "cm3": 1e-6, "mm^3": 1e-9, "mm3": 1e-9, "l": 1e-3, "ml": 1e-6},
    "mass": {"kg": 1.0, "g": 1e-3, "mg": 1e-6},
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "min": 60.0},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "bar": 1e5, "psi": PSI},
    "force": {"N": 1.0, "mN": 1e-3, "kN": 1e3},
    "density": {"kg/m^3": 1.0, "kg/m3": 1.0, "g/cm^3": 1e3, "g/cm3": 1e3},
    "linear_density": {"kg/m": 1.0, "g/m": 1e-3, "g/mm": 1.0},
    "velocity": {"m/s": 1.0, "cm/s": 1e-2, "mm/s": 1e-3},
    "frequency": {"Hz": 1.0},
    "angle": {"rad": 1.0, "deg": 3.141592653589793 / 180.0},
    "stiffness": {"N": 1.0},
    "viscosity": {"Pa s": 1.0, "Pa*s": 1.0, "mPa s": 1e-3, "mPa*s": 1e-3},
    "bending_stiffness": {"N m^2": 1.0, "N*m^2": 1.0},
    "damping": {"N s": 1.0, "N*s": 1.0},
    "curvature": {"1/m": 1.0, "1/cm": 1e2, "1/mm": 1e3},
}

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z^/*0-9 ]*?)\s*$")


class UnitError(MjsoftError, ValueError):
    """A value whose unit is unknown or of the wrong kind."""


def to_si(value: object, dimension: str, field: str = "value") -> float:
    """Convert a number (already SI) or a string such as "80 mm" into SI for `dimension`."""
    if isinstance(value, bool):
        raise UnitError(f"{field}: expected a {dimension}, got {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise UnitError(f"{field}: expected a {dimension} (a number in {SI_UNIT[dimension]} "
                        f"or a string like '3 {_example_unit(dimension)}'), got {value!r}")
    match = _QUANTITY.match(value)
    if not match:
        raise UnitError(f"{field}: cannot read {value!r} as a {dimension}")
    number, unit = float(match.group(1)), match.group(2).strip()
    if not unit:
        return number
    factors = _FACTORS[dimension]
    if unit not in factors:
        raise UnitError(f"{field}: unit {unit!r} is not a {dimension} unit "
                        f"(use one of {', '.join(factors)})")
    return number * factors[unit]


def _example_unit(dimension: str) -> str:
    units = list(_FACTORS[dimension])
    return units[1] if len(units) > 1 else units[0]


def parse_pressure(text: str, field: str = "pressure") -> float:
    """CLI helper: '8psi', '50 kPa' or '55000' (Pa) -> Pa."""
    return to_si(text, "pressure", field)
