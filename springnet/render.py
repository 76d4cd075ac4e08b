"""Rendering results: a rich table for people, JSON, NDJSON and CSV for programs.

Only this module imports rich, and only when a table is drawn, so that machine formats
start quickly. Machine formats write numbers in full precision (``repr`` of the float:
the shortest text that reads back as the same number); only the table rounds.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Iterator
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
    return f"{x:.6g}"


SUMMARY = ("name", "keq (N/m)", "mass (kg)", "ω (rad/s)", "f (Hz)", "T (s)", "source")
STEPS = ("#", "rule", "springs", "result", "k (N/m)")
_LEFT = {"name", "source", "rule", "springs", "result"}
#: On a terminal, the steps of at most this many systems are drawn (rich takes a few
#: milliseconds a table); plain text has no such limit.
TERMINAL_STEP_TABLES = 20


def _summary_row(r: Result) -> list[str]:
    o = r.oscillation
    return [
        r.name,
        _num(r.reduction.keq),
        _num(r.system.mass),
        _num(o.omega),
        _num(o.frequency),
        _num(o.period),
        r.source,
    ]


def _step_rows(r: Result, max_steps: int | None) -> tuple[list[list[str]], list[str]]:
    """The rows of a system's steps table, and the notes printed under it."""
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
        notes.append(f"one spring joins the mass to the ground: keq = {_num(r.reduction.keq)} N/m")
    if r.reduction.unused:
        notes.append(f"unused (carry no load): {', '.join(r.reduction.unused)}")
    if r.formula is not None:
        notes.append(f"keq = {r.formula.text}" if r.formula.text else str(r.formula.note))
    return rows, notes


LOADS = ("spring", "between", "k (N/m)", "deflection (m)", "force (N)", "energy (J)", "share")
SENSITIVITY = ("rank", "spring", "∂f/∂k (Hz per N/m)", "share of energy")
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
        force = f"{_num(r.loads.force)} N at the mass; it moves {_num(r.loads.displacement)} m"
        tables.append((f"{r.name}: static loads ({force})", LOADS, _load_rows(r)))
    tables.append(
        (f"{r.name}: springs by influence on f (stiffen the first to raise f most)", SENSITIVITY, _sensitivity_rows(r))
    )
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
    _plain(out, SUMMARY, [_summary_row(r) for r in results])
    for r in results:
        rows, notes = _step_rows(r, max_steps)
        out.write(f"\n{r.name}: reduction to keq\n")
        if rows:
            _plain(out, STEPS, rows)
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

    console.print(table("springnet", SUMMARY, [_summary_row(r) for r in results]))
    for r in results[:TERMINAL_STEP_TABLES]:
        rows, notes = _step_rows(r, max_steps)
        if rows:
            console.print(table(f"{r.name}: reduction to keq", STEPS, rows))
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
