"""Work on a Dask cluster (``--scheduler``): a study's partitions, a batch's systems.

``--scheduler processes`` starts a ``dask.distributed`` LocalCluster of one worker process a
CPU for the run; an address (``tcp://host:8786``) or a scheduler file (the JSON file that
``dask scheduler --scheduler-file`` writes) joins a cluster already running, whose workers
import springnet (the same version: a partition's figures are computed there). Dask is
an extra, ``pip install 'springnet[dask]'``; it is imported only here.

The work is the same function of the same arguments wherever it runs, so the results are
those of one process, bit for bit. A worker lost mid-run loses nothing: its tasks are
recomputed by the scheduler on the workers left (and a result that was on it is computed
again).
"""

from __future__ import annotations

import itertools
import os
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from .errors import SpringnetError

#: The longest wait for a scheduler to answer (s); less if Dask's own
#: ``distributed.comm.timeouts.connect`` says so.
CONNECT_TIMEOUT = 10.0


class ClusterError(SpringnetError, RuntimeError):
    """The cluster cannot be reached, or cannot do the work."""


def _timeout() -> float:
    import dask
    from dask.utils import parse_timedelta

    configured = parse_timedelta(dask.config.get("distributed.comm.timeouts.connect"), default="seconds")
    return min(CONNECT_TIMEOUT, float(configured or CONNECT_TIMEOUT))


def _probe(address: str, timeout: float) -> None:
    """A TCP address that refuses connections fails at once, not after the timeout."""
    import socket
    from urllib.parse import urlsplit

    if not address.startswith("tcp://"):
        return
    try:
        parts = urlsplit(address)
        host, port = parts.hostname, parts.port
    except ValueError as exc:
        raise ClusterError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    if host is None or port is None:
        raise ClusterError(f"cannot reach the Dask scheduler at {address}: an address is tcp://host:port")
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as exc:
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise ClusterError(f"cannot reach the Dask scheduler at {address}: {reason}") from None


@contextmanager
def connected(scheduler: str) -> Iterator[Any]:
    """A ``distributed.Client``: of a LocalCluster started for the run (``processes``), or
    of the scheduler at an address or named in a scheduler file. A scheduler that cannot
    be reached is a :class:`ClusterError` (once the timeout has passed, at most
    :data:`CONNECT_TIMEOUT`); Dask's own log lines are not shown."""
    import logging

    from .extras import need

    need("dask")
    # Failures reach the run as exceptions, said in one line; Dask's own log lines (a worker's
    # heartbeat cut short as the cluster closes, under load) would only be noise on stderr.
    for name in ("distributed", "tornado", "bokeh"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    from distributed import Client, LocalCluster

    if scheduler == "processes":
        workers = max(1, os.cpu_count() or 1)
        with (
            LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address="127.0.0.1:0",  # (None still serves one, on 8787)
                silence_logs=logging.CRITICAL,
            ) as cluster,
            Client(cluster, set_as_default=False) as client,
        ):
            yield client
        return
    timeout = _timeout()
    if os.path.isfile(scheduler):
        where: dict[str, Any] = {"scheduler_file": scheduler}
    elif "://" in scheduler:
        _probe(scheduler, timeout)
        where = {"address": scheduler}
    else:
        raise ClusterError(
            f"--scheduler {scheduler}: not local, processes, an address (tcp://host:8786) "
            "or a scheduler file that exists"
        )
    try:
        client = Client(**where, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClusterError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    with client:
        yield client


@contextmanager
def _failures(client: Any) -> Iterator[None]:
    """The cluster failing mid-run (its scheduler gone, a task's workers killed again and
    again): a :class:`ClusterError` in one line. An error of springnet's own passes."""
    from distributed import KilledWorker

    try:
        yield
    except SpringnetError:
        raise
    except KilledWorker as exc:
        raise ClusterError(f"the Dask cluster lost the workers of a task too often: {exc}") from None
    except (OSError, TimeoutError) as exc:
        address = getattr(client, "scheduler", None)
        raise ClusterError(f"the Dask scheduler {getattr(address, 'address', '')} went away: {exc}") from None


def _same(value: Any) -> Any:
    return value


def study_partitions(client: Any, spec: Any, indices: list[int]) -> Iterator[Any]:
    """The study's partitions computed on the cluster, each as it is done (in any order:
    :func:`springnet.study.gather` puts each in its place)."""
    import hashlib
    import pickle

    from distributed import as_completed

    from .study import partition

    token = hashlib.sha256(pickle.dumps(spec)).hexdigest()[:20]
    # The spec once, as a task of its own: recomputed, not lost, if its worker goes.
    held = client.submit(_same, spec, key=f"springnet-spec-{token}", pure=True)
    futures = [client.submit(partition, held, i, key=f"springnet-study-{token}-{i}", pure=True) for i in indices]
    try:
        with _failures(client):
            for future in as_completed(futures, loop=client.loop):
                part = future.result()
                future.release()
                yield part
    finally:
        client.cancel([*futures, held])


def solve_on(
    client: Any, text: str, file: str = "<input>", options: Any = None, *, fmt: str | None = None, units: Any = None
) -> Iterator[Any]:
    """What :func:`springnet.solve_text` gives, the documents solved in chunks on the
    cluster's workers and given back in input order; with ``fmt``, rendered there, as
    :func:`springnet.parallel.solve_parallel` does on local processes."""
    from .parallel import _SYSTEMS_LIST, IN_FLIGHT, _chunks, _in_order, _rendered, _work
    from .pipeline import solve_text

    if _SYSTEMS_LIST.search(text):
        yield from _rendered(solve_text(text, file, options), fmt, units)
        return
    chunks = _chunks(text, file)
    first = next(chunks, None)
    if first is None:
        yield from _rendered(solve_text(text, file, options), fmt, units)
        return
    batches = itertools.chain([first], chunks)
    workers = max(1, sum(client.nthreads().values()))
    window: deque[tuple[list[Any], Any]] = deque()
    emitted = 0

    def hand_out() -> None:
        batch = next(batches, None)
        if batch is not None:
            window.append((batch, client.submit(_work, (file, batch, options, fmt, units), pure=False)))

    try:
        for _ in range(IN_FLIGHT * workers):
            hand_out()
        while window:
            batch, pending = window.popleft()
            with _failures(client):
                outcomes, exact = pending.result()
            pending.release()
            if exact:
                emitted += len(outcomes)
                yield from outcomes
                hand_out()
                continue
            rest = itertools.chain([batch], [b for b, _ in window], batches)
            client.cancel([f for _, f in window])
            window.clear()
            for outcome in _rendered(_in_order(file, rest, batch[0][2] - 1, options), fmt, units):
                emitted += 1
                yield outcome
    finally:
        if window:
            client.cancel([f for _, f in window])
    if not emitted:
        yield from _rendered(solve_text(text, file, options), fmt, units)
