"""Rendering results: a rich table for people, JSON, NDJSON and CSV for programs.

One writer a format, used by every command with its own records: :func:`write_json` (one
array), :func:`write_ndjson`, :func:`write_csv` and :func:`write_table`. Each takes the
items with what it writes of each, writes them as they come, and passes each item on once
it is written, so that the command can count and tell of it (a table, which sizes its
columns to all its rows, draws them once the last has come).

Only this module imports rich, and only when a table is drawn, so that machine formats
start quickly. Machine formats write numbers in full precision (``repr`` of the float:
the shortest text that reads back as the same number); only the table rounds.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import IO, Any, TypeVar

import orjson

from .model import Failure, ModalResult, Outcome, Result, note_text
from .units import DIMENSIONS, quantity_text, stiffness_of, unit_label

T = TypeVar("T")

#: What a JSON writer writes of an item: its object, or its JSON text already made (by a
#: worker process, with ``--jobs``).
JSONRecord = dict[str, Any] | str


class Lines:
    """An item's CSV lines already made (each ending in a newline), in chunks: for long
    numeric records, formatted five times quicker than the csv module writes rows."""

    __slots__ = ("chunks",)

    def __init__(self, chunks: Iterable[str]) -> None:
        self.chunks = chunks


#: What the CSV writer writes of an item: its rows, each a sequence of cells, its line
#: already made, or its lines already made.
CSVRecord = Iterable[Sequence[Any]] | str | Lines

CSV_COLUMNS = ("name", "source", "keq", "mass", "omega", "frequency", "period", "error")

#: How many reduction steps a table shows before it summarises the rest.
DEFAULT_MAX_STEPS = 40


def _dumps(obj: dict[str, Any]) -> str:
    return _encoded(obj).decode()


def _encoded(obj: dict[str, Any]) -> bytes:
    # orjson: twelve times quicker than json on a 10^5-step trace (0.014 s vs 0.17 s), and
    # like it writes each float as the shortest text that reads back as the same float;
    # NumPy arrays (a response's samples) it writes as lists.
    return orjson.dumps(obj, option=orjson.OPT_SERIALIZE_NUMPY)


#: A JSON object this long (bytes) goes to a UTF-8 file's bytes directly, not through text.
_DIRECT = 1 << 20


def _bytes_of(out: IO[str]) -> IO[bytes] | None:
    """The bytes under ``out`` when a big object may go to them directly: a UTF-8 file's."""
    buffer = getattr(out, "buffer", None)
    encoding = str(getattr(out, "encoding", "")).lower().replace("-", "").replace("_", "")
    return buffer if buffer is not None and encoding == "utf8" else None


def _put(out: IO[str], record: JSONRecord, raw: IO[bytes] | None, before: str = "", after: str = "") -> None:
    """``before``, ``record`` as JSON, ``after``. A big object (a 10^6-step trace: 90 MB) is
    written to ``raw`` (``out``'s bytes) as the bytes orjson made, not decoded to text and
    encoded back: 0.08 s and twice its size in memory saved."""
    if isinstance(record, str):
        out.write(before + record + after)
        return
    data = _encoded(record)
    if raw is not None and len(data) >= _DIRECT:
        out.write(before)
        out.flush()
        raw.write(data)
        out.write(after)
    else:
        out.write(before + data.decode() + after)


def write_json(records: Iterable[tuple[T, JSONRecord]], out: IO[str], *, each: bool = True) -> Iterator[T]:
    """One JSON array of the records' objects: opened before the first, each written as it
    comes, closed after the last. ``records`` are (item, its object); each item is passed
    on once its object is written. With ``each``, ``out`` is flushed after each object;
    without, at the end (and wherever the caller flushes it: before it waits for input)."""
    raw = _bytes_of(out)
    before = "\n  "
    out.write("[")
    for item, record in records:
        _put(out, record, raw, before)
        before = ",\n  "
        if each:
            out.flush()
        yield item
        del item, record  # not held while the next is made
    out.write("]\n" if before == "\n  " else "\n]\n")
    out.flush()


def write_ndjson(records: Iterable[tuple[T, JSONRecord]], out: IO[str], *, each: bool = True) -> Iterator[T]:
    """One JSON object a line, flushed as each comes (``each``: as in :func:`write_json`).
    ``records`` are (item, its object); each item is passed on once its object is written."""
    raw = _bytes_of(out)
    for item, record in records:
        _put(out, record, raw, after="\n")
        if each:
            out.flush()
        yield item
        del item, record
    out.flush()


def write_csv(
    records: Iterable[tuple[T, CSVRecord]], out: IO[str], header: Sequence[str], *, each: bool = True
) -> Iterator[T]:
    """A header, then each record's rows as it comes. ``records`` are (item, its rows); each
    item is passed on once its rows are written (an item may have none, or many); ``out``
    is flushed after each with ``each`` (as in :func:`write_json`)."""
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    for item, rows in records:
        if isinstance(rows, str):
            out.write(rows + "\n")
        elif isinstance(rows, Lines):
            for chunk in rows.chunks:
                out.write(chunk)
        else:
            writer.writerows(rows)
        if each:
            out.flush()
        yield item
        del item, rows
    out.flush()


def write_table(
    items: Iterable[T], out: IO[str], draw: Callable[[list[T]], None], *, each: bool = False
) -> Iterator[T]:
    """Tables of ``items``, drawn by ``draw``; each item is passed on as it comes.

    A table sizes its columns to all its rows, so ``draw`` gets every item once the last
    has come (and draws what it will of none); with ``each``, every item has tables of its
    own, drawn as it comes.
    """
    held: list[T] = []
    for item in items:
        if each:
            draw([item])
            out.flush()
        else:
            held.append(item)
        yield item
        del item
    if not each:
        draw(held)
    out.flush()


#: The writers of the formats of one JSON object an item.
JSON_WRITERS = {"json": write_json, "ndjson": write_ndjson}


def _si(units: Any) -> bool:
    """Whether ``units`` (an OutputUnits, or None) leave everything in SI, as it is."""
    return units is None or units.plain


def _num(x: float) -> str:
    return f"{x + 0.0:.6g}"  # + 0.0: no "-0" for a negative zero


def _in(dimension: str, units: Any) -> tuple[str, float]:
    """The unit a quantity of ``dimension`` is shown in, and the factor from SI to it."""
    if units is None:
        return unit_label(DIMENSIONS[dimension].si), 1.0
    return unit_label(units.unit(dimension)), units.factor(dimension)


def _stiffness(r: Result, units: Any) -> tuple[str, float]:
    """The unit a system's stiffnesses are shown in, and the factor from SI to it."""
    return _in(stiffness_of(r.kind), units)


def _steps_headers(r: Result, units: Any = None) -> tuple[str, ...]:
    return ("#", "rule", "springs", "result", f"k ({_stiffness(r, units)[0]})")


_LEFT = {"name", "source", "rule", "springs", "result", "regime", "motion", "error"}
#: On a terminal, the steps of at most this many systems are drawn (rich takes a few
#: milliseconds a table); plain text has no such limit.
TERMINAL_STEP_TABLES = 20

# A column: its label, the dimension of its numbers (None for text), and its cell.
Column = tuple[str, str | None, Callable[[Result], Any]]


def _o(attr: str) -> Callable[[Result], float]:
    return lambda r: getattr(r.oscillation, attr)


def _x(key: str) -> Callable[[Result], float | None]:
    return lambda r: r.extra.get(key)


def _system(attr: str) -> Callable[[Result], Any]:
    return lambda r: getattr(r.system, attr)


def _keq(r: Result) -> float:
    assert r.reduction is not None
    return r.reduction.keq


_NAME: Column = ("name", None, lambda r: r.name)
_SOURCE: Column = ("source", None, lambda r: r.source)
_TAIL: list[Column] = [
    ("ω", "angular velocity", _o("omega")),
    ("f", "frequency", _o("frequency")),
    ("T", "time", _o("period")),
]
_SWING: list[Column] = [("θ₀", "angle", _x("amplitude_angle")), ("T at θ₀", "time", _x("period_at_amplitude"))]


def _stable(attr: str) -> Callable[[Result], float | None]:
    """ω, f or T of an energy system: none about an unstable equilibrium."""
    return lambda r: getattr(r.oscillation, attr) if r.extra.get("stable") else None


def _energy_columns(coordinate: str, stiffness: str, inertia: tuple[str, str]) -> list[Column]:
    return [
        _NAME,
        ("q₀", coordinate, _x("equilibrium")),
        ("stable", None, lambda r: "yes" if r.extra.get("stable") else "no"),
        ("keq", stiffness, _x("keq")),
        (inertia[0], inertia[1], _x("inertia")),
        ("ω", "angular velocity", _stable("omega")),
        ("f", "frequency", _stable("frequency")),
        ("T", "time", _stable("period")),
        ("growth (1/s)", None, _x("growth_rate")),
        _SOURCE,
    ]


def _family(r: Any) -> str:
    """The kind whose units a result's figures are in: an energy system's are those of a
    mass on springs or of a rotor, by its coordinate (a length or an angle)."""
    return getattr(r.system, "family", None) or r.kind


def _table_kind(r: Result) -> str:
    """The summary table a result is in (:data:`SUMMARIES`)."""
    return r.kind if r.kind != "energy" else ("energy-angle" if _family(r) == "torsional" else "energy")


#: The summary table of each kind: its columns (a column no system fills is left out).
SUMMARIES: dict[str, tuple[str, list[Column]]] = {
    "translational": (
        "mass on springs",
        [
            _NAME,
            ("keq", "stiffness", _keq),
            ("mass", "mass", _system("mass")),
            ("m eq", "mass", _x("equivalent_mass")),  # with levers or springs' own mass
            ("m springs", "mass", _x("added_mass")),
            *_TAIL,
            ("δ static", "length", _x("static_deflection")),
            _SOURCE,
        ],
    ),
    "torsional": (
        "rotor on torsional springs",
        [_NAME, ("κ", "torsional stiffness", _keq), ("J", "moment of inertia", _system("mass")), *_TAIL, _SOURCE],
    ),
    "pendulum": (
        "simple pendulum",
        [
            _NAME,
            ("l", "length", _system("length")),
            ("g", "acceleration", _system("gravity")),
            *_TAIL,
            *_SWING,
            _SOURCE,
        ],
    ),
    "compound": (
        "compound pendulum",
        [
            _NAME,
            ("m", "mass", _system("mass")),
            ("r", "length", _system("pivot_to_cm")),
            ("J pivot", "moment of inertia", _x("inertia_pivot")),
            ("l cp", "length", _x("center_of_percussion")),
            ("k gyr", "length", _x("radius_of_gyration")),
            *_TAIL,
            *_SWING,
            _SOURCE,
        ],
    ),
    "energy": ("energy method, the coordinate a length", _energy_columns("length", "stiffness", ("m_eq", "mass"))),
    "energy-angle": (
        "energy method, the coordinate an angle",
        _energy_columns("angle", "torsional stiffness", ("J_eq", "moment of inertia")),
    ),
}


def _d(attr: str) -> Callable[[Result], Any]:
    return lambda r: getattr(r.damping, attr)


def _damping_columns(kind: str) -> list[Column]:
    c = "torsional damping coefficient" if kind == "torsional" else "damping coefficient"
    return [
        _NAME,
        ("c", c, _d("c")),
        ("ζ", None, _d("ratio")),
        ("regime", None, _d("regime")),
        ("c crit", c, _d("critical")),
        *DAMPING,
    ]


DAMPING: list[Column] = [
    ("β (1/s)", None, _d("decay_rate")),
    ("ω_d", "angular velocity", _d("damped_omega")),
    ("f_d", "frequency", _d("damped_frequency")),
    ("T_d", "time", _d("damped_period")),
    ("log dec", None, _d("log_decrement")),
    ("Q", None, _d("quality_factor")),
]


def _motion_text(units: Any) -> Callable[[Result], str]:
    """The free motion's formula, its amplitude (or constants) in the output's units; ω,
    β and φ in rad/s, 1/s and rad, so that the argument of the cosine is in radians."""

    def text(r: Result) -> str:
        m = r.motion
        assert m is not None
        unit, factor = _in("length" if _family(r) == "translational" else "angle", units)
        x = "x" if _family(r) == "translational" else "θ"
        if r.kind == "energy":  # about the equilibrium q₀
            from .energy import shown_name

            x = shown_name(r.system.coordinate) + (" − q₀" if r.extra["equilibrium"] else "")

        def q(value: float) -> str:
            return f"{_num(value * factor)} {unit}"

        if m.regime == "undamped":
            return f"{x} = {q(m.amplitude)}·cos({_num(m.omega)}·t − {_num(m.phase)})"  # type: ignore[arg-type]
        if m.regime == "underdamped":
            return (
                f"{x} = {q(m.amplitude)}·e^(−{_num(m.decay_rate)}·t)·"  # type: ignore[arg-type]
                f"cos({_num(m.damped_omega)}·t − {_num(m.phase)})"  # type: ignore[arg-type]
            )
        c = m.constants
        assert c is not None
        if m.regime == "critically damped":
            return f"{x} = ({q(c['C1'])} + {q(c['C2'])}/s·t)·e^(−{_num(m.decay_rate)}·t)"
        second = f"{'−' if c['C2'] < 0 else '+'} {q(abs(c['C2']))}"
        return f"{x} = {q(c['C1'])}·e^(−{_num(-c['s1'])}·t) {second}·e^(−{_num(-c['s2'])}·t)"

    return text


def _motion_columns(rotational: bool, units: Any) -> list[Column]:
    x0, v0 = ("θ0", "θ'0") if rotational else ("x0", "v0")
    dims = ("angle", "angular velocity") if rotational else ("length", "velocity")
    # The kinematics (ωA, ω²A) in the coordinate's unit over the time's, as JSON and response have them.
    time, ft = _in("time", units)
    coordinate, fx = _in(dims[0], units)
    v, a = ("θ' amp", "θ'' amp") if rotational else ("v amp", "a amp")
    return [
        _NAME,
        (x0, dims[0], lambda r: r.motion.x0 + (r.extra["equilibrium"] if r.kind == "energy" else 0.0)),
        (v0, dims[1], lambda r: r.motion.v0),
        (f"{v} ({coordinate}/{time})", None, _scaled("velocity_amplitude", fx / ft)),
        (f"{a} ({coordinate}/{time}²)", None, _scaled("acceleration_amplitude", fx / ft / ft)),
        ("E", "energy", lambda r: r.motion.total_energy),
        ("motion (t in s)", None, _motion_text(units)),
    ]


def _scaled(attr: str, factor: float) -> Callable[[Result], float | None]:
    """A figure of the free motion, times ``factor`` (None where the motion has none)."""

    def cell(r: Result) -> float | None:
        value = getattr(r.motion, attr)
        return None if value is None else value * factor

    return cell


Section = tuple[str | None, tuple[str, ...], list[list[str]]]


def _section(title: str | None, columns: list[Column], results: list[Result], units: Any = None) -> Section:
    si = {name: d.si for name, d in DIMENSIONS.items()}
    headers_all: list[str] = []
    factors: list[float | None] = []
    for label, dimension, _ in columns:
        if dimension is None:
            headers_all.append(label)
            factors.append(None)
            continue
        unit = units.unit(dimension) if units is not None else si[dimension]
        headers_all.append(f"{label} ({unit_label(unit)})")
        factors.append(units.factor(dimension) if units is not None else 1.0)
    cells = []
    for r in results:
        row: list[str | None] = []
        for (_, _dimension, cell), factor in zip(columns, factors, strict=True):
            value = cell(r)
            if value is None:
                row.append(None)
            elif isinstance(value, float | int) and not isinstance(value, bool):
                row.append(_num(value * (factor or 1.0)))
            else:
                row.append(str(value))
        cells.append(row)
    keep = [i for i in range(len(columns)) if any(row[i] is not None for row in cells)]
    headers = tuple(headers_all[i] for i in keep)
    return title, headers, [["" if row[i] is None else str(row[i]) for i in keep] for row in cells]


def _summaries(results: list[Result], units: Any = None) -> list[Section]:
    """The summary of each kind present, then damping and motion where systems have them."""
    sections = []
    kinds = dict.fromkeys(_table_kind(r) for r in results)
    for kind in kinds:
        title, columns = SUMMARIES[kind]
        group = [r for r in results if _table_kind(r) == kind]
        sections.append(_section(title if len(kinds) > 1 else None, columns, group, units))
    for kind in dict.fromkeys(_family(r) for r in results):
        damped = [r for r in results if r.damping is not None and _family(r) == kind]
        if damped:
            title = "damping" if kind != "torsional" else "damping (rotors)"
            sections.append(_section(title, _damping_columns(kind), damped, units))
    for rotational, title in ((False, "free motion from x0, v0"), (True, "free motion from θ0, θ'0")):
        moving = [r for r in results if r.motion is not None and (_family(r) != "translational") == rotational]
        if moving:
            sections.append(_section(title, _motion_columns(rotational, units), moving, units))
    return sections


def _step_rows(r: Result, max_steps: int | None, units: Any = None) -> tuple[list[list[str]], list[str]]:
    """The rows of a system's steps table, and the notes printed under it."""
    if r.reduction is None:
        lines: list[str] = []
        if r.kind == "energy":  # its equations of motion, as the course writes them
            for what, key in (("linearised", "equation"), ("nonlinear", "nonlinear_equation")):
                text = r.extra.get(key)
                lines.append(f"{what}: {text if text is not None else '(too long to write out)'}")
        return [], [*lines, *(note_text(n, units) for n in r.notes)]
    unit, factor = _stiffness(r, units)
    steps = r.reduction.steps
    shown = steps if max_steps is None else steps[:max_steps]
    rows = [
        [
            str(i),
            s.rule,
            ", ".join(s.springs),
            s.result if s.result is not None else ("(joined)" if s.rule == "rigid" else "(dropped)"),
            "rigid" if s.k is None else _num(s.k * factor),
        ]
        for i, s in enumerate(shown, 1)
    ]
    notes = []
    if len(shown) < len(steps):
        notes.append(f"… {len(steps) - len(shown)} more steps (--all-steps shows them; --format json lists them)")
    if not steps:
        notes.append(f"one spring joins the mass to the ground: keq = {_num(r.reduction.keq * factor)} {unit}")
    if r.reduction.unused:
        notes.append(f"unused (carry no load): {', '.join(r.reduction.unused)}")
    notes += part_lines(r.system, r.kind, units)
    if r.formula is not None:
        notes.append(f"keq = {r.formula.text}" if r.formula.text else str(r.formula.note))
        notes += [f"{name} = {text}" for name, text in r.formula.parts]
    if r.damping is not None and r.damping.steps:
        rules = "; ".join(f"{s.rule} {', '.join(s.springs)} → {s.result or '(dropped)'}" for s in r.damping.steps)
        damping = "torsional damping coefficient" if r.kind == "torsional" else "damping coefficient"
        notes.append(f"dampers: {rules}; c = {quantity_text(r.damping.c, damping, units)}")
    return rows, [*notes, *(note_text(n, units) for n in r.notes)]


def part_lines(system: Any, kind: str, units: Any = None) -> list[str]:
    """Where each spring given as a part (or at an angle) got its k, in ``units``:
    ``k1 = 6453.45 N/m: a coil, G·d⁴/(8·D³·n) with G = 7.93e+10 Pa, …``."""
    from .parts import DIMENSIONS, SYMBOLS, TEXT

    stiffness = stiffness_of(kind)
    lines = []
    for p in getattr(system, "parts", ()):
        line = f"{p.spring} = {quantity_text(p.k, stiffness, units)}"
        if p.part is not None:
            fields = dict(p.fields)
            support = str(fields.get("support", ""))
            what = f"a {support} beam" if p.part == "beam" else f"a {p.part}"
            shown: list[str] = []
            section: list[str] = []  # a beam's section and its fields, shown beside its I
            for key, value in p.fields:
                if key == "section":
                    section.append(f"a {value}")
                elif key != "support":
                    text = f"{SYMBOLS.get(key, key)} = {quantity_text(float(value), DIMENSIONS[key], units)}"
                    (section if section and key not in ("length", "at") else shown).append(text)
            if section:  # (I comes just before its section)
                i = [t.startswith("I = ") for t in shown].index(True)
                shown[i] += f" ({', '.join(section)})"
            line += f": {what}, {TEXT[support or p.part]} with {', '.join(shown)}"
        if p.angle is not None:
            along = quantity_text(p.k_along_motion, stiffness, units)
            line += f"; at {quantity_text(p.angle, 'angle', units)} to the motion, {along} along it"
        lines.append(line)
    return lines


def _load_units(r: Result, units: Any) -> dict[str, tuple[str, float]]:
    rotational = r.kind != "translational"
    return {
        "k": _stiffness(r, units),
        "x": _in("angle" if rotational else "length", units),
        "F": _in("torque" if rotational else "force", units),
        "E": _in("energy", units),
    }


def _loads_headers(r: Result, units: Any = None) -> tuple[str, ...]:
    u = {key: unit for key, (unit, _) in _load_units(r, units).items()}
    return (
        "spring",
        "between",
        f"k ({u['k']})",
        f"deflection ({u['x']})",
        f"force ({u['F']})",
        f"energy ({u['E']})",
        "share",
    )


def _sensitivity_unit(r: Result, units: Any) -> tuple[str, float]:
    if units is None:
        return f"Hz per {_stiffness(r, None)[0]}", 1.0
    unit, factor = units.sensitivity(r.kind)
    return unit_label(unit).replace("/(", " per ").rstrip(")"), factor


def _sensitivity_headers(r: Result, units: Any = None) -> tuple[str, ...]:
    return ("rank", "spring", f"∂f/∂k ({_sensitivity_unit(r, units)[0]})", "share of energy")


_LEFT.update({"spring", "between"})


def _load_rows(r: Result, units: Any = None) -> list[list[str]]:
    f = {key: factor for key, (_, factor) in _load_units(r, units).items()}
    made = {p.spring: p.part for p in getattr(r.system, "parts", ()) if p.part is not None}
    return [
        [
            f"{s.name} ({made[s.name]})" if s.name in made else s.name,
            " → ".join(s.between),
            "rigid" if s.force is None else _num(s.k * f["k"]),
            _num(s.deflection * f["x"]),
            "—" if s.force is None else _num(s.force * f["F"]),
            _num(s.energy * f["E"]),
            f"{100 * s.energy_share:.1f}%",
        ]
        for s in r.loads.springs
    ]


def _sensitivity_rows(r: Result, units: Any = None) -> list[list[str]]:
    share = {s.name: s.energy_share for s in r.loads.springs}
    factor = _sensitivity_unit(r, units)[1]
    return [
        [str(i), name, _num(value * factor), f"{100 * share[name]:.1f}%"]
        for i, (name, value) in enumerate(r.loads.ranked(), 1)
    ]


def _steady_table(
    name: str, state: dict[str, Any] | None, kind: str, units: Any
) -> list[tuple[str, tuple[str, ...], list[list[str]]]]:
    """The steady state under the excitation, as a table: each node's amplitude and phase,
    and in the title what the supports take (SI ``state``, shown in ``units``)."""
    if not state:
        return []
    f_unit, f_scale = _in("frequency", units)
    at = f"{_num(state['frequency'] * f_scale)} {f_unit}"
    if state.get("resonance"):
        return [(f"{name}: driven at {at}, a natural frequency, undamped: no steady state", (), [])]
    rotational = kind == "torsional"
    x_unit, x_scale = _in("angle" if rotational else "length", units)
    p_unit, p_scale = _in("angle", units)
    F_unit, F_scale = _in("torque" if rotational else "force", units)
    T = state["transmissibility"]
    rows = []
    for node, amplitude in state["amplitude"].items():
        row = [node, _num(amplitude * x_scale), _num(state["phase"][node] * p_scale)]
        if isinstance(T, dict):
            row += [_num(T[node]), f"{100 * state['isolation'][node]:.2f}%"]
        rows.append(row)
    headers: tuple[str, ...] = ("node", f"amplitude ({x_unit})", f"phase lag ({p_unit})")
    passed = state["transmitted_torque" if rotational else "transmitted_force"]
    passed = f"the supports take {_num(passed * F_scale)} {F_unit}"
    if isinstance(T, dict):
        headers += ("transmissibility", "isolation")
    else:
        passed += f": T = {_num(T)}, isolation {100 * state['isolation']:.2f}%"
        if "amplification" in state:
            passed += f", amplification X·k/F = {_num(state['amplification'])}"
    what = "a force" if state["excitation"] == "force" else "moving supports"
    return [(f"{name}: steady state under {what} at {at} ({passed})", headers, rows)]


def _extra_tables(r: Result, units: Any = None) -> list[tuple[str, tuple[str, ...], list[list[str]]]]:
    """The loads, sensitivity and steady-state tables a result carries: (title, headers, rows)."""
    steady = _steady_table(r.name, r.extra.get("steady_state"), r.kind, units)
    if r.loads is None:
        return steady
    tables: list[tuple[str, tuple[str, ...], list[list[str]]]] = []
    if not r.sensitivity_only:
        u = _load_units(r, units)
        force = (
            f"{_num(r.loads.force * u['F'][1])} {u['F'][0]} at the mass; "
            f"it moves {_num(r.loads.displacement * u['x'][1])} {u['x'][0]}"
        )
        tables.append((f"{r.name}: static loads ({force})", _loads_headers(r, units), _load_rows(r, units)))
    title = f"{r.name}: springs by influence on f (stiffen the first to raise f most)"
    tables.append((title, _sensitivity_headers(r, units), _sensitivity_rows(r, units)))
    return tables + steady


def _plain(out: IO[str], headers: tuple[str, ...], rows: list[list[str]], left: set[str] | None = None) -> None:
    """Columns aligned with spaces: no colour, no box, one line a row."""
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(headers)]
    lefts = _LEFT if left is None else _LEFT | left

    def line(cells: Iterable[str]) -> str:
        parts = [c.ljust(w) if h in lefts else c.rjust(w) for c, w, h in zip(cells, widths, headers, strict=True)]
        return "  ".join(parts).rstrip()

    out.write(line(headers) + "\n")
    for row in rows:
        out.write(line(row) + "\n")


def _draw_results(
    outcomes: list[Outcome], out: IO[str], terminal: bool, max_steps: int | None = DEFAULT_MAX_STEPS, units: Any = None
) -> None:
    """A table of the solved systems, then each one's reduction steps.

    On a terminal the tables are drawn by rich, with colour; elsewhere (``terminal=False``)
    they are plain aligned text. ``max_steps=None`` shows every step. Failed systems are
    a table of their own, with their errors (which the CLI also tells on stderr).
    """
    results = [o for o in outcomes if isinstance(o, Result)]
    several = [o for o in outcomes if isinstance(o, ModalResult)]
    failed = [o for o in outcomes if isinstance(o, Failure)]
    if not results and not several and not failed:
        return
    sections = _summaries(results, units) if results else []
    if failed:
        rows = [[f.name or "", f.source, str(f.error)] for f in failed]
        sections.append(("failed" if results else None, ("name", "source", "error"), rows))
    if several:  # each one's modes, after the one-mass systems' table and before the failed
        at = len(sections) - (1 if failed else 0)
        sections[at:at] = _modal_sections(several, units)
    if terminal:
        _rich_tables(out, results, max_steps, units, sections)
        return
    _print_sections(out, sections, terminal=False)
    for r in results:
        rows, notes = _step_rows(r, max_steps, units)
        if not rows and not notes:
            continue
        out.write(f"\n{r.name}: reduction to keq\n" if rows else f"\n{r.name}\n")
        if rows:
            _plain(out, _steps_headers(r, units), rows)
        for note in notes:
            out.write(f"  {note}\n")
        for title, headers, extra in _extra_tables(r, units):
            out.write(f"\n{title}\n")
            if headers:
                _plain(out, headers, extra)


def _console(out: IO[str]) -> Any:
    """A rich console on ``out``, drawn as on a terminal. Colour follows NO_COLOR and
    FORCE_COLOR (rich reads them); the width is the terminal's, or COLUMNS."""
    from rich.console import Console

    return Console(file=out, force_terminal=True, highlight=False, markup=False, emoji=False)


def _print_table(
    console: Any, title: str | None, headers: tuple[str, ...], rows: list[list[str]], left: set[str] | None = None
) -> None:
    """A table, every cell as literal text (a name such as ``[red]x[/red]`` is printed as
    written, never read as markup). Where it would not fit the console's width, so that
    numbers would be cut or columns dropped, each row is a block of ``header: value``
    lines instead."""
    from rich import box
    from rich.table import Table
    from rich.text import Text

    lefts = _LEFT | (left or set())
    t = Table(box=box.SIMPLE_HEAD, title=Text(title) if title else None, header_style="bold cyan", title_style="bold")
    for h in headers:
        t.add_column(
            Text(h), justify="left" if h in lefts else "right", no_wrap=h not in ("springs", "source", "error")
        )
    folds = [h in ("springs", "source", "error") for h in headers]
    for row in rows:
        t.add_row(*(Text(cell, overflow="fold") if fold else Text(cell) for cell, fold in zip(row, folds, strict=True)))
    # The least width it takes with its text columns (names of springs, sources, errors)
    # wrapped and every number whole: past the console's, blocks instead.
    least = console.measure(t, options=console.options.update_width(1 << 16)).minimum
    if least <= console.width or not rows:
        console.print(t)
        return
    if title:
        console.print(Text(title, style="bold"))
    width = max(len(h) for h in headers)
    for row in rows:
        for h, cell in zip(headers, row, strict=True):
            if cell:
                console.print(Text.assemble((f"  {h.ljust(width)}  ", "cyan"), cell), overflow="fold")
        console.print()


def _rich_tables(
    out: IO[str], results: list[Result], max_steps: int | None, units: Any = None, sections: list[Section] | None = None
) -> None:
    from rich.text import Text

    console = _console(out)
    for title, headers, rows in _summaries(results, units) if sections is None else sections:
        if not headers:  # a line of text: a note under the table before
            console.print(Text(title or "", style="dim"))
            continue
        _print_table(console, title or "springnet", headers, rows)
    for r in results[:TERMINAL_STEP_TABLES]:
        rows, notes = _step_rows(r, max_steps, units)
        if not rows and not notes:
            continue
        if rows:
            _print_table(console, f"{r.name}: reduction to keq", _steps_headers(r, units), rows)
        else:
            console.print(Text(r.name, style="bold"))
        for note in notes:
            console.print(Text(f"  {note}", style="dim"))
        for title, headers, extra in _extra_tables(r, units):
            if headers:
                _print_table(console, title, headers, extra)
            else:
                console.print(Text(title, style="bold"))
        console.print()
    if len(results) > TERMINAL_STEP_TABLES:
        more = len(results) - TERMINAL_STEP_TABLES
        console.print(f"… the steps of {more} more systems: --format json lists them, or pipe the table", style="dim")


# Solve's results.


def render(
    outcomes: Iterable[Outcome],
    out: IO[str],
    fmt: str,
    *,
    terminal: bool = False,
    max_steps: int | None = DEFAULT_MAX_STEPS,
    units: Any = None,
    matrices: bool = False,
    each: bool = True,
) -> Iterator[Outcome]:
    """Write ``outcomes`` to ``out`` in format ``fmt``, passing each one on as it is written.

    ``units`` (a :class:`springnet.units.OutputUnits`) converts what is written; without
    it, everything is in SI. A result that cannot be written in them is passed on as a
    failure. ``matrices``: several-mass results carry their K, M and C (JSON formats).
    JSON, NDJSON and CSV flush ``out`` after each result, or with ``each=False`` only at
    the end (the caller flushes it when it waits for input: see :func:`write_json`).
    """
    if fmt == "table":
        checked = outcomes if _si(units) else (writable(o, units) for o in outcomes)
        return write_table(checked, out, lambda held: _draw_results(held, out, terminal, max_steps, units))
    if fmt == "csv":
        return write_csv(_records(outcomes, fmt, units), out, _csv_header(units), each=each)
    return JSON_WRITERS[fmt](_records(outcomes, fmt, units, matrices), out, each=each)


# The modes of several-mass systems (and the one mode of a one-mass system).

MODE_COLUMNS = (
    "name",
    "source",
    "mode",
    "omega",
    "frequency",
    "period",
    "damping_ratio",
    "participation",
    "effective_mass",
    "effective_mass_share",
)


def render_modes(
    outcomes: Iterable[Outcome],
    out: IO[str],
    fmt: str,
    *,
    terminal: bool = False,
    units: Any = None,
    matrices: bool = False,
) -> Iterator[Outcome]:
    """Each system's modes: CSV a row a mode (:data:`MODE_COLUMNS`), JSON and NDJSON the
    result objects (``modes`` listing them), the table a table of modes a system."""
    if fmt == "table":
        checked = outcomes if _si(units) else (writable(o, units) for o in outcomes)
        return write_table(checked, out, lambda held: _draw_modes(held, out, terminal, units))
    if fmt == "csv":
        header = MODE_COLUMNS if _si(units) else [units.csv_header(c) for c in MODE_COLUMNS]
        return write_csv(_mode_records(outcomes, units), out, header)
    return JSON_WRITERS[fmt](_moded(_records(outcomes, fmt, units, matrices)), out)


def _moded(records: Iterable[tuple[Outcome, Any]]) -> Iterator[tuple[Outcome, Any]]:
    """Records whose objects list their modes: a one-mass result its one mode."""
    for outcome, obj in records:
        if isinstance(outcome, Result) and "modes" not in obj:
            # (none about an unstable equilibrium of an energy system: it has no ω)
            obj = {**obj, "modes": [single_mode(obj, outcome)] if obj["omega"] is not None else []}
        yield outcome, obj


def single_mode(obj: dict[str, Any], result: Result) -> dict[str, Any]:
    """The one mode of a one-mass result's object: it moves alone, with all its mass."""
    inertia = obj.get("inertia", obj.get("mass"))
    node = getattr(result.system, "mass_node", None) or getattr(result.system, "coordinate", None)
    mode: dict[str, Any] = {
        "mode": 1,
        "omega": obj["omega"],
        "frequency": obj["frequency"],
        "period": obj["period"],
        "shape": {node: 1.0} if node is not None else {},
        "participation": 1.0,
        "effective_mass": inertia,
        "effective_mass_share": 1.0,
    }
    if "damping_ratio" in obj:
        mode["damping_ratio"] = obj["damping_ratio"]
        mode["damped_omega"] = obj.get("damped_omega")
    return mode


def _mode_records(outcomes: Iterable[Outcome], units: Any) -> Iterator[tuple[Outcome, CSVRecord]]:
    for outcome, obj in _moded(_records(outcomes, "json", units)):
        if isinstance(outcome, Failure):
            yield outcome, ()
            continue
        rows = [
            [obj["name"], obj["source"], *("" if m.get(c) is None else m[c] for c in MODE_COLUMNS[2:])]
            for m in obj["modes"]
        ]
        yield outcome, rows


def _mode_table(obj: dict[str, Any], units: Any) -> tuple[tuple[str, ...], list[list[str]]]:
    """A system's modes as table rows, its quantities as ``obj`` has them (in ``units``)."""
    modes = obj["modes"]
    rotational = obj.get("kind") == "torsional" or "inertia" in obj  # (an energy system's in an angle too)
    w, f, t = (_in(d, units)[0] for d in ("angular velocity", "frequency", "time"))
    mass_unit = _in("moment of inertia" if rotational else "mass", units)[0]
    damped = any(m.get("damping_ratio") is not None for m in modes)
    nodes = list(modes[0]["shape"]) if modes else []
    shapes = nodes if len(nodes) <= SHAPE_COLUMNS else []
    headers = (
        "mode",
        f"f ({f})",
        f"ω ({w})",
        f"T ({t})",
        *(("ζ", f"ω_d ({w})") if damped else ()),
        "participation",
        f"effective {'inertia' if rotational else 'mass'} ({mass_unit})",
        "share",
        *(f"φ {n}" for n in shapes),
        "",
    )
    rows = []
    for m in modes:
        flags = [*(["rigid-body"] if m.get("rigid_body") else []), *(["repeated"] if m.get("repeated") else [])]
        rows.append(
            [
                str(m["mode"]),
                _num(m["frequency"]),
                _num(m["omega"]),
                _num(m["period"]) if m["period"] is not None else "∞",
                *(
                    (
                        _num(m["damping_ratio"]) if m.get("damping_ratio") is not None else "",
                        _num(m["damped_omega"]) if m.get("damped_omega") is not None else "",
                    )
                    if damped
                    else ()
                ),
                _num(m["participation"]),
                _num(m["effective_mass"]),
                f"{100 * m['effective_mass_share']:.2f}%",
                *(_num(m["shape"][n]) for n in shapes),
                ", ".join(flags),
            ]
        )
    return headers, rows


#: A table of modes shows each node's shape value for systems of at most this many masses.
SHAPE_COLUMNS = 6


def _modal_sections(outcomes: Sequence[Outcome], units: Any) -> list[Section]:
    """A section a system: its modes (with its fundamental, method and notes in the title)."""
    sections: list[Section] = []
    for outcome, obj in _moded(_records(outcomes, "json", units)):
        if isinstance(outcome, Failure):
            continue
        count = len(obj["modes"][0]["shape"]) if obj["modes"] else 0
        masses = f"{len(outcome.system.masses)} masses" if isinstance(outcome, ModalResult) else "1 mass"
        if obj["frequency"] is None:  # an energy system about an unstable equilibrium
            sections.append((f"{outcome.name}: no mode: the equilibrium is unstable", (), []))
            continue
        title = f"{outcome.name}: {masses}, f₁ = {_num(obj['frequency'])} {_in('frequency', units)[0]}"
        if isinstance(outcome, ModalResult):
            title += f" ({obj['method']}; damping {obj['damping_method']})"
        headers, rows = _mode_table(obj, units)
        sections.append((title, headers, rows))
        for note in obj.get("notes", ()):
            sections.append((f"  note: {note}", (), []))
        if isinstance(outcome, ModalResult):
            sections += [(f"  {line}", (), []) for line in part_lines(outcome.system, outcome.kind, units)]
        if count > SHAPE_COLUMNS:
            sections.append((f"  the shapes of {count} masses: --format json, or plot --modes", (), []))
        if isinstance(outcome, ModalResult):
            sections += _steady_table(outcome.name, outcome.steady_state, outcome.kind, units)
    return sections


def _draw_modes(outcomes: list[Outcome], out: IO[str], terminal: bool, units: Any = None) -> None:
    """A table of modes for each system, then the failed ones."""
    sections = _modal_sections(outcomes, units)
    failed = [o for o in outcomes if isinstance(o, Failure)]
    if failed:
        sections.append(
            ("failed", ("name", "source", "error"), [[f.name or "", f.source, str(f.error)] for f in failed])
        )
    _print_sections(out, sections, terminal)


def _print_sections(out: IO[str], sections: list[Section], terminal: bool) -> None:
    """Sections as rich tables on a terminal, else as plain aligned text; a section with no
    columns is a line of text."""
    console = _console(out) if terminal else None
    for i, (title, headers, rows) in enumerate(sections):
        if not headers:
            if console is not None:
                from rich.text import Text

                console.print(Text(title or "", style="dim"))
            else:
                out.write(f"{title}\n")
            continue
        if console is not None:
            _print_table(console, title, headers, rows)
            continue
        if i:
            out.write("\n")
        if title:
            out.write(f"{title}\n")
        _plain(out, headers, rows)


def _records(
    outcomes: Iterable[Outcome], fmt: str, units: Any, matrices: bool = False
) -> Iterator[tuple[Outcome, Any]]:
    """Each outcome (its failure, where it cannot be written in ``units``) and what ``fmt``
    writes of it: its object, or its CSV row."""
    csv_row = fmt == "csv"
    steps = not csv_row or not _si(units)  # the steps are checked in the units, if not written
    for outcome in outcomes:
        written, obj = _written(outcome, units, steps=steps, matrices=matrices)
        yield written, ((_csv_row(obj),) if csv_row else obj)
        del outcome, written, obj  # not held while the next system is read


def _written(
    outcome: Outcome, units: Any, *, steps: bool = True, matrices: bool = False
) -> tuple[Outcome, dict[str, Any]]:
    """``outcome`` and its object, its quantities in ``units`` (converted once); or, when one
    of them overflows there, its failure and the failure's object. ``matrices``: a
    several-mass result's K, M and C too."""
    encoded = _steps_json(outcome) if steps and _si(units) else None
    obj = (
        outcome.to_dict(steps=steps, matrices=matrices, shape=_shapes_json(outcome) if _si(units) else None)
        if isinstance(outcome, ModalResult)
        else outcome.to_dict(steps=steps and encoded is None)
    )
    if encoded is not None:  # the steps' JSON as the engine writes it, in their place (before unused)
        keys = list(obj)
        at = keys.index("unused")
        obj = {
            **{k: obj[k] for k in keys[:at]},
            "steps": orjson.Fragment(encoded()),
            **{k: obj[k] for k in keys[at:]},
        }
    if _si(units) or isinstance(outcome, Failure):
        return outcome, obj
    converted = units.convert(obj, _family(outcome))
    problem = units.unrepresentable(obj, _family(outcome)) if _overflows(obj, converted) else None
    if problem is not None:  # (the number and its unit, found converting again: only here)
        from .errors import UnsolvableError

        system = outcome.system
        line = system.line if system.line is not None else system.locate() if system.locate is not None else None
        failure = Failure(outcome.name, outcome.source, UnsolvableError(problem, file=system.file, line=line))
        return failure, failure.to_dict()
    if outcome.notes:
        converted["notes"] = [note_text(n, units) for n in outcome.notes]
    return outcome, converted


#: Mode shapes over this many nodes are written as JSON from their arrays.
SHAPE_JSON_MIN = 1000


def _shapes_json(outcome: ModalResult) -> Callable[[Any], Any] | None:
    """What writes a large system's mode shapes as JSON (``{"node": value, …}``), the
    object orjson writes of the dict of each: one dict, its keys the nodes, made once a
    result and given each mode's values in turn (10^6 keys inserted once, not once a
    mode), each shape written as it comes."""
    nodes = outcome.modes.nodes
    if len(nodes) < SHAPE_JSON_MIN:
        return None
    import numpy as np

    held = dict.fromkeys(nodes)

    def shape(values: Any) -> Any:
        held.update(zip(nodes, (np.asarray(values, dtype=float) + 0.0).tolist(), strict=True))  # no -0.0
        return orjson.Fragment(orjson.dumps(held))

    return shape


def _steps_json(outcome: Outcome) -> Callable[[], bytes] | None:
    """What writes a result's steps as JSON from the array engine's arrays, if it has them."""
    reduction = outcome.reduction if isinstance(outcome, Result) else None
    return getattr(reduction.steps, "json_bytes", None) if reduction is not None else None


def _overflows(before: Any, after: Any) -> bool:
    """Whether a finite number of ``before`` (an object in SI) is not finite in ``after``
    (the same in the output units): beyond the range of floats there."""
    if isinstance(before, float):
        return isinstance(after, float) and math.isfinite(before) and not math.isfinite(after)
    if isinstance(before, dict):
        return isinstance(after, dict) and any(_overflows(v, after.get(k)) for k, v in before.items())
    if isinstance(before, list):
        return isinstance(after, list) and any(map(_overflows, before, after))
    return False


def writable(outcome: Outcome, units: Any) -> Outcome:
    """``outcome``, or its failure when a number of it overflows in the output units."""
    return outcome if _si(units) else _written(outcome, units)[0]


def _csv_header(units: Any) -> Sequence[str]:
    """Solve's CSV columns; with output units, each numeric one with its unit: ``keq[lbf/in]``."""
    return CSV_COLUMNS if _si(units) else [units.csv_header(c) for c in CSV_COLUMNS]


def _csv_row(obj: dict[str, Any]) -> list[Any]:
    """A result's CSV row; a failed system has only name, source and error."""
    return ["" if obj.get(c) is None else obj[c] for c in CSV_COLUMNS]


def diagnostics(outcome: Outcome) -> tuple[str, ...]:
    """The lines standard error gets for ``outcome``: its error, or its warnings."""
    if isinstance(outcome, Failure):
        return (str(outcome.error),)
    if not outcome.warnings:
        return ()
    system = outcome.system
    line = system.line if system.line is not None else system.locate() if system.locate is not None else None
    where = f"{system.file}:{line}" if system.file is not None and line is not None else system.file or outcome.source
    name = outcome.name if len(outcome.name) <= 60 else outcome.name[:59] + "…"
    return tuple(f"{where}: warning: {name}: {w}" for w in outcome.warnings)


#: What a rendered outcome carries besides its text: its lines for stderr, and whether it failed.
Rendered = tuple[str, tuple[str, ...], bool]


def rendered(outcome: Outcome, fmt: str, units: Any = None) -> Rendered:
    """``outcome`` as its JSON object (json, ndjson) or CSV row (csv), without a newline, as
    :func:`render` writes it, with its diagnostics and verdict: what a worker process sends."""
    outcome, obj = _written(outcome, units, steps=fmt != "csv" or not _si(units))
    if fmt == "csv":
        buffer = io.StringIO()
        # A real line terminator, so that a field with a line break in it is quoted as
        # write_csv quotes it; the writer adds the newline back.
        csv.writer(buffer, lineterminator="\n").writerow(_csv_row(obj))
        text = buffer.getvalue()[:-1]
    else:
        text = _dumps(obj)
    return text, diagnostics(outcome), not outcome.ok


def write_rendered(items: Iterable[Rendered], out: IO[str], fmt: str, units: Any = None) -> Iterator[Rendered]:
    """Outcomes already rendered by :func:`rendered`, written by ``fmt``'s writer; passes
    each one on as it is written."""
    records = ((item, item[0]) for item in items)
    if fmt == "csv":
        return write_csv(records, out, _csv_header(units))
    return JSON_WRITERS[fmt](records, out)


# Response's trajectories.

RESPONSE_COLUMNS = ("name", "node", "t", "x", "v", "a")


def _response_units(kind: str, units: Any) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """The units of t, x, v and a of a trajectory, and the factors from SI to them."""
    time, ft = _in("time", units)
    coordinate, fx = _in("length" if kind == "translational" else "angle", units)
    return (time, coordinate, f"{coordinate}/{time}", f"{coordinate}/{time}²"), (ft, fx, fx / ft, fx / ft / ft)


def _trajectory_in(item: Any, units: Any) -> Any:
    """A trajectory with its samples in the output units (itself when there are none)."""
    if _si(units):
        return item
    from dataclasses import replace

    _, (ft, fx, fv, fa) = _response_units(item.kind, units)
    return replace(item, t=item.t * ft, x=item.x * fx, v=item.v * fv, a=item.a * fa)


def write_response(
    items: Iterable[Any], out: IO[str], fmt: str, *, terminal: bool = False, units: Any = None
) -> Iterator[Any]:
    """Trajectories (or failures, passed on untouched) as CSV, JSON, NDJSON or tables.

    CSV has the columns ``name,node,t,x,v,a``, one row a sample of a node (a system of
    several masses gives each node's samples in turn; a pendulum's node is empty); JSON a list of
    ``{name, source, motion, t, x, v, a}`` with arrays (``motion`` says how the motion was
    found: closed form, or integrated); the table, a table of samples per system, its
    title saying the same.
    """
    if fmt == "table":
        return write_table(items, out, lambda held: _draw_response(held, out, terminal, units), each=True)
    if fmt == "csv":
        return write_csv(((item, _samples(item, units)) for item in items), out, _response_header(units))
    return JSON_WRITERS[fmt](((item, _trajectory_object(item, units)) for item in items), out)


def _response_header(units: Any) -> Sequence[str]:
    if _si(units):
        return RESPONSE_COLUMNS
    straight, _ = _response_units("translational", units)
    turning, _ = _response_units("torsional", units)
    return [
        "name",
        "node",
        *(
            f"{c}[{a}]" if a == b else f"{c}[{a}; rotational {b}]"
            for c, a, b in zip(RESPONSE_COLUMNS[2:], straight, turning, strict=True)
        ),
    ]


def _samples(item: Any, units: Any) -> CSVRecord:
    """A trajectory's CSV rows, one a sample (a failure has none)."""
    if isinstance(item, Failure):
        return ()
    item = _trajectory_in(item, units)
    name = item.name
    times = item.t.tolist()
    if item.x.ndim == 1:
        node = item.nodes[0] if item.nodes else ""
        return (
            (name, node, t, x, v, a)
            for t, x, v, a in zip(times, item.x.tolist(), item.v.tolist(), item.a.tolist(), strict=True)
        )
    return (
        (name, node, t, x, v, a)
        for j, node in enumerate(item.nodes)
        for t, x, v, a in zip(times, item.x[:, j].tolist(), item.v[:, j].tolist(), item.a[:, j].tolist(), strict=True)
    )


def _trajectory_object(item: Any, units: Any) -> dict[str, Any]:
    """A trajectory's JSON object, its samples as arrays, with a ``units`` map where output
    units were asked for (or a failure's object)."""
    if isinstance(item, Failure):
        return item.to_dict()
    obj: dict[str, Any] = _trajectory_in(item, units).to_dict()
    if not _si(units):
        obj["units"] = dict(zip(RESPONSE_COLUMNS[2:], _response_units(item.kind, units)[0], strict=True))
    return obj


def _draw_response(items: list[Any], out: IO[str], terminal: bool, units: Any = None) -> None:
    """A table of each trajectory's samples (failures have none)."""
    for item in items:
        if isinstance(item, Failure):
            continue
        item = _trajectory_in(item, units)
        shown, _ = _response_units(item.kind, units)
        if item.x.ndim == 2:  # several masses: each node's x, a column each (v and a in JSON or CSV)
            headers = (f"t ({shown[0]})", *(f"x {n} ({shown[1]})" for n in item.nodes))
            columns = [item.t.tolist(), *(item.x[:, j].tolist() for j in range(len(item.nodes)))]
        else:
            headers = tuple(f"{c} ({u})" for c, u in zip(("t", "x", "v", "a"), shown, strict=True))
            columns = [item.t.tolist(), item.x.tolist(), item.v.tolist(), item.a.tolist()]
        rows = [[_num(c) for c in row] for row in zip(*columns, strict=True)]
        title = f"{item.name}: free motion ({item.source}), {item.motion}"
        if terminal:
            _print_table(_console(out), title, headers, rows)
            continue
        out.write(f"{title}\n")
        _plain(out, headers, rows)
        out.write("\n")


# Sweep's and design's rows.

#: The text columns of a sweep's or design's table, aligned left.
_ROW_LEFT = {"name", "parameter", "quantity", "error"}


def write_rows(
    rows: Iterable[dict[str, Any]],
    columns: list[str],
    out: IO[str],
    fmt: str,
    *,
    terminal: bool = False,
    units: Any = None,
    dimensions: dict[str, list[str]] | None = None,
    names: dict[str, str] | None = None,
) -> Iterator[dict[str, Any]]:
    """Plain records (a sweep, a design) as a table, CSV, JSON or NDJSON, each passed on as
    it is written; their numbers already in ``units`` (see :func:`row_in_units`).

    ``dimensions`` gives the dimensions of a column's numbers (a sweep of rotors and masses
    has stiffnesses of two), for its unit in the table's header (``k3 (N/m)``) and, where
    output units were asked for, in the machine formats (CSV ``k3[lbf/in]``, a JSON
    ``units`` map: a row's own ``units``, where it has one); ``names``, the table's header
    of a column without a unit.
    """
    headers = dict(names or {})
    dimensions = {c: [d for d in dims if d != "number"] for c, dims in (dimensions or {}).items()}  # (no unit)
    for column, dims in dimensions.items():
        if dims:
            headers[column] = f"{column} ({' or '.join(_in(d, units)[0] for d in dims)})"
    tags = None
    if units is not None:
        tags = {column: " or ".join(units.unit(d) for d in dims) for column, dims in (dimensions or {}).items() if dims}
    if fmt == "table":
        return write_table(rows, out, lambda held: _draw_rows(held, columns, out, terminal, headers))
    if fmt == "csv":
        header = [f"{c}[{tags[c]}]" if tags and c in tags else c for c in columns]
        return write_csv(
            ((row, (["" if row.get(c) is None else row[c] for c in columns],)) for row in rows), out, header
        )
    return JSON_WRITERS[fmt](((row, _tagged(row, tags)) for row in rows), out)


def row_in_units(row: dict[str, Any], kind: str, dimensions: dict[str, str], units: Any) -> dict[str, Any]:
    """A sweep's or design's row with its quantities in the output units, and its own
    ``units`` map for the machine formats (each row its own: a torsional κ is not in N/m);
    without output units, the row as it is. ``dimensions``: the dimension of each key
    beyond keq and frequency."""
    if units is None:
        return row
    dims = {"keq": stiffness_of(kind), "frequency": "frequency", **dimensions}
    converted = {k: v * units.factor(dims[k]) if k in dims and isinstance(v, float) else v for k, v in row.items()}
    converted["units"] = {key: units.unit(d) for key, d in dims.items()}
    return converted


def _tagged(row: dict[str, Any], tags: dict[str, str] | None) -> dict[str, Any]:
    """A row's JSON object: with its ``units`` map (its columns' only) where output units
    were asked for, else without one."""
    if not tags:
        return {k: v for k, v in row.items() if k != "units"}
    return {**row, "units": {c: u for c, u in row.get("units", tags).items() if c in row}}


def _draw_rows(
    rows: list[dict[str, Any]], columns: list[str], out: IO[str], terminal: bool, headers: dict[str, str] | None
) -> None:
    """The rows as one table, of the columns some row fills."""
    shown = [c for c in columns if any(row.get(c) is not None for row in rows)]
    cells = [
        [_num(v) if isinstance(v, float) else ("" if v is None else str(v)) for v in (row.get(c) for c in shown)]
        for row in rows
    ]
    heads = tuple((headers or {}).get(c, c) for c in shown)
    if terminal:
        _print_table(_console(out), None, heads, cells, left=_ROW_LEFT)
    elif cells:
        _plain(out, heads, cells, left=_ROW_LEFT)


class ProgressCount:
    """How much of the input is read, how many systems are solved, and what is being read
    or solved now, on stderr.

    Shown only once a run has lasted ``after`` seconds, so a quick run never flickers.
    A timer thread starts the display, and rich's own thread redraws it, so it keeps
    moving while one big network is read or reduced. The bar fills as the input is read
    (``total_bytes``: the files' sizes; ``None`` for a pipe, whose length is unknown).
    Messages written to stderr meanwhile appear above it. Safe to call from the main
    thread while the timer starts it.
    """

    def __init__(self, after: float = 1.0, total_bytes: int | None = None) -> None:
        import threading
        import time

        self._began = time.monotonic()
        self._lock = threading.Lock()
        self._done = 0
        self._read = 0
        self._total = total_bytes
        self._doing = ""
        self._closed = False
        self._live: Any = None
        self._task: Any = None
        self._timer = threading.Timer(after, self._start)
        self._timer.daemon = True
        self._timer.start()

    def _start(self) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, DownloadColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
        from rich.table import Column

        with self._lock:
            if self._closed:
                return
            # Fixed widths for all but what is being done, which a narrow terminal cuts short.
            live = Progress(
                SpinnerColumn(table_column=Column(no_wrap=True, min_width=1)),
                BarColumn(bar_width=20),
                DownloadColumn(table_column=Column(no_wrap=True, min_width=13)),
                TimeElapsedColumn(table_column=Column(no_wrap=True, min_width=7)),
                TextColumn("{task.fields[solved]:,} solved", table_column=Column(no_wrap=True, min_width=16)),
                TextColumn("{task.description}", table_column=Column(no_wrap=True, overflow="ellipsis", ratio=1)),
                console=Console(stderr=True),
                transient=True,
                redirect_stdout=False,  # results go to stdout's own stream, never through rich
            )
            self._task = live.add_task(self._doing, total=self._total, completed=self._read, solved=self._done)
            live.tasks[0].start_time = self._began  # the time elapsed since the run began
            live.start()
            self._live = live

    def doing(self, what: str) -> None:
        """Say what is being read or solved now."""
        with self._lock:
            self._doing = what
            if self._live is not None:
                self._live.update(self._task, description=what)

    def read(self, size: int) -> None:
        """Count ``size`` bytes more of the input as read."""
        with self._lock:
            self._read += size
            if self._live is not None:
                self._live.update(self._task, completed=self._read)

    def done(self) -> None:
        """Count one system more as solved (or failed)."""
        with self._lock:
            self._done += 1
            self._doing = ""
            if self._live is not None:
                self._live.update(self._task, solved=self._done, description="")

    def close(self) -> None:
        self._timer.cancel()
        with self._lock:
            self._closed = True
            if self._live is not None:
                self._live.stop()


# Frequency responses.

FRF_COLUMNS = ("name", "source", "frequency", "node", "magnitude", "phase", "real", "imag")


def write_frf(
    items: Iterable[Any], out: IO[str], fmt: str, *, terminal: bool = False, units: Any = None
) -> Iterator[Any]:
    """Frequency responses (or failures, passed on) as CSV (a row a frequency of a node:
    :data:`FRF_COLUMNS`, ``frequency[rpm]`` and ``phase[deg]`` in other ``units``), JSON or
    NDJSON (each system's object, with its peaks), or a table of each system's peaks."""
    if fmt == "table":
        return write_table(items, out, lambda held: _draw_frf(held, out, terminal, units))
    if fmt == "csv":
        columns: tuple[str, ...] = FRF_COLUMNS
        if units is not None and not units.plain:
            named = {"frequency": units.unit("frequency"), "phase": units.unit("angle")}
            columns = tuple(f"{c}[{named[c]}]" if c in named else c for c in FRF_COLUMNS)
        return write_csv(((item, _frf_rows(item)) for item in items), out, columns)
    return JSON_WRITERS[fmt](((item, item.to_dict()) for item in items), out)


def _frf_rows(item: Any) -> CSVRecord:
    if isinstance(item, Failure):
        return ()
    import numpy as np

    hz = item.frequency.tolist()

    def columns(j: int) -> Iterator[tuple[float, float, float, float, float]]:
        h = item.values[:, j]
        phase = np.angle(h) * item.phase_scale if item.phase_scale != 1.0 else np.angle(h)
        return zip(hz, np.abs(h).tolist(), phase.tolist(), h.real.tolist(), h.imag.tolist(), strict=True)

    texts = (item.name, item.source, *item.nodes)
    if any(c in t for t in texts for c in ',"\r\n'):  # names the csv module must quote
        return (
            (item.name, item.source, f, node, m, p, x, y)
            for j, node in enumerate(item.nodes)
            for f, m, p, x, y in columns(j)
        )
    if _quick_floats() and not any(ord(c) < 32 for t in texts for c in t):
        return Lines(_frf_lines(item))

    def chunks() -> Iterator[str]:
        head = f"{item.name},{item.source},"
        for j, node in enumerate(item.nodes):
            # repr of a float is what the csv module writes of it (str is repr): the same bytes.
            yield "".join([f"{head}{f!r},{node},{m!r},{p!r},{x!r},{y!r}\n" for f, m, p, x, y in columns(j)])

    return Lines(chunks())


#: Rows of a frequency response formatted at once (several nodes' when each has few), and
#: made ready (magnitude, phase …) at once.
_FRF_TEXT = 8192
_FRF_TABLE = 1 << 16


def _frf_lines(item: Any) -> Iterator[str]:
    """The CSV lines of a frequency response, a node (or a few) at a time: the bytes that
    ``repr`` and the csv module write (:func:`_float_texts`), some 15 times quicker."""
    import numpy as np

    values = item.values
    count, nodes = values.shape
    if count == 0:
        return
    head = f"{item.name},{item.source},"
    newline = b"\n" + head.encode()
    per_text = max(1, _FRF_TEXT // count)
    per_table = per_text * max(1, _FRF_TABLE // (count * per_text))
    yield head
    for first in range(0, nodes, per_table):
        block = np.ascontiguousarray(values[:, first : first + per_table].T)  # (nodes, frequencies)
        table = np.empty((block.shape[0], count, 5))
        table[:, :, 0] = item.frequency
        table[:, :, 1] = np.abs(block)
        table[:, :, 2] = np.angle(block) * item.phase_scale if item.phase_scale != 1.0 else np.angle(block)
        table[:, :, 3] = block.real
        table[:, :, 4] = block.imag
        for start in range(0, block.shape[0], per_text):
            if first + start:
                yield "\n" + head
            buf, ends = _float_texts(table[start : start + per_text].ravel())
            seps = ends[:-1]
            buf[seps[0::5]] = 1  # after a frequency: the node's name goes there
            buf[seps[4::5]] = 2  # after a row: a new line and the next row's name and source
            for g in range(min(per_text, block.shape[0] - start)):
                # From the mark before the node's first row (the "[" for the first) to its last number.
                text = buf[int(ends[5 * count * g - 1]) if g else 1 : int(ends[5 * count * (g + 1) - 1])].tobytes()
                node = b"," + item.nodes[first + start + g].encode() + b","
                text = text.replace(b"\0", b"").replace(b"\3", b"-0")
                yield text.replace(b"\1", node).replace(b"\2", newline).decode()
    yield "\n"


def _float_texts(values: Any) -> tuple[Any, Any]:
    """(the bytes that orjson writes of ``values``, finite floats, as ``[v,v,…]`` (and a
    few zeros after), edited to what ``repr`` writes of each: ``\\0`` marks a byte to drop,
    ``\\3`` one to write as ``-0``; the end of each number, the ``,`` or ``]`` after it).

    orjson writes the shortest digits that read back as the same float, as ``repr`` does,
    and in the same form but for decimal exponents −5 to −9: ``0.00001234`` and ``1.5e-7``
    where ``repr`` writes ``1.234e-05`` and ``1.5e-07``. Those are rewritten here in place,
    a vector operation for all of them; :func:`_quick_floats` checks the rule on this orjson.
    (It writes ``null`` for a NaN or an infinity: none is given.)"""
    import numpy as np

    raw = orjson.dumps(values, option=orjson.OPT_SERIALIZE_NUMPY)
    buf = np.zeros(len(raw) + 8, dtype=np.uint8)  # room to look past the last number
    buf[: len(raw)] = np.frombuffer(raw, dtype=np.uint8)
    ends = np.flatnonzero(buf == 44)
    ends = np.append(ends, len(raw) - 1)
    magnitude = np.abs(values)
    which = np.flatnonzero((magnitude < 1e-4) & (magnitude >= 1e-11))  # those orjson may write otherwise
    end = ends[which]
    start = np.where(which > 0, ends[which - 1] + 1, 1)
    # 1.5e-7 → 1.5e-07: the "-" before a lone exponent digit becomes "-0".
    lone = end[(end - start >= 4) & (buf[end - 3] == 101)]
    buf[lone - 2] = 3
    # 0.00001234 → 1.234e-05 (and 0.00001 → 1e-05), within its own bytes (it is shorter).
    at = start + (buf[start] == 45)  # past a minus sign
    five = (end - at >= 7) & (buf[at + 1] == 46)
    five &= (buf[at] == 48) & (buf[at + 2] == 48) & (buf[at + 3] == 48) & (buf[at + 4] == 48) & (buf[at + 5] == 48)
    at, end = at[five], end[five]
    if at.size:
        digits = end - at - 6
        mantissa = digits + (digits > 1)  # "d.ddd", or "d"
        length = mantissa + 4  # and "e-05"
        token, offset = _spans(length)
        base, m = at[token], mantissa[token]
        new = buf[np.where(offset == 0, base + 6, base + 5 + offset)]  # d₁, then d₂… from where they are
        new[(offset == 1) & (m > 1)] = 46
        tail = offset - m
        new[tail >= 0] = np.frombuffer(b"e-05", dtype=np.uint8)[tail[tail >= 0]]
        buf[base + offset] = new
        token, offset = _spans(end - at - length)  # what is left of the old bytes
        buf[(at + length)[token] + offset] = 0
    return buf, ends


def _spans(counts: Any) -> tuple[Any, Any]:
    """(i, k) for k in range(counts[i]), for each i in turn, as two arrays."""
    import numpy as np

    index = np.repeat(np.arange(len(counts)), counts)
    return index, np.arange(index.size) - np.repeat(np.cumsum(counts) - counts, counts)


_QUICK: list[bool] = []


def _quick_floats() -> bool:
    """Whether :func:`_float_texts` writes what ``repr`` writes, on this orjson: checked once,
    on numbers of every decimal exponent and both signs (else the lines are made by ``repr``)."""
    if not _QUICK:
        import numpy as np

        exponents = np.arange(-323, 309, dtype=float)
        probe = np.concatenate(
            [
                10.0**exponents,
                1.2345678901234567 * 10.0 ** exponents[:-1],
                9.999999999999998 * 10.0 ** exponents[:-1],
                3.0 * 10.0 ** exponents[:-1],
                [0.0, -0.0, 5e-324, 1.7976931348623157e308, 2.2250738585072014e-308, 0.1, 1 / 3, 100.0],
            ]
        )
        probe = np.concatenate([probe, -probe])
        buf, ends = _float_texts(probe)
        text = buf[1 : ends[-1]].tobytes().replace(b"\0", b"").replace(b"\3", b"-0").decode()
        _QUICK.append(text == ",".join(map(repr, probe.tolist())))
    return _QUICK[0]


def _draw_frf(items: list[Any], out: IO[str], terminal: bool, units: Any = None) -> None:
    hz = _in("frequency", units)[0]  # the items' frequencies are in it already (FrequencyResponse.in_units)
    sections: list[Section] = []
    for item in items:
        if isinstance(item, Failure):
            sections.append(("failed", ("name", "source", "error"), [[item.name or "", item.source, str(item.error)]]))
            continue
        rows = [
            [
                node,
                _num(p.frequency),
                _num(p.magnitude),
                _num(p.damping_ratio) if p.damping_ratio is not None else "",
                _num(p.quality_factor) if p.quality_factor is not None else "",
            ]
            for node, found in item.peaks.items()
            for p in found
        ]
        title = f"{item.name}: {item.quantity} under a {'support motion' if item.excitation == 'base' else 'force'}"
        title += f", {len(item.frequency)} frequencies; its peaks (the curve: --format csv or json)"
        sections.append((title, ("node", f"f ({hz})", "magnitude (SI)", "ζ (half-power)", "Q"), rows))
        if item.skipped:
            skipped = ", ".join(_num(f) for f in item.skipped)
            sections.append((f"  undamped: no steady state at {skipped} {hz}", (), []))
    _print_sections(out, sections, terminal)
