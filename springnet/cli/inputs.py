"""Reading the inputs: files and standard input, whole or as a stream of blocks."""

from __future__ import annotations

import codecs
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import suppress
from typing import IO, Any, TypeVar

import typer

from ..errors import SourceError, SpringnetError
from ..model import Failure
from .app import EXIT_USAGE

STDIN = "-"


def _open(path: str) -> IO[bytes]:
    """A file opened to read, or a :class:`SourceError` saying why it cannot be."""
    try:
        return open(path, "rb")  # noqa: SIM115 - the caller closes it
    except IsADirectoryError:
        raise SourceError("cannot read: it is a directory", file=path) from None
    except FileNotFoundError:
        raise SourceError("cannot read: no such file", file=path) from None
    except PermissionError:
        raise SourceError("cannot read: permission denied", file=path) from None
    except OSError as exc:
        raise _unreadable(exc, path) from None


def _unreadable(exc: OSError, name: str) -> SourceError:
    return SourceError(f"cannot read: {exc.strerror or exc}", file=name)


def read_whole(path: str, progress: Any = None) -> tuple[str, str]:
    """(source name, text) of a file, or of standard input for ``-``."""
    name = "<stdin>" if path == STDIN else path
    fh = _stdin() if path == STDIN else _open(path)
    try:
        data = fh.read()
    except OSError as exc:
        raise _unreadable(exc, name) from None
    finally:
        if path != STDIN:
            fh.close()
    if progress is not None:
        progress.read(len(data))
    # As when streamed: a byte that is not UTF-8 fails only its own document (see yamlio).
    return name, data.decode("utf-8", errors="surrogateescape")


def _stdin() -> IO[bytes]:
    """Standard input's bytes, or a SourceError if it is closed."""
    if sys.stdin is None or getattr(sys.stdin, "buffer", None) is None:
        raise SourceError("cannot read: standard input is closed", file="<stdin>")
    return sys.stdin.buffer


def sources_of(files: list[str] | None) -> list[str]:
    if not files:
        if sys.stdin is None or sys.stdin.isatty():
            typer.echo("springnet: no input: give a YAML file, or '-' to read standard input", err=True)
            raise typer.Exit(EXIT_USAGE)
        return [STDIN]
    return files


T = TypeVar("T")


def each_file(
    files: list[str],
    job: Callable[[Any, str], Iterable[T]],
    *,
    stream: bool = True,
    progress: Any = None,
    waiting: Callable[[], None] | None = None,
) -> Iterator[T | Failure]:
    """``job(text, name)`` over each file; an unreadable file is a failure of its own.

    With ``stream``, ``text`` is the file's text in blocks as it is read (``job`` takes
    either), so that a pipe's systems are solved as they arrive, in memory that does not
    grow; without it, the whole text. ``progress`` (a ProgressCount) hears of the bytes read;
    ``waiting()`` is called before each block is read (what may wait for a pipe's writer).
    """
    for path in files:
        try:
            name, text = _lines(path, progress, waiting) if stream else read_whole(path, progress)
        except SpringnetError as exc:
            yield Failure(name=None, source=path, error=exc)
            continue
        try:
            yield from job(text, name)
        except SourceError as exc:  # the file could not be read to its end
            yield Failure(name=None, source=name, error=exc)


def _lines(path: str, progress: Any = None, waiting: Callable[[], None] | None = None) -> tuple[str, Iterator[str]]:
    """(source name, the text in blocks as it is read) of a file, or of standard input.

    Nothing is held but the document being read, so a batch of any length runs in the
    same memory, and a pipe's systems are solved as they come. A byte that is not UTF-8
    is kept as a lone surrogate (``surrogateescape``): it fails only its own document.
    """
    read = progress.read if progress is not None else None
    if path == STDIN:
        return "<stdin>", _decoded(_stdin(), "<stdin>", close=False, read=read, waiting=waiting)
    return path, _decoded(_open(path), path, close=True, read=read, waiting=waiting)


#: Bytes read at a time: whatever has arrived, up to this.
BLOCK = 1 << 16


def _decoded(
    raw: IO[bytes],
    name: str,
    *,
    close: bool,
    read: Callable[[int], None] | None = None,
    waiting: Callable[[], None] | None = None,
) -> Iterator[str]:
    """The text of ``raw`` in blocks, each as soon as it arrives (``read1``: what a pipe
    has), each block's size told to ``read``, ``waiting()`` called before each is read;
    ``raw`` is closed at the end if ``close``."""
    decoder = codecs.getincrementaldecoder("utf-8")("surrogateescape")
    take = getattr(raw, "read1", raw.read)
    try:
        while True:
            if waiting is not None:
                waiting()  # (not in the reading's try: a write that fails is the output's error)
            try:
                block = take(BLOCK)
            except OSError as exc:
                raise _unreadable(exc, name) from None
            if not block:
                break
            if read is not None:
                read(len(block))
            yield decoder.decode(block)
        if rest := decoder.decode(b"", final=True):
            yield rest
    finally:
        if close:
            raw.close()


def size_of(sources: list[str]) -> int | None:
    """The bytes in all ``sources``, or ``None`` when one is a pipe (or not a plain file)."""
    total = 0
    for path in sources:
        if path == STDIN or not os.path.isfile(path):
            return None
        with suppress(OSError):
            total += os.path.getsize(path)
    return total
