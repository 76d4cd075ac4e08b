"""The ``study`` command: tolerance and parameter studies, here or on a Dask cluster."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import AbstractContextManager, nullcontext
from dataclasses import replace
from typing import Annotated, Any

import typer

from ..cluster import ClusterError
from ..errors import SpringnetError
from ..model import Failure, ModalResult, Result
from .app import EXIT_FAILED, EXIT_OK, app
from .files import PerSystem, drawing, need_extra, picture, picture_path
from .inputs import read_whole, sources_of
from .options import Files, Format, Strict, with_units
from .report import PROGRESS_AFTER, bad_value, reader_gone, usage, write_records
from .studies import _about

#: Samples when --samples is not given.
DEFAULT_SAMPLES = 10_000

Scheduler = Annotated[
    str,
    typer.Option(
        "--scheduler",
        help="Where the work runs: local (this process), processes (a Dask LocalCluster, one worker a CPU), "
        "or a Dask scheduler's address (tcp://host:8786) or scheduler file. Needs springnet[dask] beyond local.",
    ),
]


def _varied(specs: list[str]) -> list[tuple[str, Any]]:
    from ..study import read_distribution

    out: list[tuple[str, Any]] = []
    for spec in specs:
        name, sign, text = spec.partition("=")
        if not sign or not name.strip():
            usage(f"--vary PARAMETER=DISTRIBUTION, e.g. --vary 'k1=normal(1000, 5%)', got {spec!r}")
        if any(name.strip() == other for other, _ in out):
            bad_value("--vary", f"{name.strip()} is given twice: vary it once")
        try:
            out.append((name.strip(), read_distribution(text)))
        except SpringnetError as exc:
            bad_value("--vary", f"{name.strip()}: {exc.message}")
    return out


def _percentiles(text: str) -> list[float]:
    out = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        try:
            value = float(part.rstrip("%"))
        except ValueError:
            bad_value("--percentiles", f"cannot read {part!r} as a percentage")
        if not 0.0 <= value <= 100.0:
            bad_value("--percentiles", f"a percentile is from 0 to 100, got {part}")
        out.append(value)
    return list(dict.fromkeys(out))


def _progress(spec: Any, label: str) -> Callable[[Iterable[Any]], Iterator[Any]]:
    """A bar of the samples solved, on stderr when it is a terminal, once the study has
    lasted :data:`PROGRESS_AFTER` (a quick one never flickers)."""

    def shown(parts: Iterable[Any]) -> Iterator[Any]:
        if not sys.stderr.isatty():
            yield from parts
            return
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        began = time.monotonic()
        done = 0
        bar: Any = None
        task: Any = None
        try:
            for part in parts:
                done += spec.size_of(part.index)
                if bar is None and time.monotonic() - began > PROGRESS_AFTER:
                    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
                    bar = Progress(*columns, console=Console(stderr=True), transient=True)
                    bar.start()
                    task = bar.add_task(label, total=spec.samples)
                if bar is not None:
                    bar.update(task, completed=done)
                yield part
        finally:
            if bar is not None:
                bar.stop()

    return shown


def mapper_for(scheduler: str) -> tuple[AbstractContextManager[Any], Callable[[Any], Any]]:
    """(a context to run in, and from what it yields the mapper of partitions) for
    ``--scheduler``: here, or on a Dask cluster."""
    from .. import study

    if scheduler == "local":
        return nullcontext(None), lambda _client: study.here
    need_extra("dask")
    from ..cluster import connected, study_partitions

    def on(client: Any) -> Any:
        return lambda spec, indices: study_partitions(client, spec, indices)

    return connected(scheduler), on


@app.command()
@with_units
def study(
    files: Files = None,
    vary: Annotated[
        list[str] | None,
        typer.Option(
            "--vary",
            help="PARAMETER=DISTRIBUTION, as often as needed: normal(mean, sd or %), lognormal(median, %), "
            "uniform(low, high), triangular(low, mode, high), with units ('k1=normal(1 kN/m, 5%)'); added to "
            "the file's tolerances: (and in place of one of the same name).",
        ),
    ] = None,
    samples: Annotated[
        int, typer.Option("--samples", "-n", min=1, max=10_000_000, help="How many samples (at most 10^7).")
    ] = DEFAULT_SAMPLES,
    seed: Annotated[
        int | None,
        typer.Option(
            "--seed",
            min=0,
            max=2**63 - 1,
            help="The random seed: the same seed gives the same figures, bit for bit (default: a fresh one, "
            "given in the JSON output).",
        ),
    ] = None,
    percentiles: Annotated[
        str,
        typer.Option("--percentiles", help="Which percentiles (0 to 100, comma-separated), e.g. 1,5,50,95,99."),
    ] = "5,50,95",
    limits: Annotated[
        list[str] | None,
        typer.Option(
            "--limit",
            help="QUANTITY>=VALUE (or >, <=, <), with a unit: 'frequency>=12 Hz', 'keq<2 kN/m', 'damping_ratio>0.05'; "
            "the share of samples outside each is reported. QUANTITY is one of the figures: keq, omega, frequency, "
            "period, damping_ratio (with damping), mode1_frequency, mode2_frequency, … (several masses).",
        ),
    ] = None,
    fmt: Annotated[Format, typer.Option("--format", "-f", help="table, csv, json or ndjson.")] = Format.table,
    chart: Annotated[
        str | None,
        typer.Option("--output", "-o", help="Also draw the histograms, the limits marked (.png, .svg, .pdf)."),
    ] = None,
    scheduler: Scheduler = "local",
    only: Annotated[str | None, typer.Option("--system", help="Only the system of this name.")] = None,
    strict: Strict = False,
    units: Any = None,
) -> None:
    """Tolerances: each system solved at random samples of its parameters, and the spread of keq, ω, f, T and ζ.

    Each parameter is drawn from its distribution (`--vary`, or `tolerances:` in the file:
    `{k1: 5%, mass: "uniform(1.9, 2.1)"}`, a bare % being a normal spread about the value
    written); for each figure (with several masses, each mode's frequency too) the mean,
    standard deviation, percentiles, min and max, the share of samples outside the
    `--limit`s, and each parameter's share of its variance. Systems are evaluated over
    whole arrays of samples where they can be (springs, dampers, masses, parts' fields:
    each sample's figures are solve's, bit for bit); the same seed gives the same figures
    on any scheduler.

    Example: springnet study examples/fig-2-8.yaml --vary "k1=normal(1000, 5%)" --vary "mass=uniform(1.9, 2.1)"

    Example: springnet study examples/tolerances.yaml --samples 1000000 --limit "frequency>=12 Hz" -o f.png
    """
    from .. import study as studies
    from ..pipeline import Options, solve_text
    from ..render import diagnostics

    written = _varied(vary or [])
    points = _percentiles(percentiles)
    try:
        wanted = [studies.read_limit(text) for text in limits or []]
    except SpringnetError as exc:
        bad_value("--limit", exc.message)
    if chart is not None:
        picture_path(chart, files)
    fresh = False
    if seed is None:  # a fresh one, said in the output: small enough for JSON's readers to copy exactly
        import secrets

        seed = secrets.randbits(52)
        fresh = True
    sources = sources_of(files)
    code = EXIT_OK
    chosen: list[tuple[str, str, Result | ModalResult]] = []
    for path in sources:
        try:
            name, text = read_whole(path)
        except SpringnetError as exc:
            typer.echo(str(exc), err=True)
            code = EXIT_FAILED
            continue
        for outcome in solve_text(text, name, Options(strict=strict)):
            if (
                only is not None
                and outcome.name != only
                and not (isinstance(outcome, Failure) and outcome.name is None)
            ):
                continue
            for line in diagnostics(outcome):
                typer.echo(line, err=True)
            if isinstance(outcome, Failure):
                code = EXIT_FAILED
            else:
                chosen.append((text, name, outcome))
    if only is not None and not chosen and code == EXIT_OK:
        bad_value("--system", f"{only}: no system of that name")
    context, mapper_of = mapper_for(scheduler)
    summaries = []
    try:
        with context as client:
            mapper = mapper_of(client)
            for text, name, r in chosen:
                try:
                    varied = studies.varied_of(r.system, written)
                    size = studies.size_for(text, name, r.source, varied)
                    spec = studies.StudySpec(text, name, r.source, varied, samples, seed, size)
                    summary = studies.run(
                        spec,
                        mapper=mapper,
                        percentiles=points,
                        limits=wanted,
                        progress=_progress(spec, f"{r.name}: samples"),
                    )
                except ClusterError:
                    raise
                except SpringnetError as exc:
                    said = SpringnetError(f"{exc.field}: {exc.message}" if exc.field else exc.message)
                    said.file, said.line = exc.file, exc.line
                    typer.echo(_about(r, said), err=True)
                    code = EXIT_FAILED
                    continue
                # The samples themselves are kept only for the picture.
                summaries.append(summary if chart is not None else replace(summary, values={}, drawn={}))
    except SpringnetError as exc:  # the cluster cannot be reached, or went away
        typer.echo(f"springnet: {exc.message}", err=True)
        raise typer.Exit(EXIT_FAILED) from None
    _write(summaries, fmt, units, points)
    if fresh and summaries and fmt in (Format.table, Format.csv):  # (the JSON says it)
        typer.echo(f"springnet: note: seed {seed} (--seed {seed} draws these samples again)", err=True)
    if chart is not None:
        names = PerSystem(chart)
        from ..draw import plot_study

        for summary in summaries:
            with drawing():
                path = chart if len(summaries) == 1 else names.name(summary.name)
                picture(path, plot_study, summary, units=units)
    raise typer.Exit(code)


def _write(summaries: list[Any], fmt: Format, units: Any, points: list[float]) -> None:
    from .. import study as studies
    from ..render import JSON_WRITERS

    if fmt in (Format.json, Format.ndjson):
        records: Iterable[tuple[Any, dict[str, Any]]] = ((s, studies.to_dict(s, units)) for s in summaries)
        try:
            for _ in JSON_WRITERS[fmt.value](records, sys.stdout):
                pass
        except BrokenPipeError:
            raise typer.Exit(reader_gone()) from None
        return
    names = list(dict.fromkeys(v.name for s in summaries for v in s.varied))
    columns = studies.columns(points, names)

    def rows() -> Iterator[dict[str, Any]]:
        for s in summaries:
            yield from studies.rows(s, units)

    write_records(rows(), columns, fmt, None, None, {"outside": "outside (share)"})
