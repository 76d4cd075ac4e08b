"""Sweeps and design: a system's figures against one of its parameters, and the values of
that parameter that give a target frequency, period or damping ratio.

A parameter is a value in the input as the user wrote it: a spring's or damper's name
(its k or c), a top-level quantity (``mass``, ``weight``, ``length``, ``gravity``,
``pivot_to_cm``, ``inertia_cm``, …) or the path of any number in the system
(``inertia.disc.radius``, ``k1.shaft.d``, ``k1.coil.n``, ``k2.beam.section.rectangle.h``,
``k3.angle``, ``springs[2].k``). Each value is tried by building the system again from its
input with that one value changed, so every derived quantity (the parallel-axis inertia,
a shaft's or a coil's stiffness, a shape's inertia, a mass from a weight) follows, with
every check the loader makes. Varying the k of a spring given as a part replaces the part
by that k (its angle, if any, stays).

A system of several masses is varied the same way (a mass by its path, ``masses.m2``); its
fundamental (the first mode that is not rigid-body) stands for its frequency and damping.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from typing import Any

from .errors import InputError, SpringnetError, UnsolvableError
from .loader import FIELD_DIMENSIONS, INERTIA_KEYS, TOP_LEVEL, edges_of
from .model import ModalResult, MultiMass, Pendulum, Result, System
from .parts import DIMENSIONS as PART_DIMENSIONS
from .parts import PARTS, TORSION_PARTS
from .pipeline import solve_several, solve_system

Path = tuple[str | int, ...]

#: The keys of a spring that give its k as a part.
_PART_KEYS = (*TORSION_PARTS, *PARTS)
#: The numbers of ``damping:`` (each plain, as the loader reads them).
_DAMPING_NUMBERS = ("ratio", "modal", "log_decrement", "amplitude_ratio", "cycles", "alpha", "beta")


@dataclass(frozen=True)
class Parameter:
    """What ``--vary`` names, resolved in a system's input: where its number is, and what
    it is. ``edge`` is set for a spring or damper (its k or c, removed at 0)."""

    name: str
    path: Path
    dimension: str
    edge: str | None = None  # "springs" or "dampers"
    monotonic: bool = True  # f (and ζ) move one way as it grows: one root at most


def _edge_names(items: list[Any], prefix: str) -> list[str | None]:
    """The name of each edge of a list, as the loader names it (``k3`` by position)."""
    names: list[str | None] = []
    for i, item in enumerate(items):
        given = item.get("name") if isinstance(item, dict) else None
        names.append(given if isinstance(given, str) else (f"{prefix}{i + 1}" if given is None else str(given)))
    return names


def parameters(system: System | Pendulum | MultiMass) -> list[str]:
    """What ``--vary`` can name in ``system`` (paths to any number besides)."""
    names = list(TOP_LEVEL[system.kind])
    if isinstance(system, MultiMass):
        key = "inertias" if system.kind == "torsional" else "masses"
        names = [f"{key}.{node}" for node, _ in system.masses]
        names += [s.name for s in system.springs if math.isfinite(s.k)] + [d.name for d in system.dampers]
    elif isinstance(system, System):
        if system.static_deflection is not None:  # its one spring is k = m·g/δ: δ is what the input gives
            names.append("static_deflection")
        else:
            names += [s.name for s in system.springs if math.isfinite(s.k)]
        names += [d.name for d in system.dampers]
        if system.kind == "translational":
            names.remove("weight" if "weight" not in _given(system) else "mass")
    else:
        given = _given(system)
        names = [n for n in names if n not in (*INERTIA_KEYS, "weight", "mass") or n in given]
    return names


def _given(system: System | Pendulum | MultiMass) -> set[str]:
    if system.origin is None:
        return set()
    data = system.origin.data()
    return set(data) if isinstance(data, dict) else set()


def _error(system: System | Pendulum | MultiMass, message: str) -> InputError:
    """An error about varying ``system``, at the system's line."""
    line = system.line if system.line is not None else system.locate() if system.locate is not None else None
    return InputError(message, file=system.file, line=line)


def _unknown(system: System | Pendulum | MultiMass, name: str) -> InputError:
    import difflib

    names = parameters(system)
    close = difflib.get_close_matches(name, names, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return _error(
        system,
        f"no parameter {name!r} to vary{hint}; it has: {', '.join(names)} "
        "(or the path of any number in it, such as springs[0].k)",
    )


_STEP = re.compile(r"\.?([A-Za-z_][A-Za-z0-9_\-]*)|\[(\d+)\]")


def _split(name: str) -> list[str | int] | None:
    """``k1.shaft.d`` → ['k1', 'shaft', 'd']; ``springs[2].k`` → ['springs', 2, 'k']."""
    parts: list[str | int] = []
    at = 0
    while at < len(name):
        match = _STEP.match(name, at)
        if match is None or (at == 0 and name.startswith(".")):
            return None
        parts.append(match.group(1) if match.group(1) is not None else int(match.group(2)))
        at = match.end()
    return parts


def resolve(system: System | Pendulum | MultiMass, data: Any, name: str) -> Parameter:
    """Where ``name`` is in the system's input ``data``; an :class:`InputError` otherwise."""
    kind = system.kind
    if kind == "energy":
        raise _error(system, "an energy system (kind: energy) is not swept or designed: its parameters are its own")
    if not isinstance(data, dict):
        raise _unknown(system, name)
    edge = None
    for key, prefix in (("springs", "k"), ("dampers", "c")):
        items = data.get(key)
        if isinstance(items, list) and name in _edge_names(items, prefix):
            edge = (key, _edge_names(items, prefix).index(name))
            break
    if edge is not None and (name in TOP_LEVEL[kind] or "." in name or "[" in name):
        key, i = edge
        raise _error(system, f"{name!r} names both {key}[{i}] and a quantity of the system: say {key}[{i}].k")
    if edge is not None:
        key, i = edge
        item = data[key][i]
        prefix = "k" if key == "springs" else "c"
        value_key: str | int = 2 if isinstance(item, list) else prefix
        if isinstance(item, dict) and any(part in item for part in _PART_KEYS):
            value_key = "k"  # the part's k itself: the part is replaced by it
        elif _value_at(item, value_key) == "rigid":
            raise _error(system, f"{name} is a rigid link: it has no stiffness to vary")
        return Parameter(name, (key, i, value_key), edges_of(key, kind).dimension, edge=key)
    if name in TOP_LEVEL[kind] and isinstance(system, MultiMass):
        raise _unknown(system, name)  # a system of several masses has no one mass, weight or inertia
    if name in TOP_LEVEL[kind]:
        dimension = FIELD_DIMENSIONS[name]
        top = data.get(name)
        path: Path = (name, "value") if isinstance(top, dict) and name != "inertia" else (name,)
        # A compound pendulum's f rises and falls with r and k_G (its maximum is at r = k_G).
        # (In m it is monotonic: f² = m·g·r / (J_cm + m·r²) grows with m, or is constant.)
        monotonic = kind != "compound" or name in ("gravity", "inertia_pivot", "mass", "weight")
        return Parameter(name, path, dimension, monotonic=monotonic)
    parts = _split(name)
    if parts and parts[0] not in data:  # an edge's name first: k1.shaft.d
        for key, prefix in (("springs", "k"), ("dampers", "c")):
            items = data.get(key)
            if isinstance(items, list) and parts[0] in _edge_names(items, prefix):
                parts = [key, _edge_names(items, prefix).index(str(parts[0])), *parts[1:]]
                break
    if (
        parts
        and isinstance(_value_at(data, tuple(parts)), (int, float, str))
        and not isinstance(_value_at(data, tuple(parts)), bool)
    ):
        last = parts[-1]
        if parts[0] in ("masses", "inertias") and len(parts) in (2, 3) and parts[2:] in ([], ["value"]):
            dimension = FIELD_DIMENSIONS["inertia" if parts[0] == "inertias" else "mass"]
        elif last == "value":
            parent = parts[-2] if len(parts) > 1 else ""
            dimension = FIELD_DIMENSIONS.get(str(parent), "") if parent in ("mass", "weight", "inertia") else ""
        elif parts[0] in ("springs", "dampers") and last in (edges_of(str(parts[0]), kind).value, 2):
            dimension = edges_of(str(parts[0]), kind).dimension
        elif parts[0] == "springs" and len(parts) == 3 and last == "angle":
            dimension = "angle"
        elif parts[0] == "springs" and len(parts) > 3 and parts[2] in _PART_KEYS:
            dimension = PART_DIMENSIONS.get(str(last), "")
        elif parts[0] == "levers" and len(parts) == 4 and parts[2] == "arms":  # levers[0].arms.A: a length
            dimension = "length"
        elif parts[0] == "damping":  # ζ, δ, a ratio, cycles, α, β: plain numbers; a band's ends are frequencies
            dimension = "frequency" if "between" in parts else "number" if last in _DAMPING_NUMBERS else ""
        else:
            dimension = FIELD_DIMENSIONS.get(str(last), "")
        if dimension:
            # the k or c itself, not its angle or its own mass
            value_key = parts[0] in ("springs", "dampers") and len(parts) == 3 and last not in ("angle", "mass")
            on = str(parts[0]) if value_key else None
            # A beam's k falls and rises again as its load moves across its span.
            across = (
                parts[2:3] == ["beam"] and last == "at" and _value_at(data, (*parts[:3], "support")) != "cantilever"
            )
            return Parameter(name, tuple(parts), dimension, edge=on, monotonic=kind != "compound" and not across)
    raise _unknown(system, name)


def _value_at(data: Any, path: Path | str | int) -> Any:
    parts = path if isinstance(path, tuple) else (path,)
    for part in parts:
        if isinstance(data, dict) and isinstance(part, str) and part in data:
            data = data[part]
        elif isinstance(data, list) and isinstance(part, int) and part < len(data):
            data = data[part]
        else:
            return None
    return data


class Variation:
    """A system built again from its input with one parameter set to a value.

    ``start`` is the parameter's value as the input gives it (SI); ``at(value)`` builds
    the system with the value changed (0 removes a spring or damper: an absent edge).
    """

    def __init__(self, system: System | Pendulum | MultiMass, name: str) -> None:
        if system.origin is None:
            raise _error(system, f"{system.name} was not read from an input, so it cannot be varied")
        self.system = system
        self._origin = system.origin
        self._data = system.origin.data()
        self.parameter = resolve(system, self._data, name)
        self.start = self._current()
        self._named_edges()

    def _current(self) -> float:
        p, system = self.parameter, self.system
        if p.edge is not None:
            edges = system.springs if p.edge == "springs" else system.dampers  # type: ignore[union-attr]
            name = _edge_names(self._data[p.edge], "k" if p.edge == "springs" else "c")[int(p.path[1])]
            for part in system.parts if p.edge == "springs" else ():  # type: ignore[union-attr]
                if part.spring == name:
                    return float(part.k)  # along its axis: an angle stays
            for e in edges:
                if e.name == name:
                    return float(e.k)
        if p.name in ("mass", "inertia") and len(p.path) <= 2 and p.path[0] in ("mass", "inertia", "weight"):
            return float(system.mass)  # type: ignore[arg-type]
        value = _value_at(self._data, p.path)
        if p.name == "mass" and value is None:  # given as a weight
            return float(system.mass)  # type: ignore[arg-type]
        gravity = getattr(system, "gravity", None)
        if p.name == "gravity" and value is None and gravity is not None:  # a pendulum's default g
            return float(gravity)
        if p.name == "weight" and value is None:  # given as a mass: W = m·g
            from .loader import STANDARD_GRAVITY

            g = gravity if gravity is not None else STANDARD_GRAVITY
            return float(system.mass) * g  # type: ignore[arg-type]
        if isinstance(value, str):
            from .units import UnitError, to_si

            try:
                return to_si(value, p.dimension)
            except UnitError as exc:
                raise _error(system, f"{p.name}: {exc}") from None
        if not isinstance(value, (int, float)):
            raise _error(system, f"{p.name} is not given, so it cannot be varied")
        return float(value)

    def _named_edges(self) -> None:
        """Every spring and damper given its name in the input, so that removing one (at
        0) leaves the others' names as they were."""
        for key, prefix in (("springs", "k"), ("dampers", "c")):
            items = self._data.get(key) if isinstance(self._data, dict) else None
            if not isinstance(items, list):
                continue
            for i, (item, name) in enumerate(zip(items, _edge_names(items, prefix), strict=True)):
                if isinstance(item, list) and len(item) == 3:
                    items[i] = {"name": name, "between": [item[0], item[1]], prefix: item[2]}
                elif isinstance(item, dict) and "name" not in item:
                    item["name"] = name
        p = self.parameter
        if p.edge is not None and p.path[2] == 2:
            prefix = "k" if p.edge == "springs" else "c"
            self.parameter = Parameter(p.name, (p.edge, p.path[1], prefix), p.dimension, p.edge, p.monotonic)

    def at(self, value: float) -> System | Pendulum | MultiMass:
        """The system with the parameter at ``value`` (SI), checked as the loader checks it."""
        p = self.parameter
        data = self._copy()
        if p.edge is not None and value == 0.0:
            del data[p.edge][int(p.path[1])]
            if p.edge == "dampers" and not data["dampers"]:
                del data["dampers"]
            return self._origin.build(data)
        self.edit(data, value)
        return self._origin.build(data)

    def edit(self, data: Any, value: float) -> None:
        """Set the parameter to ``value`` (SI, not 0 for an edge) in ``data``, a copy of the
        input as this variation holds it (``data()``): several variations of one system
        edit one copy, each its own part (a study varies several parameters at once)."""
        p = self.parameter
        if p.edge is not None and isinstance(data[p.edge][int(p.path[1])], dict):
            for part in _PART_KEYS:
                data[p.edge][int(p.path[1])].pop(part, None)
        if p.name == "mass" and "weight" in data:
            weight = data.pop("weight")
            data["mass"] = {**weight, "value": value} if isinstance(weight, dict) else value
            return
        if p.name == "weight" and "mass" in data:
            mass = data.pop("mass")
            data["weight"] = {**mass, "value": value} if isinstance(mass, dict) else value
            return
        if p.name in INERTIA_KEYS:
            for other in INERTIA_KEYS:
                data.pop(other, None)
        if p.name == "inertia" and isinstance(data.get("inertia"), dict):
            at = data["inertia"].get("at")
            data["inertia"] = {"value": value, **({"at": at} if at is not None else {})}
            return
        _set(data, p.path, value)

    def data(self) -> Any:
        """A copy of the input as this variation holds it (every edge named), to edit."""
        return self._copy()

    @property
    def origin(self) -> Any:
        """The loader's Origin of the system: ``origin.build(data)`` builds it from edited data."""
        return self._origin

    def _copy(self) -> Any:
        import copy

        return copy.deepcopy(self._data)


def vary(system: System | Pendulum | MultiMass, parameter: str, value: float) -> System | Pendulum | MultiMass:
    """``system`` built again from its input with ``parameter`` at ``value`` (SI)."""
    return Variation(system, parameter).at(value)


def _set(data: Any, path: Path, value: float) -> None:
    for part in path[:-1]:
        data = data[part]
    data[path[-1]] = value


class RangeUnitError(InputError):
    """The unit given with a range does not fit the parameter."""


@dataclass(frozen=True)
class Range:
    """``start:stop:step``, the stop included, optionally with a unit: ``100:2000:50 N/m``.

    The values are start + i·step in decimal arithmetic, as written: 0.1:0.3:0.1 gives
    0.1, 0.2 and 0.3 exactly (not 0.30000000000000004).
    """

    start: Decimal
    stop: Decimal
    step: Decimal
    unit: str = ""

    #: The most values one range may give.
    LIMIT = 10_000_000

    @classmethod
    def parse(cls, text: str) -> Range:
        number = r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*"
        match = re.fullmatch(f"{number}:{number}:{number}(.*?)\\s*", text)
        try:
            if match is None:
                raise InvalidOperation
            start, stop, step = (Decimal(match.group(i)) for i in (1, 2, 3))
        except InvalidOperation:
            raise InputError(
                f"a range is start:stop:step, e.g. 100:2000:50 (or '100:2000:50 N/m'), got {text!r}"
            ) from None
        if not all(x.is_finite() for x in (start, stop, step)) or step <= 0 or stop < start:
            raise InputError(f"a range needs start <= stop and a step > 0, got {text!r}")
        estimate = float(stop - start) / float(step)  # Decimal's // refuses a quotient of 10^28 or more
        if not estimate < cls.LIMIT:
            shown = f"{estimate + 1:,.0f}" if estimate < 1e18 else f"about {estimate:.3g}"
            raise InputError(f"the range {text!r} has {shown} values; at most {cls.LIMIT:,} are allowed")
        return cls(start, stop, step, match.group(4) if match else "")

    def decimals(self) -> list[Decimal]:
        """The values as written: start + i·step, exactly."""
        count = int((self.stop - self.start) // self.step) + 1
        return [self.start + i * self.step for i in range(count)]

    def values(self, dimension: str | None = None) -> list[float]:
        """The values in SI: a unit given with the range is converted by ``dimension``,
        in decimal too (1.3 mm is 0.0013 m, not 0.0013000000000000002)."""
        if not self.unit:
            return [float(x) for x in self.decimals()]
        from .units import UnitError, to_si, unit_only

        try:
            factor = Decimal(repr(to_si(f"1 {unit_only(self.unit, dimension or '')}", dimension or "")))
        except UnitError as exc:
            raise RangeUnitError(f"the range's unit: {exc}") from None
        return [float(x * factor) for x in self.decimals()]


@dataclass(frozen=True)
class Point:
    """One system solved at one value of the parameter (``error`` when it could not be)."""

    value: float
    result: Result | ModalResult | None
    error: str | None = None
    undamped: bool = False  # a damper swept to 0 left no damping: ζ = 0

    def row(self, parameter: str) -> dict[str, Any]:
        out: dict[str, Any] = {parameter: self.value}
        r = self.result
        out["keq"] = r.reduction.keq if isinstance(r, Result) and r.reduction is not None else None
        out["frequency"] = frequency_of(r) if r is not None else None
        ratio = ratio_of(r) if r is not None else None
        out["damping_ratio"] = ratio if ratio is not None else 0.0 if self.undamped else None
        out["error"] = self.error
        return out


def solve_any(system: System | Pendulum | MultiMass) -> Result | ModalResult:
    """One system solved, of one mass or several."""
    return solve_several(system) if isinstance(system, MultiMass) else solve_system(system)


def frequency_of(r: Result | ModalResult) -> float | None:
    """f (Hz): of the one mass, or of the fundamental (``None`` when every mode is rigid)."""
    if isinstance(r, ModalResult):
        first = r.fundamental
        return first.frequency if first is not None else None
    return r.oscillation.frequency


def ratio_of(r: Result | ModalResult) -> float | None:
    """ζ: of the one mass, or of the fundamental; ``None`` without damping."""
    if isinstance(r, ModalResult):
        first = r.fundamental
        return first.damping_ratio if first is not None else None
    return r.damping.ratio if r.damping is not None else None


def _solve(variation: Variation, value: float) -> Result | ModalResult:
    """The system solved at ``value``; a damper removed (at 0) that left the others
    unable to join the mass to a support leaves no damping at all."""
    try:
        return solve_any(variation.at(value))
    except UnsolvableError as exc:
        p = variation.parameter
        if p.edge != "dampers" or value != 0.0 or exc.field != "dampers":
            raise
        data = variation._copy()
        del data["dampers"]
        return solve_any(variation._origin.build(data))


def sweep(
    system: System | Pendulum | MultiMass, parameter: str, values: list[float], variation: Variation | None = None
) -> Iterator[Point]:
    """The system solved at each value; a value it cannot be solved at is a point with an error.

    Raises :class:`InputError` at once when the system has no such parameter. ``variation``
    (of the same system and parameter), where the caller has one, saves reading it again.
    """
    return _sweep(variation or Variation(system, parameter), values)


def _sweep(variation: Variation, values: list[float]) -> Iterator[Point]:
    for value in values:
        try:
            result = _solve(variation, value)
        except SpringnetError as exc:
            yield Point(value, None, exc.message)
            continue
        yield Point(value, result, undamped=ratio_of(result) is None and variation.parameter.edge == "dampers")


QUANTITIES = ("frequency", "period", "damping_ratio", "isolation")


@dataclass(frozen=True)
class Design:
    """A value of the parameter that meets the target, and what it achieves."""

    name: str
    parameter: str
    value: float
    target: float
    achieved: float
    quantity: str  # frequency (Hz), period (s), damping_ratio, or isolation (1 − T, at a running frequency)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "parameter": self.parameter,
            "value": self.value,
            "target": self.target,
            "achieved": self.achieved,
            "quantity": self.quantity,
        }


#: A monotonic search goes up to this many factors of 2 each way from the present value
#: (the whole float range), stopping where the system can no longer be solved.
SEARCH_OCTAVES = 1100
#: Where f may rise and fall (a compound pendulum's r), the scan spans this many octaves
#: each way, at ``SCAN_PER_OCTAVE`` points an octave, and refines each extreme it passes.
SCAN_OCTAVES = 200
SCAN_PER_OCTAVE = 4


def design(
    system: System | Pendulum | MultiMass,
    parameter: str,
    target: float,
    quantity: str = "frequency",
    units: Any = None,
    variation: Variation | None = None,
    running: float | None = None,
) -> list[Design]:
    """Every value of ``parameter`` that gives ``target`` (Hz, s, a damping ratio, or an
    isolation 1 − T of the force passed to the supports at the ``running`` frequency, Hz).

    A bracketing root-finder (SciPy's brentq, on the logarithm of the parameter) to full
    precision. Where the quantity moves one way with the parameter (a spring, a damper,
    a mass), there is one root at most; where it may rise and fall (a compound
    pendulum's r or k_G), the whole range is scanned, each extreme refined, and every
    root reported. Raises :class:`UnsolvableError` with the reachable range (in ``units``,
    an OutputUnits, where given) when no value reaches the target.
    """
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {', '.join(QUANTITIES)}, not {quantity!r}")
    if not (math.isfinite(target) and target > 0):
        raise InputError(f"the target must be a positive finite number, got {target!r}")
    if quantity == "isolation" and not (target < 1 and running is not None and 0 < running < math.inf):
        raise InputError("an isolation target is below 100% and at a positive finite running frequency")
    if quantity == "isolation" and isinstance(system, System) and (system.levers or system.spring_masses):
        message = "isolation is not solved with levers or springs' own mass: the support forces are not those of one "
        raise _error(system, message + "spring at the mass")
    from scipy.optimize import brentq

    variation = variation or Variation(system, parameter)
    p = variation.parameter
    start = variation.start
    if not start > 0:
        raise _error(system, f"{parameter} is {start!r}; the search needs a positive value to start from")
    # A period is met as the frequency 1/T: the same roots, better conditioned.
    goal = 1.0 / target if quantity == "period" else target
    measured = "damping_ratio" if quantity in ("damping_ratio", "isolation") else "frequency"
    if quantity == "isolation":
        measured = "isolation"

    def measure(u: float) -> float | None:
        try:
            r = solve_any(variation.at(math.exp(u)))
        except (SpringnetError, OverflowError):
            return None
        if measured == "frequency":
            return frequency_of(r)
        if measured == "isolation":
            return _isolation(r, running)
        ratio = ratio_of(r)
        if ratio is None:
            raise _error(system, "it has no dampers: it has no damping ratio to design for")
        return ratio

    u0 = math.log(start)
    f0 = measure(u0)
    if f0 is None:
        raise UnsolvableError("it cannot be solved as it is, so it cannot be designed from", file=system.file)
    seen = [(u0, f0)]
    edges: set[float] = set()  # the last values that can be solved before those that cannot
    if p.monotonic and quantity != "isolation":  # T rises and falls through a resonance
        if f0 != goal:
            _expand(measure, u0, f0, goal, seen, edges)
    else:
        _scan(measure, u0, seen, edges)
        _refine_extremes(measure, seen)
    seen.sort()
    exact = [u for u, f in seen if f == goal]
    # Sides compared, not a product of differences: near 1e-300 the product underflows to 0.
    brackets = [(ua, ub) for (ua, fa), (ub, fb) in zip(seen, seen[1:], strict=False) if (fa < goal) != (fb < goal)]
    roots = sorted(set(exact) | {_root(brentq, measure, goal, a, b) for a, b in brackets})
    if not roots:
        raise UnsolvableError(_out_of_reach(seen, target, quantity, p, units, edges), file=system.file)
    out = []
    for u in roots:
        achieved = measure(u)
        assert achieved is not None
        shown = 1.0 / achieved if quantity == "period" else achieved
        out.append(Design(system.name, parameter, math.exp(u), target, shown, quantity))
    return out


def _isolation(r: Result | ModalResult, running: float | None) -> float | None:
    """1 − T at ``running`` Hz; ``None`` at an undamped resonance. One mass: of the force it
    passes to its supports (the closed form). Several: of the force under a force (the
    excitation's, else at the first mass); under motion of the supports, the least
    isolated mass's (the largest |X|/|Y|)."""
    from .forced import Resonance, one_mass

    if isinstance(r, ModalResult):
        return _isolation_of_several(r, running)
    if r.reduction is None or running is None:
        return None
    c = r.damping.c if r.damping is not None else 0.0
    try:
        _, _, T = one_mass(r.reduction.keq, r.system.mass, c, 2.0 * math.pi * running)
    except (Resonance, ZeroDivisionError, OverflowError, ValueError):
        return None
    return 1.0 - T if math.isfinite(T) else None


def _isolation_of_several(r: ModalResult, running: float | None) -> float | None:
    from .forced import Resonance
    from .pipeline import _drive_nodes, _driven, forced_network

    if running is None:
        return None
    nodes, excitation = _drive_nodes(r)
    try:
        steady, Y = _driven(forced_network(r), nodes, excitation, running, unit=True)
    except (Resonance, UnsolvableError, ZeroDivisionError, OverflowError, ValueError):
        return None
    T = abs(steady.transmitted) if Y is None else max(abs(x) for x in steady.displacement)
    return 1.0 - T if math.isfinite(T) else None


def _expand(
    measure: Callable[[float], float | None],
    u0: float,
    f0: float,
    goal: float,
    seen: list[tuple[float, float]],
    edges: set[float],
) -> None:
    """From ``u0`` outward an octave at a time each way, until the target is passed or the
    system can no longer be solved on both sides: there, the edge of what can be solved
    is closed in on (an angle below 90°, a beam's load short of its support)."""
    open_sides = {1.0, -1.0}
    last = {1.0: u0, -1.0: u0}
    for octave in range(1, SEARCH_OCTAVES):
        for side in sorted(open_sides):
            u = u0 + side * octave * math.log(2)
            f = measure(u) if abs(u) < 708 else None  # normal floats only: e^±708 ≈ 1e±307
            if f is None or not math.isfinite(f):
                open_sides.discard(side)
                crossed = lambda f: f == goal or (f < goal) != (f0 < goal)  # noqa: E731
                if octave <= EDGE_OCTAVES and _edge(measure, last[side], u, seen, edges, crossed):
                    return
                continue
            seen.append((u, f))
            last[side] = u
            if f == goal or (f < goal) != (f0 < goal):
                return
        if not open_sides:
            return


#: Bisections toward the edge of the values that can be solved: an octave closed in on to
#: the last digits of the parameter. Only an edge within EDGE_OCTAVES of the value given
#: is closed in on (a bound of the input's own: 90°, a coil's D, a beam's length); far
#: beyond, the system fails where its figures leave the floats, and that end is said so.
EDGE_STEPS = 64
EDGE_OCTAVES = 64


def _edge(
    measure: Callable[[float], float | None],
    good: float,
    bad: float,
    seen: list[tuple[float, float]],
    edges: set[float],
    done: Callable[[float], bool] | None = None,
) -> bool:
    """Bisect from ``good`` (solved) toward ``bad`` (not), adding each point solved to
    ``seen`` and the last to ``edges``; ``True`` as soon as ``done`` holds of one."""
    for _ in range(EDGE_STEPS):
        mid = 0.5 * (good + bad)
        if math.exp(mid) in (math.exp(good), math.exp(bad)):
            break
        f = measure(mid)
        if f is None or not math.isfinite(f):
            bad = mid
            continue
        seen.append((mid, f))
        good = mid
        if done is not None and done(f):
            return True
    edges.add(good)
    return False


def _scan(
    measure: Callable[[float], float | None], u0: float, seen: list[tuple[float, float]], edges: set[float]
) -> None:
    """The whole range at ``SCAN_PER_OCTAVE`` points an octave (cheap systems only), and
    each edge between values that can be solved and values that cannot, closed in on."""
    step = math.log(2) / SCAN_PER_OCTAVE
    solved = {0: True}
    for i in range(-SCAN_OCTAVES * SCAN_PER_OCTAVE, SCAN_OCTAVES * SCAN_PER_OCTAVE + 1):
        if i == 0:
            continue
        u = u0 + i * step
        f = measure(u)
        solved[i] = f is not None and math.isfinite(f)
        if solved[i]:
            seen.append((u, f))  # type: ignore[arg-type]
    for i in range(-SCAN_OCTAVES * SCAN_PER_OCTAVE, SCAN_OCTAVES * SCAN_PER_OCTAVE):
        if solved[i] != solved[i + 1] and min(abs(i), abs(i + 1)) <= EDGE_OCTAVES * SCAN_PER_OCTAVE:
            good, bad = (i, i + 1) if solved[i] else (i + 1, i)
            _edge(measure, u0 + good * step, u0 + bad * step, seen, edges)


def _refine_extremes(measure: Callable[[float], float | None], seen: list[tuple[float, float]]) -> None:
    """Each maximum and minimum between the scan's points, found and added to them: a
    target just below a peak has two roots the points alone may straddle."""
    from scipy.optimize import minimize_scalar

    seen.sort()
    found = []
    for (ua, fa), (_, fm), (ub, fb) in zip(seen, seen[1:], seen[2:], strict=False):
        if (fm - fa) * (fm - fb) <= 0 or fm in (fa, fb):
            continue
        sign = -1.0 if fm > fa else 1.0  # a peak is a minimum of −f
        best = minimize_scalar(
            lambda u, s=sign: s * (measure(u) or -s * math.inf),
            bounds=(ua, ub),
            method="bounded",
            options={"xatol": 1e-13},
        )
        f = measure(float(best.x))
        if f is not None and math.isfinite(f):
            found.append((float(best.x), f))
    seen.extend(found)


def _root(brentq: Any, measure: Callable[[float], float | None], goal: float, a: float, b: float) -> float:
    """The root between ``a`` and ``b``, where the quantity is on either side of the goal."""
    return float(
        brentq(
            lambda u: (measure(u) or math.nan) - goal, a, b, xtol=1e-15, rtol=4 * sys.float_info.epsilon, maxiter=500
        )
    )


def _out_of_reach(
    seen: list[tuple[float, float]],
    target: float,
    quantity: str,
    p: Parameter,
    units: Any,
    edges: set[float] = frozenset(),  # type: ignore[assignment]
) -> str:
    """Why no value reaches the target: the range it can reach, and where its ends are
    (``edges``: the values beyond which the system cannot be solved)."""
    from .units import quantity_text

    dimension = {"frequency": "frequency", "period": "time"}.get(quantity)

    def shown(f: float) -> str:
        value = 1.0 / f if quantity == "period" else f
        if quantity == "isolation":
            return f"{100.0 * value:.6g}% isolation"
        return quantity_text(value, dimension, units) if dimension else f"{value:.6g}"

    def at(u: float) -> str:
        return f"{p.name} = {quantity_text(math.exp(u), p.dimension, units)}"

    symbol = {"frequency": "f", "period": "T", "damping_ratio": "ζ", "isolation": "it"}[quantity]
    head = f"the target {shown(1.0 / target if quantity == 'period' else target)} cannot be reached by varying {p.name}"
    values = [f for _, f in seen]
    low, high = min(values), max(values)
    if quantity == "isolation":  # 1 − T: no end tends anywhere in particular, the best (or least) is what counts
        i = values.index(high if target > high else low)
        where = f"at {at(seen[i][0])}"
        if seen[i][0] not in edges and i in (0, len(seen) - 1):
            where = f"as {p.name} → {'0' if i == 0 else '∞'}"
        return f"{head}: it gives {'at most' if target > high else 'at least'} {shown(values[i])}, {where}"
    if high - low <= 1e-9 * high:  # (rounding at subnormal values moves f in its last digits)
        return f"{head}: {symbol} does not depend on {p.name} ({shown(values[0])})"
    goal = 1.0 / target if quantity == "period" else target
    inner = values.index(high if goal > high else low)
    # (Not where the end's value is the extreme's, to its rounding: an edge closed in on.)
    at_end = any(abs(values[e] - values[inner]) <= 1e-9 * abs(values[inner]) for e in (0, -1))
    if 0 < inner < len(seen) - 1 and not at_end:  # an extreme inside the range
        is_max = (values[inner] == high) != (quantity == "period")
        bound = "at most" if is_max else "at least"
        return f"{head}: {symbol} is {bound} {shown(values[inner])}, at {at(seen[inner][0])}"

    middle = values[len(values) // 2]

    def end(i: int, j: int, toward: str) -> str:
        f, g = values[i], values[j]
        if seen[i][0] in edges:  # the system cannot be solved beyond it (an angle of 90°, say)
            edge = "smallest" if toward == "0" else "largest"
            return f"is {shown(f)} at the {edge} {p.name} that can be solved ({at(seen[i][0])})"
        if f > 1e9 * middle:  # f, 1/T or ζ: a period then tends to 0
            return f"{'tends to 0' if quantity == 'period' else 'grows without bound'} as {p.name} → {toward}"
        if f < 1e-9 * middle:
            return f"{'grows without bound' if quantity == 'period' else 'tends to 0'} as {p.name} → {toward}"
        if abs(f - g) > 1e-6 * max(abs(f), abs(g)):  # still moving where the solves stop
            edge = "smallest" if toward == "0" else "largest"
            return f"is {shown(f)} at the {edge} {p.name} that can be solved ({at(seen[i][0])})"
        return f"tends to {shown(f)} as {p.name} → {toward}"

    return f"{head}: {symbol} {end(0, 1, '0')} and {end(-1, -2, '∞')}"
