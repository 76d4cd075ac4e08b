"""Writing files: results, pictures, per-system names; never over an input."""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import IO, Any

import typer

from ..errors import SpringnetError
from .app import EXIT_FAILED
from .inputs import STDIN
from .report import usage_line


def _refuse_inputs(output: str, inputs: list[str] | None) -> None:
    """A usage error when ``output`` is one of the inputs: springnet never writes over one."""
    for source in inputs or ():
        if source == STDIN or not os.path.exists(source) or not os.path.exists(output):
            continue
        with suppress(OSError):
            if os.path.samefile(source, output):
                usage_line(f"--output {output} is one of the inputs: refusing to write over it")


@contextmanager
def written(output: str | None, inputs: list[str] | None = None, *, binary: bool = False) -> Iterator[IO[Any]]:
    """The stream to write results (or, ``binary``, a picture) to, the one way springnet
    writes every file.

    - ``None`` or ``-``: standard output.
    - A device, a FIFO, ``/dev/stdout``: written directly, never replaced.
    - A regular file: a temporary file beside it, renamed into place when complete, so the
      file is never half-written; an existing file keeps its mode (and owner, where that
      can be kept); a new one follows the umask. A failure (no space, no folder, a name too
      long, SIGTERM or SIGHUP) removes the temporary file and leaves the old one as it was.
    - Never one of ``inputs``.

    A file that cannot be written is a message and exit code 1.
    """
    if output is None or output == STDIN:
        yield sys.stdout.buffer if binary else sys.stdout
        return
    _refuse_inputs(output, inputs)
    try:
        existing: os.stat_result | None = os.stat(output)
    except OSError:
        existing = None
    if existing is not None and not stat.S_ISREG(existing.st_mode):
        with _failures(output):
            with open(output, "wb" if binary else "w", **({} if binary else _TEXT)) as direct:  # noqa: PTH123
                yield direct
        return
    folder = os.path.dirname(os.path.abspath(output))
    temporary = None
    with _failures(output), _removed_on_signal() as pending:
        try:
            handle, temporary = tempfile.mkstemp(prefix=".springnet-", suffix=".tmp", dir=folder)
            pending.append(temporary)
            with os.fdopen(handle, "wb" if binary else "w", **({} if binary else _TEXT)) as stream:
                yield stream
                stream.flush()
                os.fsync(stream.fileno())
            _keep_mode(temporary, existing)
            os.replace(temporary, output)
            pending.remove(temporary)
            temporary = None
        finally:
            if temporary is not None:
                with suppress(OSError):
                    os.unlink(temporary)


_TEXT: dict[str, Any] = {"encoding": "utf-8", "newline": ""}


def _keep_mode(temporary: str, existing: os.stat_result | None) -> None:
    """The new file's mode: the old file's (and its owner), or what the umask allows."""
    if existing is not None:
        os.chmod(temporary, stat.S_IMODE(existing.st_mode))
        with suppress(OSError, AttributeError):  # only root may give a file away
            os.chown(temporary, existing.st_uid, existing.st_gid)
        return
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(temporary, 0o666 & ~umask)


@contextmanager
def _failures(output: str) -> Iterator[None]:
    """An OSError while writing ``output``: one line naming it, exit code 1."""
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as exc:
        typer.echo(f"springnet: cannot write {output}: {exc.strerror or exc}", err=True)
        raise typer.Exit(EXIT_FAILED) from None


@contextmanager
def _removed_on_signal() -> Iterator[list[str]]:
    """Files to remove if SIGTERM or SIGHUP ends the process while they are written."""
    import signal
    import threading

    pending: list[str] = []
    if threading.current_thread() is not threading.main_thread():  # signals go to the main thread only
        yield pending
        return

    def remove_and_end(number: int, _frame: Any) -> None:
        for path in pending:
            with suppress(OSError):
                os.unlink(path)
        signal.signal(number, signal.SIG_DFL)
        os.kill(os.getpid(), number)

    saved = {n: signal.signal(n, remove_and_end) for n in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield pending
    finally:
        for number, handler in saved.items():
            signal.signal(number, handler)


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
        usage_line(f"--output {path}: a picture is .svg, .png or .pdf")
    need_extra("plot")
    _refuse_inputs(path, files)


def picture(path: str, draw: Any, *args: Any, **kwargs: Any) -> None:
    """``draw(*args, stream, format, **kwargs)`` written to ``path`` as :func:`written`
    writes every file; then "wrote PATH" on stderr."""
    with written(path, binary=True) as stream:
        draw(*args, stream, os.path.splitext(path)[1].lstrip(".").lower(), **kwargs)
    wrote(path)


class PerSystem:
    """Files of one run, one a system: ``response.png`` for system ``a b`` is
    ``response-a_b.png``; names that would be the same file (``a b``, ``a_b``, ``a/b``)
    get distinct ones (``response-a_b-2.png``)."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.taken: set[str] = set()

    def name(self, system: str) -> str:
        stem, dot, suffix = self.path.rpartition(".")
        if not dot:
            stem, suffix = self.path, ""
        safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in system)[:100] or "_"
        candidate, n = f"{stem}-{safe}", 1
        while candidate.lower() in self.taken:  # case too: some file systems fold it
            n += 1
            candidate = f"{stem}-{safe}-{n}"
        self.taken.add(candidate.lower())
        return f"{candidate}.{suffix}" if suffix else candidate


def wrote(path: str) -> None:
    typer.echo(f"wrote {path} ({os.path.getsize(path):,} bytes)", err=True)


@contextmanager
def drawing() -> Iterator[None]:
    """A picture being drawn: a part that is missing (matplotlib) is a message and exit 1."""
    try:
        yield
    except SpringnetError as exc:
        typer.echo(str(exc), err=True)
        raise typer.Exit(EXIT_FAILED) from None
