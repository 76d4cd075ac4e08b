"""A batch on several processes (``--jobs N``), its results in input order.

The main process splits the text into documents (cheap) and numbers them; worker
processes read, check and solve them in chunks; the results come back, in order, as each
chunk is done. A file with a top-level ``systems:`` list is solved in one process: how
many systems a document holds is known only once it is read, and the numbering
(``file#n``) must not depend on ``--jobs``.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import replace
from typing import Any

from . import yamlio
from .errors import YAMLSyntaxError
from .loader import document_systems
from .model import Outcome, Result
from .perf import collected
from .pipeline import Options, solve_item, solve_text

#: Documents a worker takes at a time: enough to pay for the trip, few enough to stream.
CHUNK = 256
_SYSTEMS_LIST = re.compile(r'^(?:systems|"systems"|\'systems\')[ \t]*:|\{[ \t]*"?systems"?[ \t]*:', re.M)
_EMPTY = re.compile(r"(?:[ \t]*(?:#.*|%.*|---[ \t]*(?:#.*)?|\.\.\.[ \t]*(?:#.*)?)?\r?\n?)*\Z")


def _chunks(text: str, file: str) -> Iterator[list[tuple[str, int, int, str | None]]]:
    """Lists of (document, lines before it, its number, why the stream stopped there) for
    the workers: the documents as the one-process path splits them (yamlio.documents)."""
    number = 0
    batch: list[tuple[str, int, int, str | None]] = []
    split = yamlio.documents(text, file)
    while True:
        try:
            chunk, offset = next(split)
        except StopIteration:
            break
        except yamlio.StreamError as exc:  # the last document: what the one-process path says
            batch.append(("", exc.line, number + 1, str(exc)))
            break
        if _EMPTY.match(chunk):
            continue  # an empty document holds no system and takes no number
        number += 1
        batch.append((chunk, offset, number, None))
        if len(batch) == CHUNK:
            yield batch
            batch = []
    if batch:
        yield batch


def _work(job: tuple[str, list[tuple[str, int, int, str | None]], Options | None, bool, str | None, Any]) -> list[Any]:
    """One chunk read and solved (in a worker process); rendered there too when ``fmt`` is
    a machine format, since sending text back costs a fraction of sending the results."""
    file, items, options, fast, fmt, units = job
    outcomes = _solve(file, items, options, fast)
    collected(len(outcomes))
    if fmt is None:
        return outcomes
    from .render import rendered

    return [rendered(o, fmt, units) for o in outcomes]


def _solve(
    file: str, items: list[tuple[str, int, int, str | None]], options: Options | None, fast: bool
) -> list[Outcome]:
    loader = yamlio.fast_loader() if fast else None
    out: list[Outcome] = []
    for text, offset, number, stopped in items:
        document = yamlio.Document(text, file, offset)
        if stopped is None:
            document._load(loader)
        else:
            document.error = YAMLSyntaxError(stopped, file=file, line=offset)
        for item in document_systems(document, number - 1):
            outcome = solve_item(item, options)
            if isinstance(outcome, Result):  # its loader's hook to the text stays behind
                outcome = replace(outcome, system=replace(outcome.system, locate=None, origin=None))
            out.append(outcome)
    return out


def solve_parallel(
    text: str,
    file: str = "<input>",
    options: Options | None = None,
    *,
    jobs: int = 2,
    fast: bool = True,
    fmt: str | None = None,
    units: Any = None,
) -> Iterator[Any]:
    """What :func:`springnet.solve_text` gives, computed on ``jobs`` processes.

    With ``fmt`` (json, ndjson or csv) each outcome comes as (its rendered text, its error
    message or ``None``) instead, rendered by the worker.
    """
    if jobs <= 1 or _SYSTEMS_LIST.search(text):
        yield from _rendered(solve_text(text, file, options, fast=fast), fmt, units)
        return
    chunks = _chunks(text, file)
    first = next(chunks, None)
    if first is None:  # nothing to share out: the one-process path says what is wrong
        yield from _rendered(solve_text(text, file, options, fast=fast), fmt, units)
        return
    import itertools
    import multiprocessing

    context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    work: Any = ((file, batch, options, fast, fmt, units) for batch in itertools.chain([first], chunks))
    with context.Pool(jobs) as pool:
        for outcomes in pool.imap(_work, work):
            yield from outcomes


def _rendered(outcomes: Iterator[Outcome], fmt: str | None, units: Any) -> Iterator[Any]:
    if fmt is None:
        yield from outcomes
        return
    from .render import rendered

    for o in outcomes:
        yield rendered(o, fmt, units)
