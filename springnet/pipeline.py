"""The whole job for one system or one text: load → reduce → dynamics."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

from .dynamics import natural
from .errors import SpringnetError, UnsolvableError
from .loader import iter_systems
from .model import Failure, Outcome, Result, System
from .reduce import reduce_system


@dataclass(frozen=True)
class Options:
    """What to work out beyond keq and the natural frequency."""

    method: str = "auto"  # see reduce.reduce_system
    loads: bool = False  # each spring's deflection, force and energy, and the sensitivities
    sensitivity: bool = False  # the sensitivities alone
    formula: bool = False  # keq as a formula in the springs' names


def solve_system(system: System, options: Options | None = None) -> Result:
    """Reduce the network and find the natural frequency; raises a ``SpringnetError``."""
    options = options or Options()
    reduction = reduce_system(system, options.method)
    if not 0.0 < reduction.keq < math.inf:
        raise UnsolvableError(
            f"keq is beyond the range of floating-point numbers ({reduction.keq!r}): "
            "the stiffnesses are too far apart to combine",
            file=system.file,
            line=system.line,
            field="springs",
        )
    try:
        oscillation = natural(reduction.keq, system.mass)
    except UnsolvableError as exc:
        raise UnsolvableError(exc.message, file=system.file, line=system.line, field="mass") from None
    loads = formula = None
    if options.loads or options.sensitivity:
        from .loads import static_loads

        loads = static_loads(system, reduction, oscillation)
    if options.formula:
        from .formula import keq_formula

        formula = keq_formula(system, reduction)
    return Result(
        system=system,
        reduction=reduction,
        oscillation=oscillation,
        loads=loads,
        formula=formula,
        sensitivity_only=options.sensitivity and not options.loads,
    )


def solve_text(
    text: str, file: str = "<input>", options: Options | None = None, *, fast: bool = True
) -> Iterator[Outcome]:
    """Every system in ``text``, solved, or a :class:`Failure` saying why not.

    A user's mistake in one system never stops the others; nothing here raises for one.
    """
    for item in iter_systems(text, file, fast=fast):
        if isinstance(item, Failure):
            yield item
            continue
        try:
            yield solve_system(item, options)
        except SpringnetError as exc:
            if exc.line is None and item.locate is not None:
                exc.line = item.locate()
            yield Failure(name=item.name, source=item.source, error=exc)
