"""Quantities with units, in and out, by pint (imported only when a file or option uses units).

Every quantity in the input may be a plain number (SI) or text with a unit, ``"2 kN/m"``,
``"500 g"``, ``"3000 rpm"``; each field expects one dimension and says so when given
another. Output can be given in other units (``--units us``, ``--stiffness-unit kN/m``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import Any


@dataclass(frozen=True)
class Dimension:
    """What a field holds: its name for messages, its SI unit, pint's dimensionality, and
    its power of angle.

    pint (as SI) treats the radian as a plain number, so rad/s and Hz look alike to it.
    springnet does not: ``angle`` is the power of angle the quantity carries (1 for an
    angle or an angular speed, −1 for a torsional stiffness, 0 for the rest), and a
    frequency counts cycles, one cycle being 2π rad. A unit may leave the angle out (rad
    is implied: ``N*m`` for a torsional stiffness, ``1/s`` for an angular speed).
    """

    name: str
    described: str  # e.g. "force/length"
    si: str
    exponents: tuple[tuple[str, int], ...]
    angle: int = 0


def _dim(name: str, described: str, si: str, angle: int = 0, **exponents: int) -> Dimension:
    return Dimension(name, described, si, tuple(sorted((f"[{k}]", v) for k, v in exponents.items())), angle)


#: Each kind of quantity springnet reads or writes.
DIMENSIONS: dict[str, Dimension] = {
    d.name: d
    for d in (
        _dim("stiffness", "force/length", "N/m", mass=1, time=-2),
        _dim("torsional stiffness", "torque/angle", "N*m/rad", -1, mass=1, length=2, time=-2),
        _dim("mass", "mass", "kg", mass=1),
        _dim("length", "length", "m", length=1),
        _dim("moment of inertia", "mass·length²", "kg*m**2", mass=1, length=2),
        _dim("pressure", "force/area", "Pa", mass=1, length=-1, time=-2),
        _dim("damping coefficient", "force·time/length", "N*s/m", mass=1, time=-1),
        _dim("torsional damping coefficient", "torque·time/angle", "N*m*s/rad", -1, mass=1, length=2, time=-1),
        _dim("acceleration", "length/time²", "m/s**2", length=1, time=-2),
        _dim("force", "force", "N", mass=1, length=1, time=-2),
        _dim("torque", "force·length", "N*m", mass=1, length=2, time=-2),
        _dim("angle", "angle", "rad", 1),
        _dim("angular velocity", "angle/time", "rad/s", 1, time=-1),
        _dim("velocity", "length/time", "m/s", length=1, time=-1),
        _dim("frequency", "cycles/time", "Hz", 1, time=-1),
        _dim("time", "time", "s", time=1),
        _dim("energy", "energy", "J", mass=1, length=2, time=-2),
        _dim("area", "length²", "m**2", length=2),
        _dim("second moment of area", "length⁴", "m**4", length=4),
        _dim("number", "a plain number", ""),
    )
}

#: Names for dimensionalities (and powers of angle), to say what a wrong unit was.
_NAMES: dict[tuple[tuple[tuple[str, int], ...], int], str] = {
    (d.exponents, d.angle): d.name for d in reversed(list(DIMENSIONS.values()))
}
_NAMES[((), 0)] = "a plain number"
_NAMES[((("[time]", -1),), 0)] = "1/time"
_NAMES[((("[time]", -1),), 1)] = "a frequency or an angular speed"
_NAMES[(DIMENSIONS["stiffness"].exponents, 0)] = "force/length (a stiffness)"
_NAMES[(DIMENSIONS["torque"].exponents, 0)] = "torque or energy"
_NAMES[(DIMENSIONS["torque"].exponents, -1)] = "torque/angle (a torsional stiffness)"
_NAMES[((("[length]", -1), ("[mass]", 1)), 0)] = "mass/length"
_NAMES[((("[mass]", 1), ("[time]", -1)), 0)] = "force·time/length (a damping coefficient)"


#: A quantity is a number and a unit: a longer text is refused unread.
MAX_TEXT = 200


class UnitError(ValueError):
    """A quantity that cannot be read, or of the wrong dimension; the loader adds where."""


#: Units vibration engineers write that pint lacks or defines otherwise: a revolution
#: and cycles per second or minute are turns (2π rad), not counts.
_EXTRA_UNITS = ("rev = turn", "rps = turn / second", "cps = turn / second", "cpm = turn / minute")


@cache
def registry() -> Any:
    import pint

    ureg: Any = pint.UnitRegistry(on_redefinition="ignore")
    for definition in _EXTRA_UNITS:
        ureg.define(definition)
    return ureg


def _clean(text: str) -> str:
    # Typographic forms engineers write, in pint's spelling.
    text = text.replace("·", "*").replace("×", "*").replace("²", "**2").replace("³", "**3").replace("⁴", "**4")
    return text.replace("µ", "u")


#: A quantity as springnet reads it: one number (a point for decimals), then a unit.
_QUANTITY = re.compile(r"\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\s*(?P<unit>(?:[A-Za-z_%°µu(/1]|$).*)\Z", re.S)
#: An exponent springnet takes: a small number, or a fraction of two, never an expression.
_POWER = re.compile(
    r"(?:\*\*|\^)\s*(?P<p>[-+]?\d{1,2}(?:\.\d+)?(?![\d.])|\(\s*[-+]?\d{1,2}(?:\.\d+)?(?:\s*/\s*\d{1,2})?\s*\))"
)


def _parse(text: str, what: str, *, unit: bool = False) -> Any:
    """``text`` as a pint quantity (a bare number is a dimensionless one); ``unit``: a
    unit alone, with no number before it.

    Only what an engineer writes is handed to pint: a number, then a unit whose powers are
    small numbers (``m^2``, ``s**-1``). Anything else (``1,5 N/m``, ``1.5.5 N/m``,
    ``9**9**9 N/m``, ``2*3 N``) is refused unread, so no text can make pint compute for
    long or read a decimal comma as a product.
    """
    if len(text) > MAX_TEXT:
        raise UnitError(f"cannot read a text of {len(text)} characters as {what}")
    if not text.strip():
        raise UnitError(f"cannot read an empty text as {what}")
    cleaned = _clean(text)
    if "," in cleaned:
        raise UnitError(f"cannot read {text!r} as {what}: write decimals with a point, not a comma")
    written = _QUANTITY.fullmatch(f"1 {cleaned}" if unit else cleaned)
    rest = written.group("unit") if written else ""
    powers = _POWER.sub("", rest)
    if written is None or "*" * 2 in powers or "^" in powers or re.search(r"(?<![\w)])\d", powers.replace("1/", "")):
        raise UnitError(
            f"cannot read {text!r} as {what}: {'not a unit' if unit else 'not a number followed by a unit'}"
        )
    ureg = registry()
    try:
        quantity = ureg.Quantity(cleaned if not unit else f"1 {cleaned}")
        if not isinstance(quantity, ureg.Quantity):  # a bare number in quotes
            quantity = ureg.Quantity(float(quantity), "")
        if not isinstance(quantity.magnitude, (int, float)) or not math.isfinite(float(quantity.magnitude)):
            raise UnitError(f"cannot read {text!r} as {what}: the number is not finite")
        _check_powers(quantity, text, what)
    except UnitError:
        raise
    except Exception as exc:  # noqa: BLE001 - pint's parser fails in many ways (even assert) on bad text
        raise UnitError(f"cannot read {text!r} as {what}: {_reason(exc, unit)}") from None
    return quantity


#: Units that are plain numbers but not angles: a quantity with one is refused.
_NOT_ANGLES = ("percent", "permille", "ppm", "count", "dimensionless", "bit", "decibel", "neper", "bel", "octave")


def _check_powers(quantity: Any, text: str, what: str) -> None:
    """Whole powers of each dimension and of angle, and no plain number disguised as a unit."""
    for name, _ in quantity.unit_items():
        if any(name == n or name.endswith(n) for n in _NOT_ANGLES) or (
            not quantity._REGISTRY.get_dimensionality(name) and name not in _ANGLES and not name.endswith("hertz")
        ):
            raise UnitError(f"cannot read {text!r} as {what}: {name!r} is a plain number, not a unit of it")
    powers = [*quantity.dimensionality.values(), _angle_power_raw(quantity)]
    if any(float(p) != int(p) for p in powers):
        raise UnitError(f"cannot read {text!r} as {what}: a unit with a fractional power")
    if any(abs(p) > 12 for p in powers):
        raise UnitError(f"cannot read {text!r} as {what}: a unit with a power beyond 12")


#: pint's units of angle (a plain number to pint, an angle to springnet).
_ANGLES = ("radian", "degree", "turn", "rev", "arcminute", "arcsecond", "gradian", "milliradian", "microradian")


def _angle_power_raw(quantity: Any) -> float:
    _, root = registry().get_root_units(quantity.units)
    return float(dict(root._units.items()).get("radian", 0)) + sum(
        float(power) for name, power in quantity.unit_items() if name.endswith("hertz")
    )


def _cycles(quantity: Any) -> int:
    """The power of hertz (kHz, MHz, …) in ``quantity``'s unit: each counts a cycle (2π rad)."""
    return sum(int(power) for name, power in quantity.unit_items() if name.endswith("hertz"))


def angle_power(quantity: Any) -> int:
    """The power of angle in ``quantity``'s unit: radians, degrees, turns, and the cycles
    of hertz (pint alone sees none in Hz)."""
    return int(_angle_power_raw(quantity))


def _described(quantity: Any) -> str:
    got = tuple(sorted((k, int(v)) for k, v in quantity.dimensionality.items() if v))
    power = angle_power(quantity)
    name = _NAMES.get((got, power))
    if name is None:
        name = _NAMES.get((got, 0), _spoken(got))
        if power:
            name += f" × angle{'' if power == 1 else f'^{power}'}"
    return name


def _spoken(exponents: tuple[tuple[str, int], ...]) -> str:
    """A dimensionality as words: ``current·time``, ``1/time²``."""
    up = [f"{k.strip('[]')}{_SUPERSCRIPT.get(v, f'^{v}')}" for k, v in exponents if v > 0]
    down = [f"{k.strip('[]')}{_SUPERSCRIPT.get(-v, f'^{-v}')}" for k, v in exponents if v < 0]
    text = "·".join(up) or "1"
    return f"{text}/{'·'.join(down)}" if down else text


_SUPERSCRIPT = {1: "", 2: "²", 3: "³"}


@lru_cache(maxsize=4096)
def to_si(text: str, dimension: str) -> float:
    """The magnitude in SI of a quantity written ``text``, which must have ``dimension``.

    An angle is in rad, an angular speed in rad/s and a frequency in Hz (cycles per
    second), each converted to the other through 2π: ``"3000 rpm"`` is 50 Hz as a
    frequency and 314.16 rad/s as an angular speed; ``"5 Hz"`` is 31.416 rad/s. As an
    acceleration, ``g`` is standard gravity (``"0.5 g"``: 4.903 m/s²), not the gram.
    """
    if dimension == "acceleration":
        match = _IN_G.match(text)
        if match:
            return float(match[1]) * STANDARD_GRAVITY
    return _magnitude(_parse(text, _article(dimension)), dimension, text)


def quantity_in_si(text: str) -> tuple[float, dict[str, float]]:
    """A quantity of any dimension (a parameter of the energy method): its magnitude in SI,
    angles in rad, and its dimensionality as pint gives it (``{'[mass]': 1, '[time]': -2}``).

    A unit of Hz is refused: it counts cycles, and an expression could take 1 Hz as 1/s or
    as 2π rad/s; rpm and rad/s are angular speeds, 1/s a rate.
    """
    quantity = _parse(text, "a quantity")
    if _cycles(quantity):
        raise UnitError(
            f"cannot read {text!r} as a parameter: Hz counts cycles, which an expression could take as 1/s "
            "or as 2π rad/s; write an angular speed in rad/s or rpm, or a rate in 1/s"
        )
    magnitude = float(quantity.to_base_units().magnitude)
    return magnitude, {k: float(v) for k, v in quantity.dimensionality.items()}


#: A quarter turn in each unit of angle that is a whole fraction of a turn.
_QUARTER = {"degree": 90.0, "arcminute": 5400.0, "arcsecond": 324000.0, "turn": 0.25, "rev": 0.25}


def cosine(text: str, angle: float) -> float:
    """cos θ of the angle written ``text`` (``angle``, the same in rad): near 90° from the
    complement formed in the unit written (90 − 89.9999999 in deg is exact), where
    cos(θ in rad, rounded) would keep none of its digits."""
    from decimal import Decimal

    quantity = _parse(text, "an angle")
    units = list(quantity.unit_items())
    number = _NUMBER.match(_clean(text))
    if number and len(units) == 1 and units[0][1] == 1 and units[0][0] in _QUARTER:
        quarter = _QUARTER[units[0][0]]
        x = abs(Decimal(number[1]))  # as written: 89.99999999 is no float
        if Decimal(quarter) / 2 <= x <= Decimal(quarter):
            return math.sin(float(Decimal(quarter) - x) * (math.pi / 2) / quarter)
    return math.cos(angle)


_NUMBER = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)")


# An acceleration in g: a number, then g alone.
_IN_G = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*g\s*\Z")
STANDARD_GRAVITY = 9.80665


def _magnitude(quantity: Any, dimension: str, shown: str) -> float:
    want = DIMENSIONS[dimension]
    got = tuple(sorted((k, int(v)) for k, v in quantity.dimensionality.items() if v))
    power = angle_power(quantity)
    if got != want.exponents or power not in (0, want.angle):
        given = f"{_described(quantity)} ({shown!r})"
        described = f" ({want.described})" if want.described != dimension else ""  # not "a mass (mass)"
        raise UnitError(f"expected {_article(dimension)}{described}, got {given}{_hint(quantity, want)}")
    # pint has the radian a plain number and Hz a plain 1/s: in the unit without its angle,
    # every angle is in radians, and each power of Hz lacks the 2π of its cycle.
    magnitude = float(quantity.to(want.si if want.angle == 0 else _without_angle(dimension)).magnitude)
    turns = _cycles(quantity) - (1 if dimension == "frequency" and power == 1 else 0)  # a frequency counts turns
    return magnitude * (2.0 * math.pi) ** turns if turns else magnitude


def _without_angle(dimension: str) -> str:
    """The SI unit of ``dimension`` with the angle left out (pint's radian is 1 anyway)."""
    return {
        "torsional stiffness": "N*m",
        "torsional damping coefficient": "N*m*s",
        "angle": "",
        "angular velocity": "1/s",
        "frequency": "1/s",
    }[dimension]


def _hint(quantity: Any, want: Dimension) -> str:
    """A likely slip: a mass unit (lb, kg) where a force was meant (lbf, kgf), or a force
    where a mass was (a weight)."""
    got = {k: int(v) for k, v in quantity.dimensionality.items() if v}
    if want.name == "mass" and tuple(sorted(got.items())) == DIMENSIONS["force"].exponents:
        return "; a weight? give it as 'weight:' instead of 'mass:' (m = W/g)"
    if want.name == "force" and tuple(sorted(got.items())) == DIMENSIONS["mass"].exponents:
        return "; a mass? give it as 'mass:', or write the force in lbf or kgf"
    as_force = dict(got)
    for key, step in (("[length]", 1), ("[time]", -2)):
        as_force[key] = as_force.get(key, 0) + step
    if tuple(sorted((k, v) for k, v in as_force.items() if v)) != want.exponents:
        return ""
    slips = (("pound", "lb", "lbf", "pound-force"), ("kilogram", "kg", "kgf", "kilogram-force"))
    written = str(quantity.units)
    for name, short, force, spoken in slips:
        if re.search(rf"\b{name}\b", written):
            return f"; did you mean {force} ({spoken}, a force) rather than {short} (a mass)?"
    return ""


def unit_only(text: str, dimension: str) -> str:
    """``text`` if it is a unit alone of ``dimension`` (``kN/m``), as an output unit
    option needs: a magnitude (``2 N/m``, ``0 N/m``) would scale every number silently."""
    alone = re.sub(r"^\s*1\s*/", "/", text)  # 1/s is a unit
    if re.match(r"\s*[-+.\d]", _clean(alone)):
        raise UnitError(f"give a unit alone (such as {DIMENSIONS[dimension].si!r}), not a quantity: got {text!r}")
    quantity = _parse(alone, f"a unit of {dimension}", unit=True)
    if quantity.magnitude != 1:
        raise UnitError(f"give a unit alone (such as {DIMENSIONS[dimension].si!r}), not a quantity: got {text!r}")
    if dimension == "angle" and angle_power(quantity) != 1:
        raise UnitError(f"an angle is written in rad, deg or rev, got {text!r}")
    _magnitude(quantity, dimension, text)
    return text


def _article(name: str) -> str:
    return ("an " if name[0] in "aeiou" else "a ") + name


def _reason(exc: Exception, unit: bool = False) -> str:
    """What pint's complaint means, in words: only its 'not defined' is passed on."""
    name = type(exc).__name__
    if name == "UndefinedUnitError":
        return str(exc).strip().splitlines()[0][:80]
    if "Offset" in name:
        return "units with an offset (degC, degF) are not quantities springnet reads"
    return "not a unit" if unit else "not a number followed by a unit"


# Output ------------------------------------------------------------------------------

#: The quantity of each output key: (in a translational system, in a rotational one:
#: torsional, or a pendulum, whose coordinate is an angle).
OUTPUT_KEYS = {
    "keq": ("stiffness", "torsional stiffness"),
    "mass": ("mass", "mass"),
    "inertia": ("moment of inertia", "moment of inertia"),
    "equivalent_mass": ("mass", "mass"),  # with levers or springs' own mass
    "added_mass": ("mass", "mass"),
    "spring_mass": ("mass", "mass"),
    "exact_omega": ("angular velocity", "angular velocity"),
    "exact_frequency": ("frequency", "frequency"),
    "effective_mass": ("mass", "moment of inertia"),  # a mode's, in the modes' CSV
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
    "amplitude": ("length", "angle"),
    "phase": ("angle", "angle"),
    "amplitude_angle": ("angle", "angle"),
    "total_energy": ("energy", "energy"),
    "equilibrium": ("length", "angle"),  # an energy system's q₀ (its coordinate a length or an angle)
}

#: The free motion's velocity and acceleration amplitudes, by their power of time: in the
#: unit of the coordinate (length or angle) over the time unit, as ``response`` writes v and a.
MOTION_RATES = {"velocity_amplitude": 1, "acceleration_amplitude": 2}

#: The option that sets each dimension's output unit.
OPTIONS = {
    "stiffness": "--stiffness-unit",
    "torsional stiffness": "--torsional-stiffness-unit",
    "mass": "--mass-unit",
    "moment of inertia": "--inertia-unit",
    "length": "--length-unit",
    "angle": "--angle-unit",
    "frequency": "--frequency-unit",
    "angular velocity": "--omega-unit",
    "time": "--period-unit",
    "force": "--force-unit",
    "torque": "--torque-unit",
    "damping coefficient": "--damping-unit",
    "energy": "--energy-unit",
}

#: The US customary units of ``--units us``.
US = {
    "stiffness": "lbf/in",
    "torsional stiffness": "lbf*in/rad",
    "mass": "lb",
    "moment of inertia": "lb*in**2",
    "length": "in",
    "velocity": "in/s",
    "damping coefficient": "lbf*s/in",
    "torsional damping coefficient": "lbf*in*s/rad",
    "acceleration": "ft/s**2",
    "force": "lbf",
    "torque": "lbf*in",
    "energy": "lbf*in",
}


def unit_label(unit: str) -> str:
    """A unit as a header writes it: ``N*m/rad`` → ``N·m/rad``, ``kg*m**2`` → ``kg·m²``."""
    return (
        re.sub(r"\*\*1(?![0-9.])", "", unit)
        .replace("**2", "²")
        .replace("**3", "³")
        .replace("**4", "⁴")
        .replace("*", "·")
    )


def stiffness_of(kind: str) -> str:
    """The dimension of a system's stiffnesses: N·m/rad for a rotor, N/m otherwise."""
    return "torsional stiffness" if kind == "torsional" else "stiffness"


def si_label(dimension: str) -> str:
    """The SI unit of ``dimension`` as tables and messages write it (``N·m/rad``)."""
    return unit_label(DIMENSIONS[dimension].si)


def quantity_text(value: float, dimension: str, units: OutputUnits | None = None) -> str:
    """``value`` (SI) as a note writes it, in the chosen unit: ``0.0302 in``. An angle
    with no unit chosen is in degrees, as people read angles (``30°``)."""
    if dimension == "angle" and (units is None or "angle" not in units.chosen):
        return f"{math.degrees(value) + 0.0:.4g}°"
    if units is None:
        return f"{value + 0.0:.6g} {unit_label(DIMENSIONS[dimension].si)}".rstrip()
    return f"{value * units.factor(dimension) + 0.0:.6g} {unit_label(units.unit(dimension))}".rstrip()


def _rotational(kind: str) -> bool:
    return kind != "translational"


class OutputUnits:
    """The units results are written in: SI, US customary, and per-quantity choices.

    A length unit chosen alone also sets the speed (``mm`` → ``mm/s``).
    """

    def __init__(self, system: str = "si", overrides: dict[str, str] | None = None) -> None:
        chosen = dict(US) if system == "us" else {}
        for dimension, unit in (overrides or {}).items():
            try:
                unit_only(unit, dimension)  # a wrong unit fails here, before any output
            except UnitError as exc:
                raise UnitError(f"{OPTIONS.get(dimension, dimension)}: {exc}") from None
            chosen[dimension] = unit
        if "length" in (overrides or {}) and "velocity" not in (overrides or {}):
            chosen["velocity"] = f"{chosen['length']}/s"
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

    def sensitivity(self, kind: str) -> tuple[str, float]:
        """The unit of ∂f/∂k (frequency per stiffness) and the factor from SI to it."""
        stiffness = stiffness_of(kind)
        unit = f"{self.unit('frequency')}/({self.unit(stiffness)})"
        return unit, self.factor("frequency") / self.factor(stiffness)

    def convert(self, obj: dict[str, Any], kind: str) -> dict[str, Any]:
        """A result object with its quantities in the chosen units, and a ``units`` map.

        The map names each converted key (``steps.k`` for the steps' stiffnesses, and so on);
        keys it does not name (ζ, Q, β, log decrement, energy shares) are plain numbers.
        """
        rotational = _rotational(kind)
        units: dict[str, str] = {}
        out = dict(obj)
        for key, dims in OUTPUT_KEYS.items():
            if key in out and isinstance(out[key], float) and math.isfinite(out[key]):
                dimension = dims[1] if rotational else dims[0]
                out[key] = out[key] * self.factor(dimension)
                units[key] = self.unit(dimension)
        stiffness = stiffness_of(kind)
        nested: dict[str, dict[str, str]] = {
            "steps": {"k": stiffness},
            "springs": {
                "k": stiffness,
                "deflection": "angle" if rotational else "length",
                "force": "torque" if rotational else "force",
                "energy": "energy",
            },
        }
        from .parts import DIMENSIONS as PART_DIMENSIONS

        nested["parts"] = {
            "k": stiffness,
            "k_along_motion": stiffness,
            "angle": "angle",
            **{key: d for key, d in PART_DIMENSIONS.items() if d != "number"},
        }
        nested["modes"] = {
            "omega": "angular velocity",
            "damped_omega": "angular velocity",
            "natural_omega": "angular velocity",
            "frequency": "frequency",
            "period": "time",
            "effective_mass": "moment of inertia" if kind == "torsional" else "mass",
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
        if isinstance(out.get("steady_state"), dict):
            out["steady_state"] = self._steady(out["steady_state"], rotational, units)
        if isinstance(out.get("sensitivity"), dict):
            unit, factor = self.sensitivity(kind)
            out["sensitivity"] = {name: value * factor for name, value in out["sensitivity"].items()}
            units["sensitivity"] = unit
        coordinate = "angle" if rotational else "length"
        for key, power in MOTION_RATES.items():
            if key in out and isinstance(out[key], float) and math.isfinite(out[key]):
                out[key] = out[key] * self.factor(coordinate) / self.factor("time") ** power
                units[key] = f"{self.unit(coordinate)}/{self.unit('time')}" + ("**2" if power == 2 else "")
        constants = out.get("constants")
        if isinstance(constants, dict):
            coordinate = "angle" if rotational else "length"
            scale = self.factor(coordinate)
            out["constants"] = {k: (v * scale if k in ("C1", "C2") else v) for k, v in constants.items()}
            units["constants.C1"] = self.unit(coordinate)
            units["constants.C2"] = self.unit(coordinate) + ("/s" if "s" in constants else "")
        if "matrices" in out:
            units["matrices"] = "SI"
        out["units"] = units
        return out

    def _steady(self, state: dict[str, Any], rotational: bool, units: dict[str, str]) -> dict[str, Any]:
        """A steady state (``steady_state``) in the chosen units: its running frequency, each
        node's amplitude and phase, what the supports take; ratios stay plain numbers."""
        fields = {
            "frequency": "frequency",
            "amplitude": "angle" if rotational else "length",
            "phase": "angle",
            "transmitted_force": "force",
            "transmitted_torque": "torque",
        }
        out = dict(state)
        for field, dimension in fields.items():
            value, factor = out.get(field), self.factor(dimension)
            if isinstance(value, float) and math.isfinite(value):
                out[field] = value * factor
            elif isinstance(value, dict):
                out[field] = {n: v * factor if isinstance(v, float) else v for n, v in value.items()}
            else:
                continue
            units[f"steady_state.{field}"] = self.unit(dimension)
        return out

    def unrepresentable(self, obj: dict[str, Any], kind: str) -> str | None:
        """What of a result cannot be written in the chosen units (a finite SI value that
        overflows in them: 1e308 N/m in yN/m), or ``None``."""
        converted = self.convert(obj, kind)
        units = converted["units"]

        def first(before: Any, after: Any, key: str) -> str | None:
            if isinstance(before, float) and isinstance(after, float):
                if math.isfinite(before) and not math.isfinite(after):
                    return key
            elif isinstance(before, dict) and isinstance(after, dict):
                for k in before:
                    found = first(before[k], after.get(k), f"{key}.{k}" if key else k)
                    if found:
                        return found
            elif isinstance(before, list) and isinstance(after, list):
                for b, a in zip(before, after, strict=False):
                    found = first(b, a, key)
                    if found:
                        return found
            return None

        key = first(obj, converted, "")
        if key is None:
            return None
        top = key.split(".")[0]
        unit = units.get(key) or units.get(top) or next((u for k, u in units.items() if k.startswith(top)), "")
        return f"{key} cannot be written in {unit}: it is beyond the range of floating-point numbers there"

    def csv_header(self, column: str) -> str:
        """A CSV column's name with its unit, ``keq[lbf/in]``; where a torsional system's unit
        differs, both: ``keq[lbf/in; torsional lbf*in/rad]``."""
        dims = OUTPUT_KEYS.get(column)
        if not dims:
            return column
        plain, torsional = self.unit(dims[0]), self.unit(dims[1])
        return f"{column}[{plain}]" if plain == torsional else f"{column}[{plain}; torsional {torsional}]"
