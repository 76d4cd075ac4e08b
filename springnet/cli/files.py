"""Writing files: results, pictures, per-system names; never over an input."""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import IO

import typer

from ..errors import SpringnetError
from .app import EXIT_FAILED, EXIT_USAGE
from .inputs import STDIN
from .report import usage


@contextmanager
def destination(output: str | None, inputs: list[str]) -> Iterator[IO[str]]:
    """Standard output, or a temporary file beside ``output`` renamed onto it at the end."""
    if output is None:
        yield sys.stdout
        return
    target = os.path.realpath(output)
    for path in inputs:
        if path != STDIN and os.path.exists(path) and os.path.realpath(path) == target:
            typer.echo(f"springnet: --output {output} is one of the inputs: refusing to write over it", err=True)
            raise typer.Exit(EXIT_USAGE)
    folder = os.path.dirname(target) or "."
    try:
        handle, temporary = tempfile.mkstemp(prefix=".springnet-", suffix=".tmp", dir=folder)
    except OSError as exc:
        typer.echo(f"springnet: cannot write {output}: {exc.strerror or exc}", err=True)
        raise typer.Exit(EXIT_FAILED) from None
    done = False
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            yield stream
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, target)
        done = True
    finally:
        if not done:
            with suppress(OSError):
                os.unlink(temporary)


def need_extra(name: str) -> None:
    """An optional part that this run needs: a message and exit 1 when it is missing."""
    from ..extras import need

    try:
        need(name)
    except SpringnetError as exc:
        typer.echo(f"springnet: {exc}", err=True)
        raise typer.Exit(EXIT_FAILED) from None


def picture_path(path: str, files: list[str] | None = None) -> None:
    """A picture's path: .svg, .png or .pdf, and not one of the inputs; matplotlib there."""
    if not path.lower().endswith((".svg", ".png", ".pdf")):
        usage(f"--output {path}: a picture is .svg, .png or .pdf")
    need_extra("plot")
    target = os.path.realpath(path)
    for source in files or ():
        if source != STDIN and os.path.exists(source) and os.path.realpath(source) == target:
            usage(f"--output {path} is one of the inputs: refusing to write over it")


@contextmanager
def drawing() -> Iterator[None]:
    """A picture being written: a file that cannot be written is a message and exit 1."""
    try:
        yield
    except SpringnetError as exc:
        typer.echo(str(exc), err=True)
        raise typer.Exit(EXIT_FAILED) from None


def per_system(path: str, name: str) -> str:
    """``response.png`` for system ``a b`` → ``response-a_b.png``."""
    stem, _, suffix = path.rpartition(".")
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in name)
    return f"{stem}-{safe}.{suffix}"


def wrote(path: str) -> None:
    typer.echo(f"wrote {path} ({os.path.getsize(path):,} bytes)", err=True)
