"""The entry point: what a shell can do to the process (closed streams, a gone reader)."""

from __future__ import annotations

import io
import os
import sys

import typer

from ..perf import collect_by_hand
from .app import EXIT_FAILED, EXIT_INTERNAL, EXIT_OK, EXIT_USAGE, app
from .report import reader_gone


class _Closed(io.TextIOBase):
    """Standard output closed by the shell (``>&-``): any write fails, as on a bad descriptor."""

    encoding = "utf-8"

    def write(self, _text: str) -> int:
        import errno

        raise OSError(errno.EBADF, "standard output is closed")

    def isatty(self) -> bool:
        return False


def main() -> None:
    """Entry point of the ``springnet`` script: exit codes for everything a shell does to it.

    A closed stderr (``2>&-``) loses the messages, not the results; a closed stdout
    (``>&-``) is a clean failure; a reader that goes (``| head``) ends quietly with 141;
    Python's own warnings never reach the terminal; and a bug is one line, exit 70.
    """
    import errno
    import signal
    import warnings

    warnings.simplefilter("ignore")
    if hasattr(signal, "SIGPIPE"):  # a reader that goes ends the process, quietly, as cat
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    if sys.stderr is None:
        sys.stderr = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115 - for the life of the process
    if sys.stdout is None:
        sys.stdout = _Closed()
    collect_by_hand()
    # click's (typer ships its own copy): the root of its usage errors.
    usage_error: type[Exception] = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")
    try:
        # Not standalone: click's own handling would end a gone reader with 1, not 141.
        code = app(prog_name="springnet", standalone_mode=False)
    except usage_error as exc:  # a usage error: typer's own message, exit 2
        from typer import rich_utils

        rich_utils.rich_format_error(exc)  # type: ignore[arg-type]
        sys.exit(getattr(exc, "exit_code", EXIT_USAGE))
    except typer.Abort:  # end of input at a prompt
        sys.exit(EXIT_FAILED)
    except BrokenPipeError:
        sys.exit(reader_gone())
    except KeyboardInterrupt:
        sys.exit(130)
    except OSError as exc:
        if exc.errno == errno.EPIPE:
            sys.exit(reader_gone())
        reason = "standard output is closed" if exc.errno == errno.EBADF else (exc.strerror or str(exc))
        print(f"springnet: cannot write the results: {reason}", file=sys.stderr)
        sys.exit(EXIT_FAILED)
    except Exception as exc:  # noqa: BLE001 - never a traceback: one line, and a code of its own
        print(f"springnet: internal error ({type(exc).__name__}: {str(exc)[:200]}); please report it", file=sys.stderr)
        sys.exit(EXIT_INTERNAL)
    sys.exit(code if isinstance(code, int) else EXIT_OK)
