"""From YAML text to :class:`~springnet.model.System` values, with exact error locations.

The YAML layer (:mod:`springnet.yamlio`) turns text into plain Python data quickly; this
module checks that data field by field. Line numbers are looked up only when an error
needs one, so a valid file never pays for them.
"""

from __future__ import annotations

import difflib
import math
import re
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from itertools import chain
from typing import Any, Literal, overload

from . import parts as formulas
from . import yamlio
from .compact import SpringColumns
from .errors import FieldError, InputError, SpringnetError, clipped
from .model import (
    DampingGiven,
    EnergySystem,
    Excitation,
    Failure,
    Lever,
    MultiMass,
    Pendulum,
    Spring,
    SpringTable,
    System,
)
from .parts import DIMENSIONS as PART_DIMENSIONS
from .parts import PARTS, SECTIONS, SUPPORTS, Part
from .perf import no_gc
from .yamlio import field_name

Path = tuple[str | int, ...]

MASS_KEYS = ("value", "at")
INERTIA_KEYS = ("inertia_pivot", "inertia_cm", "radius_of_gyration_pivot", "radius_of_gyration_cm")
#: Each kind of system and the keys it takes (a bare ``radius_of_gyration`` is refused
#: with a message of its own: textbooks give it about the pivot or about the centre).
KINDS: dict[str, tuple[str, ...]] = {
    "translational": (
        "name",
        "kind",
        "mass",
        "weight",
        "masses",
        "ground",
        "springs",
        "static_deflection",
        "dampers",
        "damping",
        "force",
        "gravity",
        "initial",
        "excitation",
        "levers",
        "tolerances",
    ),
    "torsional": (
        "name",
        "kind",
        "inertia",
        "inertias",
        "ground",
        "springs",
        "dampers",
        "damping",
        "force",
        "initial",
        "excitation",
        "tolerances",
    ),
    "pendulum": ("name", "kind", "length", "gravity", "initial", "tolerances"),
    "compound": (
        "name",
        "kind",
        "mass",
        "weight",
        "pivot_to_cm",
        *INERTIA_KEYS,
        "radius_of_gyration",
        "gravity",
        "initial",
        "tolerances",
    ),
    "energy": (
        "name",
        "kind",
        "coordinate",
        "parameters",
        "kinetic",
        "potential",
        "dissipation",
        "equilibrium",
        "initial",
    ),
}
STANDARD_GRAVITY = 9.80665  # m/s²
#: ``k: rigid`` joins a spring's two nodes into one; it is kept as an infinite stiffness.
RIGID = "rigid"


#: The dimension of each number an input may give with a unit, by its key: the one table
#: that the loader reads by and that sweeps and designs vary by.
FIELD_DIMENSIONS: dict[str, str] = {
    "G": "pressure",
    "d": "length",
    "d_inner": "length",
    "length": "length",
    "radius": "length",
    "inner_radius": "length",
    "mass": "mass",
    "weight": "force",
    "gravity": "acceleration",
    "inertia": "moment of inertia",
    "pivot_to_cm": "length",
    "inertia_pivot": "moment of inertia",
    "inertia_cm": "moment of inertia",
    "radius_of_gyration_pivot": "length",
    "radius_of_gyration_cm": "length",
    "static_deflection": "length",
}

#: The top-level quantities of each kind (their dimensions in :data:`FIELD_DIMENSIONS`).
TOP_LEVEL: dict[str, tuple[str, ...]] = {
    "translational": ("mass", "weight", "gravity"),
    "torsional": ("inertia",),
    "pendulum": ("length", "gravity"),
    "compound": (
        "mass",
        "weight",
        "pivot_to_cm",
        "gravity",
        "inertia_pivot",
        "inertia_cm",
        "radius_of_gyration_pivot",
        "radius_of_gyration_cm",
    ),
    "energy": (),  # its parameters are its own: a sweep names them by path (parameters.k)
}


def _shown(value: Any) -> str:
    """A value as the message quotes it: text in quotes, numbers as written."""
    if isinstance(value, str):
        return repr(clipped(value))
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return ".nan" if math.isnan(value) else ("-.inf" if value < 0 else ".inf")
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, int) and value.bit_length() > 10_000:
        return "a number of thousands of digits"
    return clipped(str(value))


# Integers that yaml-rs reads whose text is not what str() gives back: 007, +7, 1_000, 0x1F.
_ODD_INT = re.compile(r"(?:^|[\s\[{,])(?:\+|-?_|-?0[0-9_xXoObB]|-0(?![.0-9eE_])|-?[0-9]+_)", re.M)


@dataclass
class _Document:
    """One system being checked: its YAML document, and where in it the system is."""

    doc: yamlio.Document
    prefix: Path = ()  # where the system is in the document, e.g. ("systems", 2)
    rebuilt: bool = False  # built again with values changed (a sweep): quote values, not the text

    @property
    def file(self) -> str:
        return self.doc.file

    def error(self, path: Path, message: str, *, key: bool = False, shown: Path | None = None) -> FieldError:
        """An error at ``path``; ``shown`` names the field otherwise (``springs[3].k`` for
        the k of a spring written ``[a, b, k]``)."""
        full = (*self.prefix, *path)
        line = self.doc.line(full, key=key)
        name = field_name((*self.prefix, *(path if shown is None else shown)))
        return FieldError(message, file=self.file, line=line, field=name or None)

    def line(self, path: Path = ()) -> int | None:
        """The line of ``path`` in this system (``()``: where the system starts)."""
        return self.doc.line((*self.prefix, *path))

    def text(self, path: Path, value: Any, *, key: bool = False) -> str:
        """A scalar used as a name, as written in the file: ``1.50`` stays ``1.50``
        (with ``key``, the mapping key at ``path``)."""
        if isinstance(value, str):
            return value
        if self.rebuilt and isinstance(value, float):
            return repr(value)
        if type(value) is int and value.bit_length() < 10_000:  # str() refuses 4,300 digits or more
            if self.doc.odd_ints is None:  # once a document, however many systems it lists
                self.doc.odd_ints = bool(_ODD_INT.search(self.doc.text))
            if not self.doc.odd_ints:  # str() gives the text back; no need to look it up
                return str(value)
        raw = self.doc.scalar_text((*self.prefix, *path), key=key)
        return raw if raw is not None else str(value)


@dataclass(frozen=True)
class Origin:
    """How a system was written, so that it can be built again with a value changed.

    ``data()`` reads the system's part of the input afresh (plain data, the caller's to
    change); ``build(data)`` checks and builds it as the loader built the system, with
    every derived quantity and every check. Sweeps and designs vary a system this way.
    """

    doc: _Document
    number: int

    def data(self) -> Any:
        document = yamlio.Document(self.doc.doc.text, self.doc.file, self.doc.doc.offset)
        document._load()
        if document.error is not None:
            raise document.error
        data = document.data
        for part in self.doc.prefix:
            data = data[part]
        return data

    def build(self, data: Any) -> System | Pendulum | MultiMass | EnergySystem:
        from dataclasses import replace

        return _system(replace(self.doc, rebuilt=True), data, self.number)


def _check_keys(doc: _Document, path: Path, mapping: dict[str, Any], allowed: tuple[str, ...]) -> None:
    for key in mapping:
        if not isinstance(key, str):
            raise doc.error(path, f"a key must be text, got {_shown(key)}")
        if key not in allowed:
            hint = difflib.get_close_matches(str(key), allowed, n=1)
            suggestion = f"; did you mean {hint[0]!r}?" if hint else f"; expected one of {', '.join(allowed)}"
            raise doc.error((*path, str(key)), f"unknown key{suggestion}", key=True)


def _positive(
    doc: _Document, path: Path, value: Any, what: str, shown: Path | None = None, dimension: str | None = None
) -> float:
    """A positive finite number: SI, or text with a unit of ``dimension`` (``"2 kN/m"``)."""
    written = value
    if isinstance(value, str) and dimension is not None:
        value = _with_unit(doc, path, value, dimension, shown)
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if number:
        try:
            x = float(value)
        except OverflowError:  # an integer beyond the float range
            x = math.inf
        if x > 0.0 and math.isfinite(x):
            return x
    if isinstance(written, str) and dimension is not None:
        got = repr(clipped(written))
    else:
        got = clipped(doc.text(path, value)) if number else _shown(value)  # a number as written: 1e400, not .inf
    hint = ""
    if what == "stiffness" and isinstance(value, str):
        hint = "; did you mean 'rigid'?" if difflib.get_close_matches(value, [RIGID]) else " (or 'rigid')"
    raise doc.error(path, f"{what} must be a positive finite number, got {got}{hint}", shown=shown)


def _with_unit(doc: _Document, path: Path, text: str, dimension: str, shown: Path | None = None) -> Any:
    """``text`` as a number in SI; pint reads it (imported only now that a unit is used)."""
    from .units import UnitError, to_si

    if _PLAIN_WORD.match(text):
        return text  # a word such as 'stiff' or 'rigd': the caller says what is wrong with it
    try:
        return to_si(text, dimension)
    except UnitError as exc:
        raise doc.error(path, str(exc), shown=shown) from None


# Text that cannot be a quantity (no digit): left to the caller's own message.
_PLAIN_WORD = re.compile(r"[^0-9]*\Z")


def _node(doc: _Document, path: Path, value: Any, what: str = "a node name") -> str:
    """A name (of a node, by default) as written: text, or a number taken as its text."""
    if isinstance(value, str):
        if not value:
            raise doc.error(path, f"{what} must not be empty")
        return value
    if value is None or isinstance(value, (dict, list)):
        raise doc.error(path, f"{what} must be text, got {_shown(value)}")
    return doc.text(path, value)


def _force(doc: _Document, value: Any, dimension: str = "force") -> float:
    """The static force at the mass (N): any finite number but zero; its sign is its direction."""
    if isinstance(value, str):
        value = _with_unit(doc, ("force",), value, dimension)
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if number and value != 0 and -_LARGEST <= value <= _LARGEST:  # NaN fails this too
        return float(value)
    got = clipped(doc.text(("force",), value)) if number else _shown(value)
    raise doc.error(("force",), f"force must be a finite, non-zero number (N), got {got}")


def _mass(doc: _Document, data: dict[str, Any], gravity: float | None = None) -> tuple[float, str]:
    """The mass (kg) and its node: from ``mass:``, or from ``weight:`` as m = W/g (the
    system's ``gravity``, else standard gravity)."""
    if "mass" in data and "weight" in data:
        raise doc.error(("weight",), "give 'mass' or 'weight', not both", key=True)
    key = "weight" if "weight" in data else "mass"
    if key not in data:
        raise doc.error((), "mass: missing: give the mass in kg, e.g. 'mass: 2.0' (or its weight: 'weight: 19.6 N')")
    value = data[key]
    what, dimension, unit = ("weight", "force", "N") if key == "weight" else ("mass", "mass", "kg")
    path: Path = (key,)
    at = "mass"
    if isinstance(value, dict):
        _check_keys(doc, (key,), value, MASS_KEYS)
        if "value" not in value:
            raise doc.error((key,), f"missing 'value': the {what} in {unit}, e.g. {{value: 2.0, at: cart}}")
        at = _node(doc, (key, "at"), value["at"]) if "at" in value else "mass"
        path, value = (key, "value"), value["value"]
    m = _positive(doc, path, value, what, dimension=dimension)
    if key == "weight":
        m = _in_range(doc, path, m / (gravity if gravity is not None else STANDARD_GRAVITY), "the mass W/g")
    return m, at


def _ground(doc: _Document, data: dict[str, Any]) -> tuple[str, ...]:
    value = data.get("ground", ["ground"])
    if isinstance(value, list):
        if not value:
            raise doc.error(("ground",), "give at least one support node")
        if all(type(v) is str and v for v in value):  # the common case: names, as _node takes them
            return tuple(dict.fromkeys(value))
        return tuple(dict.fromkeys(_node(doc, ("ground", i), v) for i, v in enumerate(value)))
    return (_node(doc, ("ground",), value),)


_LARGEST = 1.7976931348623157e308


@dataclass(frozen=True)
class _Edges:
    """How a list of edges is written: springs (k, rigid, shafts) or dampers (c)."""

    key: str  # the system's key: springs or dampers
    value: str  # the edge's number: k or c
    what: str  # what the number is, for messages
    example: str
    dimension: str  # of the number, for a value with a unit
    rigid: bool = False
    shaft: bool = False
    parts: bool = False  # coil, bar and beam, and an angle to the motion: translational springs

    @property
    def keys(self) -> tuple[str, ...]:
        return (
            "name",
            "between",
            self.value,
            *(("shaft",) if self.shaft else ()),
            *((*PARTS, "angle") if self.parts else ()),
        )


SPRINGS = _Edges("springs", "k", "stiffness", "[[mass, ground, 1000]]", "stiffness", rigid=True, parts=True)
TORSION_SPRINGS = _Edges(
    "springs", "k", "stiffness", "[[mass, ground, 50]]", "torsional stiffness", rigid=True, shaft=True
)
DAMPERS = _Edges("dampers", "c", "damping coefficient", "[[mass, ground, 12.0]]", "damping coefficient")
TORSION_DAMPERS = _Edges(
    "dampers", "c", "damping coefficient", "[[mass, ground, 0.5]]", "torsional damping coefficient"
)


def edges_of(key: str, kind: str) -> _Edges:
    """How the edges under ``key`` (springs or dampers) of a system of ``kind`` are read."""
    torsional = kind == "torsional"
    if key == "springs":
        return TORSION_SPRINGS if torsional else SPRINGS
    return TORSION_DAMPERS if torsional else DAMPERS


#: The keys of an edge in its common form, by the name of its number (k or c).
_QUICK_KEYS = {"k": frozenset(("name", "between", "k")), "c": frozenset(("name", "between", "c"))}


#: The default names of the first edges (k1, k2, …; c1, c2, …), made once.
_DEFAULT_NAMES = {prefix: [f"{prefix}{i}" for i in range(1, 257)] for prefix in ("k", "c")}


@overload
def _springs(
    doc: _Document,
    data: dict[str, Any],
    edges: _Edges = SPRINGS,
    parts: list[Part] | None = None,
    massive: list[int] | None = None,
    table: Literal[False] = False,
) -> tuple[Spring, ...]: ...


@overload
def _springs(
    doc: _Document,
    data: dict[str, Any],
    edges: _Edges = SPRINGS,
    parts: list[Part] | None = None,
    massive: list[int] | None = None,
    *,
    table: Literal[True],
) -> tuple[Spring, ...] | SpringTable: ...


def _springs(
    doc: _Document,
    data: dict[str, Any],
    edges: _Edges = SPRINGS,
    parts: list[Part] | None = None,
    massive: list[int] | None = None,
    table: bool = False,
) -> tuple[Spring, ...] | SpringTable:
    """The edges under ``edges.key``; the springs given as parts (or at an angle) are
    added to ``parts``, and ``massive`` gets the positions of those that give their own
    mass (``mass:``), where given. With ``table``, a large list of springs all in the short
    form comes as a :class:`SpringTable` (for the array engine), not as tuples."""
    key, value_key, prefix = edges.key, edges.value, edges.value
    if key not in data:
        raise doc.error((), f"{key}: missing: list the {key}, e.g. '{key}: {edges.example}'")
    items = data[key]
    if isinstance(items, SpringColumns):  # a large block of [a, b, k], read as columns
        if table and len(items) >= TABLE_MIN_SPRINGS and (columns := _columns_table(items)) is not None:
            return columns
        items = data[key] = items.tolist()  # as yaml-rs reads it: checked, and refused, below
    if not isinstance(items, list):
        raise doc.error((key,), f"must be a list of {key}, got {_shown(items)}")
    if not items:
        if key == "dampers":
            return ()
        raise doc.error((key,), "the list is empty: the mass needs at least one spring")
    if table and len(items) >= TABLE_MIN_SPRINGS:
        columns = _spring_table(items)
        if columns is not None:
            return columns
    quick = _QUICK_KEYS[value_key]
    defaults = _DEFAULT_NAMES[prefix]
    new = tuple.__new__
    springs: list[Spring] = []
    explicit: dict[str, int] = {}  # names given in the file, and where
    defaulted: list[int] = []  # edges named k1, k2, … (c1, c2, …) by position
    pending: list[tuple[int, Part]] = []  # the parts, named once their springs are
    for i, item in enumerate(items):
        # The common, valid forms are taken in a few checks; anything else goes through
        # _spring, which names exactly what is wrong.
        kind = type(item)
        name: Any = None
        if kind is list and len(item) == 3:
            a, b, k = item
        elif kind is dict and item.keys() <= quick and type(item.get("between")) is list:
            between = item["between"]
            a, b = between if len(between) == 2 else (None, None)
            k = item.get(value_key)
            name = item.get("name")
        else:
            a = None
        if (
            type(a) is str
            and type(b) is str
            and a
            and b
            and (type(k) is float or type(k) is int)
            and 0 < k <= _LARGEST
            and (name is None or (type(name) is str and name and name not in explicit))
        ):
            # tuple.__new__, not Spring(...): the named tuple's own __new__ is Python code,
            # twice the cost at 10^6 springs.
            default = defaults[i] if i < len(defaults) else f"{prefix}{i + 1}"
            spring = new(Spring, (name or default, a, b, k if type(k) is float else float(k)))
        else:
            spring = _spring(doc, i, item, explicit, edges, pending)
            if massive is not None and kind is dict and "mass" in item:
                massive.append(i)
            name = spring.name if spring.name else None
            if name is None:
                spring = Spring(f"{prefix}{i + 1}", spring.a, spring.b, spring.k)
        if name is None:
            defaulted.append(i)
        else:
            explicit[name] = i
        springs.append(spring)
    for i in defaulted if explicit else ():
        default = springs[i].name
        if default in explicit:
            raise doc.error(
                (key, i),
                f"its default name {default!r} is taken by {key}[{explicit[default]}]; give this {key[:-1]} a name",
            )
    if parts is not None:
        from dataclasses import replace

        parts += [replace(part, spring=springs[i].name) for i, part in pending]
    return tuple(springs)


#: A list of at least this many springs is read as a SpringTable, where a table may be
#: taken: as many as the array engine takes before NumPy is imported (reduce.ARRAY_MIN_COLD).
TABLE_MIN_SPRINGS = 100_000


def _spring_table(items: list[Any]) -> SpringTable | None:
    """Springs all written ``[a, b, k]``, both ends text and k a plain positive finite
    number (the common form, as :func:`_springs` takes it one by one), as columns; ``None``
    when any is not. The checks go over the columns: a set of types, NumPy's comparisons."""
    if set(map(type, items)) != {list} or set(map(len, items)) != {3}:
        return None
    a, b, k = zip(*items, strict=True)
    if set(map(type, a)) != {str} or set(map(type, b)) != {str} or "" in a or "" in b:
        return None
    if not set(map(type, k)) <= {float, int}:  # (bool is neither)
        return None
    import numpy as np

    from .engine import first_seen

    try:
        ks = np.array(k, dtype=np.float64)  # an int as float() has it, correctly rounded
    except OverflowError:  # an integer beyond the floats: refused one by one
        return None
    if not bool(np.all(ks > 0.0) and np.all(ks <= _LARGEST)):
        return None
    del k
    ends = list(chain.from_iterable(zip(a, b, strict=True)))
    del a, b
    nodes, index = first_seen(ends)
    return SpringTable(nodes, index, ks)


def _columns_table(columns: SpringColumns) -> SpringTable | None:
    """The table of springs read as columns (:mod:`springnet.compact`: their ends are
    names, each k a number) when every k is as :func:`_spring_table` takes it."""
    import numpy as np

    ks = columns.k
    if not bool(np.all(ks > 0.0) and np.all(ks <= _LARGEST)):
        return None
    return SpringTable(columns.nodes, columns.ends, ks)


def _mass_columns(value: dict[Any, Any], supports: set[str]) -> list[tuple[str, float]] | None:
    """A large ``masses:`` mapping all in the common form (names, and plain positive finite
    numbers, no node a support) as (node, mass) pairs, checked over its columns as
    :func:`_several` checks it one entry at a time; ``None`` when any entry is not."""
    if set(map(type, value)) != {str} or "" in value or not supports.isdisjoint(value):
        return None
    given = list(value.values())
    if not set(map(type, given)) <= {float, int}:
        return None
    import numpy as np

    try:
        ms = np.array(given, dtype=np.float64)
    except OverflowError:
        return None
    if not bool(np.all(ms > 0.0) and np.all(ms <= _LARGEST)):
        return None
    return list(zip(value, ms.tolist(), strict=True))


def _spring(
    doc: _Document,
    i: int,
    item: Any,
    explicit: dict[str, int],
    edges: _Edges = SPRINGS,
    pending: list[tuple[int, Part]] | None = None,
) -> Spring:
    """One edge, checked field by field; its name is empty when the file gives none. A
    spring given as a part (or at an angle) adds (i, its :class:`Part`) to ``pending``."""
    key, value_key = edges.key, edges.value
    path: Path = (key, i)
    made = None  # the k of a part
    part: tuple[str, tuple[tuple[str, float | str], ...]] | None = None  # (coil, its fields)
    if isinstance(item, list):
        if len(item) != 3:
            raise doc.error(path, f"a {key[:-1]} in short form is [end, end, {value_key}], got {len(item)} items")
        a, b, k, name = item[0], item[1], item[2], None
        ends_path: tuple[Path, Path] = ((*path, 0), (*path, 1))
        k_path: Path = (*path, 2)
    elif isinstance(item, dict):
        if "shaft" in item and not edges.shaft:
            raise doc.error((*path, "shaft"), "a shaft is a torsional spring: it needs 'kind: torsional'", key=True)
        if key == "springs" and not edges.parts:
            _not_in_torsion(doc, path, item)
        if "mass" in item and edges.shaft:
            raise doc.error(
                (*path, "mass"),
                "a torsional spring's own inertia is not modelled: add its share to the rotors' inertias "
                "(a third of a shaft's J to a rotor at its free end)",
                key=True,
            )
        # A translational spring may give its own mass (mass:, read by _spring_masses).
        _check_keys(doc, path, item, (*edges.keys, "mass") if key == "springs" and not edges.shaft else edges.keys)
        if "between" not in item:
            raise doc.error(path, "missing 'between'")
        given = [p for p in ("shaft", *PARTS) if p in item] if key == "springs" else []
        if len(given) > 1:
            raise doc.error((*path, given[1]), f"give one part, not {given[0]} and {given[1]}", key=True)
        if given and value_key in item:
            raise doc.error((*path, given[0]), f"give '{value_key}' or '{given[0]}', not both")
        if given:
            fields: list[tuple[str, float | str]] = []
            read = _shaft if given == ["shaft"] else _PART_READERS[given[0]]
            made = read(doc, (*path, given[0]), item[given[0]], fields)
            part = (given[0], tuple(fields))
        elif value_key not in item:
            hint = " (or 'shaft')" if edges.shaft else " (or a part: 'coil', 'bar' or 'beam')" if edges.parts else ""
            raise doc.error(path, f"missing {value_key!r}{hint}")
        between = item["between"]
        if not isinstance(between, list):
            raise doc.error(
                (*path, "between"), f"must be a list of the {key[:-1]}'s two end nodes, got {_shown(between)}"
            )
        if len(between) != 2:
            raise doc.error((*path, "between"), f"a {key[:-1]} has two ends, got {len(between)}")
        a, b, k = between[0], between[1], item.get(value_key)
        ends_path = ((*path, "between", 0), (*path, "between", 1))
        k_path = (*path, value_key)
        what = f"a {key[:-1]}'s name"
        name = _node(doc, (*path, "name"), item["name"], what) if "name" in item else None
        if name is not None and name in explicit:
            raise doc.error((*path, "name"), f"{key[:-1]} name {name!r} is already used by {key}[{explicit[name]}]")
    else:
        form = f"{{between: [a, b], {value_key}: ...}} or [a, b, {value_key}]"
        raise doc.error(path, f"a {key[:-1]} is {form}, got {_shown(item)}")
    if made is not None:
        value = made
    elif edges.rigid and k == RIGID:
        value = math.inf
    else:
        value = _positive(doc, k_path, k, edges.what, shown=(*path, value_key), dimension=edges.dimension)
    along, angle = value, None
    if isinstance(item, dict) and "angle" in item:
        angle = _angle(doc, (*path, "angle"), item["angle"], value)
        cosine = None
        if isinstance(item["angle"], str):  # in deg near 90°: cos θ from 90° − θ, exact
            from .units import cosine as cos_of

            cosine = cos_of(item["angle"], angle)
        along = _in_range(
            doc, (*path, "angle"), formulas.along(value, angle, cosine), "the stiffness along the motion, k·cos²θ"
        )
    if pending is not None and (part is not None or angle is not None):
        which, given_fields = part if part is not None else (None, ())
        pending.append((i, Part("", which, given_fields, value, angle, along)))
    return Spring(name=name or "", a=_node(doc, ends_path[0], a), b=_node(doc, ends_path[1], b), k=along)


def _shaft(doc: _Document, path: Path, value: Any, fields: list[tuple[str, float | str]] | None = None) -> float:
    """κ = G·Jp / l of a round shaft, Jp = π(d⁴ − d_inner⁴)/32 (N·m/rad); its fields (SI)
    are added to ``fields``, where given."""
    if not isinstance(value, dict):
        raise doc.error(path, f"a shaft is {{G: ..., d: ..., length: ...}}, got {_shown(value)}")
    _check_keys(doc, path, value, ("G", "d", "length", "d_inner"))
    for required in ("G", "d", "length"):
        if required not in value:
            raise doc.error(path, f"missing {required!r} (shear modulus G in Pa, diameter d and length in m)")
    g = _positive(doc, (*path, "G"), value["G"], "the shear modulus", dimension=FIELD_DIMENSIONS["G"])
    d = _positive(doc, (*path, "d"), value["d"], "the diameter", dimension=FIELD_DIMENSIONS["d"])
    length = _positive(doc, (*path, "length"), value["length"], "the length", dimension=FIELD_DIMENSIONS["length"])
    inner = 0.0
    if "d_inner" in value:
        inner = _positive(
            doc, (*path, "d_inner"), value["d_inner"], "the inner diameter", dimension=FIELD_DIMENSIONS["d_inner"]
        )
        if inner >= d:
            raise doc.error((*path, "d_inner"), f"the inner diameter must be less than d = {d!r}")
    if fields is not None:
        fields += [("G", g), ("d", d), *((("d_inner", inner),) if "d_inner" in value else ()), ("length", length)]
    return _in_range(doc, path, formulas.shaft(g, d, length, inner), "the shaft's stiffness")


Fields = list[tuple[str, float | str]]

#: Why each translational part is refused on a rotor.
_NOT_TORSIONAL = {
    "coil": "a coil is a translational spring (k = G·d⁴/(8·D³·n), along its axis); wound up about its "
    "axis, a coil spring has another stiffness (E·d⁴/(64·D·n)): give that as its 'k' (N·m/rad)",
    "bar": "a bar is a translational spring (k = E·A/L, along its axis): a torsional spring is 'k' (N·m/rad) "
    "or a round 'shaft'",
    "beam": "a beam is a translational spring (a point load across it): a torsional spring is 'k' (N·m/rad) "
    "or a round 'shaft'",
    "angle": "an angle to the motion is for a translational spring (k·cos²θ): a torsional spring turns with the rotor",
}


def _not_in_torsion(doc: _Document, path: Path, item: dict[str, Any]) -> None:
    for key, why in _NOT_TORSIONAL.items():
        if key in item:
            raise doc.error((*path, key), why, key=True)


def _fields(
    doc: _Document, path: Path, value: Any, what: str, keys: tuple[str, ...], required: tuple[str, ...] | None = None
) -> None:
    """``value`` a mapping of ``keys``, with every one of ``required`` (all of them by default)."""
    required = keys if required is None else required
    if not isinstance(value, dict):
        form = ", ".join(f"{k}: ..." for k in required)
        raise doc.error(path, f"{what} is {{{form}}}, got {_shown(value)}")
    _check_keys(doc, path, value, keys)
    for key in required:
        if key not in value:
            raise doc.error(path, f"missing {key!r} ({_MEANING[key]})")


#: What each field of a part is, for a message saying it is missing.
_MEANING = {
    "G": "the shear modulus, in Pa or e.g. '79.3 GPa'",
    "E": "Young's modulus, in Pa or e.g. '200 GPa'",
    "d": "the diameter, in m or e.g. '2 mm'",
    "D": "the mean coil diameter, in m or e.g. '16 mm'",
    "n": "the number of active coils",
    "A": "the cross-section's area, in m² or e.g. '50 mm^2'",
    "length": "the length, in m or e.g. '200 mm'",
    "support": f"how it is held: {', '.join(SUPPORTS)}",
    "b": "the width, in m or e.g. '20 mm'",
    "h": "the depth along the motion, in m or e.g. '3 mm'",
    "d_inner": "the inner diameter, in m or e.g. '8 mm'",
}


def _field(doc: _Document, path: Path, value: dict[str, Any], key: str, what: str) -> float:
    return _positive(doc, (*path, key), value[key], what, dimension=PART_DIMENSIONS[key])


def _coil(doc: _Document, path: Path, value: Any, fields: Fields) -> float:
    """k = G·d⁴ / (8·D³·n) of a helical spring (N/m)."""
    _fields(doc, path, value, "a coil", ("G", "d", "D", "n"))
    g = _field(doc, path, value, "G", "the shear modulus")
    d = _field(doc, path, value, "d", "the wire diameter")
    coil = _field(doc, path, value, "D", "the mean coil diameter")
    n = _field(doc, path, value, "n", "the number of active coils")
    if d >= coil:
        raise doc.error((*path, "d"), f"the wire diameter must be less than the mean coil diameter D = {coil!r}")
    fields += [("G", g), ("d", d), ("D", coil), ("n", n)]
    return _in_range(doc, path, formulas.coil(g, d, coil, n), "the coil's stiffness")


def _bar(doc: _Document, path: Path, value: Any, fields: Fields) -> float:
    """k = E·A / L of a bar in tension and compression (N/m)."""
    _fields(doc, path, value, "a bar", ("E", "A", "length"))
    e = _field(doc, path, value, "E", "Young's modulus")
    area = _field(doc, path, value, "A", "the cross-section's area")
    length = _field(doc, path, value, "length", "the length")
    fields += [("E", e), ("A", area), ("length", length)]
    return _in_range(doc, path, formulas.bar(e, area, length), "the bar's stiffness")


def _beam(doc: _Document, path: Path, value: Any, fields: Fields) -> float:
    """P/δ of a beam under a point load at ``at``, where the mass is (N/m)."""
    _fields(doc, path, value, "a beam", ("E", "I", "section", "length", "support", "at"), ("E", "length", "support"))
    if "I" in value and "section" in value:
        raise doc.error((*path, "section"), "give 'I' or 'section', not both", key=True)
    if "I" not in value and "section" not in value:
        raise doc.error(path, "missing 'I' (the second moment of area, in m⁴ or e.g. '500 mm^4') or 'section'")
    e = _field(doc, path, value, "E", "Young's modulus")
    section: Fields = []
    if "I" in value:
        inertia = _field(doc, path, value, "I", "the second moment of area")
    else:
        inertia = _section(doc, (*path, "section"), value["section"], section)
    length = _field(doc, path, value, "length", "the length")
    support = value["support"]
    if support not in SUPPORTS:
        hint = difflib.get_close_matches(support, SUPPORTS, n=1) if isinstance(support, str) else []
        suggestion = f"; did you mean {hint[0]!r}?" if hint else f"; expected one of {', '.join(SUPPORTS)}"
        raise doc.error((*path, "support"), f"unknown support {_shown(support)}{suggestion}")
    at = formulas.default_at(support, length)
    if "at" in value:
        at = _field(doc, path, value, "at", "at (the load's distance from the left support)")
        # The same length in two units ('7 in' and '177.8 mm') differs in its last digits:
        # within a relative _AT_SUPPORT of the length, at is at the tip, or the right support.
        near = abs(length - at) <= _AT_SUPPORT * length
        if support == "cantilever" and at > length:
            if not near:
                raise doc.error((*path, "at"), f"at must be on the beam: 0 < at ≤ length = {length!r}")
            at = length
        if support != "cantilever" and (at >= length or near):
            where = f"; at = {at!r} is at the right support (within a relative {_AT_SUPPORT:g})" if at < length else ""
            raise doc.error((*path, "at"), f"at must be between the supports: 0 < at < length = {length!r}{where}")
    fields += [("support", support), ("E", e), ("I", inertia), *section, ("length", length), ("at", at)]
    return _in_range(doc, path, formulas.beam(e, inertia, length, support, at), "the beam's stiffness")


#: A beam's load this close to its length, relatively, is at its end (see _beam).
_AT_SUPPORT = 1e-9


def _section(doc: _Document, path: Path, value: Any, fields: Fields) -> float:
    """The second moment of area of a rectangle, a circle or a tube (m⁴)."""
    forms = "{rectangle: {b, h}}, {circle: {d}} or {tube: {d, d_inner}}"
    if not isinstance(value, dict):
        raise doc.error(path, f"a section is {forms}, got {_shown(value)}")
    _check_keys(doc, path, value, SECTIONS)
    if len(value) != 1:
        raise doc.error(path, f"give one section: {forms}")
    ((shape, given),) = value.items()
    where: Path = (*path, shape)
    if shape == "rectangle":
        _fields(doc, where, given, "a rectangle", ("b", "h"))
        b = _field(doc, where, given, "b", "the width")
        h = _field(doc, where, given, "h", "the depth")
        fields += [("section", shape), ("b", b), ("h", h)]
        inertia = formulas.rectangle(b, h)
    elif shape == "circle":
        _fields(doc, where, given, "a circle", ("d",))
        d = _field(doc, where, given, "d", "the diameter")
        fields += [("section", shape), ("d", d)]
        inertia = formulas.circle(d)
    else:
        _fields(doc, where, given, "a tube", ("d", "d_inner"))
        d = _field(doc, where, given, "d", "the diameter")
        inner = _field(doc, where, given, "d_inner", "the inner diameter")
        if inner >= d:
            raise doc.error((*where, "d_inner"), f"the inner diameter must be less than d = {d!r}")
        fields += [("section", shape), ("d", d), ("d_inner", inner)]
        inertia = formulas.tube(d, inner)
    return _in_range(doc, where, inertia, f"the {shape}'s second moment of area")


_PART_READERS = {"coil": _coil, "bar": _bar, "beam": _beam}


def _angle(doc: _Document, path: Path, value: Any, k: float) -> float:
    """θ between a spring's axis and the motion (rad), |θ| < π/2."""
    theta = _finite(doc, path, value, "the angle", "angle")
    if math.isinf(k):
        raise doc.error(path, "a rigid link stays rigid at any angle: leave out 'angle'")
    if abs(theta) < math.pi / 2:
        return theta
    if isinstance(value, str):
        got = repr(clipped(value))
    elif doc.rebuilt:  # a value a sweep tried, in rad
        got = f"{value!r} rad"
    else:
        written = clipped(doc.text(path, value))
        got = f"{written} rad; a plain number is in radians: for degrees write '{written} deg'"
    why = "at 90° the spring does not resist the motion"
    raise doc.error(path, f"the angle to the motion must be less than 90° (π/2 rad) either way ({why}), got {got}")


def _in_range(doc: _Document, path: Path, value: float, what: str) -> float:
    """A figure derived from the input: a normal float, which keeps its digits."""
    if _NORMAL <= value < math.inf:
        return value
    if 0.0 < value < _NORMAL:
        raise doc.error(
            path,
            f"{what} is below the range of floating-point numbers that keep their precision "
            f"({value:.2g}, under 2.2e-308)",
        )
    raise doc.error(path, f"{what} is beyond the range of floating-point numbers ({value!r})")


_NORMAL = sys.float_info.min  # 2.2e-308: below it a float loses digits


def _finite(doc: _Document, path: Path, value: Any, what: str, dimension: str | None = None) -> float:
    if isinstance(value, str) and dimension is not None:
        value = _with_unit(doc, path, value, dimension)
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if number and -_LARGEST <= value <= _LARGEST:
        return float(value)
    got = clipped(doc.text(path, value)) if number else _shown(value)
    raise doc.error(path, f"{what} must be a finite number, got {got}")


def _initial(doc: _Document, data: dict[str, Any], rotational: bool = False) -> tuple[float, float] | None:
    if "initial" not in data:
        return None
    value = data["initial"]
    if not isinstance(value, dict) or not value:
        raise doc.error(("initial",), f"give the initial conditions as {{x0: ..., v0: ...}}, got {_shown(value)}")
    _check_keys(doc, ("initial",), value, ("x0", "v0"))
    x0 = _finite(doc, ("initial", "x0"), value.get("x0", 0), "x0", "angle" if rotational else "length")
    v0 = _finite(doc, ("initial", "v0"), value.get("v0", 0), "v0", "angular velocity" if rotational else "velocity")
    return x0, v0


def _gravity(doc: _Document, data: dict[str, Any], default: float | None) -> float | None:
    if "gravity" not in data:
        return default
    return _positive(doc, ("gravity",), data["gravity"], "gravity", dimension=FIELD_DIMENSIONS["gravity"])


#: The moment of inertia of each shape about its axis: (fields, J(fields)).
SHAPES: dict[str, tuple[tuple[str, ...], Any]] = {
    "disc": (("mass", "radius"), lambda m, r: m * r * r / 2.0),
    "ring": (("mass", "radius", "inner_radius"), None),  # thin, or thick with an inner radius
    "rod": (("mass", "length", "about"), None),  # about its centre (default) or its end
    "sphere": (("mass", "radius", "hollow"), None),  # solid, or a thin shell
}


def _inertia(doc: _Document, data: dict[str, Any]) -> tuple[float, str]:
    """A rotor's moment of inertia (kg·m²), a number or a shape, and the node it is at."""
    if "inertia" not in data:
        raise doc.error(
            (),
            "inertia: missing: give the rotor's moment of inertia in kg·m², "
            "e.g. 'inertia: 0.01' or 'inertia: {disc: {mass: 2.0, radius: 0.1}}'",
        )
    value = data["inertia"]
    if not isinstance(value, dict):
        return _positive(doc, ("inertia",), value, "inertia", dimension=FIELD_DIMENSIONS["inertia"]), "mass"
    _check_keys(doc, ("inertia",), value, ("value", "at", *SHAPES))
    given = [k for k in ("value", *SHAPES) if k in value]
    if len(given) != 1:
        choices = "'value' or one shape (" + ", ".join(SHAPES) + ")"
        raise doc.error(("inertia",), f"give {choices}" + (f", not {' and '.join(given)}" if given else ""))
    at = _node(doc, ("inertia", "at"), value["at"]) if "at" in value else "mass"
    (which,) = given
    if which == "value":
        return _positive(
            doc, ("inertia", "value"), value["value"], "inertia", dimension=FIELD_DIMENSIONS["inertia"]
        ), at
    return _shape(doc, ("inertia", which), which, value[which]), at


def _shape(doc: _Document, path: Path, shape: str, value: Any) -> float:
    fields, _ = SHAPES[shape]
    if not isinstance(value, dict):
        raise doc.error(path, f"a {shape} is {{{', '.join(f'{f}: ...' for f in fields[:2])}}}, got {_shown(value)}")
    _check_keys(doc, path, value, fields)
    for required in fields[:2]:
        if required not in value:
            raise doc.error(path, f"missing {required!r}")
    m = _positive(doc, (*path, "mass"), value["mass"], "mass", dimension=FIELD_DIMENSIONS["mass"])
    size = _positive(doc, (*path, fields[1]), value[fields[1]], fields[1], dimension=FIELD_DIMENSIONS[fields[1]])
    if shape == "disc":
        j = m * size * size / 2.0
    elif shape == "ring":
        if "inner_radius" in value:
            inner = _positive(
                doc,
                (*path, "inner_radius"),
                value["inner_radius"],
                "inner_radius",
                dimension=FIELD_DIMENSIONS["inner_radius"],
            )
            if inner >= size:
                raise doc.error((*path, "inner_radius"), f"the inner radius must be less than the radius {size!r}")
            j = m * (size * size + inner * inner) / 2.0
        else:
            j = m * size * size
    elif shape == "rod":
        about = value.get("about", "centre")
        if about not in ("centre", "center", "end"):
            raise doc.error((*path, "about"), f"a rod turns about its 'centre' or its 'end', got {_shown(about)}")
        j = m * size * size / (3.0 if about == "end" else 12.0)
    else:
        hollow = value.get("hollow", False)
        if not isinstance(hollow, bool):
            raise doc.error((*path, "hollow"), f"hollow is true or false, got {_shown(hollow)}")
        j = m * size * size * (2.0 / 3.0 if hollow else 2.0 / 5.0)
    return _in_range(doc, path, j, f"the {shape}'s moment of inertia")


def _spring_masses(
    sub: _Document, data: dict[str, Any], massive: list[int], springs: Sequence[Spring]
) -> tuple[tuple[str, float], ...]:
    """(name, m_s) of each spring that gives its own mass (kg, ≥ 0; 0 is none)."""
    out = []
    for i in massive:
        path: Path = ("springs", i, "mass")
        m = _finite(sub, path, data["springs"][i]["mass"], "a spring's mass", FIELD_DIMENSIONS["mass"])
        if m < 0:
            raise sub.error(path, f"a spring's mass must not be negative, got {m!r}")
        if springs[i].k == math.inf:
            raise sub.error(path, "a rigid link has no stiffness to spread a mass over: put the mass on a node")
        if m > 0:
            out.append((springs[i].name, m))
    return tuple(out)


_LEVER_FORM = "{name: bar, pivot: O, arms: {A: 0.3, B: -200 mm}, inertia: 0.5 kg*m^2}"


def _levers(
    sub: _Document,
    data: dict[str, Any],
    ground: tuple[str, ...],
    springs: Sequence[Spring],
    dampers: tuple[Spring, ...],
    masses: list[str],
) -> tuple[Lever, ...]:
    """``levers:``: rigid bars turning about a support, each node of ``arms`` at its signed
    distance d from the pivot (x = d·θ), with the bar's own inertia about the pivot."""
    value = data["levers"]
    if not isinstance(value, list) or not value:
        got = "an empty list" if value == [] else _shown(value)
        raise sub.error(("levers",), f"give a list of levers, e.g. [{_LEVER_FORM}], got {got}")
    supports = set(ground)
    nodes = {n for e in (*springs, *dampers) for n in (e.a, e.b)} | set(masses)
    on: dict[str, int] = {}  # each arm's node → its lever
    levers: list[Lever] = []
    for i, item in enumerate(value):
        path: Path = ("levers", i)
        if not isinstance(item, dict):
            raise sub.error(path, f"a lever is {_LEVER_FORM}, got {_shown(item)}")
        _check_keys(sub, path, item, ("name", "pivot", "arms", "inertia"))
        for required in ("pivot", "arms"):
            if required not in item:
                raise sub.error(path, f"missing {required!r}: a lever is {_LEVER_FORM}")
        named = "name" in item
        name = _node(sub, (*path, "name"), item["name"], "a lever's name") if named else f"lever{i + 1}"
        where: Path = (*path, "name") if named else path
        taken = next((j for j, other in enumerate(levers) if other.name == name), None)
        if taken is not None:
            raise sub.error(where, f"lever name {name!r} is already used by levers[{taken}]")
        if name in nodes:
            what = "name" if named else "default name"
            raise sub.error(where, f"the lever's {what} {name!r} is also a node's: give the lever a name of its own")
        pivot = _node(sub, (*path, "pivot"), item["pivot"])
        if pivot not in supports:
            raise sub.error(
                (*path, "pivot"),
                f"pivot {pivot!r} is not a support: a lever turns about a fixed point; list {pivot!r} in 'ground'",
            )
        given = item["arms"]
        if not isinstance(given, dict) or not given:
            raise sub.error(
                (*path, "arms"),
                "give each node on the lever and its signed distance from the pivot, e.g. {A: 0.3, B: -200 mm}, "
                f"got {_shown(given)}",
            )
        arms = []
        for node_key, d_given in given.items():
            where = (*path, "arms", node_key)
            if isinstance(node_key, bool) or not isinstance(node_key, (str, int, float)) or node_key == "":
                raise sub.error((*path, "arms"), f"a node's name must be text, got {_shown(node_key)}")
            node = sub.text(where, node_key, key=True)
            if node in supports:
                raise sub.error(
                    where, f"node {node!r} is a support: it does not move, so it cannot be on a lever", key=True
                )
            if node in on:
                j = on[node]
                raise sub.error(
                    where,
                    f"node {node!r} is already on lever {levers[j].name!r} (levers[{j}]): a node is on one lever",
                    key=True,
                )
            d = _finite(sub, where, d_given, "an arm", FIELD_DIMENSIONS["length"])
            if d == 0:
                raise sub.error(
                    where, f"an arm of 0 puts node {node!r} at the pivot, where it cannot move: join it to {pivot!r}"
                )
            on[node] = i
            arms.append((node, d))
        inertia = 0.0
        if "inertia" in item:
            inertia = _finite(sub, (*path, "inertia"), item["inertia"], "a lever's inertia", "moment of inertia")
            if inertia < 0:
                raise sub.error((*path, "inertia"), f"a lever's inertia must not be negative, got {inertia!r}")
        levers.append(Lever(name, pivot, tuple(arms), inertia))
        if _may_hide_controls(sub):  # no escape sequence in a name that reaches a screen
            for shown in (name, pivot, *(node for node, _ in arms)):
                if not shown.isprintable():
                    raise sub.error(path, f"a name must be printable text, got {ascii(clipped(shown))}")
    for j, s in enumerate(springs):
        if s.k == math.inf and (s.a in on or s.b in on):
            node = s.a if s.a in on else s.b
            raise sub.error(
                ("springs", j),
                f"rigid link {s.name} ends at node {node!r} of lever {levers[on[node]].name!r}: a lever's nodes "
                "take springs; put the arm at the node the link joins instead",
            )
    return tuple(levers)


def _constrained(sub: _Document, data: dict[str, Any], what: str) -> None:
    """What levers and springs' own mass are not yet solved with (``what`` says which is there)."""
    if "excitation" in data:
        raise sub.error(
            ("excitation",),
            f"forced vibration is not solved with {what}: the support forces are not those of one "
            "spring at the mass; solve its free vibration",
            key=True,
        )


def _system(sub: _Document, data: Any, number: int) -> System | Pendulum | MultiMass | EnergySystem:
    if not isinstance(data, dict):
        raise sub.error((), f"a system is a mapping with mass and springs, got {_shown(data)}")
    kind = data.get("kind", "translational")
    if not isinstance(kind, str) or kind not in KINDS:
        raise sub.error(("kind",), f"unknown kind {_shown(kind)}; springnet solves: {', '.join(KINDS)}")
    if kind == "torsional" and "mass" in data and "inertia" not in data:
        raise sub.error(("mass",), "a torsional system has 'inertia' (kg·m²), not 'mass'", key=True)
    for wrong, right, other in (("inertias", "masses", "torsional"), ("masses", "inertias", "translational")):
        if wrong in data and wrong not in KINDS[kind]:  # (two look-ups of a dict: no cost to speak of)
            raise sub.error(
                (wrong,), f"a {kind} system has {right!r}; {wrong!r} is for a {other} one ('kind: {other}')", key=True
            )
    if "static_deflection" in data and kind != "translational":
        raise sub.error(
            ("static_deflection",),
            f"static_deflection (k = m·g/δ) is for a mass on springs under gravity, not a {kind} system",
            key=True,
        )
    _check_keys(sub, (), data, KINDS[kind])
    if "tolerances" in data:
        _tolerances(sub, data["tolerances"])
    given = data.get("name")
    name = _node(sub, ("name",), given, "a system's name") if given is not None else f"{_stem(sub.file)}#{number}"
    where: dict[str, Any] = {
        "source": f"{sub.file}#{number}",
        "file": sub.file,
        "line": sub.line() if not sub.prefix else None,
        # The line of any part of the system: a second parse, made only if an error needs it.
        "locate": sub.line,
        "origin": Origin(sub, number),
    }
    if kind in ("pendulum", "compound"):
        return _pendulum(sub, data, name, kind, where)
    if kind == "energy":
        return _energy(sub, data, name, where)
    if ("inertias" if kind == "torsional" else "masses") in data:
        return _several(sub, data, name, kind, where)
    if "damping" in data and "dampers" in data:
        raise sub.error(
            ("damping",),
            "give 'dampers' or 'damping', not both: 'damping' gives the whole "
            f"c = 2ζ√(keq·{'J' if kind == 'torsional' else 'm'})",
            key=True,
        )
    gravity: float | None = None  # a rotor's torque from gravity is not modelled
    if kind == "torsional":
        mass, at = _inertia(sub, data)
        at_path: Path = ("inertia", "at")
        spring_kind = TORSION_SPRINGS
    else:
        gravity = _gravity(sub, data, None)
        mass, at = _mass(sub, data, gravity)
        at_path = ("weight" if "weight" in data else "mass", "at")
        spring_kind = SPRINGS
    ground = _ground(sub, data)
    if at in ground:
        place = at_path if isinstance(data.get(at_path[0]), dict) else ("ground",)
        raise sub.error(
            place, f"node {at!r} holds the mass and is also a support: a mass fixed to the ground cannot move"
        )
    deflection = None
    parts: list[Part] = []
    massive: list[int] = []
    springs: tuple[Spring, ...] | SpringTable
    if "static_deflection" in data:
        gravity = gravity if gravity is not None else STANDARD_GRAVITY
        springs, deflection = _static_deflection(sub, data, mass, at, ground, gravity)
    else:
        springs = _springs(sub, data, spring_kind, parts, massive, table=True)
    if parts:
        where["parts"] = tuple(parts)
    torsional = kind == "torsional"
    dampers = _springs(sub, data, TORSION_DAMPERS if torsional else DAMPERS) if "dampers" in data else ()
    if _may_hide_controls(sub):
        _printable(sub, name, at, ground, springs, dampers)
    constraints = _constraints(sub, data, ground, springs, dampers, [at], massive)
    one = (mass, at, ground, springs, dampers, _initial(sub, data, rotational=torsional), gravity)
    return _one_mass(sub, data, name, kind, where, *one, *constraints, static_deflection=deflection)


def _tolerances(doc: _Document, value: Any) -> None:
    """``tolerances: {k1: 5%, mass: "uniform(1.9, 2.1)"}``: each a distribution as a study
    reads it (checked here, where its line is known; springnet.study resolves the names)."""
    from .study import read_distribution

    if not isinstance(value, dict) or not value:
        raise doc.error(("tolerances",), f"tolerances are a mapping of parameters to spreads, got {_shown(value)}")
    for name, text in value.items():
        if not isinstance(name, str):
            raise doc.error(("tolerances",), f"a parameter's name is text, got {_shown(name)}")
        try:
            read_distribution(text)
        except InputError as exc:
            raise doc.error(("tolerances", name), exc.message) from None


def _one_mass(
    sub: _Document,
    data: dict[str, Any],
    name: str,
    kind: str,
    where: dict[str, Any],
    mass: float,
    at: str,
    ground: tuple[str, ...],
    springs: tuple[Spring, ...] | SpringTable,
    dampers: tuple[Spring, ...],
    initial: tuple[float, float] | None,
    gravity: float | None,
    levers: tuple[Lever, ...] = (),
    spring_masses: tuple[tuple[str, float], ...] = (),
    static_deflection: float | None = None,
) -> System:
    """A one-mass system, its static force, excitation and ``damping:`` read here (from
    ``mass:`` or a ``masses:`` of one entry alike)."""
    torsional = kind == "torsional"
    for i, lever in enumerate(levers):
        if lever.inertia > 0 and all(node != at for node, _ in lever.arms):
            raise sub.error(
                ("levers", i, "inertia"),
                f"lever {lever.name!r} does not carry the mass ({at!r}): with an inertia it would be a second "
                "degree of freedom; put the mass on it, or give several masses ('masses:')",
            )
    if levers or spring_masses:
        _constrained(sub, data, "levers" if levers else "springs' own mass")
    force = _force(sub, data["force"], "torque" if torsional else "force") if "force" in data else 1.0
    return System(
        name=name,
        mass=mass,
        springs=springs,
        mass_node=at,
        ground=ground,
        force=force,
        kind=kind,
        dampers=dampers,
        initial=initial,
        gravity=gravity,
        excitation=_excitation(sub, data, [at], torsional) if "excitation" in data else None,
        levers=levers,
        spring_masses=spring_masses,
        static_deflection=static_deflection,
        damping=_damping_given(sub, data["damping"], one=True) if "damping" in data else None,
        **where,
    )


def _static_deflection(
    sub: _Document, data: dict[str, Any], mass: float, at: str, ground: tuple[str, ...], gravity: float
) -> tuple[tuple[Spring, ...], float]:
    """``static_deflection: δ`` in place of the springs: the one spring k = m·g/δ (named
    k1) that sags by δ under the mass's weight, from the mass to the supports; and δ."""
    path: Path = ("static_deflection",)
    if "springs" in data:
        raise sub.error(
            path, "give 'springs' or 'static_deflection', not both: k = m·g/δ stands for the springs", key=True
        )
    delta = _positive(sub, path, data["static_deflection"], "the static deflection", dimension="length")
    weight = data.get("weight")
    if weight is not None:  # k = W/δ as given, not (W/g)·g/δ rounded twice
        given = weight["value"] if isinstance(weight, dict) else weight
        up: tuple[float, ...] = (_positive(sub, ("weight",), given, "weight", dimension="force"),)
    else:
        up = (mass, gravity)
    k = _in_range(sub, path, formulas.quotient(up, (delta,)), "the stiffness m·g/δ")
    return (Spring("k1", at, ground[0], k),), delta


def _several(sub: _Document, data: dict[str, Any], name: str, kind: str, where: dict[str, Any]) -> System | MultiMass:
    """A system given by ``masses:`` (``inertias:`` when torsional): one mass node gives
    exactly the :class:`System` that ``mass: {value, at}`` gives; several, a
    :class:`MultiMass`."""
    torsional = kind == "torsional"
    key, what = ("inertias", "inertia") if torsional else ("masses", "mass")
    for single in ("inertia",) if torsional else ("mass", "weight"):
        if single in data:
            raise sub.error((single,), f"give {single!r} or {key!r}, not both", key=True)
    if "static_deflection" in data:
        raise sub.error(
            ("static_deflection",),
            "static_deflection (k = m·g/δ) stands for the springs of one mass ('mass:'): "
            "several masses need their springs",
            key=True,
        )
    value = data[key]
    example = "{rotor1: 0.02, rotor2: {disc: {mass: 2, radius: 0.1}}}" if torsional else "{floor1: 2000, floor2: 1.5 t}"
    if not isinstance(value, dict) or not value:
        raise sub.error((key,), f"{key} maps each mass node to its {what}, e.g. {example}, got {_shown(value)}")
    ground = _ground(sub, data)
    supports = set(ground)
    masses = _mass_columns(value, supports) if len(value) >= TABLE_MIN_SPRINGS else None
    if masses is None:
        masses = []
        for node_key, given in value.items():
            # The common form (a name and a plain positive number) in a few checks; anything
            # else is checked field by field below.
            number = type(given)
            if type(node_key) is str and (number is float or number is int) and 0 < given <= _LARGEST and node_key:
                if node_key not in supports:
                    masses.append((node_key, float(given)))
                    continue
            path: Path = (key, node_key)
            if isinstance(node_key, bool) or not isinstance(node_key, (str, int, float)) or node_key == "":
                raise sub.error((key,), f"a mass node's name must be text, got {_shown(node_key)}")
            node = sub.text(path, node_key, key=True)  # as written, as the springs' ends are: 007 stays 007
            if torsional and isinstance(given, dict):
                _check_keys(sub, path, given, tuple(SHAPES))
                if len(given) != 1:
                    raise sub.error(path, f"give one shape ({', '.join(SHAPES)}) or a number (kg·m²)")
                (shape,) = given
                m = _shape(sub, (*path, shape), shape, given[shape])
            else:
                m = _positive(sub, path, given, what, dimension=FIELD_DIMENSIONS[what])
            if node in supports:
                raise sub.error(
                    path, f"node {node!r} holds a {what} and is also a support: a mass fixed to the ground cannot move"
                )
            masses.append((node, m))
    parts: list[Part] = []
    massive: list[int] = []
    springs = _springs(sub, data, TORSION_SPRINGS if torsional else SPRINGS, parts, massive, table=True)
    if parts:
        where = {**where, "parts": tuple(parts)}
    touched = set(springs.nodes) if isinstance(springs, SpringTable) else {n for s in springs for n in (s.a, s.b)}
    if "levers" in data:  # a mass on a lever sits on the network through it
        touched |= _arm_nodes(sub, data["levers"])
    if not touched.issuperset([node for node, _ in masses]):
        for (node, _), node_key in zip(masses, value, strict=True):
            if node not in touched:
                raise sub.error((key, node_key), f"no spring touches node {node!r}: a {what} must sit on the network")
    dampers = _springs(sub, data, TORSION_DAMPERS if torsional else DAMPERS) if "dampers" in data else ()
    if _may_hide_controls(sub):
        _printable(sub, name, masses[0][0], ground, springs, dampers)
        for node, _ in masses:
            if not node.isprintable():
                raise sub.error((key,), f"a name must be printable text, got {ascii(clipped(node))}")
    constraints = _constraints(sub, data, ground, springs, dampers, [n for n, _ in masses], massive)
    initial = _initials(sub, data, [n for n, _ in masses], torsional)
    if len(masses) == 1 and "damping" not in data:
        (node, m), x = masses[0], (initial[0][1], initial[0][2]) if initial else None
        gravity = None if torsional else _gravity(sub, data, None)
        return _one_mass(sub, data, name, kind, where, m, node, ground, springs, dampers, x, gravity, *constraints)
    if constraints[0] or constraints[1]:
        _several_constrained(sub, data, springs, *constraints)
    if "force" in data or "gravity" in data:
        what = "force" if "force" in data else "gravity"
        why = (
            "a damping model is solved by modes, which have no static load"
            if len(masses) == 1
            else "several masses report their modes, not a static deflection"
        )
        raise sub.error((what,), f"{what!r} is for one mass's static deflection: {why}", key=True)
    return MultiMass(
        name=name,
        masses=tuple(masses),
        springs=springs,
        ground=ground,
        kind=kind,
        dampers=dampers,
        initial=tuple(initial),
        damping=_damping_model(sub, data),
        excitation=_excitation(sub, data, [n for n, _ in masses], torsional) if "excitation" in data else None,
        levers=constraints[0],
        spring_masses=constraints[1],
        **where,
    )


def _constraints(
    sub: _Document,
    data: dict[str, Any],
    ground: tuple[str, ...],
    springs: Sequence[Spring],
    dampers: tuple[Spring, ...],
    masses: list[str],
    massive: list[int],
) -> tuple[tuple[Lever, ...], tuple[tuple[str, float], ...]]:
    """The system's levers and its springs' own masses (both empty for most systems)."""
    levers = _levers(sub, data, ground, springs, dampers, masses) if "levers" in data else ()
    return levers, _spring_masses(sub, data, massive, springs) if massive else ()


def _arm_nodes(sub: _Document, value: Any) -> set[str]:
    """The nodes on the levers of ``levers:`` as written, before they are checked."""
    out: set[str] = set()
    for i, lever in enumerate(value if isinstance(value, list) else ()):
        arms = lever.get("arms") if isinstance(lever, dict) else None
        for key in arms if isinstance(arms, dict) else ():
            if type(key) in (str, int, float):  # (a float key is looked up as it is)
                out.add(sub.text(("levers", i, "arms", key), key, key=True))
    return out


def _several_constrained(
    sub: _Document,
    data: dict[str, Any],
    springs: Sequence[Spring],
    levers: tuple[Lever, ...],
    spring_masses: tuple[tuple[str, float], ...],
) -> None:
    """Several masses with levers or springs' own mass: what is not yet solved with them."""
    what = "levers" if levers else "springs' own mass"
    _constrained(sub, data, what)
    if "initial" in data:
        raise sub.error(
            ("initial",),
            f"the free motion of several masses is not sampled with {what}: ask for the modes",
            key=True,
        )
    heavy = {name for name, _ in spring_masses}
    ends = {n for s in springs if s.name in heavy for n in (s.a, s.b)}
    for j, s in enumerate(springs):
        if s.k == math.inf and (s.a in ends or s.b in ends):
            node = s.a if s.a in ends else s.b
            raise sub.error(
                ("springs", j),
                f"rigid link {s.name} ends at node {node!r}, the end of a spring with its own mass: "
                "with several masses, give the link a stiffness or join the spring to the other node",
            )


_EXCITATION = "{force: {amplitude: 250 N, at: NODE}} or {base: {displacement: 1 mm}}, and frequency: 1500 rpm"


def _excitation(sub: _Document, data: dict[str, Any], nodes: list[str], torsional: bool) -> Excitation:
    """``excitation:``: a harmonic force at a mass node, or motion of the supports."""
    path: Path = ("excitation",)
    value = data["excitation"]
    if not isinstance(value, dict) or not value:
        raise sub.error(path, f"give {_EXCITATION}; got {_shown(value)}")
    _check_keys(sub, path, value, ("force", "base", "frequency"))
    if ("force" in value) == ("base" in value):
        raise sub.error(path, "give a force ('force: {amplitude, at}') or motion of the supports ('base: ...'): one")
    frequency = None
    if "frequency" in value:
        frequency = _positive(sub, (*path, "frequency"), value["frequency"], "the frequency", dimension="frequency")
    if "force" in value:
        given = value["force"]
        where: Path = (*path, "force")
        if not isinstance(given, dict) or "amplitude" not in given:
            raise sub.error(where, f"give {{amplitude: ..., at: NODE}}, got {_shown(given)}")
        _check_keys(sub, where, given, ("amplitude", "at"))
        what = "torque" if torsional else "force"
        amplitude = _positive(sub, (*where, "amplitude"), given["amplitude"], f"the {what}", dimension=what)
        at = _node(sub, (*where, "at"), given["at"]) if "at" in given else nodes[0]
        if at not in nodes:
            raise sub.error(
                (*where, "at"), f"node {at!r} holds no mass: the force acts at a mass node ({', '.join(nodes[:6])})"
            )
        return Excitation("force", amplitude, "force", at, frequency)
    given = value["base"]
    where = (*path, "base")
    quantities = ("displacement", "velocity") if torsional else ("displacement", "velocity", "acceleration")
    if not isinstance(given, dict) or len(given) != 1:
        raise sub.error(where, f"give one of {', '.join(quantities)}, e.g. {{displacement: 1 mm}}; got {_shown(given)}")
    _check_keys(sub, where, given, quantities)
    ((quantity, amount),) = given.items()
    dimension = {
        "displacement": "angle" if torsional else "length",
        "velocity": "angular velocity" if torsional else "velocity",
        "acceleration": "acceleration",
    }[quantity]
    amplitude = _positive(sub, (*where, quantity), amount, f"the support's {quantity}", dimension=dimension)
    return Excitation("base", amplitude, quantity, None, frequency)


def _initials(
    sub: _Document, data: dict[str, Any], nodes: list[str], torsional: bool
) -> list[tuple[str, float, float]]:
    """(node, x0, v0) for each mass node of ``initial:``, in input order. One mass may
    also write ``initial: {x0: ..., v0: ...}``."""
    if "initial" not in data:
        return []
    value = data["initial"]
    if len(nodes) == 1 and isinstance(value, dict) and set(value) <= {"x0", "v0"} and value:
        x = _initial(sub, data, rotational=torsional)
        assert x is not None
        return [(nodes[0], *x)]
    example = f"{{{nodes[-1]}: {{x0: 0.01}}}}"
    if not isinstance(value, dict) or not value:
        raise sub.error(
            ("initial",), f"give initial conditions for each mass node, e.g. {example}, got {_shown(value)}"
        )
    out = []
    for node_key, given in value.items():
        named = isinstance(node_key, (str, int, float)) and not isinstance(node_key, bool)
        node = sub.text(("initial", node_key), node_key, key=True) if named else None
        if node not in nodes:
            if node_key in ("x0", "v0"):
                raise sub.error(("initial",), f"give initial conditions for each mass node, e.g. {example}")
            raise sub.error(
                ("initial", node_key) if node is not None else ("initial",),
                f"node {_shown(node_key)} holds no mass: initial conditions are given for mass nodes "
                f"({', '.join(clipped(n) for n in nodes[:6])}{', …' if len(nodes) > 6 else ''})",
                key=True,
            )
        path: Path = ("initial", node_key)
        if not isinstance(given, dict) or not given:
            raise sub.error(path, f"give {{x0: ..., v0: ...}}, got {_shown(given)}")
        _check_keys(sub, path, given, ("x0", "v0"))
        x0 = _finite(sub, (*path, "x0"), given.get("x0", 0), "x0", "angle" if torsional else "length")
        v0 = _finite(sub, (*path, "v0"), given.get("v0", 0), "v0", "angular velocity" if torsional else "velocity")
        out.append((node, x0, v0))
    return out


_DAMPING_FORMS = (
    "{modal: 0.02}, {rayleigh: {alpha: 0.1, beta: 0.001}} or {rayleigh: {ratio: 0.02, between: [2 Hz, 20 Hz]}}"
)


def _ratio(sub: _Document, path: Path, value: Any) -> float:
    z = _finite(sub, path, value, "a damping ratio")
    if z < 0:
        raise sub.error(path, f"a damping ratio must not be negative, got {z!r}")
    return z


#: The forms of ``damping:`` that give a damping ratio ζ (one mass: c = 2ζ√(keq·m);
#: several masses: ζ of every mode, as ``{modal: ζ}``).
_RATIO_KEYS = ("ratio", "log_decrement", "amplitude_ratio", "cycles")
_RATIO_FORMS = "{ratio: 0.05}, {log_decrement: 0.3} or {amplitude_ratio: 0.5, cycles: 3}"


def _damping_given(sub: _Document, value: Any, *, one: bool) -> DampingGiven:
    """ζ from ``damping:`` given as a ratio, a logarithmic decrement δ = ln(x_n/x_{n+1})
    (ζ = δ/√(4π² + δ²)) or the ratio x_{n+N}/x_n of two amplitudes N cycles apart
    (δ = ln(1/ratio)/N). ``one``: of one mass, which also takes ``{modal: ζ}`` as its ratio
    and needs ζ > 0 (c > 0, as a damper's); several masses take ζ = 0 as ``modal`` does."""
    path: Path = ("damping",)
    if not isinstance(value, dict) or not value:
        extra = ", or 'dampers'" if one else f", or a model: {_DAMPING_FORMS}"
        raise sub.error(path, f"give the damping as {_RATIO_FORMS}{extra}; got {_shown(value)}")
    forms = [k for k in ("ratio", "modal", "log_decrement", "amplitude_ratio", "rayleigh") if k in value]
    if len(forms) > 1:
        raise sub.error(
            (*path, forms[1]), f"give one form of damping, not both {forms[0]!r} and {forms[1]!r}", key=True
        )
    if one and forms == ["rayleigh"]:
        raise sub.error(
            (*path, "rayleigh"),
            f"Rayleigh damping (C = αM + βK) is for several masses ('masses:'); one mass takes {_RATIO_FORMS}, "
            "or 'dampers'",
            key=True,
        )
    _check_keys(sub, path, value, ("ratio", "modal", "log_decrement", "amplitude_ratio", "cycles"))
    if not forms:
        raise sub.error((*path, "cycles"), f"cycles goes with amplitude_ratio: {_RATIO_FORMS}", key=True)
    (form,) = forms
    where: Path = (*path, form)
    if "cycles" in value and form != "amplitude_ratio":
        raise sub.error((*path, "cycles"), f"cycles goes with amplitude_ratio, not {form}", key=True)
    if form in ("ratio", "modal"):
        z = _ratio(sub, where, value[form])
        if one and z == 0.0:
            raise sub.error(where, "a damping ratio of 0 is no damping: leave 'damping' out, or give ζ > 0")
        return DampingGiven(z, (("ratio", z),))
    if form == "log_decrement":
        delta = _finite(sub, where, value[form], "a logarithmic decrement")
        if delta <= 0.0:
            raise sub.error(
                where, f"a logarithmic decrement δ = ln(x_n/x_(n+1)) of a decaying motion is positive, got {delta!r}"
            )
        return DampingGiven(_decrement_ratio(sub, where, delta), (("log_decrement", delta),))
    ratio = _finite(sub, where, value[form], "an amplitude ratio")
    if not 0.0 < ratio < 1.0:
        hint = f" (did you mean {1.0 / ratio:.6g}, the later over the earlier?)" if ratio > 1.0 else ""
        raise sub.error(
            where,
            f"amplitude_ratio is x_(n+N)/x_n, the later amplitude over the earlier: a decay is between 0 and 1, "
            f"got {ratio!r}{hint}",
        )
    if "cycles" not in value:
        raise sub.error(path, "give the cycles the amplitude falls over, e.g. {amplitude_ratio: 0.5, cycles: 3}")
    cycles = _positive(sub, (*path, "cycles"), value["cycles"], "cycles")
    delta = -math.log(ratio) / cycles  # ln(x_n/x_(n+N)) = N·δ
    if not math.isfinite(delta):
        raise sub.error(
            (*path, "cycles"), "the logarithmic decrement ln(1/amplitude_ratio)/cycles is beyond the floats"
        )
    return DampingGiven(_decrement_ratio(sub, where, delta), (("amplitude_ratio", ratio), ("cycles", cycles)))


def _decrement_ratio(sub: _Document, path: Path, delta: float) -> float:
    """ζ = δ/√(4π² + δ²), the inverse of δ = 2πζ/√(1 − ζ²): below 1 for every δ."""
    z = delta / math.hypot(2.0 * math.pi, delta)
    if z < _NORMAL:  # one mass or several: a decay given is no ζ of 0, nor one without its digits
        raise sub.error(
            path,
            f"a logarithmic decrement of {delta!r} is a damping ratio ζ = δ/√(4π² + δ²) below the range of "
            f"floating-point numbers that keep their precision ({z:.2g}, under 2.2e-308)",
        )
    return z


def _damping_model(sub: _Document, data: dict[str, Any]) -> tuple[Any, ...] | None:
    """``("modal", ζ)``, ``("rayleigh", α, β)`` or ``("rayleigh-band", ζ, ω1, ω2)`` (ζ at
    both ω) from ``damping:``, or ``None``."""
    if "damping" not in data:
        return None
    value = data["damping"]
    if isinstance(value, dict) and any(k in value for k in _RATIO_KEYS):
        return ("modal", _damping_given(sub, value, one=False).ratio)  # one damping key, one design
    if not isinstance(value, dict) or len(value) != 1:
        raise sub.error(("damping",), f"give one damping model: {_DAMPING_FORMS}; got {_shown(value)}")
    _check_keys(sub, ("damping",), value, ("modal", "rayleigh"))
    if "modal" in value:
        return ("modal", _ratio(sub, ("damping", "modal"), value["modal"]))
    path: Path = ("damping", "rayleigh")
    given = value["rayleigh"]
    if not isinstance(given, dict):
        raise sub.error(
            path, f"give {{alpha: ..., beta: ...}} or {{ratio: ..., between: [f1, f2]}}, got {_shown(given)}"
        )
    if "ratio" in given or "between" in given:
        _check_keys(sub, path, given, ("ratio", "between"))
        if "ratio" not in given or "between" not in given:
            raise sub.error(path, "give both 'ratio' and 'between: [f1, f2]' (two frequencies)")
        z = _ratio(sub, (*path, "ratio"), given["ratio"])
        band = given["between"]
        if not isinstance(band, list) or len(band) != 2:
            raise sub.error((*path, "between"), f"give two frequencies, e.g. [2 Hz, 20 Hz], got {_shown(band)}")
        f1, f2 = (
            _in_range(
                sub,
                (*path, "between", i),
                2 * math.pi * _positive(sub, (*path, "between", i), f, "a frequency", dimension="frequency"),
                "the angular frequency 2πf",
            )
            for i, f in enumerate(band)
        )
        if f1 == f2:
            raise sub.error((*path, "between"), "the two frequencies must differ")
        return ("rayleigh-band", z, f1, f2)
    _check_keys(sub, path, given, ("alpha", "beta"))
    if not given:
        raise sub.error(path, "give alpha (1/s) and beta (s): C = alpha·M + beta·K")
    alpha, beta = (_finite(sub, (*path, c), given.get(c, 0), c) for c in ("alpha", "beta"))
    for c, x in (("alpha", alpha), ("beta", beta)):
        if x < 0:
            raise sub.error((*path, c), f"{c} must not be negative, got {x!r}")
    return ("rayleigh", alpha, beta)


def _pendulum(sub: _Document, data: dict[str, Any], name: str, kind: str, where: dict[str, Any]) -> Pendulum:
    gravity = _gravity(sub, data, STANDARD_GRAVITY)
    assert gravity is not None
    initial = _initial(sub, data, rotational=True)
    if initial is not None and abs(initial[0]) > math.pi:
        raise sub.error(("initial", "x0"), f"a pendulum's starting angle is within ±π rad (±180°), got {initial[0]!r}")
    if kind == "pendulum":
        if "length" not in data:
            raise sub.error((), "length: missing: give the pendulum's length in m, e.g. 'length: 1.0'")
        length = _positive(sub, ("length",), data["length"], "length", dimension=FIELD_DIMENSIONS["length"])
        return Pendulum(name=name, kind=kind, gravity=gravity, length=length, initial=initial, **where)
    if "radius_of_gyration" in data:
        raise sub.error(
            ("radius_of_gyration",),
            "say about which point: 'radius_of_gyration_cm' (about the centre of mass, as most textbooks "
            "give k_G) or 'radius_of_gyration_pivot' (about the pivot)",
            key=True,
        )
    if "pivot_to_cm" not in data:
        raise sub.error((), "pivot_to_cm: missing: e.g. 'pivot_to_cm: 0.25'")
    if isinstance(data.get("mass", data.get("weight")), dict):
        key = "mass" if "mass" in data else "weight"
        raise sub.error((key,), f"a pendulum's {key} is a number (it hangs from its pivot, not at a node)")
    mass, _ = _mass(sub, data, gravity)
    r = _positive(sub, ("pivot_to_cm",), data["pivot_to_cm"], "pivot_to_cm", dimension=FIELD_DIMENSIONS["pivot_to_cm"])
    given = [k for k in INERTIA_KEYS if k in data]
    if len(given) != 1:
        options = ", ".join(INERTIA_KEYS)
        raise sub.error(
            (given[1],) if len(given) > 1 else (),
            f"give one of {options}" + (f", not {' and '.join(given)}" if len(given) > 1 else ""),
        )
    (which,) = given
    dimension = "length" if which.startswith("radius_of_gyration") else "moment of inertia"
    if which in ("inertia_cm", "radius_of_gyration_cm") and data[which] == 0 and not isinstance(data[which], bool):
        value = 0.0  # about its centre of mass, a point mass has none: J = m·r²
    else:
        value = _positive(sub, (which,), data[which], which.replace("_", " "), dimension=dimension)
    if which == "inertia_pivot":
        j = value
    elif which == "inertia_cm":
        j = value + mass * r * r  # the parallel-axis theorem
    elif which == "radius_of_gyration_cm":
        j = mass * (value * value + r * r)  # k_G about the centre, then the parallel axis
    else:
        j = mass * value * value  # the radius of gyration about the pivot
    j = _in_range(sub, (which,), j, "the inertia about the pivot")
    if j < mass * r * r * (1.0 - 1e-12):
        raise sub.error(
            (which,),
            f"the inertia about the pivot, {_short(j, mass * r * r)} kg·m², is less than "
            f"m·r² = {_short(mass * r * r, j)}: "
            "no body has that (J about the pivot = J about the centre of mass + m·r²)",
        )
    return Pendulum(
        name=name, kind=kind, gravity=gravity, mass=mass, pivot_to_cm=r, inertia_pivot=j, initial=initial, **where
    )


# The energy method: T, V and D as expressions in one coordinate (springnet.energy reads them).

_EXPRESSIONS = (
    ("kinetic", "the kinetic energy", "1/2*m*{rate}**2"),
    ("potential", "the potential energy", "1/2*k*{q}**2"),
    ("dissipation", "Rayleigh's dissipation function", "1/2*c*{rate}**2"),
)


def _energy(sub: _Document, data: dict[str, Any], name: str, where: dict[str, Any]) -> EnergySystem:
    """``kind: energy``: the coordinate, the parameters (SI, or with units), T, V and D read
    on springnet.energy's grammar, each checked to be an energy (a power for D) where every
    name in it has a unit."""
    from . import energy

    if _may_hide_controls(sub) and not name.isprintable():
        raise sub.error(("name",), f"a name must be printable text, got {ascii(clipped(name))}")
    q, angular = _coordinate(sub, data)
    rate = q + "dot"
    values, dimensions = _energy_parameters(sub, data, q)
    dimensions[q] = energy.PLAIN if angular else energy.LENGTH
    dimensions[rate] = energy.dims_product(dimensions[q], energy.dims(time=-1))
    gravity = "g" not in dimensions
    if gravity:  # g, unless the file gives it: standard gravity, and a note says so
        dimensions["g"] = energy.ACCELERATION
    read: dict[str, energy.Expression] = {}
    for key, what, example in _EXPRESSIONS:
        if key not in data:
            if key == "dissipation":
                continue
            raise sub.error(
                (), f"{key}: missing: {what} in {q} and {rate}, e.g. '{key}: {example.format(q=q, rate=rate)}'"
            )
        unitless = frozenset((q, rate, *(("g",) if gravity else ())))  # no unit the file gave
        read[key] = _expression(sub, key, data[key], dimensions, unitless, what, example.format(q=q, rate=rate))
    wanted = {"kinetic": energy.ENERGY, "potential": energy.ENERGY, "dissipation": energy.POWER}
    for key, what, example in _EXPRESSIONS:
        if key not in read:
            continue
        found = read[key]
        if key == "potential" and rate in found.names:
            raise sub.error((key,), f"{what} depends on the position alone: it has the rate {rate}")
        if key != "potential" and rate not in found.names:
            raise sub.error((key,), f"{what} must depend on the rate {rate} (e.g. {example.format(q=q, rate=rate)})")
        if found.dimension is not None and found.dimension != wanted[key]:
            want = "an energy (J = kg·m²/s²)" if key != "dissipation" else "a power (W = kg·m²/s³: ½·c·q̇²)"
            raise sub.error((key,), f"{what} must be {want}; it comes out as {energy.described(found.dimension)}")
    parameters = tuple(values.items())
    standard = gravity and any("g" in e.names for e in read.values())
    if standard:
        parameters += (("g", STANDARD_GRAVITY),)
    coordinate = "angle" if angular else "length"
    equilibrium = _finite(sub, ("equilibrium",), data.get("equilibrium", 0), "equilibrium", coordinate)
    initial = None
    if "initial" in data:
        given = data["initial"]
        if not isinstance(given, dict) or not given:
            raise sub.error(("initial",), f"give the initial conditions as {{x0: ..., v0: ...}}, got {_shown(given)}")
        _check_keys(sub, ("initial",), given, ("x0", "v0"))
        x0 = _finite(sub, ("initial", "x0"), given["x0"], "x0", coordinate) if "x0" in given else None
        speed = "angular velocity" if angular else "velocity"
        initial = (x0, _finite(sub, ("initial", "v0"), given.get("v0", 0), "v0", speed))
    return EnergySystem(
        name=name,
        coordinate=q,
        angular=angular,
        parameters=parameters,
        kinetic=read["kinetic"].tree,
        potential=read["potential"].tree,
        dissipation=read["dissipation"].tree if "dissipation" in read else None,
        texts=tuple((key, e.text) for key, e in read.items()),
        equilibrium=equilibrium,
        initial=initial,
        standard_gravity=standard,
        **where,
    )


def _coordinate(sub: _Document, data: dict[str, Any]) -> tuple[str, bool]:
    """The coordinate's name, and whether it is an angle: by ``unit:`` (m or rad), else by
    its name (theta, phi, psi, alpha, … are angles; anything else is a length)."""
    from . import energy

    if "coordinate" not in data:
        raise sub.error(
            (),
            "coordinate: missing: name the generalised coordinate, e.g. 'coordinate: x' (its rate is then xdot) "
            "or 'coordinate: {name: theta, unit: rad}'",
        )
    value = data["coordinate"]
    path: Path = ("coordinate",)
    unit = None
    if isinstance(value, dict):
        _check_keys(sub, path, value, ("name", "unit"))
        if "name" not in value:
            raise sub.error(path, "missing 'name': e.g. {name: theta, unit: rad}")
        unit, value, path = value.get("unit"), value["name"], ("coordinate", "name")
    if not isinstance(value, str) or not value:
        raise sub.error(path, f"the coordinate's name is text, e.g. x or theta, got {_shown(value)}")
    q = energy.normal_name(value)
    problem = energy.name_problem(q)
    if problem is not None:
        raise sub.error(path, f"{clipped(value)!r} cannot be the coordinate's name: {problem}")
    if unit is None:
        angular = re.fullmatch(rf"(?:{'|'.join(energy.ANGLE_NAMES)})(?:\d+|_\w*)?", q) is not None
        return q, angular
    if not isinstance(unit, str) or unit not in energy.COORDINATE_UNITS:
        raise sub.error(
            ("coordinate", "unit"),
            f"the coordinate is in m (a length) or rad (an angle), got {_shown(unit)}: "
            "its expressions are evaluated in SI",
        )
    return q, energy.COORDINATE_UNITS[unit]


def _energy_parameters(sub: _Document, data: dict[str, Any], q: str) -> tuple[dict[str, float], dict[str, Any]]:
    """Each parameter's value in SI, and its dimension (``None`` for a plain number, whose
    dimension is not known: an expression with one is not checked for units)."""
    from . import energy

    given = data.get("parameters", {})
    if not isinstance(given, dict):
        raise sub.error(
            ("parameters",), f"parameters map each name to its value, e.g. {{m: 2, k: 1 kN/m}}, got {_shown(given)}"
        )
    values: dict[str, float] = {}
    dimensions: dict[str, Any] = {}
    for key, value in given.items():
        if not isinstance(key, str):
            raise sub.error(("parameters",), f"a parameter's name must be text, got {_shown(key)}")
        path: Path = ("parameters", key)
        name = energy.normal_name(key)
        problem = energy.name_problem(name)
        if problem is None and name == q:
            problem = "it is the coordinate"
        if problem is None and name == q + "dot":
            problem = "it is the coordinate's rate"
        if problem is None and name in values:
            problem = "it is another parameter's name, written otherwise"
        if problem is not None:
            raise sub.error(path, f"{clipped(key)!r} cannot be a parameter's name: {problem}", key=True)
        if isinstance(value, str):
            from .units import UnitError, quantity_in_si

            try:
                number, powers = quantity_in_si(value)
            except UnitError as exc:
                raise sub.error(path, str(exc)) from None
            if not math.isfinite(number):
                raise sub.error(path, f"{clipped(value)!r} is beyond the range of floating-point numbers in SI")
            values[name], dimensions[name] = number, energy.dims_of(powers)
            continue
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            values[name], dimensions[name] = _finite(sub, path, value, f"parameter {clipped(key)}"), None
            continue
        raise sub.error(
            path, f"a parameter is a number (SI) or a number and a unit, e.g. '2 kN/m', got {_shown(value)}"
        )
    return values, dimensions


def _expression(
    sub: _Document, key: str, value: Any, dimensions: dict[str, Any], unitless: frozenset[str], what: str, example: str
) -> Any:
    """One of T, V and D read on the grammar; an error in it names the field and where in it."""
    from . import energy

    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = sub.text((key,), value)
    if not isinstance(value, str):
        raise sub.error((key,), f"{what} is an expression as text, e.g. '{example}', got {_shown(value)}")
    try:
        return energy.parse(value, dimensions, unitless)
    except energy.ExpressionError as exc:
        raise sub.error((key,), str(exc)) from None


def _short(x: float, other: float) -> str:
    """``x`` in six figures, or in full where six would not tell it from ``other``."""
    return f"{x:.6g}" if f"{x:.6g}" != f"{other:.6g}" else repr(x)


#: What could put a control character (an escape sequence) in a name: a backslash escape
#: in a double-quoted scalar, or a C1 control YAML lets through.
_HIDDEN = re.compile(r"\\|[\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069]")


def _may_hide_controls(doc: _Document) -> bool:
    """Whether a name in this document could hold a control character (found once a
    document; most have no backslash at all, and then no name is checked)."""
    if doc.doc.hidden is None:
        text = doc.doc.text
        # str's own scans (memchr, and a flag of the string) first: 60 MB in a few ms.
        doc.doc.hidden = "\\" in text or (not text.isascii() and bool(_HIDDEN.search(text)))
    return doc.doc.hidden


def _printable(
    doc: _Document,
    name: str,
    at: str,
    ground: tuple[str, ...],
    springs: Sequence[Spring],
    dampers: tuple[Spring, ...],
) -> None:
    """Every name printable: a terminal escape or a line break in one would reach a user's
    screen and a log's lines."""
    places: list[tuple[Path, str]] = [(("name",), name), (("mass", "at"), at)]
    places += [(("ground", i), g) for i, g in enumerate(ground)]
    for key, edges in (("springs", springs), ("dampers", dampers)):
        for i, e in enumerate(edges):
            places += [((key, i, "name"), e.name), ((key, i, "between", 0), e.a), ((key, i, "between", 1), e.b)]
    for path, text in places:
        if not text.isprintable():
            bad = next(c for c in text if not c.isprintable())
            raise doc.error(path, f"a name must be printable text, got {ascii(clipped(text))} (with U+{ord(bad):04X})")


def _stem(file: str) -> str:
    base = file.replace("\\", "/").rsplit("/", 1)[-1]
    return base.rsplit(".", 1)[0] if "." in base.lstrip(".") else base


def iter_systems(
    text: str | Iterable[str],
    file: str = "<input>",
    quick: Callable[[yamlio.Document, int], Any] | None = None,
) -> Iterator[System | Pendulum | MultiMass | EnergySystem | Failure]:
    """Each system in ``text``, or a :class:`Failure` for each one that cannot be read.

    A file holds one system per YAML document (documents separated by ``---``), or a
    document ``systems: [...]`` with a list of them. Systems are numbered in file order
    (``file#1``, ``file#2``, …); a document that is not valid YAML counts as one. ``text`` may be a stream of lines
    (an open file, ``sys.stdin``): each system is then yielded as soon as its document
    has been read. ``quick(document, number)``, where given, may take a document's system
    first: what it gives (not ``None``) is yielded in place of the loaded system
    (:mod:`springnet.batch`).
    """
    number = 0
    documents = 0
    marked = False  # a '---' seen: the file has documents, all of them empty
    for document in yamlio.iter_documents(text, file):
        documents += 1
        if quick is not None and document.error is None:
            made = quick(document, number + 1)
            if made is not None:
                number += 1
                yield made
                continue
        found = document_systems(document, number)
        if not found and "---" in document.text:
            marked = True
        number += len(found)
        del document  # neither is held while the next document is read
        found.reverse()
        while found:
            yield found.pop()
    if number == 0:
        what = "only empty documents" if marked or documents > 1 else "no YAML document"
        yield Failure(None, file, InputError(f"no system found: the file holds {what}", file=file))


def document_systems(
    document: yamlio.Document, number: int = 0
) -> list[System | Pendulum | MultiMass | EnergySystem | Failure]:
    """The systems of one read document, numbered on from ``number`` (``file#number+1``, …).

    Takes the document's data: the systems hold all they need of it, and the parsed tree of
    a big file (10^6 dicts, 600 MB) is freed before anything is solved.
    """
    file = document.file
    data, document.data = document.data, None
    doc = _Document(document)
    if document.error is not None:
        return [Failure(None, f"{file}#{number + 1}", document.error)]
    if isinstance(data, dict) and "systems" in data:
        group = data["systems"]
        try:
            _check_keys(doc, (), data, ("systems",))
            if not isinstance(group, list):
                raise doc.error(("systems",), f"must be a list of systems, got {_shown(group)}")
        except SpringnetError as exc:
            return [Failure(None, f"{file}#{number + 1}", exc)]
        return [_one(_Document(document, ("systems", j)), item, number + 1 + j) for j, item in enumerate(group)]
    if data is None:  # an empty document, e.g. after a trailing '---'
        return []
    return [_one(doc, data, number + 1)]


def _one(doc: _Document, data: Any, number: int) -> System | Pendulum | MultiMass | EnergySystem | Failure:
    try:
        with no_gc():
            return _system(doc, data, number)
    except SpringnetError as exc:
        name = data.get("name") if isinstance(data, dict) else None
        if not isinstance(name, str) or not name or not name.isprintable():
            name = f"{_stem(doc.file)}#{number}"  # as the system would have been named
        return Failure(name=name, source=f"{doc.file}#{number}", error=exc)


def load(text: str, file: str = "<input>") -> list[System | Pendulum | MultiMass | EnergySystem]:
    """Every system in ``text``; raises the first input error instead of reporting it."""
    systems = []
    for item in iter_systems(text, file):
        if isinstance(item, Failure):
            raise item.error
        systems.append(item)
    return systems
