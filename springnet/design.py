"""Sweeps and design: a system's figures against one of its parameters, and the value of
that parameter that gives a target frequency or damping ratio."""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

from .errors import InputError, SpringnetError, UnsolvableError
from .model import Pendulum, Result, System
from .pipeline import solve_system

#: The parameters of each kind besides its springs' and dampers' names.
NAMED = {
    "translational": ("mass", "gravity"),
    "torsional": ("inertia",),
    "pendulum": ("length", "gravity"),
    "compound": ("mass", "pivot_to_cm", "inertia_pivot", "gravity"),
}


def parameters(system: System | Pendulum) -> list[str]:
    """What ``--vary`` can name in ``system``."""
    names = list(NAMED[system.kind])
    if isinstance(system, System):
        names += [s.name for s in system.springs if math.isfinite(s.k)] + [d.name for d in system.dampers]
    return names


def value_of(system: System | Pendulum, parameter: str) -> float:
    """The parameter's value in ``system`` (SI)."""
    _check(system, parameter)
    if isinstance(system, System):
        for edge in (*system.springs, *system.dampers):
            if edge.name == parameter:
                return edge.k
        attribute = "mass" if parameter == "inertia" else parameter
    else:
        attribute = parameter
    value = getattr(system, attribute)
    if value is None:
        raise InputError(f"{system.name}: {parameter} is not given, so it cannot be varied", file=system.file)
    return float(value)


def vary(system: System | Pendulum, parameter: str, value: float) -> System | Pendulum:
    """``system`` with ``parameter`` set to ``value`` (SI)."""
    _check(system, parameter)
    if isinstance(system, System):
        springs = tuple(s._replace(k=value) if s.name == parameter else s for s in system.springs)
        dampers = tuple(d._replace(k=value) if d.name == parameter else d for d in system.dampers)
        changes: dict[str, Any] = {"springs": springs, "dampers": dampers}
        if parameter in ("mass", "inertia"):
            changes["mass"] = value
        elif parameter == "gravity":
            changes["gravity"] = value
        return replace(system, **changes)
    changed: dict[str, Any] = {parameter: value}
    return replace(system, **changed)


def _check(system: System | Pendulum, parameter: str) -> None:
    names = parameters(system)
    if parameter not in names:
        import difflib

        close = difflib.get_close_matches(parameter, names, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise InputError(
            f"{system.name} has no parameter {parameter!r} to vary{hint}; it has: {', '.join(names)}",
            file=system.file,
            line=system.line,
        )


def unit_of(system: System | Pendulum, parameter: str) -> str:
    """The SI unit a parameter is given and varied in."""
    torsional = system.kind == "torsional"
    if isinstance(system, System):
        if any(s.name == parameter for s in system.springs):
            return "N·m/rad" if torsional else "N/m"
        if any(d.name == parameter for d in system.dampers):
            return "N·m·s/rad" if torsional else "N·s/m"
    units = {
        "mass": "kg",
        "inertia": "kg·m²",
        "inertia_pivot": "kg·m²",
        "gravity": "m/s²",
        "length": "m",
        "pivot_to_cm": "m",
    }
    return units.get(parameter, "SI")


@dataclass(frozen=True)
class Range:
    """``start:stop:step``, the stop included."""

    start: float
    stop: float
    step: float

    @classmethod
    def parse(cls, text: str) -> Range:
        try:
            start, stop, step = (float(x) for x in text.split(":"))
        except ValueError:
            raise InputError(f"a range is start:stop:step, e.g. 100:2000:50, got {text!r}") from None
        if not all(math.isfinite(x) for x in (start, stop, step)) or step <= 0 or stop < start:
            raise InputError(f"a range needs start <= stop and a step > 0, got {text!r}")
        return cls(start, stop, step)

    def values(self) -> list[float]:
        count = math.floor((self.stop - self.start) / self.step * (1 + 1e-12) + 1e-9) + 1
        return [self.start + i * self.step for i in range(count)]


@dataclass(frozen=True)
class Point:
    """One system solved at one value of the parameter (``error`` when it could not be)."""

    value: float
    result: Result | None
    error: str | None = None

    def row(self, parameter: str) -> dict[str, Any]:
        out: dict[str, Any] = {parameter: self.value}
        r = self.result
        out["keq"] = r.reduction.keq if r is not None and r.reduction is not None else None
        out["frequency"] = r.oscillation.frequency if r is not None else None
        out["damping_ratio"] = r.damping.ratio if r is not None and r.damping is not None else None
        out["error"] = self.error
        return out


def sweep(system: System | Pendulum, parameter: str, values: list[float]) -> Iterator[Point]:
    """The system solved at each value; a value it cannot be solved at is a point with an error.

    Raises :class:`InputError` at once when the system has no such parameter.
    """
    _check(system, parameter)
    return _sweep(system, parameter, values)


def _sweep(system: System | Pendulum, parameter: str, values: list[float]) -> Iterator[Point]:
    for value in values:
        try:
            if not value > 0:
                raise UnsolvableError(f"{parameter} must be positive, got {value!r}")
            yield Point(value, solve_system(vary(system, parameter, value)))
        except SpringnetError as exc:
            yield Point(value, None, exc.message)


@dataclass(frozen=True)
class Design:
    """The parameter's value that meets the target, and what it achieves."""

    name: str
    parameter: str
    value: float
    target: float
    achieved: float
    quantity: str  # frequency (Hz) or damping_ratio

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "parameter": self.parameter,
            "value": self.value,
            "target": self.target,
            "achieved": self.achieved,
            "quantity": self.quantity,
        }


#: The bracket search goes this many factors of 2 each way from the present value.
SEARCH_OCTAVES = 200


def design(system: System | Pendulum, parameter: str, target: float, quantity: str = "frequency") -> Design:
    """The value of ``parameter`` that gives ``target`` (Hz, or a damping ratio).

    A bracketing root-finder (SciPy's brentq, on the logarithm of the parameter) to full
    precision; :class:`UnsolvableError` with the reachable range when no value reaches it.
    """
    from scipy.optimize import brentq

    start = value_of(system, parameter)

    def measure(u: float) -> float | None:
        try:
            r = solve_system(vary(system, parameter, math.exp(u)))
        except SpringnetError:
            return None
        if quantity == "frequency":
            return r.oscillation.frequency
        if r.damping is None:
            raise InputError(f"{system.name} has no dampers: it has no damping ratio to design for")
        return r.damping.ratio

    u0 = math.log(start)
    f0 = measure(u0)
    if f0 is None:
        raise UnsolvableError(f"{system.name} cannot be solved as it is, so it cannot be designed from")
    if f0 == target:
        return Design(system.name, parameter, start, target, f0, quantity)
    seen = [(u0, f0)]
    bracket = None
    for octave in range(1, SEARCH_OCTAVES):
        for u in (u0 + octave * math.log(2), u0 - octave * math.log(2)):
            f = measure(u)
            if f is None or not math.isfinite(f):
                continue
            seen.append((u, f))
            if (f - target) * (f0 - target) <= 0:
                bracket = (min(u, u0), max(u, u0))
                break
        if bracket:
            break
    if bracket is None:
        ends = sorted(seen)  # by the parameter: its smallest value tried first
        small, large = ends[0][1], ends[-1][1]
        what = " Hz" if quantity == "frequency" else ""

        def end(value: float, toward: str) -> str:
            if value > 1e9 * abs(f0):
                return f"grows without bound as {parameter} → {toward}"
            return f"tends to {value:.6g}{what} as {parameter} → {toward}"

        name = "f" if quantity == "frequency" else "ζ"
        raise UnsolvableError(
            f"the target {target:.6g}{what} cannot be reached by varying {parameter}: {name} "
            f"{end(small, '0')} and {end(large, '∞')}"
        )
    a, b = bracket
    fa = measure(a)
    if fa is not None and fa == target:
        root = a
    else:
        root = brentq(
            lambda u: (measure(u) or math.nan) - target, a, b, xtol=1e-15, rtol=4 * sys.float_info.epsilon, maxiter=500
        )
    value = math.exp(root)
    achieved = measure(root)
    assert achieved is not None
    return Design(system.name, parameter, value, target, achieved, quantity)
