"""Options declared once, used by every command that takes them (as pip's cmdoptions)."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from enum import Enum
from typing import Annotated, Any, TypeVar

import typer

#: --jobs at most: more processes than this only share the same cores.
MAX_JOBS = 4 * (os.cpu_count() or 1)


class Method(str, Enum):
    auto = "auto"
    series_parallel = "series-parallel"
    nodal = "nodal"


class UnitSystem(str, Enum):
    si = "si"
    us = "us"


class Format(str, Enum):
    table = "table"
    json = "json"
    ndjson = "ndjson"
    csv = "csv"


Files = Annotated[
    list[str] | None,
    typer.Argument(
        metavar="FILE...",
        help="YAML files, one or more systems each; '-' or none reads standard input.",
        show_default=False,
    ),
]


class Spacing(str, Enum):
    log = "log"
    linear = "linear"


class Quantity(str, Enum):
    receptance = "receptance"
    mobility = "mobility"
    accelerance = "accelerance"
    transmissibility = "transmissibility"


class Normalize(str, Enum):
    max = "max"
    mass = "mass"


Count = Annotated[
    int | None,
    typer.Option(
        "--count",
        "-n",
        min=1,
        max=100_000,
        help="Several masses: the lowest N modes (default: all of a system of up to 1000 masses, else the lowest 10).",
        show_default=False,
    ),
]

NormalizeOption = Annotated[
    Normalize,
    typer.Option("--normalize", help="Mode shapes: max |φ| = 1, or mass: φᵀMφ = 1."),
]

Matrices = Annotated[
    bool,
    typer.Option(
        "--matrices", help="Several masses, in JSON: the stiffness, mass and damping matrices between the masses (SI)."
    ),
]


Output = Annotated[
    str | None,
    typer.Option(
        "--output",
        "-o",
        help="Write to this file instead of standard output: atomically (a temporary file renamed "
        "into place, so never half-written), and never over one of the inputs.",
        show_default=False,
    ),
]


#: The output unit options, declared once: (parameter, dimension, option, help).
UNIT_OPTIONS = (
    ("stiffness_unit", "stiffness", "--stiffness-unit", "e.g. `kN/m`, `lbf/in`."),
    ("torsional_stiffness_unit", "torsional stiffness", "--torsional-stiffness-unit", "e.g. `N*m/deg`, `lbf*ft/rad`."),
    ("mass_unit", "mass", "--mass-unit", "e.g. `g`, `lb`."),
    ("inertia_unit", "moment of inertia", "--inertia-unit", "e.g. `g*cm^2`, `lb*in^2`."),
    ("length_unit", "length", "--length-unit", "e.g. `mm` (speeds follow: mm/s)."),
    ("angle_unit", "angle", "--angle-unit", "e.g. `deg`."),
    ("frequency_unit", "frequency", "--frequency-unit", "e.g. `rpm`, `kHz`, `rad/s` (f·2π)."),
    ("omega_unit", "angular velocity", "--omega-unit", "e.g. `rpm`, `deg/s`, `Hz` (ω/2π)."),
    ("period_unit", "time", "--period-unit", "e.g. `ms`."),
    ("force_unit", "force", "--force-unit", "e.g. `kN`, `lbf`."),
    ("torque_unit", "torque", "--torque-unit", "e.g. `N*mm`, `lbf*in`."),
    ("damping_unit", "damping coefficient", "--damping-unit", "e.g. `N*s/mm`, `lbf*s/in`."),
    ("energy_unit", "energy", "--energy-unit", "e.g. `mJ`, `lbf*in`."),
)


F = TypeVar("F", bound=Callable[..., Any])


def with_units(command: F) -> F:
    """Give ``command`` the output unit options (``--units`` and one a quantity), read
    into one ``units`` argument: an OutputUnits, or ``None`` for plain SI."""
    import functools
    import inspect

    signature = inspect.signature(command, eval_str=True)
    kept = [p for name, p in signature.parameters.items() if name != "units"]
    keyword = inspect.Parameter.KEYWORD_ONLY
    added = [
        inspect.Parameter(
            "units_system",
            keyword,
            default=UnitSystem.si,
            annotation=Annotated[
                UnitSystem, typer.Option("--units", help="Output units: si, or us (lbf/in, lb, in, lbf, …).")
            ],
        ),
        *(
            inspect.Parameter(
                name, keyword, default=None, annotation=Annotated[str | None, typer.Option(flag, help=text)]
            )
            for name, _, flag, text in UNIT_OPTIONS
        ),
    ]

    @functools.wraps(command)
    def run(*args: Any, **kwargs: Any) -> Any:
        system = kwargs.pop("units_system")
        overrides = {dimension: kwargs.pop(name) for name, dimension, _, _ in UNIT_OPTIONS}
        return command(*args, units=_output_units(system, overrides), **kwargs)

    run.__signature__ = signature.replace(parameters=[*kept, *added])  # type: ignore[attr-defined]
    run.__annotations__ = {p.name: p.annotation for p in [*kept, *added]}
    return run  # type: ignore[return-value]


Strict = Annotated[
    bool,
    typer.Option(
        "--strict",
        help="Fail a system over what is otherwise a warning: springs or dampers that carry no load "
        "(a misspelled support, a node missing from ground).",
    ),
]


def _output_units(system: UnitSystem, overrides: dict[str, str | None]) -> Any:
    """The output units asked for, or ``None`` for plain SI (pint is not even imported)."""
    given = {dimension: unit for dimension, unit in overrides.items() if unit is not None}
    if system is UnitSystem.si and not given:
        return None
    from ..units import OutputUnits, UnitError

    try:
        return OutputUnits(system.value, given)
    except UnitError as exc:
        # "--stiffness-unit: give a unit alone …": the option, then what is wrong with its value.
        option, _, why = str(exc).partition(": ")
        if not option.startswith("--"):
            option, why = "--units", str(exc)
        raise typer.BadParameter(why, param_hint=f"'{option}'") from None


#: The most samples a response or plot may ask for.
MAX_POINTS = 10_000_000


def _finite_seconds(value: float | None) -> float | None:
    """``--duration`` is finite, too: its range (at least 0) lets inf and NaN through."""
    if value is not None and not math.isfinite(value):
        raise typer.BadParameter(f"must be a finite number of seconds, got {value}")
    return value


Duration = Annotated[
    float | None,
    typer.Option(
        "--duration",
        min=0.0,
        callback=_finite_seconds,
        help="How long to follow the motion, in s. Default: five periods (at the amplitude).",
    ),
]


Points = Annotated[
    int, typer.Option("--points", min=2, max=MAX_POINTS, help="How many samples, evenly spaced from t = 0.")
]


PictureOutput = Annotated[str, typer.Option("--output", "-o", help="The picture: .svg, .png or .pdf.")]
