"""The ``springnet`` command: the only package that touches argv, files and exit codes.

Exit codes: 0 when every system was solved (or checked), 1 when any system or file
failed, 2 for a usage error, 70 for a bug, 130 when interrupted, 141 when the reader of
the output has gone (``| head -1``).

- :mod:`.app`: the typer application and its exit codes;
- :mod:`.options`: every option, declared once;
- :mod:`.inputs`: files and standard input, read whole or as a stream;
- :mod:`.files`: every file springnet writes;
- :mod:`.report`: messages, exit codes and progress, on stderr;
- :mod:`.solve` (solve, check, response, schema), :mod:`.studies` (draw, plot, sweep,
  design) and :mod:`.study` (study): the commands, thin: parse, call the library, render;
- :mod:`.shell`: the entry point, and what a shell can do to the process.
"""

from __future__ import annotations

from . import solve, studies, study  # noqa: F401 - registers the commands
from .app import app
from .shell import main

__all__ = ["app", "main"]
