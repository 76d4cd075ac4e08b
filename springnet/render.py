"""Rendering results: a rich table for people, JSON, NDJSON and CSV for programs.

Only this module imports rich, and only when a table is drawn, so that machine formats
start quickly. Machine formats write numbers in full precision (``repr`` of the float:
the shortest text that reads back as the same number); only the table rounds.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Iterable, Iterator
from typing import IO, Any

import orjson

from .model import Outcome, Result, note_text
from .units import DIMENSIONS, quantity_text, stiffness_of, unit_label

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


def _write_object(out: IO[str], obj: dict[str, Any], before: str = "", after: str = "") -> None:
    """``before``, ``obj`` as JSON, ``after``. A big object (a 10^6-step trace: 90 MB) is
    written as the bytes orjson made, not decoded to text and encoded back: 0.08 s and
    twice its size in memory saved."""
    data = _encoded(obj)
    buffer = getattr(out, "buffer", None)
    encoding = str(getattr(out, "encoding", "")).lower().replace("-", "").replace("_", "")
    if len(data) >= _DIRECT and buffer is not None and encoding == "utf8":
        out.write(before)
        out.flush()
        buffer.write(data)
        out.write(after)
    else:
        out.write(before + data.decode() + after)


def _object(outcome: Outcome, units: Any, *, steps: bool = True) -> dict[str, Any]:
    obj = outcome.to_dict(steps=steps)
    if units is None or units.plain or not isinstance(outcome, Result):
        return obj
    converted = units.convert(obj, outcome.kind)
    if outcome.notes:
        converted["notes"] = [note_text(n, units) for n in outcome.notes]
    return converted


def write_ndjson(outcomes: Iterable[Outcome], out: IO[str], units: Any = None) -> Iterator[Outcome]:
    """One JSON object a line, flushed as each system is solved."""
    for outcome in outcomes:
        _write_object(out, _object(outcome, units), after="\n")
        out.flush()
        yield outcome
        del outcome  # not held while the next system is read


def write_json(outcomes: Iterable[Outcome], out: IO[str], units: Any = None) -> Iterator[Outcome]:
    """One JSON array of result objects, written element by element."""
    first = True
    out.write("[")
    for outcome in outcomes:
        _write_object(out, _object(outcome, units), before="\n  " if first else ",\n  ")
        first = False
        yield outcome
        del outcome
    out.write("\n]\n" if not first else "]\n")
    out.flush()


def write_csv(outcomes: Iterable[Outcome], out: IO[str], units: Any = None) -> Iterator[Outcome]:
    """A header, then one row a system; a failed system has only name, source and error.

    With output units, each numeric column's header carries its unit: ``keq[lbf/in]``.
    """
    writer = csv.writer(out, lineterminator="\n")
    plain = units is None or units.plain
    writer.writerow(CSV_COLUMNS if plain else [units.csv_header(c) for c in CSV_COLUMNS])
    for outcome in outcomes:
        row = _object(outcome, units, steps=False)
        writer.writerow(["" if row.get(c) is None else row[c] for c in CSV_COLUMNS])
        yield outcome
        del outcome, row
    out.flush()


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
#: The summary table of each kind: its columns (a column no system fills is left out).
SUMMARIES: dict[str, tuple[str, list[Column]]] = {
    "translational": (
        "mass on springs",
        [
            _NAME,
            ("keq", "stiffness", _keq),
            ("mass", "mass", _system("mass")),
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
        unit, factor = _in("length" if r.kind == "translational" else "angle", units)
        x = "x" if r.kind == "translational" else "θ"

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
    return [
        _NAME,
        (x0, dims[0], lambda r: r.motion.x0),
        (v0, dims[1], lambda r: r.motion.v0),
        ("motion (t in s)", None, _motion_text(units)),
    ]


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
    kinds = dict.fromkeys(r.kind for r in results)
    for kind in kinds:
        title, columns = SUMMARIES[kind]
        group = [r for r in results if r.kind == kind]
        sections.append(_section(title if len(kinds) > 1 else None, columns, group, units))
    for kind in kinds:
        damped = [r for r in results if r.damping is not None and r.kind == kind]
        if damped:
            title = "damping" if kind != "torsional" else "damping (rotors)"
            sections.append(_section(title, _damping_columns(kind), damped, units))
    for rotational, title in ((False, "free motion from x0, v0"), (True, "free motion from θ0, θ'0")):
        moving = [r for r in results if r.motion is not None and (r.kind != "translational") == rotational]
        if moving:
            sections.append(_section(title, _motion_columns(rotational, units), moving, units))
    return sections


def _step_rows(r: Result, max_steps: int | None, units: Any = None) -> tuple[list[list[str]], list[str]]:
    """The rows of a system's steps table, and the notes printed under it."""
    if r.reduction is None:
        return [], [note_text(n, units) for n in r.notes]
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
    if r.formula is not None:
        notes.append(f"keq = {r.formula.text}" if r.formula.text else str(r.formula.note))
    if r.damping is not None and r.damping.steps:
        rules = "; ".join(f"{s.rule} {', '.join(s.springs)} → {s.result or '(dropped)'}" for s in r.damping.steps)
        damping = "torsional damping coefficient" if r.kind == "torsional" else "damping coefficient"
        notes.append(f"dampers: {rules}; c = {quantity_text(r.damping.c, damping, units)}")
    return rows, [*notes, *(note_text(n, units) for n in r.notes)]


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
    return [
        [
            s.name,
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


def _extra_tables(r: Result, units: Any = None) -> list[tuple[str, tuple[str, ...], list[list[str]]]]:
    """The loads and sensitivity tables a result carries: (title, headers, rows)."""
    if r.loads is None:
        return []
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
    return tables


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


def write_table(
    outcomes: Iterable[Outcome],
    out: IO[str],
    *,
    terminal: bool,
    max_steps: int | None = DEFAULT_MAX_STEPS,
    units: Any = None,
) -> Iterator[Outcome]:
    """A table of the solved systems, then each one's reduction steps.

    On a terminal the tables are drawn by rich, with colour; elsewhere (``terminal=False``)
    they are plain aligned text. ``max_steps=None`` shows every step. Failed systems are
    a table of their own, with their errors (which the CLI also tells on stderr).
    """
    results: list[Result] = []
    failed: list[Any] = []
    for outcome in outcomes:
        if isinstance(outcome, Result):
            results.append(outcome)
        else:
            failed.append(outcome)
        yield outcome
    if not results and not failed:
        return
    sections = _summaries(results, units) if results else []
    if failed:
        rows = [[f.name or "", f.source, str(f.error)] for f in failed]
        sections.append(("failed" if results else None, ("name", "source", "error"), rows))
    if terminal:
        _rich_tables(out, results, max_steps, units, sections)
        return
    for i, (title, headers, rows) in enumerate(sections):
        if i:
            out.write("\n")
        if title:
            out.write(f"{title}\n")
        _plain(out, headers, rows)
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
            _plain(out, headers, extra)
    out.flush()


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
            _print_table(console, title, headers, extra)
        console.print()
    if len(results) > TERMINAL_STEP_TABLES:
        more = len(results) - TERMINAL_STEP_TABLES
        console.print(f"… the steps of {more} more systems: --format json lists them, or pipe the table", style="dim")


WRITERS = {"json": write_json, "ndjson": write_ndjson, "csv": write_csv}

RESPONSE_COLUMNS = ("name", "t", "x", "v", "a")


def _response_units(kind: str, units: Any) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """The units of t, x, v and a of a trajectory, and the factors from SI to them."""
    time, ft = _in("time", units)
    coordinate, fx = _in("length" if kind == "translational" else "angle", units)
    return (time, coordinate, f"{coordinate}/{time}", f"{coordinate}/{time}²"), (ft, fx, fx / ft, fx / ft / ft)


def _trajectory_in(item: Any, units: Any) -> Any:
    """A trajectory with its samples in the output units (itself when there are none)."""
    if units is None or units.plain:
        return item
    from dataclasses import replace

    _, (ft, fx, fv, fa) = _response_units(item.kind, units)
    return replace(item, t=item.t * ft, x=item.x * fx, v=item.v * fv, a=item.a * fa)


def write_response(
    items: Iterable[Any], out: IO[str], fmt: str, *, terminal: bool = False, units: Any = None
) -> Iterator[Any]:
    """Trajectories (or failures, passed on untouched) as CSV, JSON, NDJSON or tables.

    CSV has the columns ``name,t,x,v,a``, one row a sample; JSON a list of
    ``{name, source, motion, t, x, v, a}`` with arrays (``motion`` says how the motion was
    found: closed form, or integrated); the table, a table of samples per system, its
    title saying the same.
    """
    from .model import Failure

    plain = units is None or units.plain
    if fmt == "csv":
        writer = csv.writer(out, lineterminator="\n")
        if plain:
            writer.writerow(RESPONSE_COLUMNS)
        else:
            straight, _ = _response_units("translational", units)
            turning, _ = _response_units("torsional", units)
            writer.writerow(
                [
                    "name",
                    *(
                        f"{c}[{a}]" if a == b else f"{c}[{a}; rotational {b}]"
                        for c, a, b in zip(RESPONSE_COLUMNS[1:], straight, turning, strict=True)
                    ),
                ]
            )
    elif fmt == "json":
        out.write("[")
    first = True
    for item in items:
        if isinstance(item, Failure):
            if fmt in ("json", "ndjson"):
                text = _dumps(item.to_dict())
                out.write(text + "\n" if fmt == "ndjson" else ("\n  " if first else ",\n  ") + text)
                first = False
            yield item
            continue
        solved, item = item, _trajectory_in(item, units)
        if fmt == "csv":
            name = item.name
            writer.writerows(
                (name, t, x, v, a)
                for t, x, v, a in zip(item.t.tolist(), item.x.tolist(), item.v.tolist(), item.a.tolist(), strict=True)
            )
        elif fmt in ("json", "ndjson"):
            obj = item.to_dict()
            if not plain:
                obj["units"] = dict(zip(RESPONSE_COLUMNS[1:], _response_units(item.kind, units)[0], strict=True))
            text = _dumps(obj)
            out.write(text + "\n" if fmt == "ndjson" else ("\n  " if first else ",\n  ") + text)
        else:
            _response_table(out, item, terminal, units)
        first = False
        out.flush()
        yield solved
    if fmt == "json":
        out.write("]\n" if first else "\n]\n")
    out.flush()


def _response_table(out: IO[str], item: Any, terminal: bool, units: Any = None) -> None:
    shown, _ = _response_units(item.kind, units)
    headers = tuple(f"{c} ({u})" for c, u in zip(("t", "x", "v", "a"), shown, strict=True))
    rows = [
        [_num(c) for c in row]
        for row in zip(item.t.tolist(), item.x.tolist(), item.v.tolist(), item.a.tolist(), strict=True)
    ]
    title = f"{item.name}: free motion ({item.source}), {item.motion}"
    if terminal:
        _print_table(_console(out), title, headers, rows)
        return
    out.write(f"{title}\n")
    _plain(out, headers, rows)
    out.write("\n")


def render(
    outcomes: Iterable[Outcome],
    out: IO[str],
    fmt: str,
    *,
    terminal: bool = False,
    max_steps: int | None = DEFAULT_MAX_STEPS,
    units: Any = None,
) -> Iterator[Outcome]:
    """Write ``outcomes`` to ``out`` in format ``fmt``, passing each one on as it is written.

    ``units`` (a :class:`springnet.units.OutputUnits`) converts what is written; without
    it, everything is in SI. A result that cannot be written in them is passed on as a
    failure.
    """
    if units is not None and not units.plain:
        outcomes = (writable(o, units) for o in outcomes)
    if fmt == "table":
        return write_table(outcomes, out, terminal=terminal, max_steps=max_steps, units=units)
    return WRITERS[fmt](outcomes, out, units)


def write_rows(
    rows: Iterable[dict[str, Any]],
    columns: list[str],
    out: IO[str],
    fmt: str,
    *,
    terminal: bool = False,
    units: dict[str, str] | None = None,
    tags: dict[str, str] | None = None,
) -> None:
    """Plain records (a sweep, a design) as a table, CSV, JSON or NDJSON. ``units`` gives
    the table's headers with their units; ``tags``, where output units were asked for,
    the units of the machine formats' columns (CSV ``k3[lbf/in]``, a JSON ``units`` map:
    a row's own ``units``, where it has one). The machine formats write each row as it
    comes; a table, which sizes its columns, waits for the last."""

    def tagged(row: dict[str, Any]) -> dict[str, Any]:
        if not tags:
            return {k: v for k, v in row.items() if k != "units"}
        return {**row, "units": {c: u for c, u in row.get("units", tags).items() if c in row}}

    if fmt == "csv":
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow([f"{c}[{tags[c]}]" if tags and c in tags else c for c in columns])
        for row in rows:
            writer.writerow(["" if row.get(c) is None else row[c] for c in columns])
    elif fmt == "ndjson":
        for row in rows:
            out.write(_dumps(tagged(row)) + "\n")
    elif fmt == "json":
        first = True
        out.write("[")
        for row in rows:
            out.write(("\n  " if first else ",\n  ") + _dumps(tagged(row)))
            first = False
        out.write("]\n" if first else "\n]\n")
    else:
        kept = list(rows)
        shown = [c for c in columns if any(row.get(c) is not None for row in kept)]
        cells = [
            [_num(v) if isinstance(v, float) else ("" if v is None else str(v)) for v in (row.get(c) for c in shown)]
            for row in kept
        ]
        headers = tuple((units or {}).get(c, c) for c in shown)
        if terminal:
            _print_table(_console(out), None, headers, cells, left={"name", "parameter", "quantity", "error"})
        elif cells:
            _plain(out, headers, cells, left={"name", "parameter", "quantity", "error"})
    out.flush()


def diagnostics(outcome: Outcome) -> tuple[str, ...]:
    """The lines standard error gets for ``outcome``: its error, or its warnings."""
    if not isinstance(outcome, Result):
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
    """``outcome`` rendered (as :func:`render_one`), with its diagnostics and verdict."""
    outcome = writable(outcome, units)
    return render_one(outcome, fmt, units), diagnostics(outcome), not outcome.ok


def writable(outcome: Outcome, units: Any) -> Outcome:
    """``outcome``, or its failure when a number of it overflows in the output units."""
    if units is None or units.plain or not isinstance(outcome, Result):
        return outcome
    problem = units.unrepresentable(outcome.to_dict(), outcome.kind)
    if problem is None:
        return outcome
    from .errors import UnsolvableError
    from .model import Failure

    system = outcome.system
    line = system.line if system.line is not None else system.locate() if system.locate is not None else None
    return Failure(outcome.name, outcome.source, UnsolvableError(problem, file=system.file, line=line))


def render_one(outcome: Outcome, fmt: str, units: Any = None) -> str:
    """One outcome as its JSON object (json, ndjson) or CSV row (csv), without a newline."""
    if fmt == "csv":
        row = _object(outcome, units, steps=False)
        buffer = io.StringIO()
        # A real line terminator, so that a field with a line break in it is quoted as
        # write_csv quotes it; the framer adds the newline back.
        csv.writer(buffer, lineterminator="\n").writerow(["" if row.get(c) is None else row[c] for c in CSV_COLUMNS])
        return buffer.getvalue()[:-1]
    return _dumps(_object(outcome, units))


def write_rendered(items: Iterable[Rendered], out: IO[str], fmt: str, units: Any = None) -> Iterator[Rendered]:
    """Outcomes already rendered by :func:`rendered`, framed as ``fmt`` wants; passes
    each one on as it is written."""
    if fmt == "csv":
        plain = units is None or units.plain
        out.write(",".join(CSV_COLUMNS if plain else [units.csv_header(c) for c in CSV_COLUMNS]) + "\n")
    first = True
    if fmt == "json":
        out.write("[")
    for item in items:
        text = item[0]
        if fmt == "json":
            out.write(("\n  " if first else ",\n  ") + text)
        else:
            out.write(text + "\n")
            if fmt == "ndjson":
                out.flush()
        first = False
        yield item
    if fmt == "json":
        out.write("]\n" if first else "\n]\n")
    out.flush()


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
