"""Rendering results: a rich table for people, JSON, NDJSON and CSV for programs.

Only this module imports rich, and only when a table is drawn, so that machine formats
start quickly. Machine formats write numbers in full precision (``repr`` of the float:
the shortest text that reads back as the same number); only the table rounds.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Iterator
from typing import IO, Any

from .model import Failure, Outcome, Result

FORMATS = ("table", "json", "ndjson", "csv")
CSV_COLUMNS = ("name", "source", "keq", "mass", "omega", "frequency", "period", "error")

#: How many reduction steps a table shows before it summarises the rest.
DEFAULT_MAX_STEPS = 40


def _dumps(obj: dict[str, Any]) -> str:
    return json.dumps(obj, ensure_ascii=False, allow_nan=False)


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


def write_table(
    outcomes: Iterable[Outcome],
    out: IO[str],
    *,
    terminal: bool,
    max_steps: int | None = DEFAULT_MAX_STEPS,
) -> Iterator[Outcome]:
    """A table of the solved systems, then each one's reduction steps.

    On a terminal the tables are drawn with rich's boxes and colours; elsewhere
    (``terminal=False``) they are plain aligned text. ``max_steps=None`` shows every step.
    Failed systems are not drawn here: the CLI reports them on stderr.
    """
    from rich import box
    from rich.console import Console
    from rich.table import Table

    console = Console(
        file=out,
        force_terminal=terminal,
        no_color=not terminal,
        highlight=False,
        soft_wrap=not terminal,
        width=None if terminal else 10_000,
    )
    style = box.SIMPLE_HEAD if terminal else None
    results: list[Result] = []
    for outcome in outcomes:
        if isinstance(outcome, Result):
            results.append(outcome)
        yield outcome
    if not results:
        return

    summary = Table(box=style, title="springnet" if terminal else None, header_style="bold")
    for header in ("name", "source", "keq (N/m)", "mass (kg)", "ω (rad/s)", "f (Hz)", "T (s)"):
        summary.add_column(header, justify="left" if header in ("name", "source") else "right")
    for r in results:
        o = r.oscillation
        summary.add_row(
            r.name,
            r.source,
            _num(r.reduction.keq),
            _num(r.system.mass),
            _num(o.omega),
            _num(o.frequency),
            _num(o.period),
        )
    console.print(summary)

    for r in results:
        _print_steps(console, r, style, max_steps)


def _print_steps(console: Any, r: Result, style: Any, max_steps: int | None) -> None:
    from rich.table import Table

    steps = r.reduction.steps
    shown = steps if max_steps is None else steps[:max_steps]
    table = Table(box=style, title=f"{r.name}: reduction to keq", header_style="bold")
    for header in ("#", "rule", "springs", "result", "k (N/m)"):
        table.add_column(header, justify="right" if header in ("#", "k (N/m)") else "left")
    for i, step in enumerate(shown, 1):
        table.add_row(
            str(i),
            step.rule,
            ", ".join(step.springs),
            step.result if step.result is not None else "(dropped)",
            _num(step.k),
        )
    console.print(table)
    if len(shown) < len(steps):
        more = len(steps) - len(shown)
        console.print(f"  … {more} more steps (--all-steps shows them; --format json lists them)")
    if not steps:
        console.print(f"  one spring joins the mass to the ground: keq = {_num(r.reduction.keq)} N/m")
    if r.reduction.unused:
        console.print(f"  unused (carry no load): {', '.join(r.reduction.unused)}")
    console.print()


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


def failure_message(failure: Failure) -> str:
    """The one line a failed system or file gets on stderr."""
    return str(failure.error)
