"""Telling the user: messages and exit codes, progress on stderr, rows written."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Iterator
from contextlib import suppress
from typing import IO, Any

import typer

from ..model import Failure, Outcome, Pendulum, Result, System
from ..perf import collected
from .app import EXIT_BROKEN_PIPE, EXIT_FAILED, EXIT_OK, EXIT_USAGE
from .options import Format


def report_outcomes(outcomes: Iterable[Outcome | System | Pendulum]) -> int:
    """Pass over ``outcomes``, telling stderr of each failure; the exit code."""
    from ..render import diagnostics

    code = EXIT_OK
    for outcome in outcomes:
        if isinstance(outcome, (Result, Failure)):
            for message in diagnostics(outcome):
                typer.echo(message, err=True)
        if isinstance(outcome, Failure):
            code = EXIT_FAILED
        del outcome  # not held while the next system is read
        collected()
    return code


#: A run shows its progress on a terminal once it has lasted this long (s): never a quick one.
PROGRESS_AFTER = 1.0


def counted_text(n: int, thing: str) -> str:
    """``1 spring``, ``1,000 springs``."""
    return f"{n:,} {thing}{'s' * (n != 1)}"


def shows_progress(out: IO[str]) -> bool:
    """Progress goes to stderr when it is a terminal, unless stdout's results go to the
    same screen (they show the progress themselves, and would be torn by the display)."""
    return sys.stderr.isatty() and not out.isatty()


def counted(
    items: Iterable[System | Pendulum | Failure], progress: Any, name: str
) -> Iterator[System | Pendulum | Failure]:
    """``items`` read from file ``name``, each named on the progress display while it is
    solved, the file while the next is read."""
    progress.doing(f"reading {name}")
    for item in items:
        if not isinstance(item, Failure):
            springs = f" ({counted_text(len(item.springs), 'spring')})" if isinstance(item, System) else ""
            progress.doing(f"solving {item.source}{springs}")
        yield item
        del item  # not held while the next system is read
        progress.doing(f"reading {name}")


def counting(outcomes: Iterable[Any], progress: Any) -> Iterator[Any]:
    """``outcomes``, each counted on the progress display as it comes; closes it at the end."""
    try:
        for outcome in outcomes:
            progress.done()
            yield outcome
            del outcome
    finally:
        progress.close()


def report_quietly(written: Iterable[Any]) -> int:
    """Pass over the outputs as they are written; the exit code they call for."""
    try:
        return report_outcomes(written)
    except BrokenPipeError:
        return reader_gone()


def reader_gone() -> int:
    """The reader of stdout has gone (``| head -1``): stop quietly, as tools ended by
    SIGPIPE do (later writes, and Python's own flush at exit, go to /dev/null)."""
    with suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return EXIT_BROKEN_PIPE


def usage(message: str) -> Any:
    """A usage error: the message on stderr, exit code 2."""
    typer.echo(f"springnet: {message}", err=True)
    raise typer.Exit(EXIT_USAGE)


def progress_of(items: Iterable[Any], total: int, label: str) -> Iterator[Any]:
    """``items``, with a progress bar on stderr when it is a terminal and the work is long."""
    if total < 50 or not sys.stderr.isatty():
        yield from items
        return
    from rich.console import Console
    from rich.progress import track

    yield from track(items, total=total, description=label, console=Console(stderr=True), transient=True)


def write_records(
    rows: Iterable[dict[str, Any]],
    columns: list[str],
    fmt: Format,
    headers: dict[str, str] | None = None,
    tags: dict[str, str] | None = None,
) -> None:
    from ..render import write_rows

    try:
        write_rows(rows, columns, sys.stdout, fmt.value, terminal=is_terminal(sys.stdout), units=headers, tags=tags)
    except BrokenPipeError:
        raise typer.Exit(reader_gone()) from None


def is_terminal(out: IO[str]) -> bool:
    """Tables for people (rich, in colour) on a terminal, or anywhere with FORCE_COLOR set."""
    return out.isatty() or bool(os.environ.get("FORCE_COLOR"))
