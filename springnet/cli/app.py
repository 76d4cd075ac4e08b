"""The ``springnet`` command itself: the typer application, its root options and exit codes."""

from __future__ import annotations

from typing import Annotated

import typer

from .. import __version__

app = typer.Typer(
    name="springnet",
    no_args_is_help=True,
    rich_markup_mode="markdown",
    add_completion=True,  # --install-completion, --show-completion
    pretty_exceptions_enable=False,  # main() turns anything unforeseen into one line
)


EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


EXIT_INTERNAL = 70  # EX_SOFTWARE: a bug in springnet, said in one line


EXIT_BROKEN_PIPE = 128 + 13  # as a shell reports a process ended by SIGPIPE


def _version(value: bool) -> None:
    if value:
        typer.echo(f"springnet {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", "-V", callback=_version, is_eager=True, help="Print the version and exit."),
    ] = False,
) -> None:
    """Spring networks reduced to one equivalent stiffness, and the natural frequency they give.

    Example: springnet solve examples/fig-2-8.yaml
    """
