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

#: A document for a worker: (its text, lines before it, the number of its first system as
#: foreseen, why the stream stopped there or ``None``).
Item = tuple[str, int, int, str | None]

#: Batches handed out ahead, per worker: enough to keep each busy, few enough to stream.
IN_FLIGHT = 2

#: Documents a worker takes at a time: enough to pay for the trip, few enough to stream.
CHUNK = 256
_SYSTEMS_LIST = re.compile(r'^(?:systems|"systems"|\'systems\')[ \t]*:|\{[ \t]*"?systems"?[ \t]*:', re.M)
_EMPTY = re.compile(r"(?:[ \t]*(?:#.*|%.*|---[ \t]*(?:#.*)?|\.\.\.[ \t]*(?:#.*)?)?\r?\n?)*\Z")


def _chunks(text: str, file: str) -> Iterator[list[Item]]:
    """Lists of (document, lines before it, its number, why the stream stopped there) for
    the workers: the documents as the one-process path splits them (yamlio.documents)."""
    number = 0
    batch: list[Item] = []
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


def _work(job: tuple[str, list[Item], Options | None, str | None, Any]) -> list[Any]:
    """One chunk read and solved (in a worker process); rendered there too when ``fmt`` is
    a machine format, since sending text back costs a fraction of sending the results."""
    file, items, options, fmt, units = job
    outcomes, exact = _solve(file, items, options, _quick(options, fmt, units))
    collected(len(outcomes))
    if fmt is None:
        return [outcomes, exact]
    from .render import rendered

    return [[rendered(o, fmt, units) for o in outcomes], exact]


#: The quick path of this process (springnet.batch), by method: shapes met are kept.
_QUICK: dict[str, Any] = {}


def _quick(options: Options | None, fmt: str | None, units: Any) -> Any:
    """The quick path for outcomes rendered here (a machine format, in SI), or ``None``."""
    from .batch import _Quick, quick_options

    if fmt is None or not (units is None or units.plain) or not quick_options(options):
        return None
    method = options.method if options is not None else "auto"
    if method not in _QUICK:
        _QUICK[method] = _Quick(method)
    return _QUICK[method]


def _solve(file: str, items: list[Item], options: Options | None, quick: Any = None) -> tuple[list[Any], bool]:
    """The chunk's outcomes, numbered as the main process foresaw (one system a document),
    and whether that was so: the loader, not a guess, says how many systems each holds.
    ``quick`` (springnet.batch) takes the documents it can first."""
    out: list[Any] = []
    exact = True
    for text, offset, number, stopped in items:
        document = _document(text, file, offset, stopped)
        if quick is not None and document.error is None:
            solved = quick(document, number)
            if solved is not None:
                out.append(solved)
                continue
        found = document_systems(document, number - 1)
        exact = exact and len(found) == 1
        for item in found:
            outcome = solve_item(item, options)
            if isinstance(outcome, Result):  # its loader's hook to the text stays behind
                outcome = replace(outcome, system=replace(outcome.system, locate=None, origin=None))
            out.append(outcome)
    return out, exact


def _document(text: str, file: str, offset: int, stopped: str | None) -> yamlio.Document:
    document = yamlio.Document(text, file, offset)
    if stopped is None:
        document._load(columns=True)
    else:
        document.error = YAMLSyntaxError(stopped, file=file, line=offset)
    return document


def _in_order(
    file: str,
    batches: Iterator[list[Item]],
    number: int,
    options: Options | None,
) -> Iterator[Outcome]:
    """The systems of ``batches`` solved here, numbered on from ``number`` as the loader
    counts them: the rest of a batch whose documents the main process had miscounted."""
    for batch in batches:
        for text, offset, _, stopped in batch:
            found = document_systems(_document(text, file, offset, stopped), number)
            number += len(found)
            for item in found:
                yield solve_item(item, options)


def solve_parallel(
    text: str,
    file: str = "<input>",
    options: Options | None = None,
    *,
    jobs: int = 2,
    fmt: str | None = None,
    units: Any = None,
) -> Iterator[Any]:
    """What :func:`springnet.solve_text` gives, computed on ``jobs`` processes.

    With ``fmt`` (json, ndjson or csv) each outcome comes as (its rendered text, its error
    message or ``None``) instead, rendered by the worker.
    """
    if jobs <= 1 or _SYSTEMS_LIST.search(text):
        yield from _rendered(solve_text(text, file, options), fmt, units)
        return
    chunks = _chunks(text, file)
    first = next(chunks, None)
    if first is None:  # nothing to share out: the one-process path says what is wrong
        yield from _rendered(solve_text(text, file, options), fmt, units)
        return
    import itertools
    import multiprocessing

    context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    from collections import deque

    batches = itertools.chain([first], chunks)  # read here, in the main thread, only
    window: deque[tuple[list[Item], Any]] = deque()  # batches handed out, in order, with their results
    emitted = 0
    with context.Pool(jobs) as pool:

        def hand_out() -> None:
            batch = next(batches, None)
            if batch is not None:
                window.append((batch, pool.apply_async(_work, ((file, batch, options, fmt, units),))))

        for _ in range(IN_FLIGHT * jobs):
            hand_out()
        while window:
            batch, pending = window.popleft()
            outcomes, exact = pending.get()
            if exact:
                emitted += len(outcomes)
                yield from outcomes
                hand_out()
                continue
            # A document held no system (``~``) or several (a ``systems:`` list the pattern
            # missed): the numbers foreseen are off from here, so the rest is solved here,
            # numbered by the loader, as one process numbers it.
            rest = itertools.chain([batch], [b for b, _ in window], batches)
            window.clear()
            for outcome in _rendered(_in_order(file, rest, batch[0][2] - 1, options), fmt, units):
                emitted += 1
                yield outcome
    if not emitted:  # no system at all: what one process says of such a file
        yield from _rendered(solve_text(text, file, options), fmt, units)


def _rendered(outcomes: Iterator[Outcome], fmt: str | None, units: Any) -> Iterator[Any]:
    if fmt is None:
        yield from outcomes
        return
    from .render import rendered

    for o in outcomes:
        yield rendered(o, fmt, units)
