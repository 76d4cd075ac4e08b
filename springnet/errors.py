"""springnet's exceptions: one root, each subclass also a matching builtin.

Every error for a user's mistake carries where it happened (file, line, field) so that the
CLI can print ``file:line: field: message`` and nothing more.
"""

from __future__ import annotations

from typing import TypeVar


def clipped(text: str, limit: int = 40) -> str:
    """``text`` as a message echoes it: at most ``limit`` characters, ``…`` where cut."""
    return text if len(text) <= limit else text[: limit - 1] + "…"


class SpringnetError(Exception):
    """Root of every error springnet raises for a user's input.

    ``file``, ``line`` and ``field`` say where; ``message`` says what. ``str()`` joins them
    as ``file:line: field: message``, leaving out the parts that are not known.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        field: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.field = field

    @property
    def location(self) -> str:
        """``file:line`` (or the part that is known), empty when nothing is."""
        if self.file is None:
            return f"line {self.line}" if self.line is not None else ""
        return f"{self.file}:{self.line}" if self.line is not None else self.file

    def __str__(self) -> str:
        parts = [p for p in (self.location, self.field) if p]
        return ": ".join([*parts, self.message])

    def __reduce__(self):  # type: ignore[no-untyped-def]
        # Keep the keyword-only fields when the error crosses a process boundary.
        return (_rebuild, (type(self), self.message, self.file, self.line, self.field))


def _rebuild(
    cls: type[SpringnetError], message: str, file: str | None, line: int | None, field: str | None
) -> SpringnetError:
    return cls(message, file=file, line=line, field=field)


E = TypeVar("E", bound="SpringnetError")


def bare(error: E) -> E:
    """``error`` without the frames it was raised from, to be kept (in a Failure, say).

    A kept traceback holds its frames and everything they hold: a cycle that only the
    cyclic collector frees, which the command line runs only now and then.
    """
    error.__traceback__ = None
    error.__context__ = None
    return error


class InputError(SpringnetError, ValueError):
    """The input cannot be read as a springnet system (bad YAML, bad field)."""


class YAMLSyntaxError(InputError):
    """The text is not well-formed YAML, or uses YAML that springnet refuses."""


class FieldError(InputError):
    """A field is missing, unknown, or has a value springnet cannot use."""


class StrictError(InputError):
    """With ``--strict``: what would be a warning (springs that carry no load) fails."""


class SourceError(SpringnetError, OSError):
    """A file cannot be opened or read."""


class MissingExtraError(SpringnetError, ImportError):
    """An optional part of springnet (an extra: pictures, formulas) is not installed."""


class UnsolvableError(SpringnetError, ArithmeticError):
    """A valid system that has no natural frequency, or none springnet can find."""


class FreeBodyError(UnsolvableError):
    """The mass is joined to no support by springs: it is free, with no natural frequency."""


class RigidBodyError(UnsolvableError):
    """Rigid links fix the mass to a support: nothing is left to vibrate."""


class NotSeriesParallelError(UnsolvableError):
    """Series and parallel rules alone cannot reduce the network to one spring."""
