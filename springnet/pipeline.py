"""The whole job for one system or one text: load → reduce → dynamics."""

from __future__ import annotations

from collections.abc import Iterator

from .dynamics import natural
from .errors import SpringnetError, UnsolvableError
from .loader import iter_systems
from .model import Failure, Outcome, Result, System
from .reduce import reduce_system


def solve_system(system: System) -> Result:
    """Reduce the network and find the natural frequency; raises a ``SpringnetError``."""
    reduction = reduce_system(system)
    try:
        oscillation = natural(reduction.keq, system.mass)
    except UnsolvableError as exc:
        raise UnsolvableError(exc.message, file=system.file, line=system.line, field="mass") from None
    return Result(system=system, reduction=reduction, oscillation=oscillation)


def solve_text(text: str, file: str = "<input>", *, fast: bool = True) -> Iterator[Outcome]:
    """Every system in ``text``, solved, or a :class:`Failure` saying why not.

    A user's mistake in one system never stops the others; nothing here raises for one.
    """
    for item in iter_systems(text, file, fast=fast):
        if isinstance(item, Failure):
            yield item
            continue
        try:
            yield solve_system(item)
        except SpringnetError as exc:
            if exc.line is None and item.locate is not None:
                exc.line = item.locate()
            yield Failure(name=item.name, source=item.source, error=exc)
