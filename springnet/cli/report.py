"""Telling the user: messages and exit codes, progress on stderr, rows written."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Iterator
from contextlib import suppress
from typing import IO, Any, NoReturn

import typer

from ..model import EnergySystem, Failure, MultiMass, Outcome, Pendulum, Result, System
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
    items: Iterable[System | MultiMass | Pendulum | EnergySystem | Failure], progress: Any, name: str
) -> Iterator[System | MultiMass | Pendulum | EnergySystem | Failure]:
    """``items`` read from file ``name``, each named on the progress display while it is
    solved, the file while the next is read."""
    progress.doing(f"reading {name}")
    for item in items:
        if not isinstance(item, Failure):
            springs = f" ({counted_text(len(item.springs), 'spring')})" if isinstance(item, (System, MultiMass)) else ""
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


#: click's usage error (typer ships its own copy of click, and names only BadParameter).
UsageError: type[Exception] = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "UsageError")


def bad_value(option: str, message: str) -> NoReturn:
    """A usage error about the value given to ``option``, told as click tells its own:
    the command's usage, then ``Invalid value for '--target': message``; exit code 2."""
    raise typer.BadParameter(message, param_hint=f"'{option}'")


def usage_line(message: str) -> NoReturn:
    """A usage error in one line, ``springnet: message`` on stderr, and exit code 2: for
    where the output goes (``--output``), whose messages name whole paths, which click's
    error panel would break across lines."""
    typer.echo(f"springnet: {message}", err=True)
    raise typer.Exit(EXIT_USAGE)


def usage(message: str) -> NoReturn:
    """A usage error not about one option's value (one missing, two that exclude each
    other), told as click tells its own: the command's usage, then ``message``; exit code 2."""
    raise UsageError(message)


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
    units: Any = None,
    dimensions: dict[str, list[str]] | None = None,
    names: dict[str, str] | None = None,
) -> None:
    """Sweep's or design's rows on stdout, each as it comes (a table once the last has);
    see :func:`springnet.render.write_rows`."""
    from ..render import write_rows

    out = sys.stdout
    terminal = is_terminal(out)
    try:
        for _ in write_rows(
            rows, columns, out, fmt.value, terminal=terminal, units=units, dimensions=dimensions, names=names
        ):
            pass
    except BrokenPipeError:
        raise typer.Exit(reader_gone()) from None


def is_terminal(out: IO[str]) -> bool:
    """Tables for people (rich, in colour) on a terminal, or anywhere with FORCE_COLOR set."""
    return out.isatty() or bool(os.environ.get("FORCE_COLOR"))
