"""From YAML text to :class:`~springnet.model.System` values, with exact error locations.

The YAML layer (:mod:`springnet.yamlio`) turns text into plain Python data quickly; this
module checks that data field by field. Line numbers are looked up only when an error
needs one, so a valid file never pays for them.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from . import yamlio
from .errors import FieldError, InputError, SpringnetError
from .model import Failure, Spring, System
from .perf import no_gc
from .yamlio import field_name

Path = tuple[str | int, ...]

SYSTEM_KEYS = ("name", "kind", "mass", "ground", "springs", "force")
SPRING_KEYS = ("name", "between", "k")
MASS_KEYS = ("value", "at")
KINDS = ("translational",)
#: ``k: rigid`` joins a spring's two nodes into one; it is kept as an infinite stiffness.
RIGID = "rigid"


def _clip(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _shown(value: Any) -> str:
    """A value as the message quotes it: text in quotes, numbers as written."""
    if isinstance(value, str):
        return repr(_clip(value))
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
    return _clip(str(value))


# Integers that yaml-rs reads whose text is not what str() gives back: 007, +7, 1_000, 0x1F.
_ODD_INT = re.compile(r"(?:^|[\s\[{,])(?:\+|-?_|-?0[0-9_xXoObB]|-0(?![.0-9eE_])|-?[0-9]+_)", re.M)


@dataclass
class _Document:
    """One system being checked: its YAML document, and where in it the system is."""

    doc: yamlio.Document
    prefix: Path = ()  # where the system is in the document, e.g. ("systems", 2)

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

    def line(self) -> int | None:
        return self.doc.line(self.prefix)

    def text(self, path: Path, value: Any) -> str:
        """A scalar used as a name, as written in the file: ``1.50`` stays ``1.50``."""
        if isinstance(value, str):
            return value
        if type(value) is int and value.bit_length() < 10_000:  # str() refuses 4,300 digits or more
            if self.doc.odd_ints is None:  # once a document, however many systems it lists
                self.doc.odd_ints = bool(_ODD_INT.search(self.doc.text))
            if not self.doc.odd_ints:  # str() gives the text back; no need to look it up
                return str(value)
        raw = self.doc.scalar_text((*self.prefix, *path))
        return raw if raw is not None else str(value)


def _check_keys(doc: _Document, path: Path, mapping: dict[str, Any], allowed: tuple[str, ...]) -> None:
    for key in mapping:
        if not isinstance(key, str):
            raise doc.error(path, f"a key must be text, got {_shown(key)}")
        if key not in allowed:
            hint = difflib.get_close_matches(str(key), allowed, n=1)
            suggestion = f"; did you mean {hint[0]!r}?" if hint else f"; expected one of {', '.join(allowed)}"
            raise doc.error((*path, str(key)), f"unknown key{suggestion}", key=True)


def _positive(doc: _Document, path: Path, value: Any, what: str, shown: Path | None = None) -> float:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if number:
        try:
            x = float(value)
        except OverflowError:  # an integer beyond the float range
            x = math.inf
        if x > 0.0 and math.isfinite(x):
            return x
    got = _clip(doc.text(path, value)) if number else _shown(value)  # a number as written: 1e400, not .inf
    hint = ""
    if what == "stiffness" and isinstance(value, str):
        hint = "; did you mean 'rigid'?" if difflib.get_close_matches(value, [RIGID]) else " (or 'rigid')"
    raise doc.error(path, f"{what} must be a positive finite number, got {got}{hint}", shown=shown)


def _node(doc: _Document, path: Path, value: Any, what: str = "a node name") -> str:
    """A name (of a node, by default) as written: text, or a number taken as its text."""
    if isinstance(value, str):
        if not value:
            raise doc.error(path, f"{what} must not be empty")
        return value
    if value is None or isinstance(value, (dict, list)):
        raise doc.error(path, f"{what} must be text, got {_shown(value)}")
    return doc.text(path, value)


def _force(doc: _Document, value: Any) -> float:
    """The static force at the mass (N): any finite number but zero; its sign is its direction."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if number and value != 0 and -_LARGEST <= value <= _LARGEST:  # NaN fails this too
        return float(value)
    got = _clip(doc.text(("force",), value)) if number else _shown(value)
    raise doc.error(("force",), f"force must be a finite, non-zero number (N), got {got}")


def _mass(doc: _Document, data: dict[str, Any]) -> tuple[float, str]:
    if "mass" not in data:
        raise doc.error((), "mass: missing: give the mass in kg, e.g. 'mass: 2.0'")
    value = data["mass"]
    if isinstance(value, dict):
        _check_keys(doc, ("mass",), value, MASS_KEYS)
        if "value" not in value:
            raise doc.error(("mass",), "missing 'value': the mass in kg, e.g. {value: 2.0, at: cart}")
        m = _positive(doc, ("mass", "value"), value["value"], "mass")
        at = _node(doc, ("mass", "at"), value["at"]) if "at" in value else "mass"
        return m, at
    return _positive(doc, ("mass",), value, "mass"), "mass"


def _ground(doc: _Document, data: dict[str, Any]) -> tuple[str, ...]:
    value = data.get("ground", ["ground"])
    if isinstance(value, list):
        if not value:
            raise doc.error(("ground",), "give at least one support node")
        return tuple(dict.fromkeys(_node(doc, ("ground", i), v) for i, v in enumerate(value)))
    return (_node(doc, ("ground",), value),)


_SPRING_KEYSET = frozenset(SPRING_KEYS)
_LARGEST = 1.7976931348623157e308


def _springs(doc: _Document, data: dict[str, Any]) -> tuple[Spring, ...]:
    if "springs" not in data:
        raise doc.error((), "springs: missing: list the springs, e.g. 'springs: [[mass, ground, 1000]]'")
    items = data["springs"]
    if not isinstance(items, list):
        raise doc.error(("springs",), f"must be a list of springs, got {_shown(items)}")
    if not items:
        raise doc.error(("springs",), "the list is empty: the mass needs at least one spring")
    springs: list[Spring] = []
    explicit: dict[str, int] = {}  # names given in the file, and where
    defaulted: list[int] = []  # springs named k1, k2, … by position
    for i, item in enumerate(items):
        # The common, valid forms are taken in a few checks; anything else goes through
        # _spring, which names exactly what is wrong.
        kind = type(item)
        name: Any = None
        if kind is list and len(item) == 3:
            a, b, k = item
        elif kind is dict and item.keys() <= _SPRING_KEYSET and type(item.get("between")) is list:
            between = item["between"]
            a, b = between if len(between) == 2 else (None, None)
            k = item.get("k")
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
            spring = Spring(name or f"k{i + 1}", a, b, float(k))
        else:
            spring = _spring(doc, i, item, explicit)
            name = spring.name if spring.name else None
        if name is None:
            defaulted.append(i)
            spring = Spring(f"k{i + 1}", spring.a, spring.b, spring.k) if not spring.name else spring
        else:
            explicit[name] = i
        springs.append(spring)
    for i in defaulted:
        default = springs[i].name
        if default in explicit:
            raise doc.error(
                ("springs", i),
                f"its default name {default!r} is taken by springs[{explicit[default]}]; give this spring a name",
            )
    return tuple(springs)


def _spring(doc: _Document, i: int, item: Any, explicit: dict[str, int]) -> Spring:
    """One spring, checked field by field; its name is empty when the file gives none."""
    path: Path = ("springs", i)
    if isinstance(item, list):
        if len(item) != 3:
            raise doc.error(path, f"a spring in short form is [end, end, k], got {len(item)} items")
        a, b, k, name = item[0], item[1], item[2], None
        ends_path: tuple[Path, Path] = ((*path, 0), (*path, 1))
        k_path: Path = (*path, 2)
    elif isinstance(item, dict):
        _check_keys(doc, path, item, SPRING_KEYS)
        for required in ("between", "k"):
            if required not in item:
                raise doc.error(path, f"missing {required!r}")
        between = item["between"]
        if not isinstance(between, list):
            raise doc.error((*path, "between"), f"must be a list of the spring's two end nodes, got {_shown(between)}")
        if len(between) != 2:
            raise doc.error((*path, "between"), f"a spring has two ends, got {len(between)}")
        a, b, k = between[0], between[1], item["k"]
        ends_path = ((*path, "between", 0), (*path, "between", 1))
        k_path = (*path, "k")
        name = _node(doc, (*path, "name"), item["name"], "a spring's name") if "name" in item else None
        if name is not None and name in explicit:
            raise doc.error((*path, "name"), f"spring name {name!r} is already used by springs[{explicit[name]}]")
    else:
        raise doc.error(path, f"a spring is {{between: [a, b], k: ...}} or [a, b, k], got {_shown(item)}")
    return Spring(
        name=name or "",
        a=_node(doc, ends_path[0], a),
        b=_node(doc, ends_path[1], b),
        k=math.inf if k == RIGID else _positive(doc, k_path, k, "stiffness", shown=(*path, "k")),
    )


def _system(sub: _Document, data: Any, number: int) -> System:
    if not isinstance(data, dict):
        raise sub.error((), f"a system is a mapping with mass and springs, got {_shown(data)}")
    _check_keys(sub, (), data, SYSTEM_KEYS)
    kind = data.get("kind", "translational")
    if kind not in KINDS:
        raise sub.error(("kind",), f"unknown kind {_shown(kind)}; springnet solves: {', '.join(KINDS)}")
    mass, at = _mass(sub, data)
    ground = _ground(sub, data)
    if at in ground:
        where: Path = ("mass", "at") if isinstance(data["mass"], dict) else ("ground",)
        raise sub.error(
            where, f"node {at!r} holds the mass and is also a support: a mass fixed to the ground cannot move"
        )
    springs = _springs(sub, data)
    force = _force(sub, data["force"]) if "force" in data else 1.0
    given = data.get("name")
    name = _node(sub, ("name",), given, "a system's name") if given is not None else f"{_stem(sub.file)}#{number}"
    return System(
        name=name,
        mass=mass,
        springs=springs,
        mass_node=at,
        ground=ground,
        source=f"{sub.file}#{number}",
        file=sub.file,
        force=force,
        line=sub.line() if not sub.prefix else None,
        locate=sub.line if sub.prefix else None,  # a second parse: only if an error needs it
    )


def _stem(file: str) -> str:
    base = file.replace("\\", "/").rsplit("/", 1)[-1]
    return base.rsplit(".", 1)[0] if "." in base.lstrip(".") else base


def iter_systems(text: str, file: str = "<input>", *, fast: bool = True) -> Iterator[System | Failure]:
    """Each system in ``text``, or a :class:`Failure` for each one that cannot be read.

    A file holds one system per YAML document (documents separated by ``---``), or a
    document ``systems: [...]`` with a list of them. Systems are numbered in file order
    (``file#1``, ``file#2``, …); a document that is not valid YAML counts as one. ``fast``
    picks the parser (see :mod:`springnet.yamlio`).
    """
    number = 0
    documents = 0
    for document in yamlio.iter_documents(text, file, fast=fast):
        documents += 1
        data = document.data
        doc = _Document(document)
        if document.error is not None:
            number += 1
            yield Failure(None, f"{file}#{number}", document.error)
        elif isinstance(data, dict) and "systems" in data:
            group = data["systems"]
            try:
                _check_keys(doc, (), data, ("systems",))
                if not isinstance(group, list):
                    raise doc.error(("systems",), f"must be a list of systems, got {_shown(group)}")
            except SpringnetError as exc:
                number += 1
                yield Failure(None, f"{file}#{number}", exc)
                continue
            for j, item in enumerate(group):
                number += 1
                yield _one(_Document(document, ("systems", j)), item, number)
        elif data is not None:  # None: an empty document, e.g. after a trailing '---'
            number += 1
            yield _one(doc, data, number)
    if number == 0:
        what = "no YAML document" if documents <= 1 and "---" not in text else "only empty documents"
        yield Failure(None, file, InputError(f"no system found: the file holds {what}", file=file))


def _one(doc: _Document, data: Any, number: int) -> System | Failure:
    try:
        with no_gc():
            return _system(doc, data, number)
    except SpringnetError as exc:
        name = data.get("name") if isinstance(data, dict) else None
        return Failure(name=name if isinstance(name, str) else None, source=f"{doc.file}#{number}", error=exc)


def load(text: str, file: str = "<input>", *, fast: bool = True) -> list[System]:
    """Every system in ``text``; raises the first input error instead of reporting it."""
    systems = []
    for item in iter_systems(text, file, fast=fast):
        if isinstance(item, Failure):
            raise item.error
        systems.append(item)
    return systems
