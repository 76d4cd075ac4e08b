"""Quantities with units, in and out, by pint (imported only when a file or option uses units).

Every quantity in the input may be a plain number (SI) or text with a unit, ``"2 kN/m"``,
``"500 g"``, ``"3000 rpm"``; each field expects one dimension and says so when given
another. Output can be given in other units (``--units us``, ``--stiffness-unit kN/m``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Any


@dataclass(frozen=True)
class Dimension:
    """What a field holds: its name for messages, its SI unit, and pint's dimensionality."""

    name: str
    described: str  # e.g. "force/length"
    si: str
    exponents: tuple[tuple[str, int], ...]


def _dim(name: str, described: str, si: str, **exponents: int) -> Dimension:
    return Dimension(name, described, si, tuple(sorted((f"[{k}]", v) for k, v in exponents.items())))


#: Each kind of quantity springnet reads or writes. Angles are dimensionless, as in SI.
DIMENSIONS: dict[str, Dimension] = {
    d.name: d
    for d in (
        _dim("stiffness", "force/length", "N/m", mass=1, time=-2),
        _dim("torsional stiffness", "torque/angle", "N*m/rad", mass=1, length=2, time=-2),
        _dim("mass", "mass", "kg", mass=1),
        _dim("length", "length", "m", length=1),
        _dim("moment of inertia", "mass·length²", "kg*m**2", mass=1, length=2),
        _dim("pressure", "force/area", "Pa", mass=1, length=-1, time=-2),
        _dim("damping coefficient", "force·time/length", "N*s/m", mass=1, time=-1),
        _dim("torsional damping coefficient", "torque·time/angle", "N*m*s/rad", mass=1, length=2, time=-1),
        _dim("acceleration", "length/time²", "m/s**2", length=1, time=-2),
        _dim("force", "force", "N", mass=1, length=1, time=-2),
        _dim("torque", "force·length", "N*m", mass=1, length=2, time=-2),
        _dim("angle", "angle", "rad"),
        _dim("angular velocity", "angle/time", "rad/s", time=-1),
        _dim("velocity", "length/time", "m/s", length=1, time=-1),
        _dim("frequency", "cycles/time", "Hz", time=-1),
        _dim("time", "time", "s", time=1),
        _dim("energy", "energy", "J", mass=1, length=2, time=-2),
    )
}

#: Names for dimensionalities, to say what a wrong unit was (first match wins).
_NAMES = {d.exponents: d.name for d in reversed(list(DIMENSIONS.values()))}
_NAMES[()] = "a plain number"
_NAMES[(("[time]", -1),)] = "1/time"
_NAMES[DIMENSIONS["stiffness"].exponents] = "force/length (a stiffness)"
_NAMES[DIMENSIONS["torque"].exponents] = "torque or energy"


#: A quantity is a number and a unit: a longer text is refused unread.
MAX_TEXT = 200


class UnitError(ValueError):
    """A quantity that cannot be read, or of the wrong dimension; the loader adds where."""


@cache
def registry() -> Any:
    import pint

    return pint.UnitRegistry()


def _clean(text: str) -> str:
    # Typographic forms engineers write, in pint's spelling.
    return text.replace("·", "*").replace("×", "*").replace("²", "**2").replace("³", "**3").replace("µ", "u")


def to_si(text: str, dimension: str) -> float:
    """The magnitude in SI of a quantity written ``text``, which must have ``dimension``."""
    want = DIMENSIONS[dimension]
    if len(text) > MAX_TEXT:
        raise UnitError(f"cannot read a text of {len(text)} characters as a quantity")
    ureg = registry()
    try:
        quantity = ureg.Quantity(_clean(text))
    except Exception as exc:  # noqa: BLE001 - pint's parser fails in many ways (even assert) on bad text
        raise UnitError(f"cannot read {text!r} as {_article(dimension)}: {_reason(exc)}") from None
    if isinstance(quantity, ureg.Quantity) and not isinstance(quantity.magnitude, (int, float)):
        raise UnitError(f"cannot read {text!r} as {_article(dimension)}")
    if not isinstance(quantity, ureg.Quantity):  # a bare number in quotes
        quantity = ureg.Quantity(float(quantity), "")
    got = tuple(sorted((k, int(v)) for k, v in quantity.dimensionality.items() if v))
    if got != want.exponents:
        given = _NAMES.get(got, str(quantity.dimensionality))
        raise UnitError(f"expected {_article(dimension)} ({want.described}), got {given} ({text!r})")
    if dimension == "frequency":  # cycles per second: Hz, rpm as revolutions per minute
        return (
            float(quantity.to("revolution/second").magnitude)
            if _is_angular(quantity)
            else float(quantity.to("Hz").magnitude)
        )
    return float(quantity.to(want.si).magnitude)


def _is_angular(quantity: Any) -> bool:
    return "revolution" in str(quantity.units) or "rpm" in str(quantity.units)


def _article(name: str) -> str:
    return ("an " if name[0] in "aeiou" else "a ") + name


def _reason(exc: Exception) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return text[:80] if text and not isinstance(exc, AssertionError) else "not a number followed by a unit"


# Output ------------------------------------------------------------------------------

#: The quantity of each output key, by the kind of system (torsional keys differ).
OUTPUT_KEYS = {
    "keq": ("stiffness", "torsional stiffness"),
    "mass": ("mass", "mass"),
    "inertia": ("moment of inertia", "moment of inertia"),
    "inertia_pivot": ("moment of inertia", "moment of inertia"),
    "omega": ("angular velocity", "angular velocity"),
    "damped_omega": ("angular velocity", "angular velocity"),
    "frequency": ("frequency", "frequency"),
    "damped_frequency": ("frequency", "frequency"),
    "period": ("time", "time"),
    "damped_period": ("time", "time"),
    "period_at_amplitude": ("time", "time"),
    "length": ("length", "length"),
    "pivot_to_cm": ("length", "length"),
    "center_of_percussion": ("length", "length"),
    "radius_of_gyration": ("length", "length"),
    "static_deflection": ("length", "length"),
    "gravity": ("acceleration", "acceleration"),
    "damping": ("damping coefficient", "torsional damping coefficient"),
    "critical_damping": ("damping coefficient", "torsional damping coefficient"),
    "force": ("force", "torque"),
    "displacement": ("length", "angle"),
}

#: The US customary units of ``--units us``.
US = {
    "stiffness": "lbf/in",
    "torsional stiffness": "lbf*in/rad",
    "mass": "lb",
    "moment of inertia": "lb*in**2",
    "length": "in",
    "damping coefficient": "lbf*s/in",
    "torsional damping coefficient": "lbf*in*s/rad",
    "acceleration": "ft/s**2",
    "force": "lbf",
    "torque": "lbf*in",
}


class OutputUnits:
    """The units results are written in: SI, US customary, and per-quantity choices."""

    def __init__(self, system: str = "si", overrides: dict[str, str] | None = None) -> None:
        chosen = dict(US) if system == "us" else {}
        for dimension, unit in (overrides or {}).items():
            try:
                to_si(f"1 {unit}", dimension)  # a wrong unit fails here, before any output
            except UnitError as exc:
                option = "--" + dimension.replace(" ", "-").replace("angular-velocity", "omega").replace(
                    "time", "period"
                )
                raise UnitError(f"{option}-unit: {exc}") from None
            chosen[dimension] = unit
        self.chosen = chosen
        self._factor: dict[str, float] = {}

    @property
    def plain(self) -> bool:
        """No unit asked for: SI numbers, and the output keys and columns as always."""
        return not self.chosen

    def unit(self, dimension: str) -> str:
        return self.chosen.get(dimension, DIMENSIONS[dimension].si)

    def factor(self, dimension: str) -> float:
        """What to multiply an SI magnitude by to write it in the chosen unit."""
        if dimension not in self._factor:
            self._factor[dimension] = 1.0 / to_si(f"1 {self.unit(dimension)}", dimension)
        return self._factor[dimension]

    def convert(self, obj: dict[str, Any], kind: str) -> dict[str, Any]:
        """A result object with its quantities in the chosen units, and a ``units`` map.

        The map names each converted key (``steps.k`` for the steps' stiffnesses, and so on);
        keys it does not name (ζ, Q, β, phases) are as they always are.
        """
        torsional = kind == "torsional"
        units: dict[str, str] = {}
        out = dict(obj)
        for key, dims in OUTPUT_KEYS.items():
            if key in out and isinstance(out[key], float) and math.isfinite(out[key]):
                dimension = dims[1] if torsional else dims[0]
                out[key] = out[key] * self.factor(dimension)
                units[key] = self.unit(dimension)
        stiffness = "torsional stiffness" if torsional else "stiffness"
        nested = {
            "steps": {"k": stiffness},
            "springs": {
                "k": stiffness,
                "deflection": "angle" if torsional else "length",
                "force": "torque" if torsional else "force",
            },
        }
        for key, fields in nested.items():
            if key not in out:
                continue
            rows = []
            for row in out[key]:
                row = dict(row)
                for field, dimension in fields.items():
                    if isinstance(row.get(field), float) and math.isfinite(row[field]):
                        row[field] = row[field] * self.factor(dimension)
                        units[f"{key}.{field}"] = self.unit(dimension)
                rows.append(row)
            out[key] = rows
        out["units"] = units
        return out

    def csv_header(self, column: str) -> str:
        """A CSV column's name with its unit, ``keq[lbf/in]``; where a torsional system's unit
        differs, both: ``keq[lbf/in; torsional lbf*in/rad]``."""
        dims = OUTPUT_KEYS.get(column)
        if not dims:
            return column
        plain, torsional = self.unit(dims[0]), self.unit(dims[1])
        return f"{column}[{plain}]" if plain == torsional else f"{column}[{plain}; torsional {torsional}]"
