"""Pictures and studies: draw, plot, sweep and design."""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from typing import Annotated, Any

import typer

from ..errors import SpringnetError
from ..model import Failure, ModalResult, Result
from ..perf import collect_automatically
from ..pipeline import response as trajectory
from ..pipeline import solve_text
from ..render import row_in_units
from ..units import stiffness_of
from .app import EXIT_FAILED, EXIT_OK, app
from .files import PerSystem, drawing, picture, picture_path
from .inputs import each_file, sources_of
from .options import Duration, Files, Format, PictureOutput, Points, Strict, with_units
from .report import bad_value, progress_of, usage, write_records


def _solved_all(
    files: list[str] | None, only: str | None = None, strict: bool = False
) -> tuple[list[Result | ModalResult], int]:
    """Every system solved (only the one named ``only``, if given), failures and warnings
    told on stderr as solve tells them: (results, exit code so far). A system that was not
    asked for is not told of, and does not fail the run."""
    from ..pipeline import Options
    from ..render import diagnostics

    # Pictures and sweeps keep every result, and matplotlib's figures are full of cycles:
    # the collector runs by itself again here (the batch speed-up does not apply).
    collect_automatically()
    results: list[Result | ModalResult] = []
    failed: list[Failure] = []
    options = Options(strict=strict)
    for outcome in each_file(sources_of(files), lambda text, name: solve_text(text, name, options)):
        if isinstance(outcome, Failure):
            failed.append(outcome)
        else:
            results.append(outcome)
    if only is not None:
        chosen = [r for r in results if r.name == only]
        failed = [f for f in failed if f.name == only or f.name is None]
        if not chosen and not failed:
            names = ", ".join(r.name for r in results)
            bad_value("--system", f"{only}: no system of that name (there are: {names})")
        results = chosen
    for failure in failed:
        typer.echo(str(failure.error), err=True)
    for result in results:
        for line in diagnostics(result):
            typer.echo(line, err=True)
    return results, EXIT_FAILED if failed else EXIT_OK


def _solved(
    files: list[str] | None, only: str | None = None, strict: bool = False, *, done: str
) -> tuple[list[Result], int]:
    """As :func:`_solved_all`, for a command that takes one mass a system: a system of
    several masses fails, said to be not ``done`` (plotted, swept, …)."""
    results, code = _solved_all(files, only, strict)
    one = [r for r in results if isinstance(r, Result)]
    for r in results:
        if isinstance(r, ModalResult):
            typer.echo(f"{r.source}: {r.name}: several masses: not {done}", err=True)
    return one, EXIT_FAILED if len(one) < len(results) else code


def _plot_modes(files: list[str] | None, output: str, *, each: bool, strict: bool, count: int | None) -> None:
    """Each several-mass system's mode shapes: one picture, or one a system (NAME added)."""
    from ..draw import draw_modes

    results, code = _solved_all(files, strict=strict)
    several = [r for r in results if isinstance(r, ModalResult)]
    for r in results:
        if not isinstance(r, ModalResult):
            typer.echo(f"{r.source}: {r.name}: one mass: no mode shapes to draw", err=True)
            code = EXIT_FAILED
    if not several:
        raise typer.Exit(EXIT_FAILED)
    names = PerSystem(output)
    for r in several:
        with drawing():
            picture(names.name(r.name) if each or len(several) > 1 else output, draw_modes, r, count=count)
    raise typer.Exit(code)


@app.command()
def draw(
    files: Files = None,
    output: PictureOutput = "network.svg",
    steps: Annotated[bool, typer.Option("--steps", help="Draw the (first) system's reduction stage by stage.")] = False,
    strict: Strict = False,
) -> None:
    """Draw each network: supports as ground, the mass as a block, each spring with its k.

    Example: springnet draw examples/fig-2-8.yaml -o fig-2-8.svg --steps
    """
    from ..draw import draw as draw_networks

    picture_path(output, files)
    results, code = _solved_all(files, strict=strict)
    try:
        with drawing():
            picture(output, draw_networks, results, steps=steps)
    except ValueError as exc:
        typer.echo(f"springnet: {exc}", err=True)
        raise typer.Exit(EXIT_FAILED) from None
    raise typer.Exit(code)


@app.command()
def plot(
    files: Files = None,
    output: PictureOutput = "response.png",
    each: Annotated[
        bool, typer.Option("--each", help="One picture per system: NAME is added to the file's name.")
    ] = False,
    duration: Duration = None,
    points: Points = 1000,
    strict: Strict = False,
    modes: Annotated[
        bool,
        typer.Option("--modes", help="The mode shapes of each system of several masses, instead of the motion."),
    ] = False,
    count: Annotated[
        int | None,
        typer.Option(
            "--count", "-n", min=1, max=24, help="With --modes: how many modes (default 6).", show_default=False
        ),
    ] = None,
) -> None:
    """Plot x(t) from the initial conditions, with the decaying envelope when underdamped;
    or, with --modes, the mode shapes of systems of several masses.

    Example: springnet plot examples/damped.yaml -o damped.png

    Example: springnet plot examples/two-storey.yaml --modes -o modes.png
    """
    from ..draw import plot_motion

    picture_path(output, files)
    if modes:
        _plot_modes(files, output, each=each, strict=strict, count=count)
    results, code = _solved(files, strict=strict, done="plotted")
    moving = [r for r in results if r.motion is not None]
    for r in results:
        if r.motion is None:
            typer.echo(f"{r.source}: {r.name}: no initial conditions: not plotted", err=True)
            code = EXIT_FAILED
    tracks, plotted = [], []
    for r in moving:
        try:
            tracks.append(trajectory(r, duration, points))
            plotted.append(r)
        except SpringnetError as exc:
            typer.echo(str(exc), err=True)
            code = EXIT_FAILED
    moving = plotted
    if not moving:
        raise typer.Exit(EXIT_FAILED)
    names = PerSystem(output)
    if each:
        for track, r in zip(tracks, moving, strict=True):
            with drawing():
                picture(names.name(r.name), plot_motion, [track], [r])
    else:
        with drawing():
            picture(output, plot_motion, tracks, moving)
    raise typer.Exit(code)


@app.command()
@with_units
def sweep(
    files: Files = None,
    vary_spec: Annotated[
        str,
        typer.Option(
            "--vary",
            help="PARAMETER=start:stop:step, the stop included, in SI or with a unit ('k3=100:2000:50 N/m'): "
            "a spring's or damper's name, mass, weight, inertia, length, gravity, pivot_to_cm, or the path "
            "of any number (inertia.disc.radius, k1.shaft.d).",
        ),
    ] = "",
    fmt: Annotated[Format, typer.Option("--format", "-f", help="table, csv, json or ndjson.")] = Format.table,
    chart: Annotated[str | None, typer.Option("--output", "-o", help="Also plot f (and ζ) to this picture.")] = None,
    only: Annotated[str | None, typer.Option("--system", help="Only the system of this name.")] = None,
    strict: Strict = False,
    units: Any = None,
) -> None:
    """Solve each system across a range of one parameter: keq, f and ζ against it.

    Each value is tried by building the system again from its input with that value, so
    everything that follows from it (a pendulum's inertia about its pivot, a shaft's
    stiffness) follows. CSV columns: name, the parameter, keq, frequency, damping_ratio, error.

    Example: springnet sweep examples/fig-2-8.yaml --vary k3=100:2000:50 --format csv
    """
    from ..design import Range, RangeUnitError, Variation
    from ..design import sweep as run_sweep

    if "=" not in vary_spec:
        usage("--vary PARAMETER=start:stop:step is required, e.g. --vary k3=100:2000:50")
    parameter, _, spec = vary_spec.partition("=")
    try:
        span = Range.parse(spec)
    except SpringnetError as exc:
        bad_value("--vary", exc.message)
    if chart is not None:
        picture_path(chart, files)
        names = PerSystem(chart)
    results, code = _solved_all(files, only, strict)
    # each system, varied, its dimension, its values
    plans: list[tuple[Result | ModalResult, Variation, str, list[float]]] = []
    for r in results:
        try:
            variation = Variation(r.system, parameter)
            dimension = variation.parameter.dimension
            plans.append((r, variation, dimension, span.values(dimension)))
        except RangeUnitError as exc:
            bad_value("--vary", exc.message)
        except SpringnetError as exc:
            typer.echo(_about(r, exc), err=True)
            code = EXIT_FAILED

    def rows() -> Iterator[dict[str, Any]]:
        """Each point's row as it is solved: written at once (but for a table), and held
        only for the picture, so that a long sweep runs in bounded memory."""
        for r, variation, dimension, values in plans:
            drawn: list[dict[str, Any]] = []
            # In the range's own unit, a value is written as the range gives it: 1.3, not 1.3000000000000003.
            same = (
                units is not None and span.unit and units.unit(dimension).replace(" ", "") == span.unit.replace(" ", "")
            )
            written = span.decimals() if same else None
            solved = run_sweep(r.system, parameter, values, variation)
            points = progress_of(solved, len(values), f"{r.name}: {parameter}")
            for i, point in enumerate(points):
                row = {"name": r.name, **row_in_units(point.row(parameter), r.kind, {parameter: dimension}, units)}
                if written is not None:
                    row[parameter] = float(written[i])
                if chart is not None:
                    drawn.append(row)
                yield row
                del point
            if chart is not None:
                from ..draw import plot_sweep

                path = chart if len(plans) == 1 else names.name(r.name)
                with drawing():
                    picture(path, plot_sweep, r.name, parameter, drawn)

    stiffnesses = sorted({stiffness_of(r.kind) for r, *_ in plans})
    labels = {
        parameter: sorted({dimension for _, _, dimension, _ in plans}),
        "keq": stiffnesses,
        "frequency": ["frequency"],
    }
    columns = ["name", parameter, "keq", "frequency", "damping_ratio", "error"]
    write_records(rows(), columns, fmt, units, labels, {"damping_ratio": "ζ"})
    raise typer.Exit(code)


def _about(r: Result | ModalResult, exc: SpringnetError) -> str:
    """A sweep's or design's failure for one system: ``file:line: name: message``."""
    system = r.system
    line = exc.line if exc.line is not None else system.line
    if line is None and system.locate is not None:
        line = system.locate()
    where = f"{exc.file or system.file}:{line}" if line is not None else (exc.file or system.file or r.source)
    return f"{where}: {r.name}: {exc.message}"


#: What ``--target`` may name besides a frequency or a period: ``zeta=0.7``.
_RATIO = re.compile(r"\s*(?:ζ|zeta|ratio|damping[_ ]ratio)\s*[=:]?\s*(.+?)\s*", re.IGNORECASE)


#: "90% isolation at 1500 rpm": the share of the force the mounts keep from the supports.
_ISOLATION = re.compile(r"\s*([-+0-9.eE]+)\s*%\s*isolation\s+at\s+(.+?)\s*", re.IGNORECASE)


def _isolation_target(text: str) -> tuple[float, float] | None:
    """(the isolation as a fraction, the running frequency in Hz) of an isolation target,
    or ``None`` when ``text`` is not one."""
    from ..units import UnitError, to_si

    match = _ISOLATION.fullmatch(text)
    if match is None:
        return None
    try:
        share = float(match.group(1)) / 100.0
    except ValueError:
        bad_value("--target", f"cannot read {match.group(1)!r} as a percentage")
    if not (0.0 < share < 1.0):
        bad_value("--target", f"an isolation is above 0% and below 100%, got {match.group(1)}%")
    speed = match.group(2)
    try:
        running = float(speed) if _is_number(speed) else to_si(speed, "frequency")
    except UnitError as exc:
        bad_value("--target", str(exc))
    if not (0.0 < running < math.inf):
        bad_value("--target", f"the running frequency must be positive and finite, got {speed!r}")
    return share, running


def _target(text: str) -> tuple[float, str]:
    """``--target`` as (value, quantity): a frequency in Hz (a plain number, '12 Hz',
    '720 rpm', '31.4 rad/s'), a period in s ('1.2 s', '800 ms'), or a damping ratio
    ('zeta=0.7'). NaN, zero and negative targets are usage errors."""
    from ..units import UnitError, to_si

    ratio = _RATIO.fullmatch(text)
    try:
        if ratio:
            value, quantity = float(ratio.group(1)), "damping_ratio"
        elif _is_number(text):
            value, quantity = float(text), "frequency"
        else:
            try:
                value, quantity = to_si(text, "frequency"), "frequency"
            except UnitError as exc:
                try:
                    value, quantity = to_si(text, "time"), "period"
                except UnitError:
                    message = str(exc).replace("expected a frequency (cycles/time)", "expected a frequency or a period")
                    raise UnitError(message) from None
    except (UnitError, ValueError) as exc:
        bad_value("--target", str(exc) if isinstance(exc, UnitError) else f"cannot read {text!r} as a number")
    if not (math.isfinite(value) and value > 0):
        bad_value("--target", f"must be a positive finite frequency, period or damping ratio, got {text!r}")
    return value, quantity


@app.command()
@with_units
def design(
    files: Files = None,
    vary_name: Annotated[
        str,
        typer.Option("--vary", help="The parameter to find: a spring's or damper's name, mass, pivot_to_cm, …"),
    ] = "",
    target: Annotated[
        str | None,
        typer.Option(
            "--target",
            help="What to reach: a natural frequency ('12 Hz', '720 rpm', '31.4 rad/s'; a plain number is Hz), "
            "a period ('1.2 s'), a damping ratio ('zeta=0.7'), or an isolation of the force the mounts pass "
            "on ('90% isolation at 1500 rpm').",
        ),
    ] = None,
    target_ratio: Annotated[float | None, typer.Option("--target-ratio", help="The damping ratio ζ to reach.")] = None,
    fmt: Annotated[Format, typer.Option("--format", "-f", help="table, csv, json or ndjson.")] = Format.table,
    only: Annotated[str | None, typer.Option("--system", help="Only the system of this name.")] = None,
    strict: Strict = False,
    units: Any = None,
) -> None:
    """Find every value of one parameter that gives a target frequency, period or damping ratio.

    A bracketing root-finder over the parameter's physical range, to full precision;
    where the frequency rises and falls with the parameter (a compound pendulum's r),
    every root is reported, one row each. A target out of reach says what range can be
    reached, or the extreme value and where it is reached. JSON: name, parameter, value,
    target, achieved, quantity.

    Example: springnet design examples/fig-2-8.yaml --target "5 Hz" --vary k3
    """
    from ..design import Variation
    from ..design import design as find

    if not vary_name:
        usage("--vary PARAMETER is required: the spring, damper or quantity to find")
    if (target is None) == (target_ratio is None):
        usage("give --target (a frequency, a period or 'zeta=…') or --target-ratio (a damping ratio)")
    running = None
    isolation = _isolation_target(target) if target is not None else None
    if isolation is not None:
        (goal, running), quantity = isolation, "isolation"
    elif target is not None:
        goal, quantity = _target(target)
    else:
        goal, quantity = float(target_ratio), "damping_ratio"  # type: ignore[arg-type]
        if not (math.isfinite(goal) and goal > 0):
            bad_value("--target-ratio", f"must be a positive finite number, got {target_ratio}")
    results, code = _solved_all(files, only, strict)
    rows: list[dict[str, Any]] = []
    dimensions: dict[str, str] = {}
    for r in progress_of(results, len(results), "design"):
        try:
            variation = Variation(r.system, vary_name)
            dimension = variation.parameter.dimension
            found = find(r.system, vary_name, goal, quantity, units, variation, running)
        except SpringnetError as exc:
            typer.echo(_about(r, exc), err=True)
            code = EXIT_FAILED
            continue
        dimensions[r.name] = dimension
        if len(found) > 1:
            from ..units import quantity_text

            values = ", ".join(quantity_text(d.value, dimension, units) for d in found)
            said = _about(r, SpringnetError(f"{len(found)} values of {vary_name} give the target: {values}"))
            where, _, rest = said.partition(f": {r.name}: ")
            typer.echo(f"{where}: note: {r.name}: {rest}", err=True)
        goal_dimension = {"frequency": "frequency", "period": "time"}.get(quantity)
        dims = {
            "value": dimension,
            **({"target": goal_dimension, "achieved": goal_dimension} if goal_dimension else {}),
        }
        rows.extend(row_in_units(d.to_dict(), r.kind, dims, units) for d in found)
    goal_dims = {"frequency": ["frequency"], "period": ["time"]}.get(quantity, [])
    labels = {"value": sorted(set(dimensions.values())), "target": goal_dims, "achieved": goal_dims}
    columns = ["name", "parameter", "value", "target", "achieved", "quantity"]
    write_records(rows, columns, fmt, units, labels)
    raise typer.Exit(code)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
