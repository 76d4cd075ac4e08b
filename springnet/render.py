"""Rendering results: a rich table for people, JSON, NDJSON and CSV for programs.

Only this module imports rich, and only when a table is drawn, so that machine formats
start quickly. Machine formats write numbers in full precision (``repr`` of the float:
the shortest text that reads back as the same number); only the table rounds.
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Iterable, Iterator
from typing import IO, Any

import orjson

from .model import Outcome, Result

CSV_COLUMNS = ("name", "source", "keq", "mass", "omega", "frequency", "period", "error")

#: How many reduction steps a table shows before it summarises the rest.
DEFAULT_MAX_STEPS = 40


def _dumps(obj: dict[str, Any]) -> str:
    # orjson: twelve times quicker than json on a 10^5-step trace (0.014 s vs 0.17 s), and
    # like it writes each float as the shortest text that reads back as the same float.
    return orjson.dumps(obj).decode()


def write_ndjson(outcomes: Iterable[Outcome], out: IO[str]) -> Iterator[Outcome]:
    """One JSON object a line, flushed as each system is solved."""
    for outcome in outcomes:
        out.write(_dumps(outcome.to_dict()) + "\n")
        out.flush()
        yield outcome


def write_json(outcomes: Iterable[Outcome], out: IO[str]) -> Iterator[Outcome]:
    """One JSON array of result objects, written element by element."""
    first = True
    out.write("[")
    for outcome in outcomes:
        out.write("\n  " if first else ",\n  ")
        out.write(_dumps(outcome.to_dict()))
        first = False
        yield outcome
    out.write("\n]\n" if not first else "]\n")
    out.flush()


def write_csv(outcomes: Iterable[Outcome], out: IO[str]) -> Iterator[Outcome]:
    """A header, then one row a system; a failed system has only name, source and error."""
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for outcome in outcomes:
        row = outcome.to_dict(steps=False)
        writer.writerow(["" if row.get(c) is None else row[c] for c in CSV_COLUMNS])
        yield outcome
    out.flush()


def _num(x: float) -> str:
    return f"{x + 0.0:.6g}"  # + 0.0: no "-0" for a negative zero


#: Units of stiffness, deflection, force and energy by kind of network.
UNITS = {
    "translational": {"k": "N/m", "x": "m", "F": "N", "E": "J"},
    "torsional": {"k": "N·m/rad", "x": "rad", "F": "N·m", "E": "J"},
}


def _steps_headers(r: Result) -> tuple[str, ...]:
    return ("#", "rule", "springs", "result", f"k ({UNITS[r.kind]['k']})")


_LEFT = {"name", "source", "rule", "springs", "result", "regime", "motion"}
#: On a terminal, the steps of at most this many systems are drawn (rich takes a few
#: milliseconds a table); plain text has no such limit.
TERMINAL_STEP_TABLES = 20

Column = tuple[str, Callable[[Result], str | None]]


def _o(attr: str) -> Callable[[Result], str]:
    return lambda r: _num(getattr(r.oscillation, attr))


def _x(key: str) -> Callable[[Result], str | None]:
    return lambda r: _num(r.extra[key]) if key in r.extra else None


_TAIL: list[Column] = [("ω (rad/s)", _o("omega")), ("f (Hz)", _o("frequency")), ("T (s)", _o("period"))]
#: The summary table of each kind: its columns (a column no system fills is left out).
SUMMARIES: dict[str, tuple[str, list[Column]]] = {
    "translational": (
        "mass on springs",
        [
            ("name", lambda r: r.name),
            ("keq (N/m)", lambda r: _num(r.reduction.keq)),  # type: ignore[union-attr]
            ("mass (kg)", lambda r: _num(r.system.mass)),
            *_TAIL,
            ("δ static (m)", _x("static_deflection")),
            ("source", lambda r: r.source),
        ],
    ),
    "torsional": (
        "rotor on torsional springs",
        [
            ("name", lambda r: r.name),
            ("κ (N·m/rad)", lambda r: _num(r.reduction.keq)),  # type: ignore[union-attr]
            ("J (kg·m²)", lambda r: _num(r.system.mass)),
            *_TAIL,
            ("source", lambda r: r.source),
        ],
    ),
    "pendulum": (
        "simple pendulum",
        [
            ("name", lambda r: r.name),
            ("l (m)", lambda r: _num(r.system.length)),
            ("g (m/s²)", lambda r: _num(r.system.gravity)),
            *_TAIL,
            ("θ₀ (rad)", _x("amplitude_angle")),
            ("T at θ₀ (s)", _x("period_at_amplitude")),
            ("source", lambda r: r.source),
        ],
    ),
    "compound": (
        "compound pendulum",
        [
            ("name", lambda r: r.name),
            ("m (kg)", lambda r: _num(r.system.mass)),
            ("r (m)", lambda r: _num(r.system.pivot_to_cm)),
            ("J pivot (kg·m²)", _x("inertia_pivot")),
            ("l cp (m)", _x("center_of_percussion")),
            ("k gyr (m)", _x("radius_of_gyration")),
            *_TAIL,
            ("θ₀ (rad)", _x("amplitude_angle")),
            ("T at θ₀ (s)", _x("period_at_amplitude")),
            ("source", lambda r: r.source),
        ],
    ),
}


def _d(attr: str) -> Callable[[Result], str | None]:
    def cell(r: Result) -> str | None:
        value = getattr(r.damping, attr)
        return None if value is None else value if isinstance(value, str) else _num(value)

    return cell


DAMPING: list[Column] = [
    ("name", lambda r: r.name),
    ("c", _d("c")),
    ("ζ", _d("ratio")),
    ("regime", _d("regime")),
    ("c crit", _d("critical")),
    ("β (1/s)", _d("decay_rate")),
    ("ω_d (rad/s)", _d("damped_omega")),
    ("f_d (Hz)", _d("damped_frequency")),
    ("T_d (s)", _d("damped_period")),
    ("log dec", _d("log_decrement")),
    ("Q", _d("quality_factor")),
]


def _motion(r: Result) -> str:
    m = r.motion
    assert m is not None
    if m.regime == "undamped":
        return f"x = {_num(m.amplitude)}·cos({_num(m.omega)}·t − {_num(m.phase)})"  # type: ignore[arg-type]
    if m.regime == "underdamped":
        return (
            f"x = {_num(m.amplitude)}·e^(−{_num(m.decay_rate)}·t)·"  # type: ignore[arg-type]
            f"cos({_num(m.damped_omega)}·t − {_num(m.phase)})"  # type: ignore[arg-type]
        )
    c = m.constants
    assert c is not None
    if m.regime == "critically damped":
        return f"x = ({_num(c['C1'])} + {_num(c['C2'])}·t)·e^(−{_num(m.decay_rate)}·t)"
    second = f"{'−' if c['C2'] < 0 else '+'} {_num(abs(c['C2']))}"
    return f"x = {_num(c['C1'])}·e^(−{_num(-c['s1'])}·t) {second}·e^(−{_num(-c['s2'])}·t)"


MOTION: list[Column] = [
    ("name", lambda r: r.name),
    ("x0", lambda r: _num(r.motion.x0)),  # type: ignore[union-attr]
    ("v0", lambda r: _num(r.motion.v0)),  # type: ignore[union-attr]
    ("motion", _motion),
]

Section = tuple[str | None, tuple[str, ...], list[list[str]]]


def _section(title: str | None, columns: list[Column], results: list[Result]) -> Section:
    cells = [[cell(r) for _, cell in columns] for r in results]
    keep = [i for i in range(len(columns)) if any(row[i] is not None for row in cells)]
    headers = tuple(columns[i][0] for i in keep)
    return title, headers, [["" if row[i] is None else str(row[i]) for i in keep] for row in cells]


def _summaries(results: list[Result]) -> list[Section]:
    """The summary of each kind present, then damping and motion where systems have them."""
    sections = []
    kinds = dict.fromkeys(r.kind for r in results)
    for kind in kinds:
        title, columns = SUMMARIES[kind]
        group = [r for r in results if r.kind == kind]
        sections.append(_section(title if len(kinds) > 1 else None, columns, group))
    damped = [r for r in results if r.damping is not None]
    if damped:
        sections.append(_section("damping", DAMPING, damped))
    moving = [r for r in results if r.motion is not None]
    if moving:
        sections.append(_section("free motion from x0, v0", MOTION, moving))
    return sections


def _step_rows(r: Result, max_steps: int | None) -> tuple[list[list[str]], list[str]]:
    """The rows of a system's steps table, and the notes printed under it."""
    if r.reduction is None:
        return [], list(r.notes)
    steps = r.reduction.steps
    shown = steps if max_steps is None else steps[:max_steps]
    rows = [
        [
            str(i),
            s.rule,
            ", ".join(s.springs),
            s.result if s.result is not None else ("(joined)" if s.rule == "rigid" else "(dropped)"),
            "rigid" if s.k is None else _num(s.k),
        ]
        for i, s in enumerate(shown, 1)
    ]
    notes = []
    if len(shown) < len(steps):
        notes.append(f"… {len(steps) - len(shown)} more steps (--all-steps shows them; --format json lists them)")
    if not steps:
        notes.append(f"one spring joins the mass to the ground: keq = {_num(r.reduction.keq)} {UNITS[r.kind]['k']}")
    if r.reduction.unused:
        notes.append(f"unused (carry no load): {', '.join(r.reduction.unused)}")
    if r.formula is not None:
        notes.append(f"keq = {r.formula.text}" if r.formula.text else str(r.formula.note))
    if r.damping is not None and r.damping.steps:
        rules = "; ".join(f"{s.rule} {', '.join(s.springs)} → {s.result or '(dropped)'}" for s in r.damping.steps)
        notes.append(f"dampers: {rules}; c = {_num(r.damping.c)}")
    return rows, [*notes, *r.notes]


def _loads_headers(r: Result) -> tuple[str, ...]:
    u = UNITS[r.kind]
    return ("spring", "between", f"k ({u['k']})", f"deflection ({u['x']})", f"force ({u['F']})", "energy (J)", "share")


def _sensitivity_headers(r: Result) -> tuple[str, ...]:
    return ("rank", "spring", f"∂f/∂k (Hz per {UNITS[r.kind]['k']})", "share of energy")


_LEFT.update({"spring", "between"})


def _load_rows(r: Result) -> list[list[str]]:
    return [
        [
            s.name,
            " → ".join(s.between),
            "rigid" if s.force is None else _num(s.k),
            _num(s.deflection),
            "—" if s.force is None else _num(s.force),
            _num(s.energy),
            f"{100 * s.energy_share:.1f}%",
        ]
        for s in r.loads.springs
    ]


def _sensitivity_rows(r: Result) -> list[list[str]]:
    share = {s.name: s.energy_share for s in r.loads.springs}
    return [
        [str(i), name, _num(value), f"{100 * share[name]:.1f}%"] for i, (name, value) in enumerate(r.loads.ranked(), 1)
    ]


def _extra_tables(r: Result) -> list[tuple[str, tuple[str, ...], list[list[str]]]]:
    """The loads and sensitivity tables a result carries: (title, headers, rows)."""
    if r.loads is None:
        return []
    tables: list[tuple[str, tuple[str, ...], list[list[str]]]] = []
    if not r.sensitivity_only:
        u = UNITS[r.kind]
        force = f"{_num(r.loads.force)} {u['F']} at the mass; it moves {_num(r.loads.displacement)} {u['x']}"
        tables.append((f"{r.name}: static loads ({force})", _loads_headers(r), _load_rows(r)))
    title = f"{r.name}: springs by influence on f (stiffen the first to raise f most)"
    tables.append((title, _sensitivity_headers(r), _sensitivity_rows(r)))
    return tables


def _plain(out: IO[str], headers: tuple[str, ...], rows: list[list[str]]) -> None:
    """Columns aligned with spaces: no colour, no box, one line a row."""
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(headers)]

    def line(cells: Iterable[str]) -> str:
        parts = [c.ljust(w) if h in _LEFT else c.rjust(w) for c, w, h in zip(cells, widths, headers, strict=True)]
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
) -> Iterator[Outcome]:
    """A table of the solved systems, then each one's reduction steps.

    On a terminal the tables are drawn by rich, with colour; elsewhere (``terminal=False``)
    they are plain aligned text. ``max_steps=None`` shows every step. Failed systems are
    not drawn here: the CLI reports them on stderr.
    """
    results: list[Result] = []
    for outcome in outcomes:
        if isinstance(outcome, Result):
            results.append(outcome)
        yield outcome
    if not results:
        return
    if terminal:
        _rich_tables(out, results, max_steps)
        return
    for i, (title, headers, rows) in enumerate(_summaries(results)):
        if i:
            out.write("\n")
        if title:
            out.write(f"{title}\n")
        _plain(out, headers, rows)
    for r in results:
        rows, notes = _step_rows(r, max_steps)
        if not rows and not notes:
            continue
        out.write(f"\n{r.name}: reduction to keq\n" if rows else f"\n{r.name}\n")
        if rows:
            _plain(out, _steps_headers(r), rows)
        for note in notes:
            out.write(f"  {note}\n")
        for title, headers, extra in _extra_tables(r):
            out.write(f"\n{title}\n")
            _plain(out, headers, extra)
    out.flush()


def _rich_tables(out: IO[str], results: list[Result], max_steps: int | None) -> None:
    from rich import box
    from rich.console import Console
    from rich.table import Table

    console = Console(file=out, force_terminal=True, highlight=False)

    def table(title: str | None, headers: tuple[str, ...], rows: list[list[str]]) -> Table:
        t = Table(box=box.SIMPLE_HEAD, title=title, header_style="bold cyan", title_style="bold")
        for h in headers:
            t.add_column(h, justify="left" if h in _LEFT else "right", no_wrap=h not in ("springs", "source"))
        for row in rows:
            t.add_row(*row)
        return t

    for title, headers, rows in _summaries(results):
        console.print(table(title or "springnet", headers, rows))
    for r in results[:TERMINAL_STEP_TABLES]:
        rows, notes = _step_rows(r, max_steps)
        if not rows and not notes:
            continue
        if rows:
            console.print(table(f"{r.name}: reduction to keq", _steps_headers(r), rows))
        else:
            console.print(f"[bold]{r.name}[/bold]")
        for note in notes:
            console.print(f"  {note}", markup=False, style="dim")
        for title, headers, extra in _extra_tables(r):
            console.print(table(title, headers, extra))
        console.print()
    if len(results) > TERMINAL_STEP_TABLES:
        more = len(results) - TERMINAL_STEP_TABLES
        console.print(f"… the steps of {more} more systems: --format json lists them, or pipe the table", style="dim")


WRITERS = {"json": write_json, "ndjson": write_ndjson, "csv": write_csv}

RESPONSE_COLUMNS = ("name", "t", "x", "v", "a")


def _json_bytes(obj: dict[str, Any]) -> str:
    return orjson.dumps(obj, option=orjson.OPT_SERIALIZE_NUMPY).decode()


def write_response(items: Iterable[Any], out: IO[str], fmt: str, *, terminal: bool = False) -> Iterator[Any]:
    """Trajectories (or failures, passed on untouched) as CSV, JSON, NDJSON or tables.

    CSV has the columns ``name,t,x,v,a``, one row a sample; JSON a list of
    ``{name, source, t, x, v, a}`` with arrays; the table, a table of samples per system.
    """
    from .model import Failure

    if fmt == "csv":
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(RESPONSE_COLUMNS)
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
        if fmt == "csv":
            name = item.name
            writer.writerows(
                (name, t, x, v, a)
                for t, x, v, a in zip(item.t.tolist(), item.x.tolist(), item.v.tolist(), item.a.tolist(), strict=True)
            )
        elif fmt == "ndjson":
            out.write(_json_bytes(item.to_dict()) + "\n")
        elif fmt == "json":
            out.write(("\n  " if first else ",\n  ") + _json_bytes(item.to_dict()))
        else:
            _response_table(out, item, terminal)
        first = False
        out.flush()
        yield item
    if fmt == "json":
        out.write("]\n" if first else "\n]\n")
    out.flush()


def _response_table(out: IO[str], item: Any, terminal: bool) -> None:
    unit = "rad" if item.kind != "translational" else "m"
    headers = ("t (s)", f"x ({unit})", f"v ({unit}/s)", f"a ({unit}/s²)")
    rows = [
        [_num(c) for c in row]
        for row in zip(item.t.tolist(), item.x.tolist(), item.v.tolist(), item.a.tolist(), strict=True)
    ]
    title = f"{item.name}: free motion ({item.source})"
    if terminal:
        from rich import box
        from rich.console import Console
        from rich.table import Table

        table = Table(*headers, box=box.SIMPLE_HEAD, title=title, header_style="bold cyan")
        for row in rows:
            table.add_row(*row)
        Console(file=out, force_terminal=True).print(table)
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
) -> Iterator[Outcome]:
    """Write ``outcomes`` to ``out`` in format ``fmt``, passing each one on as it is written."""
    if fmt == "table":
        return write_table(outcomes, out, terminal=terminal, max_steps=max_steps)
    return WRITERS[fmt](outcomes, out)
