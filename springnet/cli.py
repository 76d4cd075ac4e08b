"""The ``springnet`` command. The only module that touches argv, files and exit codes.

Exit codes: 0 when every system was solved (or checked), 1 when any system or file
failed, 2 for a usage error, 130 when interrupted, 141 when the reader of the output has
gone (``| head -1``).
"""

from __future__ import annotations

import codecs
import io
import math
import os
import re
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from enum import Enum
from typing import IO, Annotated, Any, TypeVar

import typer

from . import __version__
from .errors import SourceError, SpringnetError
from .loader import iter_systems
from .model import Failure, Outcome, Pendulum, Result, System
from .perf import collect_automatically, collect_by_hand, collected
from .pipeline import Options, solve_items, solve_text
from .pipeline import response as trajectory
from .render import DEFAULT_MAX_STEPS, ProgressCount, render, write_response

app = typer.Typer(
    name="springnet",
    no_args_is_help=True,
    rich_markup_mode="markdown",
    add_completion=True,  # --install-completion, --show-completion
    pretty_exceptions_enable=False,  # main() turns anything unforeseen into one line
)

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2
EXIT_INTERNAL = 70  # EX_SOFTWARE: a bug in springnet, said in one line
#: --jobs at most: more processes than this only share the same cores.
MAX_JOBS = 4 * (os.cpu_count() or 1)
EXIT_BROKEN_PIPE = 128 + 13  # as a shell reports a process ended by SIGPIPE
STDIN = "-"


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


Files = Annotated[
    list[str] | None,
    typer.Argument(
        metavar="FILE...",
        help="YAML files, one or more systems each; '-' or none reads standard input.",
        show_default=False,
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


@contextmanager
def _destination(output: str | None, inputs: list[str]) -> Iterator[IO[str]]:
    """Standard output, or a temporary file beside ``output`` renamed onto it at the end."""
    if output is None:
        yield sys.stdout
        return
    target = os.path.realpath(output)
    for path in inputs:
        if path != STDIN and os.path.exists(path) and os.path.realpath(path) == target:
            typer.echo(f"springnet: --output {output} is one of the inputs: refusing to write over it", err=True)
            raise typer.Exit(EXIT_USAGE)
    folder = os.path.dirname(target) or "."
    try:
        handle, temporary = tempfile.mkstemp(prefix=".springnet-", suffix=".tmp", dir=folder)
    except OSError as exc:
        typer.echo(f"springnet: cannot write {output}: {exc.strerror or exc}", err=True)
        raise typer.Exit(EXIT_FAILED) from None
    done = False
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            yield stream
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, target)
        done = True
    finally:
        if not done:
            with suppress(OSError):
                os.unlink(temporary)


def _open(path: str) -> IO[bytes]:
    """A file opened to read, or a :class:`SourceError` saying why it cannot be."""
    try:
        return open(path, "rb")  # noqa: SIM115 - the caller closes it
    except IsADirectoryError:
        raise SourceError("cannot read: it is a directory", file=path) from None
    except FileNotFoundError:
        raise SourceError("cannot read: no such file", file=path) from None
    except PermissionError:
        raise SourceError("cannot read: permission denied", file=path) from None
    except OSError as exc:
        raise _unreadable(exc, path) from None


def _unreadable(exc: OSError, name: str) -> SourceError:
    return SourceError(f"cannot read: {exc.strerror or exc}", file=name)


def _read(path: str, progress: Any = None) -> tuple[str, str]:
    """(source name, text) of a file, or of standard input for ``-``."""
    name = "<stdin>" if path == STDIN else path
    fh = _stdin() if path == STDIN else _open(path)
    try:
        data = fh.read()
    except OSError as exc:
        raise _unreadable(exc, name) from None
    finally:
        if path != STDIN:
            fh.close()
    if progress is not None:
        progress.read(len(data))
    # As when streamed: a byte that is not UTF-8 fails only its own document (see yamlio).
    return name, data.decode("utf-8", errors="surrogateescape")


def _stdin() -> IO[bytes]:
    """Standard input's bytes, or a SourceError if it is closed."""
    if sys.stdin is None or getattr(sys.stdin, "buffer", None) is None:
        raise SourceError("cannot read: standard input is closed", file="<stdin>")
    return sys.stdin.buffer


def _sources(files: list[str] | None) -> list[str]:
    if not files:
        if sys.stdin is None or sys.stdin.isatty():
            typer.echo("springnet: no input: give a YAML file, or '-' to read standard input", err=True)
            raise typer.Exit(EXIT_USAGE)
        return [STDIN]
    return files


T = TypeVar("T")


def _each_file(
    files: list[str], job: Callable[[Any, str], Iterable[T]], *, stream: bool = True, progress: Any = None
) -> Iterator[T | Failure]:
    """``job(text, name)`` over each file; an unreadable file is a failure of its own.

    With ``stream``, ``text`` is the file's text in blocks as it is read (``job`` takes
    either), so that a pipe's systems are solved as they arrive, in memory that does not
    grow; without it, the whole text. ``progress`` (a ProgressCount) hears of the bytes read.
    """
    for path in files:
        try:
            name, text = _lines(path, progress) if stream else _read(path, progress)
        except SpringnetError as exc:
            yield Failure(name=None, source=path, error=exc)
            continue
        try:
            yield from job(text, name)
        except SourceError as exc:  # the file could not be read to its end
            yield Failure(name=None, source=name, error=exc)


def _lines(path: str, progress: Any = None) -> tuple[str, Iterator[str]]:
    """(source name, the text in blocks as it is read) of a file, or of standard input.

    Nothing is held but the document being read, so a batch of any length runs in the
    same memory, and a pipe's systems are solved as they come. A byte that is not UTF-8
    is kept as a lone surrogate (``surrogateescape``): it fails only its own document.
    """
    read = progress.read if progress is not None else None
    if path == STDIN:
        return "<stdin>", _decoded(_stdin(), "<stdin>", close=False, read=read)
    return path, _decoded(_open(path), path, close=True, read=read)


#: Bytes read at a time: whatever has arrived, up to this.
BLOCK = 1 << 16


def _decoded(raw: IO[bytes], name: str, *, close: bool, read: Callable[[int], None] | None = None) -> Iterator[str]:
    """The text of ``raw`` in blocks, each as soon as it arrives (``read1``: what a pipe
    has), each block's size told to ``read``; ``raw`` is closed at the end if ``close``."""
    decoder = codecs.getincrementaldecoder("utf-8")("surrogateescape")
    take = getattr(raw, "read1", raw.read)
    try:
        while block := take(BLOCK):
            if read is not None:
                read(len(block))
            yield decoder.decode(block)
        if rest := decoder.decode(b"", final=True):
            yield rest
    except OSError as exc:
        raise _unreadable(exc, name) from None
    finally:
        if close:
            raw.close()


def _report(outcomes: Iterable[Outcome | System | Pendulum]) -> int:
    """Pass over ``outcomes``, telling stderr of each failure; the exit code."""
    from .render import diagnostics

    code = EXIT_OK
    for outcome in outcomes:
        if isinstance(outcome, (Result, Failure)):
            for message in diagnostics(outcome):
                typer.echo(message, err=True)
        if isinstance(outcome, Failure):
            code = EXIT_FAILED
        del outcome  # not held while the next system is read
        collected()
    return code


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
) -> None:
    """Reduce each system's springs to keq and report ω, f and T.

    Results go to standard output; messages to standard error. Exit code 0 when every
    system was solved, 1 when any failed, 2 for a usage error.

    Example: springnet solve examples/fig-2-8.yaml --format json

    Example: springnet solve examples/bridge.yaml --loads --formula
    """
    chosen = units
    if formula:
        _extra("formula")
    sources = _sources(files)
    options = Options(method=method.value, loads=loads, sensitivity=sensitivity, formula=formula, strict=strict)
    if jobs > 1 and fmt is not Format.table:
        _solve_on(jobs, sources, options, fmt.value, chosen, output)
    with _destination(output, sources) as out:
        progress = ProgressCount(PROGRESS_AFTER, _size(sources)) if _shows_progress(out) else None
        outcomes: Iterable[Outcome]
        if jobs > 1:
            from .parallel import solve_parallel

            # Whole texts: the documents are shared out before any is read.
            outcomes = _each_file(
                sources,
                lambda text, name: solve_parallel(text, name, options, jobs=jobs),
                stream=False,
                progress=progress,
            )
        elif progress is not None:
            outcomes = _each_file(
                sources,
                lambda text, name: solve_items(_counted(iter_systems(text, name), progress, name), options),
                progress=progress,
            )
        else:
            outcomes = _each_file(sources, lambda text, name: solve_text(text, name, options))
        if progress is not None:
            outcomes = _counting(outcomes, progress)
        written = render(
            outcomes,
            out,
            fmt.value,
            terminal=_terminal(out),
            max_steps=None if all_steps else DEFAULT_MAX_STEPS,
            units=chosen,
        )
        code = _report_quietly(written)
    raise typer.Exit(code)


def _solve_on(jobs: int, sources: list[str], options: Options, fmt: str, units: Any, output: str | None) -> None:
    """A batch on ``jobs`` processes, rendered by the workers; exits."""
    from .parallel import solve_parallel
    from .render import rendered as render_outcome
    from .render import write_rendered

    progress = None  # set below when shown; items() reads it as it runs

    def items() -> Iterator[Any]:
        for path in sources:
            try:
                name, text = _read(path, progress)
            except SpringnetError as exc:
                yield render_outcome(Failure(name=None, source=path, error=exc), fmt, units)
                continue
            yield from solve_parallel(text, name, options, jobs=jobs, fmt=fmt, units=units)

    code = EXIT_OK
    with _destination(output, sources) as out:
        rendered: Iterable[Any] = items()
        if _shows_progress(out):
            progress = ProgressCount(PROGRESS_AFTER, _size(sources))
            rendered = _counting(rendered, progress)
        try:
            for _, messages, failed in write_rendered(rendered, out, fmt, units):
                for message in messages:
                    typer.echo(message, err=True)
                if failed:
                    code = EXIT_FAILED
        except BrokenPipeError:
            code = _reader_gone()
    raise typer.Exit(code)


def _output_units(system: UnitSystem, overrides: dict[str, str | None]) -> Any:
    """The output units asked for, or ``None`` for plain SI (pint is not even imported)."""
    given = {dimension: unit for dimension, unit in overrides.items() if unit is not None}
    if system is UnitSystem.si and not given:
        return None
    from .units import OutputUnits, UnitError

    try:
        return OutputUnits(system.value, given)
    except UnitError as exc:
        typer.echo(f"springnet: {exc}", err=True)
        raise typer.Exit(EXIT_USAGE) from None


#: A run shows its progress on a terminal once it has lasted this long (s): never a quick one.
PROGRESS_AFTER = 1.0


def _size(sources: list[str]) -> int | None:
    """The bytes in all ``sources``, or ``None`` when one is a pipe (or not a plain file)."""
    total = 0
    for path in sources:
        if path == STDIN or not os.path.isfile(path):
            return None
        with suppress(OSError):
            total += os.path.getsize(path)
    return total


def _count(n: int, thing: str) -> str:
    """``1 spring``, ``1,000 springs``."""
    return f"{n:,} {thing}{'s' * (n != 1)}"


def _shows_progress(out: IO[str]) -> bool:
    """Progress goes to stderr when it is a terminal, unless stdout's results go to the
    same screen (they show the progress themselves, and would be torn by the display)."""
    return sys.stderr.isatty() and not out.isatty()


def _counted(
    items: Iterable[System | Pendulum | Failure], progress: Any, name: str
) -> Iterator[System | Pendulum | Failure]:
    """``items`` read from file ``name``, each named on the progress display while it is
    solved, the file while the next is read."""
    progress.doing(f"reading {name}")
    for item in items:
        if not isinstance(item, Failure):
            springs = f" ({_count(len(item.springs), 'spring')})" if isinstance(item, System) else ""
            progress.doing(f"solving {item.source}{springs}")
        yield item
        del item  # not held while the next system is read
        progress.doing(f"reading {name}")


def _counting(outcomes: Iterable[Any], progress: Any) -> Iterator[Any]:
    """``outcomes``, each counted on the progress display as it comes; closes it at the end."""
    try:
        for outcome in outcomes:
            progress.done()
            yield outcome
            del outcome
    finally:
        progress.close()


def _report_quietly(written: Iterable[Any]) -> int:
    """Pass over the outputs as they are written; the exit code they call for."""
    try:
        return _report(written)
    except BrokenPipeError:
        return _reader_gone()


def _reader_gone() -> int:
    """The reader of stdout has gone (``| head -1``): stop quietly, as tools ended by
    SIGPIPE do (later writes, and Python's own flush at exit, go to /dev/null)."""
    with suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return EXIT_BROKEN_PIPE


#: The most samples a response or plot may ask for.
MAX_POINTS = 10_000_000

Duration = Annotated[
    float | None,
    typer.Option(
        "--duration", min=0.0, help="How long to follow the motion, in s. Default: five periods (at the amplitude)."
    ),
]
Points = Annotated[
    int, typer.Option("--points", min=2, max=MAX_POINTS, help="How many samples, evenly spaced from t = 0.")
]


@app.command()
@with_units
def response(
    files: Files = None,
    duration: Duration = None,
    points: Points = 500,
    fmt: Annotated[
        Format, typer.Option("--format", "-f", help="csv (name,t,x,v,a), json, ndjson, or table.")
    ] = Format.csv,
    output: Output = None,
    units: Any = None,
) -> None:
    """Sample each system's free motion from its initial conditions: t, x, v and a.

    From `initial: {x0, v0}` (an angle and an angular speed for rotors and pendulums): a
    spring network follows its closed form, undamped or in any damping regime; a pendulum
    swings by the nonlinear θ'' = −ω₀² sin θ, integrated (the small-angle closed form only
    where that is as exact). Exit code 1 when any system failed or has no initial conditions.

    Example: springnet response examples/damped.yaml --duration 1 --points 200 --format csv
    """

    if duration is not None and not math.isfinite(duration):
        typer.echo(f"springnet: --duration must be a finite number of seconds, got {duration}", err=True)
        raise typer.Exit(EXIT_USAGE)

    def trajectories(text: str, name: str) -> Iterator[Any]:
        for outcome in solve_text(text, name):
            if isinstance(outcome, Failure):
                yield outcome
                continue
            try:
                yield trajectory(outcome, duration, points)
            except SpringnetError as exc:
                yield Failure(outcome.name, outcome.source, exc)

    sources = _sources(files)
    with _destination(output, sources) as out:
        written = write_response(
            _each_file(sources, trajectories), out, fmt.value, terminal=_terminal(out), units=units
        )
        code = _report_quietly(written)
    raise typer.Exit(code)


def _solved(files: list[str] | None, only: str | None = None) -> tuple[list[Result], int]:
    """Every system solved (only the one named ``only``, if given), failures told on
    stderr: (results, exit code so far). A failed system that was not asked for is not
    told of, and does not fail the run."""
    # Pictures and sweeps keep every result, and matplotlib's figures are full of cycles:
    # the collector runs by itself again here (the batch speed-up does not apply).
    collect_automatically()
    results: list[Result] = []
    failed: list[Failure] = []
    for outcome in _each_file(_sources(files), solve_text):
        if isinstance(outcome, Failure):
            failed.append(outcome)
        else:
            results.append(outcome)
    if only is not None:
        chosen = [r for r in results if r.name == only]
        failed = [f for f in failed if f.name == only or f.name is None]
        if not chosen and not failed:
            names = ", ".join(r.name for r in results)
            _usage(f"--system {only}: no system of that name (there are: {names})")
        results = chosen
    for failure in failed:
        typer.echo(str(failure.error), err=True)
    return results, EXIT_FAILED if failed else EXIT_OK


PictureOutput = Annotated[str, typer.Option("--output", "-o", help="The picture: .svg, .png or .pdf.")]


def _extra(name: str) -> None:
    """An optional part that this run needs: a message and exit 1 when it is missing."""
    from .extras import need

    try:
        need(name)
    except SpringnetError as exc:
        typer.echo(f"springnet: {exc}", err=True)
        raise typer.Exit(EXIT_FAILED) from None


def _picture(path: str, files: list[str] | None = None) -> None:
    """A picture's path: .svg, .png or .pdf, and not one of the inputs; matplotlib there."""
    if not path.lower().endswith((".svg", ".png", ".pdf")):
        _usage(f"--output {path}: a picture is .svg, .png or .pdf")
    _extra("plot")
    target = os.path.realpath(path)
    for source in files or ():
        if source != STDIN and os.path.exists(source) and os.path.realpath(source) == target:
            _usage(f"--output {path} is one of the inputs: refusing to write over it")


@contextmanager
def _drawing() -> Iterator[None]:
    """A picture being written: a file that cannot be written is a message and exit 1."""
    try:
        yield
    except SpringnetError as exc:
        typer.echo(str(exc), err=True)
        raise typer.Exit(EXIT_FAILED) from None


@app.command()
def draw(
    files: Files = None,
    output: PictureOutput = "network.svg",
    steps: Annotated[bool, typer.Option("--steps", help="Draw the (first) system's reduction stage by stage.")] = False,
) -> None:
    """Draw each network: supports as ground, the mass as a block, each spring with its k.

    Example: springnet draw examples/fig-2-8.yaml -o fig-2-8.svg --steps
    """
    from .draw import draw as draw_networks

    _picture(output, files)
    results, code = _solved(files)
    try:
        with _drawing():
            draw_networks(results, output, steps=steps)
    except ValueError as exc:
        typer.echo(f"springnet: {exc}", err=True)
        raise typer.Exit(EXIT_FAILED) from None
    _wrote(output)
    raise typer.Exit(code)


def _per_system(path: str, name: str) -> str:
    """``response.png`` for system ``a b`` → ``response-a_b.png``."""
    stem, _, suffix = path.rpartition(".")
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in name)
    return f"{stem}-{safe}.{suffix}"


def _wrote(path: str) -> None:
    typer.echo(f"wrote {path} ({os.path.getsize(path):,} bytes)", err=True)


@app.command()
def plot(
    files: Files = None,
    output: PictureOutput = "response.png",
    each: Annotated[
        bool, typer.Option("--each", help="One picture per system: NAME is added to the file's name.")
    ] = False,
    duration: Duration = None,
    points: Points = 1000,
) -> None:
    """Plot x(t) from the initial conditions, with the decaying envelope when underdamped.

    Example: springnet plot examples/damped.yaml -o damped.png
    """
    from .draw import plot_motion

    _picture(output, files)
    results, code = _solved(files)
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
    if each:
        for track, r in zip(tracks, moving, strict=True):
            path = _per_system(output, r.name)
            with _drawing():
                plot_motion([track], [r], path)
            _wrote(path)
    else:
        with _drawing():
            plot_motion(tracks, moving, output)
        _wrote(output)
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
    picture: Annotated[str | None, typer.Option("--output", "-o", help="Also plot f (and ζ) to this picture.")] = None,
    only: Annotated[str | None, typer.Option("--system", help="Only the system of this name.")] = None,
    units: Any = None,
) -> None:
    """Solve each system across a range of one parameter: keq, f and ζ against it.

    Each value is tried by building the system again from its input with that value, so
    everything that follows from it (a pendulum's inertia about its pivot, a shaft's
    stiffness) follows. CSV columns: name, the parameter, keq, frequency, damping_ratio, error.

    Example: springnet sweep examples/fig-2-8.yaml --vary k3=100:2000:50 --format csv
    """
    from .design import Range, RangeUnitError, Variation
    from .design import sweep as run_sweep

    if "=" not in vary_spec:
        _usage("--vary PARAMETER=start:stop:step is required, e.g. --vary k3=100:2000:50")
    parameter, _, spec = vary_spec.partition("=")
    try:
        span = Range.parse(spec)
    except SpringnetError as exc:
        _usage(f"--vary: {exc.message}")
    if picture is not None:
        _picture(picture, files)
    results, code = _solved(files, only)
    plans: list[tuple[Result, str, list[float]]] = []  # each system, its parameter's dimension, its values
    for r in results:
        try:
            dimension = Variation(r.system, parameter).parameter.dimension
            plans.append((r, dimension, span.values(dimension)))
        except RangeUnitError as exc:
            _usage(f"--vary: {exc.message}")
        except SpringnetError as exc:
            typer.echo(_about(r, exc), err=True)
            code = EXIT_FAILED

    def rows() -> Iterator[dict[str, Any]]:
        """Each point's row as it is solved: written at once (but for a table), and held
        only for the picture, so that a long sweep runs in bounded memory."""
        for r, dimension, values in plans:
            tags = _row_units(r.kind, {parameter: dimension}, units)
            drawn: list[dict[str, Any]] = []
            for point in _progress(run_sweep(r.system, parameter, values), len(values), f"{r.name}: {parameter}"):
                row = {"name": r.name, **_in_units(point.row(parameter), r.kind, {parameter: dimension}, units), **tags}
                if picture is not None:
                    drawn.append(row)
                yield row
                del point
            if picture is not None:
                from .draw import plot_sweep

                path = picture if len(plans) == 1 else _per_system(picture, r.name)
                with _drawing():
                    plot_sweep(r.name, parameter, drawn, path)
                _wrote(path)

    stiffnesses = sorted({"torsional stiffness" if r.kind == "torsional" else "stiffness" for r, _, _ in plans})
    labels = {
        parameter: sorted({dimension for _, dimension, _ in plans}),
        "keq": stiffnesses,
        "frequency": ["frequency"],
    }
    columns = ["name", parameter, "keq", "frequency", "damping_ratio", "error"]
    _write_rows(rows(), columns, fmt, _headers(labels, units, {"damping_ratio": "ζ"}), _tags(labels, units))
    raise typer.Exit(code)


def _about(r: Result, exc: SpringnetError) -> str:
    """A sweep's or design's failure for one system: ``file:line: name: message``."""
    system = r.system
    line = exc.line if exc.line is not None else system.line
    if line is None and system.locate is not None:
        line = system.locate()
    where = f"{exc.file or system.file}:{line}" if line is not None else (exc.file or system.file or r.source)
    return f"{where}: {r.name}: {exc.message}"


def _row_units(kind: str, dimensions: dict[str, str], units: Any) -> dict[str, Any]:
    """A sweep's or design's row's ``units`` map for the machine formats, where output
    units were asked for (each row its own: a torsional κ is not in N/m)."""
    if units is None:
        return {}
    stiffness = "torsional stiffness" if kind == "torsional" else "stiffness"
    dims = {"keq": stiffness, "frequency": "frequency", **dimensions}
    return {"units": {key: units.unit(d) for key, d in dims.items()}}


def _in_units(row: dict[str, Any], kind: str, dimensions: dict[str, str], units: Any) -> dict[str, Any]:
    """A sweep's or design's row with its quantities in the output units (``dimensions``:
    the dimension of each key beyond keq, frequency, target and achieved)."""
    if units is None:
        return row
    stiffness = "torsional stiffness" if kind == "torsional" else "stiffness"
    dims = {"keq": stiffness, "frequency": "frequency", **dimensions}
    return {k: v * units.factor(dims[k]) if k in dims and isinstance(v, float) else v for k, v in row.items()}


def _unit_shown(dimension: str, units: Any) -> str:
    from .units import DIMENSIONS, unit_label

    return unit_label(units.unit(dimension) if units is not None else DIMENSIONS[dimension].si)


def _headers(labels: dict[str, list[str]], units: Any, extra: dict[str, str]) -> dict[str, str]:
    """The table's headers: each column with its unit (``k3 (N/m)``)."""
    headers = dict(extra)
    for column, dims in labels.items():
        if dims:
            headers[column] = f"{column} ({' or '.join(_unit_shown(d, units) for d in dims)})"
    return headers


def _tags(labels: dict[str, list[str]], units: Any) -> dict[str, str] | None:
    """The units of the machine formats' columns, when a unit option was given."""
    if units is None:
        return None
    return {column: " or ".join(units.unit(d) for d in dims) for column, dims in labels.items() if dims}


#: What ``--target`` may name besides a frequency or a period: ``zeta=0.7``.
_RATIO = re.compile(r"\s*(?:ζ|zeta|ratio|damping[_ ]ratio)\s*[=:]?\s*(.+?)\s*", re.IGNORECASE)


def _target(text: str) -> tuple[float, str]:
    """``--target`` as (value, quantity): a frequency in Hz (a plain number, '12 Hz',
    '720 rpm', '31.4 rad/s'), a period in s ('1.2 s', '800 ms'), or a damping ratio
    ('zeta=0.7'). NaN, zero and negative targets are usage errors."""
    from .units import UnitError, to_si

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
                    raise exc from None
    except (UnitError, ValueError) as exc:
        _usage(f"--target: {exc if isinstance(exc, UnitError) else f'cannot read {text!r} as a number'}")
    if not (math.isfinite(value) and value > 0):
        _usage(f"--target must be a positive finite frequency, period or damping ratio, got {text!r}")
    return value, quantity


def _usage(message: str) -> Any:
    """A usage error: the message on stderr, exit code 2."""
    typer.echo(f"springnet: {message}", err=True)
    raise typer.Exit(EXIT_USAGE)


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
            "a period ('1.2 s') or a damping ratio ('zeta=0.7').",
        ),
    ] = None,
    target_ratio: Annotated[float | None, typer.Option("--target-ratio", help="The damping ratio ζ to reach.")] = None,
    fmt: Annotated[Format, typer.Option("--format", "-f", help="table, csv, json or ndjson.")] = Format.table,
    only: Annotated[str | None, typer.Option("--system", help="Only the system of this name.")] = None,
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
    from .design import Variation
    from .design import design as find

    if not vary_name:
        _usage("--vary PARAMETER is required: the spring, damper or quantity to find")
    if (target is None) == (target_ratio is None):
        _usage("give --target (a frequency, a period or 'zeta=…') or --target-ratio (a damping ratio)")
    if target is not None:
        goal, quantity = _target(target)
    else:
        goal, quantity = float(target_ratio), "damping_ratio"  # type: ignore[arg-type]
        if not (math.isfinite(goal) and goal > 0):
            _usage(f"--target-ratio must be a positive finite number, got {target_ratio}")
    results, code = _solved(files, only)
    rows: list[dict[str, Any]] = []
    dimensions: dict[str, str] = {}
    for r in _progress(results, len(results), "design"):
        try:
            dimension = Variation(r.system, vary_name).parameter.dimension
            found = find(r.system, vary_name, goal, quantity, units)
        except SpringnetError as exc:
            typer.echo(_about(r, exc), err=True)
            code = EXIT_FAILED
            continue
        dimensions[r.name] = dimension
        if len(found) > 1:
            from .units import quantity_text

            values = ", ".join(quantity_text(d.value, dimension, units) for d in found)
            where = _about(r, SpringnetError(f"{len(found)} values of {vary_name} give the target: {values}"))
            typer.echo(where, err=True)
        goal_dimension = {"frequency": "frequency", "period": "time"}.get(quantity)
        dims = {
            "value": dimension,
            **({"target": goal_dimension, "achieved": goal_dimension} if goal_dimension else {}),
        }
        tags = _row_units(r.kind, dims, units)
        rows.extend({**_in_units(d.to_dict(), r.kind, dims, units), **tags} for d in found)
    goal_dims = {"frequency": ["frequency"], "period": ["time"]}.get(quantity, [])
    labels = {"value": sorted(set(dimensions.values())), "target": goal_dims, "achieved": goal_dims}
    columns = ["name", "parameter", "value", "target", "achieved", "quantity"]
    _write_rows(rows, columns, fmt, _headers(labels, units, {}), _tags(labels, units))
    raise typer.Exit(code)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _progress(items: Iterable[Any], total: int, label: str) -> Iterator[Any]:
    """``items``, with a progress bar on stderr when it is a terminal and the work is long."""
    if total < 50 or not sys.stderr.isatty():
        yield from items
        return
    from rich.console import Console
    from rich.progress import track

    yield from track(items, total=total, description=label, console=Console(stderr=True), transient=True)


def _write_rows(
    rows: Iterable[dict[str, Any]],
    columns: list[str],
    fmt: Format,
    headers: dict[str, str] | None = None,
    tags: dict[str, str] | None = None,
) -> None:
    from .render import write_rows

    try:
        write_rows(rows, columns, sys.stdout, fmt.value, terminal=_terminal(sys.stdout), units=headers, tags=tags)
    except BrokenPipeError:
        raise typer.Exit(_reader_gone()) from None


@app.command()
def schema() -> None:
    """Print the JSON Schema of springnet's input format, for editors and validators.

    A YAML language server validates and completes a file that starts with
    `# yaml-language-server: $schema=<path or URL of this schema>`; the package ships it
    as `springnet/schema.json`, which the files in `examples/` point at.

    Example: springnet schema > springnet.schema.json
    """
    from .schema import text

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
        for outcome in _each_file(_sources(files), lambda text, name: solve_text(text, name, options)):
            if isinstance(outcome, Result):
                system = outcome.system
                if isinstance(system, System):
                    dampers = f", {_count(len(system.dampers), 'damper')}" if system.dampers else ""
                    what = f"{_count(len(system.springs), 'spring')}{dampers}"
                else:
                    what = "simple pendulum" if system.kind == "pendulum" else "compound pendulum"
                warned = f" ({_count(len(outcome.warnings), 'warning')})" if outcome.warnings else ""
                typer.echo(f"ok {outcome.source} {outcome.name}: {what}{warned}")
            else:
                typer.echo(f"failed {outcome.source} {outcome.name or ''}".rstrip())
            yield outcome

    raise typer.Exit(_report_quietly(checked()))


def _terminal(out: IO[str]) -> bool:
    """Tables for people (rich, in colour) on a terminal, or anywhere with FORCE_COLOR set."""
    return out.isatty() or bool(os.environ.get("FORCE_COLOR"))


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
        sys.exit(_reader_gone())
    except KeyboardInterrupt:
        sys.exit(130)
    except OSError as exc:
        if exc.errno == errno.EPIPE:
            sys.exit(_reader_gone())
        reason = "standard output is closed" if exc.errno == errno.EBADF else (exc.strerror or str(exc))
        print(f"springnet: cannot write the results: {reason}", file=sys.stderr)
        sys.exit(EXIT_FAILED)
    except Exception as exc:  # noqa: BLE001 - never a traceback: one line, and a code of its own
        print(f"springnet: internal error ({type(exc).__name__}: {str(exc)[:200]}); please report it", file=sys.stderr)
        sys.exit(EXIT_INTERNAL)
    sys.exit(code if isinstance(code, int) else EXIT_OK)
