"""The commands that solve: solve, check, response and schema."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterable, Iterator
from typing import Annotated, Any

import typer

from ..batch import quick_options, solve_quickly
from ..errors import SpringnetError
from ..loader import iter_systems
from ..model import EnergySystem, Failure, MultiMass, Outcome, Pendulum
from ..pipeline import Options, solve_items, solve_text
from ..pipeline import response as trajectory
from ..render import DEFAULT_MAX_STEPS, ProgressCount, diagnostics, render, render_modes, write_frf, write_response
from .app import EXIT_FAILED, EXIT_OK, app
from .files import need_extra
from .files import written as output_to
from .inputs import each_file, read_whole, size_of, sources_of
from .options import (
    MAX_JOBS,
    Count,
    Duration,
    Files,
    Format,
    Matrices,
    Method,
    Normalize,
    NormalizeOption,
    Output,
    Points,
    Quantity,
    Spacing,
    Strict,
    with_units,
)
from .report import (
    PROGRESS_AFTER,
    counted,
    counted_text,
    counting,
    is_terminal,
    reader_gone,
    report_quietly,
    shows_progress,
)


@app.command()
@with_units
def solve(
    files: Files = None,
    fmt: Annotated[
        Format, typer.Option("--format", "-f", help="Output: table for people; json, ndjson or csv for programs.")
    ] = Format.table,
    all_steps: Annotated[
        bool, typer.Option("--all-steps", help="Show every reduction step in the table (else the first 40).")
    ] = False,
    loads: Annotated[
        bool,
        typer.Option(
            "--loads",
            help="Each spring's deflection, force and energy under the static force at the mass "
            "(`force:` in the file, default 1 N), and ∂f/∂k for every spring.",
        ),
    ] = False,
    sensitivity: Annotated[
        bool, typer.Option("--sensitivity", help="∂f/∂k for every spring: which to stiffen to raise f most.")
    ] = False,
    formula: Annotated[bool, typer.Option("--formula", help="keq as a formula in the springs' names.")] = False,
    method: Annotated[
        Method,
        typer.Option(
            "--method",
            help="auto: series-parallel rules, then nodal analysis of what they leave; "
            "series-parallel: the rules alone; nodal: nodal analysis of the whole network.",
        ),
    ] = Method.auto,
    units: Any = None,
    output: Output = None,
    strict: Strict = False,
    count: Count = None,
    normalize: NormalizeOption = Normalize.max,
    matrices: Matrices = False,
    jobs: Annotated[
        int,
        typer.Option(
            "--jobs",
            "-j",
            min=1,
            max=MAX_JOBS,
            help="Solve a batch on this many processes (at most 4 a CPU); results stay in input order.",
        ),
    ] = 1,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Solve a batch on a Dask cluster: processes (a LocalCluster, one worker a CPU), or a scheduler's "
            "address (tcp://host:8786) or scheduler file; results stay in input order. Needs springnet[dask].",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Reduce each system's springs to keq and report ω, f and T.

    Results go to standard output; messages to standard error. Exit code 0 when every
    system was solved, 1 when any failed, 2 for a usage error.

    Example: springnet solve examples/fig-2-8.yaml --format json

    Example: springnet solve examples/bridge.yaml --loads --formula
    """
    chosen = units
    if formula:
        need_extra("formula")
    sources = sources_of(files)
    options = Options(
        method=method.value,
        loads=loads,
        sensitivity=sensitivity,
        formula=formula,
        strict=strict,
        count=count,
        normalize=normalize.value,
    )
    if scheduler is not None and scheduler != "local":
        _solve_on_cluster(scheduler, sources, options, fmt, chosen, output, all_steps, matrices)
    if jobs > 1 and fmt is not Format.table and not matrices:
        _solve_on(jobs, sources, options, fmt.value, chosen, output)
    with output_to(output, sources) as out:
        progress = ProgressCount(PROGRESS_AFTER, size_of(sources)) if shows_progress(out) else None
        # Streamed results are flushed whenever springnet is about to wait for input, and at
        # the end, not one by one (a write a system): a pipe's reader still has each result
        # before springnet waits for the next document. On a terminal, each as it comes.
        each = jobs > 1 or is_terminal(out)
        waiting = None if each else out.flush
        outcomes: Iterable[Outcome]
        if jobs > 1:
            from ..parallel import solve_parallel

            # Whole texts: the documents are shared out before any is read.
            outcomes = each_file(
                sources,
                lambda text, name: solve_parallel(text, name, options, jobs=jobs),
                stream=False,
                progress=progress,
            )
        elif progress is not None:
            outcomes = each_file(
                sources,
                lambda text, name: solve_items(counted(iter_systems(text, name), progress, name), options),
                progress=progress,
                waiting=waiting,
            )
        elif fmt is not Format.table and (chosen is None or chosen.plain) and quick_options(options):
            # Straight from the data to the JSON object where a system allows (springnet.batch).
            outcomes = each_file(sources, lambda text, name: solve_quickly(text, name, options), waiting=waiting)
        else:
            outcomes = each_file(sources, lambda text, name: solve_text(text, name, options), waiting=waiting)
        if progress is not None:
            outcomes = counting(outcomes, progress)
        code = _rendered(outcomes, out, fmt, all_steps=all_steps, units=chosen, matrices=matrices, each=each)
    raise typer.Exit(code)


def _rendered(
    outcomes: Iterable[Any], out: Any, fmt: Format, *, all_steps: bool, units: Any, matrices: bool, each: bool = True
) -> int:
    """``outcomes`` written to ``out`` as ``solve`` writes them; the exit code."""
    written = render(
        outcomes,
        out,
        fmt.value,
        terminal=is_terminal(out),
        max_steps=None if all_steps else DEFAULT_MAX_STEPS,
        units=units,
        matrices=matrices,
        each=each,
    )
    return report_quietly(written)


@app.command()
@with_units
def modes(
    files: Files = None,
    count: Count = None,
    normalize: NormalizeOption = Normalize.max,
    matrices: Matrices = False,
    fmt: Annotated[
        Format,
        typer.Option(
            "--format",
            "-f",
            help="table; json or ndjson (each system's object, with its modes); csv (a row a mode).",
        ),
    ] = Format.table,
    output: Output = None,
    strict: Strict = False,
    units: Any = None,
) -> None:
    """Each system's natural frequencies and mode shapes, with participation and effective mass.

    Several masses (`masses:`, or `inertias:` for rotors) on one network: the massless nodes
    are eliminated by the series and parallel rules and condensed exactly, then K φ = ω² M φ
    is solved. A one-mass system has one mode. Exit code 1 when any system failed.

    Example: springnet modes examples/two-storey.yaml

    Example: springnet modes examples/two-storey.yaml --format csv
    """
    options = Options(strict=strict, count=count, normalize=normalize.value)
    sources = sources_of(files)
    with output_to(output, sources) as out:
        outcomes = each_file(sources, lambda text, name: solve_text(text, name, options))
        written = render_modes(outcomes, out, fmt.value, terminal=is_terminal(out), units=units, matrices=matrices)
        code = report_quietly(written)
    raise typer.Exit(code)


def _solve_on_cluster(
    scheduler: str,
    sources: list[str],
    options: Options,
    fmt: Format,
    units: Any,
    output: str | None,
    all_steps: bool,
    matrices: bool,
) -> None:
    """A batch on a Dask cluster, in input order: rendered by the workers (JSON, NDJSON,
    CSV), or rendered here (a table, --matrices); exits."""
    from ..cluster import connected, solve_on

    need_extra("dask")
    try:
        with connected(scheduler) as client:
            if fmt is not Format.table and not matrices:
                _solve_on(
                    1,
                    sources,
                    options,
                    fmt.value,
                    units,
                    output,
                    solver=lambda text, name: solve_on(client, text, name, options, fmt=fmt.value, units=units),
                )
            with output_to(output, sources) as out:
                outcomes = each_file(sources, lambda text, name: solve_on(client, text, name, options), stream=False)
                code = _rendered(outcomes, out, fmt, all_steps=all_steps, units=units, matrices=matrices)
    except SpringnetError as exc:  # the cluster cannot be reached, or went away
        typer.echo(f"springnet: {exc.message}", err=True)
        raise typer.Exit(EXIT_FAILED) from None
    raise typer.Exit(code)


def _solve_on(
    jobs: int,
    sources: list[str],
    options: Options,
    fmt: str,
    units: Any,
    output: str | None,
    solver: Callable[[str, str], Iterable[Any]] | None = None,
) -> None:
    """A batch on ``jobs`` processes (or by ``solver``, on a cluster), rendered by the
    workers; exits."""
    from ..parallel import solve_parallel
    from ..render import rendered as render_outcome
    from ..render import write_rendered

    progress = None  # set below when shown; items() reads it as it runs
    if solver is None:
        solver = lambda text, name: solve_parallel(text, name, options, jobs=jobs, fmt=fmt, units=units)  # noqa: E731

    def items() -> Iterator[Any]:
        for path in sources:
            try:
                name, text = read_whole(path, progress)
            except SpringnetError as exc:
                yield render_outcome(Failure(name=None, source=path, error=exc), fmt, units)
                continue
            yield from solver(text, name)

    code = EXIT_OK
    with output_to(output, sources) as out:
        rendered: Iterable[Any] = items()
        if shows_progress(out):
            progress = ProgressCount(PROGRESS_AFTER, size_of(sources))
            rendered = counting(rendered, progress)
        try:
            for _, messages, failed in write_rendered(rendered, out, fmt, units):
                for message in messages:
                    typer.echo(message, err=True)
                if failed:
                    code = EXIT_FAILED
        except BrokenPipeError:
            code = reader_gone()
    raise typer.Exit(code)


@app.command()
@with_units
def response(
    files: Files = None,
    duration: Duration = None,
    points: Points = 500,
    fmt: Annotated[
        Format, typer.Option("--format", "-f", help="csv (name,node,t,x,v,a), json, ndjson, or table.")
    ] = Format.csv,
    output: Output = None,
    strict: Strict = False,
    units: Any = None,
) -> None:
    """Sample each system's free motion from its initial conditions: t, x, v and a.

    From `initial: {x0, v0}` (an angle and an angular speed for rotors and pendulums): a
    spring network follows its closed form, undamped or in any damping regime; a pendulum
    swings by the nonlinear θ'' = −ω₀² sin θ, integrated (the small-angle closed form only
    where that is as exact). Exit code 1 when any system failed or has no initial conditions.

    Example: springnet response examples/damped.yaml --duration 1 --points 200 --format csv
    """

    def trajectories(text: str, name: str) -> Iterator[Any]:
        for outcome in solve_text(text, name, Options(strict=strict)):
            if isinstance(outcome, Failure):
                yield outcome
                continue
            for line in diagnostics(outcome):  # its warnings, as solve gives them
                typer.echo(line, err=True)
            try:
                yield trajectory(outcome, duration, points)
            except SpringnetError as exc:
                yield Failure(outcome.name, outcome.source, exc)

    sources = sources_of(files)
    with output_to(output, sources) as out:
        written = write_response(
            each_file(sources, trajectories), out, fmt.value, terminal=is_terminal(out), units=units
        )
        code = report_quietly(written)
    raise typer.Exit(code)


@app.command()
def schema() -> None:
    """Print the JSON Schema of springnet's input format, for editors and validators.

    A YAML language server validates and completes a file that starts with
    `# yaml-language-server: $schema=<path or URL of this schema>`; the package ships it
    as `springnet/schema.json`, which the files in `examples/` point at.

    Example: springnet schema > springnet.schema.json
    """
    from ..schema import text

    sys.stdout.write(text())


@app.command()
def check(files: Files = None, strict: Strict = False) -> None:
    """Check each system as `solve` would, without printing its figures: one line per
    system on stdout (ok, or failed), its error or warnings on stderr.

    The verdict is solve's: a free mass, a mass fixed rigidly to a support, a network
    beyond the float range fail here too. Exit code 0 when every system is valid, 1 when
    any is not.

    Example: springnet check examples/*.yaml
    """
    options = Options(strict=strict)

    def checked() -> Iterator[Outcome]:
        for outcome in each_file(sources_of(files), lambda text, name: solve_text(text, name, options)):
            if not isinstance(outcome, Failure):
                system = outcome.system
                if isinstance(system, Pendulum):
                    what = "simple pendulum" if system.kind == "pendulum" else "compound pendulum"
                elif isinstance(system, EnergySystem):
                    what = f"energy method in {system.coordinate}"
                else:
                    n = len(system.masses) if isinstance(system, MultiMass) else 0
                    masses = f"{n:,} mass{'es' * (n != 1)}, " if n else ""
                    dampers = f", {counted_text(len(system.dampers), 'damper')}" if system.dampers else ""
                    what = f"{masses}{counted_text(len(system.springs), 'spring')}{dampers}"
                warned = f" ({counted_text(len(outcome.warnings), 'warning')})" if outcome.warnings else ""
                typer.echo(f"ok {outcome.source} {outcome.name}: {what}{warned}")
            else:
                typer.echo(f"failed {outcome.source} {outcome.name or ''}".rstrip())
            yield outcome

    raise typer.Exit(report_quietly(checked()))


def _hz(value: str, option: str) -> float:
    """A frequency option: a number in Hz, or a number and a unit (``1500 rpm``, ``10 rad/s``)."""
    from ..units import UnitError, to_si

    try:
        number = float(value)
    except ValueError:
        try:
            number = to_si(value, "frequency")
        except UnitError as exc:
            raise typer.BadParameter(str(exc), param_hint=f"'{option}'") from None
    if not (0.0 < number < math.inf):
        raise typer.BadParameter(f"must be a positive finite frequency, got {value!r}", param_hint=f"'{option}'")
    return number


@app.command()
@with_units
def frf(
    files: Files = None,
    low: Annotated[
        str, typer.Option("--from", help="The band's lowest frequency: Hz, or with a unit (`60 rpm`).")
    ] = "1",
    high: Annotated[str, typer.Option("--to", help="The band's highest frequency.")] = "100",
    points: Annotated[int, typer.Option("--points", min=3, max=1_000_000, help="How many frequencies.")] = 400,
    spacing: Annotated[Spacing, typer.Option("--spacing", help="log or linear.")] = Spacing.log,
    quantity: Annotated[
        Quantity,
        typer.Option(
            "--quantity",
            help="receptance (x/F), mobility (v/F), accelerance (a/F), or transmissibility (of the force to "
            "the supports; of the supports' motion, under base motion).",
        ),
    ] = Quantity.receptance,
    at: Annotated[str | None, typer.Option("--at", help="Only this mass node.", show_default=False)] = None,
    fmt: Annotated[
        Format,
        typer.Option(
            "--format", "-f", help="csv (name,source,frequency,node,magnitude,phase,real,imag), json, ndjson, table."
        ),
    ] = Format.csv,
    output: Output = None,
    strict: Strict = False,
    units: Any = None,
) -> None:
    """The complex frequency response of each system over a band, with its resonance peaks.

    Driven as the file's `excitation:` says (a force at a node, or motion of the supports),
    else by a unit force at the (first) mass. Every natural frequency in the band gets points
    of its own (at it and either side), so that no resonance falls between two; a peak's
    damping comes from its half-power points (systems of up to 50 masses). Magnitudes are in
    SI (m/N, m/s/N, m/s²/N; a ratio for transmissibility); the frequencies and the phase
    (rad) follow the unit options (`--frequency-unit rpm`, `--angle-unit deg`).

    With `-o bode.png` (or .svg, .pdf) it draws a Bode plot instead: the magnitude on a
    log scale and the phase, each peak marked.

    Example: springnet frf examples/two-storey.yaml --from 1 --to 30 --points 200 --format table

    Example: springnet frf examples/two-storey.yaml --from 1 --to 30 -o bode.png
    """
    from ..pipeline import frequency_response

    f_low, f_high = _hz(low, "--from"), _hz(high, "--to")
    if f_low >= f_high:
        raise typer.BadParameter(f"must be above --from ({low})", param_hint="'--to'")
    options = Options(strict=strict)

    def responses(text: str, name: str) -> Iterator[Any]:
        for outcome in solve_text(text, name, options):
            if isinstance(outcome, Failure):
                yield outcome
                continue
            for line in diagnostics(outcome):
                typer.echo(line, err=True)
            try:
                yield frequency_response(
                    outcome, f_low, f_high, points, spacing=spacing.value, quantity=quantity.value, at=at
                ).in_units(units)
            except SpringnetError as exc:
                system = outcome.system
                exc.file = exc.file or system.file
                exc.line = exc.line or system.line
                yield Failure(outcome.name, outcome.source, exc)

    sources = sources_of(files)
    if output is not None and output.lower().endswith((".svg", ".png", ".pdf")):  # a Bode plot
        from ..draw import plot_bode
        from .files import drawing, picture, picture_path

        picture_path(output, files)
        drawn, code = [], EXIT_OK
        for item in each_file(sources, responses):
            if isinstance(item, Failure):
                typer.echo(str(item.error), err=True)
                code = EXIT_FAILED
            else:
                drawn.append(item)
        if not drawn:
            raise typer.Exit(EXIT_FAILED)
        with drawing():
            picture(output, plot_bode, drawn)
        raise typer.Exit(code)
    with output_to(output, sources) as out:
        written = write_frf(each_file(sources, responses), out, fmt.value, terminal=is_terminal(out), units=units)
        code = report_quietly(written)
    raise typer.Exit(code)
