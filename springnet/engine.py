"""The series-parallel reduction on arrays, for large networks.

The same rules as :mod:`springnet.reduce` (rigid joins, parallel, series, dead ends, parts
that carry no load, nodal analysis of what is left), applied in vectorised rounds over
NumPy arrays instead of a walk over a dict of dicts:

- the network is arrays: integer node ids (every support is node 0, the mass node 1, the
  others in order of first appearance), the two ends, the stiffness and the name of each
  spring (an input's index, or a result's);
- **parallel**: the springs are sorted by their node pair; each group of two or more is one
  step, summed with compensation (two floats' sum is correctly rounded);
- **dead ends**: every spring at a node with one spring is dropped, round by round;
- **series**: an independent set of the inner nodes with two springs (none two of them
  neighbours, chosen by a fixed pseudo-random priority of the node) is eliminated, each
  node's two springs becoming one, in one round;
- **unused parts**: parts that do not reach the mass and the ground (connected components)
  and parts that hang off a single node (outside the biconnected block that joins the
  mass to the ground, found by a depth-first tree and range minima) are dropped;
- what no rule reduces is solved as one sparse system (:func:`springnet.nodal.keq_indexed`).

Steps are recorded as arrays, round by round, and turned into :class:`Step` values at the
end. The rounds follow the input alone (ids, priorities and orders are fixed by it), so
the same input gives the same trace every time. The trace is not the walk's step for
step (the rules meet the springs in another order, and so the results have other names
and another grouping, e.g. a chain is joined as a balanced tree of series steps), but it
is made of the same rules and gives the same ``keq`` to rounding, the same ``unused`` and
the same ``method``.

A network whose rounds stop paying (each removing only a few springs while many are left:
a series-parallel network nested thousands of levels deep) is handed to the walk, which
is linear in the springs whatever their shape.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections import defaultdict
from collections.abc import Iterator, Sequence
from itertools import chain, compress, count, islice
from operator import itemgetter
from typing import Any, overload

import numpy as np

from .errors import FreeBodyError, UnsolvableError
from .graph import GROUND, Node, join_rigid
from .model import Reduction, SpringTable, Step, System, step_dicts
from .perf import fields, windows

#: Rounds are abandoned for the walk once they have touched this many times the springs.
WORK_LIMIT = 24
#: Groups of parallel springs up to this size are summed in NumPy (compensated, by
#: position); larger ones by ``math.fsum``, one by one.
VECTOR_GROUP = 32

_PARALLEL, _SERIES, _DEAD = 0, 1, 2
_RULES = ("parallel", "series", "dead-end")


class _Abandon(Exception):
    """The rounds stopped paying: the walk takes the network."""


class _Results:
    """The results' names in the order they were made: runs of a prefix and consecutive
    numbers (P1, P2, …, from a :class:`springnet.reduce._Namer`), kept as (prefix, first
    number, count) and written out only when asked for; a run the input's names break
    into is a list of its names."""

    __slots__ = ("runs", "size", "starts")

    def __init__(self) -> None:
        self.runs: list[tuple[str, int, int] | list[str]] = []
        self.starts: list[int] = []  # each run's first position
        self.size = 0

    def add(self, namer: Any, prefix: str, count: int) -> None:
        """The next ``count`` names of ``prefix`` from ``namer``."""
        taken = namer._taken
        start = namer._count[prefix]
        if not taken or not any(f"{prefix}{i}" in taken for i in range(start + 1, start + count + 1)):
            namer._count[prefix] = start + count
            run: tuple[str, int, int] | list[str] = (prefix, start + 1, count)
        else:
            run = [namer.next(prefix) for _ in range(count)]
        self.starts.append(self.size)
        self.runs.append(run)
        self.size += count

    def __len__(self) -> int:
        return self.size

    def __getitem__(self, i: int) -> str:
        j = bisect_right(self.starts, i) - 1
        run, at = self.runs[j], i - self.starts[j]
        return run[at] if isinstance(run, list) else f"{run[0]}{run[1] + at}"

    def tolist(self) -> list[str]:
        out: list[str] = []
        for run in self.runs:
            out += run if isinstance(run, list) else [f"{run[0]}{i}" for i in range(run[1], run[1] + run[2])]
        return out

    def coded(self) -> list[Any] | None:
        """Each name's JSON text without its quotes, as NumPy bytes a run (see :meth:`_Names.coded`)."""
        import orjson

        parts = []
        for run in self.runs:
            if isinstance(run, list):
                coded = orjson.dumps(run)[2:-2].split(b'","')
                if max(map(len, coded)) > _WIDE_NAME:
                    return None
                parts.append(np.array(coded))
            elif run[2]:
                parts.append(_numbered(run[0], run[1], run[2]))
        return parts


def _numbered(prefix: str, first: int, count: int) -> Any:
    """prefix + first, prefix + (first + 1), …: ``count`` names as NumPy bytes (their JSON
    text, for a prefix JSON writes as it is). The digits are worked out by integer
    arithmetic, the numbers of each length as one block of bytes (NumPy's own int-to-text
    cast is 5x slower: 0.1 s for 10^6 names)."""
    head = np.frombuffer(prefix.encode(), dtype=np.uint8)
    last = first + count - 1
    width = len(head) + len(str(last))
    out = np.zeros((count, width), dtype=np.uint8)
    out[:, : len(head)] = head
    low = first
    for digits in range(len(str(first)), len(str(last)) + 1):
        high = min(last, 10**digits - 1)  # the numbers of this many digits
        rows = out[low - first : high - first + 1]
        number = np.arange(low, high + 1, dtype=np.int64)
        for place in range(digits - 1, -1, -1):
            number, digit = np.divmod(number, 10)
            rows[:, len(head) + place] = digit + 48
        low = high + 1
    return out.view(f"S{width}").ravel()


def _mix(ids: Any) -> Any:
    """A fixed pseudo-random priority of each id (splitmix64)."""
    z = ids.astype(np.uint64) + np.uint64(0x9E3779B97F4A7C15)
    with np.errstate(over="ignore"):
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def _series_k(k1: Any, k2: Any) -> Any:
    """:func:`springnet.reduce.series`, element by element: lo / (1 + lo/hi)."""
    lo = np.minimum(k1, k2)
    hi = np.maximum(k1, k2)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = lo / (1.0 + lo / hi)
    return np.where(lo == 0.0, 0.0, k)


def _group_sums(k: Any, starts: Any, sizes: Any) -> Any:
    """The sum of each group ``k[start : start + size]`` (sizes ≥ 2): correctly rounded for
    two springs and for large groups (``math.fsum``), compensated (Neumaier) for the rest."""
    total = k[starts] + k[starts + 1]
    big = sizes > 2
    if not big.any():
        return total
    many = big & (sizes > VECTOR_GROUP)
    mid = np.flatnonzero(big & ~many)
    if mid.size:
        s0, c0 = starts[mid], sizes[mid]
        acc = k[s0].copy()
        comp = np.zeros(mid.size)
        for j in range(1, int(c0.max())):
            on = c0 > j
            x = np.where(on, k[np.where(on, s0 + j, s0)], 0.0)
            t = acc + x
            comp += np.where(np.abs(acc) >= np.abs(x), (acc - t) + x, (x - t) + acc)
            acc = t
        total[mid] = acc + comp
    for g in np.flatnonzero(many).tolist():
        s, c = int(starts[g]), int(sizes[g])
        try:
            total[g] = math.fsum(k[s : s + c].tolist())
        except OverflowError:
            total[g] = math.inf
    return total


def first_seen(names: list[str]) -> tuple[list[str], Any]:
    """Each distinct name of ``names`` once, in order of first appearance, and the index of
    each name among those. Short ASCII names (most node names) are told apart by NumPy, as
    8 or 16 bytes each: sorting them is quicker than a dict look-up a name, 10^6 distinct
    strings missing the cache in turn."""
    n = len(names)
    try:
        # (Only short names: one long name would make every name as wide, in memory.)
        raw = np.array(names, dtype="S") if n and max(map(len, names)) <= 16 else None
    except UnicodeEncodeError:  # not ASCII: a dict, as below
        raw = None
    # NumPy's bytes drop a name's last NULs ("a\0", written in quotes, would be "a"): a
    # name that holds a NUL goes by the dict.
    if raw is not None and raw.dtype.itemsize <= 16 and np.count_nonzero(raw.view(np.uint8)) == sum(map(len, names)):
        first, index = _first_seen_raw(raw)
        return [names[i] for i in first.tolist()], index
    ids: defaultdict[str, int] = defaultdict(count().__next__)
    index = np.fromiter(map(ids.__getitem__, names), np.int64, n)
    return list(ids), index


def first_seen_bytes(raw: Any) -> tuple[list[str], Any]:
    """:func:`first_seen` of names given as a NumPy array of ASCII bytes (``S``, padded
    with NULs, none empty)."""
    if raw.dtype.itemsize <= 16:
        first, index = _first_seen_raw(raw)
        return [x.decode() for x in raw[first].tolist()], index
    return first_seen([x.decode() for x in raw.tolist()])


def _first_seen_raw(raw: Any) -> tuple[Any, Any]:
    """(the first place of each distinct name, in order; each name's index among them) of
    names as fixed-width bytes, 16 at most."""
    n = len(raw)
    # Padded with NULs, which no name holds: two names are equal when their bytes are.
    new = np.empty(n, dtype=bool)
    new[0] = True
    if raw.dtype.itemsize > 8:  # two words a name
        words = raw.astype("S16").view(">u8").reshape(n, 2)
        order = np.lexsort((words[:, 1], words[:, 0]))
        ordered = words[order]
        np.any(ordered[1:] != ordered[:-1], axis=1, out=new[1:])
    else:
        keys = raw.astype("S8").view(">u8")
        order = np.argsort(keys)  # equal names in any order: each one's first place is found below
        ordered = keys[order]
        np.not_equal(ordered[1:], ordered[:-1], out=new[1:])
    del ordered
    starts = np.flatnonzero(new)
    first = np.minimum.reduceat(order, starts)  # each distinct name's first place
    by_first = np.argsort(first)
    rank = np.empty(len(first), dtype=np.int64)
    rank[by_first] = np.arange(len(first))
    index = np.empty(n, dtype=np.int64)
    index[order] = rank[np.cumsum(new) - 1]
    return first[by_first], index


class _Names(Sequence[str]):
    """The names of a reduction's springs by id: the inputs' (k1, k2, … when ``inputs`` is
    their count: a :class:`springnet.model.SpringTable`'s), then the results'."""

    __slots__ = ("_inputs", "_results", "_size")

    def __init__(self, inputs: Sequence[str] | int, results: _Results) -> None:
        self._inputs = inputs
        self._results = results
        self._size = inputs if isinstance(inputs, int) else len(inputs)

    def __len__(self) -> int:
        return self._size + len(self._results)

    @overload
    def __getitem__(self, index: int) -> str: ...

    @overload
    def __getitem__(self, index: slice) -> list[str]: ...

    def __getitem__(self, index: int | slice) -> str | list[str]:
        if isinstance(index, slice):
            return self.tolist()[index]
        if index < 0:
            index += len(self)
        if index >= self._size:
            return self._results[index - self._size]
        inputs = self._inputs
        return f"k{index + 1}" if isinstance(inputs, int) else inputs[index]

    def tolist(self) -> list[str]:
        inputs = self._inputs
        given = [f"k{i}" for i in range(1, inputs + 1)] if isinstance(inputs, int) else list(inputs)
        return given + self._results.tolist()

    def take(self, ids: Any) -> list[str]:
        """The names of ``ids`` (an array), as ``[self[i] for i in ids]`` gives them: the
        inputs' by one comprehension, not a method call each (a grid's 10^6-spring core:
        0.9 s -> 0.1 s)."""
        ids = np.asarray(ids, dtype=np.int64)
        given = ids < self._size
        out = np.empty(len(ids), dtype=object)
        inputs = self._inputs
        if isinstance(inputs, int):
            out[given] = [f"k{i}" for i in (ids[given] + 1).tolist()]
        else:
            out[given] = list(map(inputs.__getitem__, ids[given].tolist()))
        made = ~given
        if made.any():
            results = self._results
            out[made] = [results[i] for i in (ids[made] - self._size).tolist()]
        return out.tolist()

    def coded(self) -> Any:
        """Each name's JSON text (without its quotes), as NumPy bytes; ``None`` when a name
        is too long for a fixed width to be worth it (or NumPy is older than 2.0, which
        has no string functions)."""
        import orjson

        if not hasattr(np, "strings"):
            return None
        inputs = self._inputs
        parts = []
        if isinstance(inputs, int):  # k1, k2, …: made by NumPy
            if inputs:
                parts.append(_numbered("k", 1, inputs))
        elif len(inputs):
            coded = orjson.dumps(list(inputs))[2:-2].split(b'","')
            if max(map(len, coded)) > _WIDE_NAME:
                return None
            parts.append(np.array(coded))
        results = self._results.coded()
        if results is None:
            return None
        parts += results
        return np.concatenate(parts) if parts else np.zeros(0, dtype="S1")


class _Rounds:
    """The network as arrays and the steps recorded so far."""

    def __init__(self, system: System) -> None:
        from .reduce import _Namer

        springs = system.springs
        self.system = system
        self.inputs = n = len(springs)
        self.rigid_steps: list[Step] = []
        self.idle: tuple[str, ...] = ()
        nodes: list[Node]
        self.input_names: Sequence[str]
        if isinstance(springs, SpringTable):  # the loader's columns, names k1, k2, … by position
            self.input_names = _Names(n, _Results())
            self.namer = _Namer(())  # (no kN is a result's name)
            k = springs.k
            ends, nodes = self._ids(springs, system)
            id_of: Any = None  # (rigid links alone need it, below)
        else:
            names = tuple(map(itemgetter(0), springs))
            self.input_names = names
            self.namer = _Namer(names)
            k = np.fromiter(map(itemgetter(3), springs), dtype=np.float64, count=n)
            # Node ids: every support 0, the mass 1, the others by first appearance. One pass
            # over both ends, each spring's two names looked up while they are in the cache.
            ids: defaultdict[Node, int] = defaultdict(count(2).__next__)
            ids.update(dict.fromkeys(system.ground, 0))
            ids[system.mass_node] = 1
            fixed = len(ids)
            get = ids.__getitem__
            ends = np.fromiter(map(get, chain.from_iterable(map(itemgetter(1, 2), springs))), np.int64, 2 * n)
            nodes = [GROUND, system.mass_node, *islice(ids, fixed, None)]
            id_of = get
        a, b = ends[0::2], ends[1::2]
        self.nodes = nodes
        name = np.arange(len(springs), dtype=np.int64)
        rigid = np.isinf(k)
        if rigid.any():
            joins = join_rigid(system)
            self.rigid_steps = [Step("rigid", (link,), None, None) for link in joins.links]
            self.idle = joins.idle
            where = np.arange(len(nodes), dtype=np.int64)
            if id_of is None:
                id_of = {node: i for i, node in enumerate(nodes)}.__getitem__
            for node, into in joins.where.items():
                where[0 if node is GROUND else id_of(node)] = 0 if into is GROUND else id_of(into)
            a, b = where[a], where[b]
            keep = ~rigid
            a, b, k, name = a[keep], b[keep], k[keep], name[keep]
        loop = a == b
        self.dropped: list[Any] = [name[loop]]  # name ids of springs that carry no load
        keep = ~loop
        self.a, self.b, self.k, self.name = a[keep], b[keep], k[keep], name[keep]
        self.count = len(nodes)
        self.prio = _mix(np.arange(self.count, dtype=np.int64))
        # Results: name ids from ``inputs`` on; their names; each step chunk.
        self.result_names = _Results()
        self.chunks: list[tuple[int, Any, Any, Any, Any]] = []  # rule, results, members, offsets, k
        self.parent_of: list[tuple[Any, Any]] = []  # (member ids, result ids) for unused leaves
        self.work = 0
        self.fresh: Any = None

    @staticmethod
    def _ids(table: SpringTable, system: System) -> tuple[Any, list[Node]]:
        """The ends of a table's springs as node ids (as the look-ups below number them:
        the supports 0, the mass 1, the others by first appearance), and the nodes by id."""
        mass = system.mass_node
        kind = np.full(len(table.nodes), 2, dtype=np.int64)
        # The few supports and the mass found by a search each (list.index, in C), or by
        # one pass when there are many supports.
        if len(system.ground) <= 16:
            for name, value in [*((x, 0) for x in system.ground), (mass, 1)]:
                try:
                    kind[table.nodes.index(name)] = value
                except ValueError:  # no spring reaches it
                    pass
        else:
            supports = set(system.ground)
            kind = np.fromiter((0 if x in supports else 1 if x == mass else 2 for x in table.nodes), np.int64)
        other = kind == 2
        remap = np.where(other, 1 + np.cumsum(other), kind)
        nodes: list[Node] = [GROUND, mass, *compress(table.nodes, other.tolist())]
        return remap[table.ends], nodes

    @property
    def names(self) -> _Names:
        """Every spring's name by id: the inputs', then the results'."""
        inputs = self.input_names
        return _Names(inputs._size if isinstance(inputs, _Names) else inputs, self.result_names)

    # -- the rules ---------------------------------------------------------------------

    def _new(self, prefix: str, count: int) -> Any:
        start = self.inputs + len(self.result_names)
        self.result_names.add(self.namer, prefix, count)
        return np.arange(start, start + count, dtype=np.int64)

    def parallel(self, fresh: Any = None) -> int:
        """Merge every group of springs between the same two nodes; how many springs went.

        With ``fresh`` (the positions of the springs that a series round made), only the
        groups holding one of them: no other group can have changed."""
        a, b = self.a, self.b
        if len(a) < 2:
            return 0
        low, high = np.minimum(a, b), np.maximum(a, b)
        key = low * self.count + high
        if fresh is None:
            # Only springs whose pair's hash is another's can share their pair: those are
            # sorted below, not all of them (hashes into twice as many buckets as springs).
            bits = max(1, (2 * len(a)).bit_length())
            with np.errstate(over="ignore"):
                bucket = ((key.astype(np.uint64) * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(64 - bits)).astype(
                    np.int64
                )
            pick = np.flatnonzero(np.bincount(bucket, minlength=1 << bits)[bucket] > 1)
            if not len(pick):
                return 0
        else:
            # Every group holds a fresh spring (the last round merged all the others), and
            # only a spring whose lower node is a fresh one's lower node, and its higher
            # node a fresh one's higher node, can share a fresh one's pair: those few
            # are found by marks on the nodes, and grouped below.
            lows, highs = np.zeros(self.count, dtype=bool), np.zeros(self.count, dtype=bool)
            lows[low[fresh]] = True
            highs[high[fresh]] = True
            pick = np.flatnonzero(lows[low] & highs[high])
        sub = key[pick]
        order = pick[np.argsort(sub, kind="stable")]
        sk = key[order]
        first = np.empty(len(sk), dtype=bool)
        first[0] = True
        np.not_equal(sk[1:], sk[:-1], out=first[1:])
        starts = np.flatnonzero(first)
        sizes = np.diff(np.append(starts, len(sk)))
        multi = sizes > 1
        if not multi.any():
            return 0
        gs, gz = starts[multi], sizes[multi]
        # The groups' springs, each group in the order of its springs' names (inputs in
        # input order, then results in the order they were made), and the groups in the
        # order of their first names.
        lead = np.cumsum(gz) - gz
        group = np.repeat(np.arange(len(gs)), gz)
        spots = order[np.repeat(gs, gz) + (np.arange(int(gz.sum())) - np.repeat(lead, gz))]
        named = self.name[spots]
        if not np.all((named[1:] > named[:-1]) | (group[1:] != group[:-1])):  # (in order already: the inputs)
            spots = spots[np.lexsort((named, group))]
        firsts = self.name[spots[lead]]
        by = np.argsort(firsts, kind="stable")
        if not np.all(by[:-1] < by[1:]):
            gz = gz[by]
            spots = spots[np.argsort(np.argsort(by)[group], kind="stable")]
            lead = np.cumsum(gz) - gz
        ks = self.k[spots]
        total = _group_sums(ks, lead, gz)
        if np.isinf(total).any():
            from .reduce import _overflow

            g = int(np.flatnonzero(np.isinf(total))[0])
            raise _overflow(ks[lead[g] : lead[g] + gz[g]].tolist())
        members = self.name[spots]
        results = self._new("P", len(gz))
        offsets = np.append(lead, len(spots))
        self.chunks.append((_PARALLEL, results, members, offsets, total))
        self.parent_of.append((members, np.repeat(results, gz)))
        keep_at = spots[lead]  # each group's first spring becomes the result
        self.k[keep_at] = total
        self.name[keep_at] = results
        keep = np.ones(len(a), dtype=bool)
        keep[spots] = False
        keep[keep_at] = True
        self._keep(keep)
        return int(len(spots) - len(gz))

    def _keep(self, mask: Any) -> None:
        self.a, self.b, self.k, self.name = self.a[mask], self.b[mask], self.k[mask], self.name[mask]

    def _degree(self) -> Any:
        degree = np.bincount(self.a, minlength=self.count) + np.bincount(self.b, minlength=self.count)
        degree[:2] = 0  # the ground and the mass are never reduced
        return degree

    def dead_ends(self, degree: Any) -> int:
        """Drop every spring at an inner node with one spring; how many went."""
        leaf = degree == 1
        out = leaf[self.a] | leaf[self.b]
        if not out.any():
            return 0
        names, ks = self.name[out], self.k[out]
        self.chunks.append((_DEAD, None, names, None, ks))
        self.dropped.append(names)
        self._keep(~out)
        return len(names)

    def series(self, degree: Any) -> int:
        """Eliminate an independent set of inner nodes with two springs; how many went."""
        a, b = self.a, self.b
        cand = degree == 2
        ca, cb = cand[a], cand[b]
        if not (ca.any() or cb.any()):
            return 0
        both = np.flatnonzero(ca & cb)
        if both.size:
            pa, pb = self.prio[a[both]], self.prio[b[both]]
            cand = cand.copy()
            cand[np.where(pa > pb, a[both], b[both])] = False
        at_a, at_b = cand[a], cand[b]
        touched = np.flatnonzero(at_a | at_b)
        node = np.where(at_a[touched], a[touched], b[touched])
        # Each chosen node's two springs, by node (no sort: the least and the greatest place).
        chosen = np.flatnonzero(cand)
        lowest, highest = np.full(self.count, len(a), dtype=np.int64), np.full(self.count, -1, dtype=np.int64)
        np.minimum.at(lowest, node, touched)
        np.maximum.at(highest, node, touched)
        e1, e2 = lowest[chosen], highest[chosen]
        o1, o2 = a[e1] + b[e1] - chosen, a[e2] + b[e2] - chosen
        swap = self.name[e1] > self.name[e2]
        e1, e2 = np.where(swap, e2, e1), np.where(swap, e1, e2)
        o1, o2 = np.where(swap, o2, o1), np.where(swap, o1, o2)
        k = _series_k(self.k[e1], self.k[e2])
        n1, n2 = self.name[e1], self.name[e2]
        results = self._new("S", len(e1))
        members = np.empty(2 * len(e1), dtype=np.int64)
        members[0::2], members[1::2] = n1, n2
        self.chunks.append((_SERIES, results, members, None, k))
        self.parent_of.append((members, np.repeat(results, 2)))
        self.a[e1], self.b[e1], self.k[e1], self.name[e1] = o1, o2, k, results
        keep = np.ones(len(a), dtype=bool)
        keep[e2] = False
        self.fresh = np.cumsum(keep)[e1] - 1  # where the results are once the others go
        self._keep(keep)
        return len(e1)

    def detach(self) -> None:
        """Drop the parts that the mass does not reach; :class:`FreeBodyError` if it does not
        reach the ground."""
        part = components(self.count, self.a, self.b)
        if part[0] != part[1]:
            raise self._free_body()
        out = part[self.a] != part[1]
        if out.any():
            self.dropped.append(self.name[out])
            self._keep(~out)

    def _free_body(self) -> FreeBodyError:
        from .reduce import _free_body

        at_mass = bool(np.any((self.a == 1) | (self.b == 1)))
        return _free_body(self.system, {self.system.mass_node: {0: 0} if at_mass else {}})

    def hanging(self) -> bool:
        """Drop every spring outside the block that joins the mass to the ground (each a
        dead end, in the order of the springs); whether any went."""
        held = main_block(self.count, self.a, self.b)
        if held.all():
            return False
        out = ~held
        names, ks = self.name[out], self.k[out]
        self.chunks.append((_DEAD, None, names, None, ks))
        self.dropped.append(names)
        self._keep(held)
        return True

    def reduce(self, method: str) -> None:
        """The rules, round by round, until none applies."""
        start = max(len(self.a), 1)
        self.parallel()
        self.detach()
        if method == "nodal":
            return
        while len(self.a) > 1:
            self.work += len(self.a)
            if self.work > WORK_LIMIT * start:
                raise _Abandon
            degree = self._degree()
            if self.dead_ends(degree):
                continue
            if self.series(degree):
                self.parallel(self.fresh)
                continue
            if not self.hanging():
                return

    # -- the result --------------------------------------------------------------------

    def steps(self, tail: tuple[Step, ...] = ()) -> StepArrays:
        """The steps recorded, as arrays (``tail``: steps after them, the nodal one)."""
        return StepArrays(self.rigid_steps, self.names, self.chunks, tail)

    def unused(self) -> tuple[str, ...]:
        """The input springs inside the dropped springs, in input order."""
        dropped = np.concatenate(self.dropped) if self.dropped else np.zeros(0, dtype=np.int64)
        idle = set(self.idle)
        if not dropped.size:
            return tuple(n for n in self.input_names if n in idle) if idle else ()
        total = self.inputs + len(self.result_names)
        up = np.arange(total, dtype=np.int64)
        for members, results in self.parent_of:
            up[members] = results
        while True:  # each id's last result, by pointer jumping
            nxt = up[up]
            if np.array_equal(nxt, up):
                break
            up = nxt
        out = np.zeros(total, dtype=bool)
        out[dropped] = True
        leaves = np.flatnonzero(out[up[: self.inputs]])
        if idle:
            leaves = np.union1d(leaves, [i for i, n in enumerate(self.input_names) if n in idle])
        names = self.input_names
        return tuple(names[i] for i in leaves.tolist())


#: Chunks of steps: (rule, result ids, member ids, offsets of the members of each step
#: (parallel steps) or None, each step's k), the ids indexing the names.
_Chunk = tuple[int, Any, Any, Any, Any]


class StepArrays(Sequence[Step]):
    """A reduction's steps as the engine records them, arrays a round: a sequence of
    :class:`Step`, each made only when it is asked for, equal to the tuple of the same steps.

    ``head`` (rigid links) and ``tail`` (the nodal step) are steps; between them, the
    rounds' chunks. :meth:`dicts` gives the steps' JSON objects and :meth:`json_bytes` their
    JSON, from the arrays (a 10^6-spring network's 0.85·10^6 steps go to JSON without a
    Step or a dict made for each).
    """

    __slots__ = ("_chunks", "_head", "_names", "_sizes", "_tail")

    def __init__(self, head: Sequence[Step], names: _Names, chunks: list[_Chunk], tail: Sequence[Step] = ()):
        self._head = tuple(head)
        self._names = names
        self._chunks = chunks
        self._tail = tuple(tail)
        self._sizes = [len(ks) for *_, ks in chunks]

    def __len__(self) -> int:
        return len(self._head) + sum(self._sizes) + len(self._tail)

    def _made(self, chunk: _Chunk, start: int = 0, stop: int | None = None) -> list[Step]:
        """The steps ``start:stop`` of ``chunk``."""
        rule, results, members, offsets, ks = chunk
        stop = len(ks) if stop is None else stop
        label = _RULES[rule]
        names = self._names
        kk = ks[start:stop].tolist()
        new = tuple.__new__
        if rule == _DEAD:
            dropped = members[start:stop].tolist()
            return [new(Step, (label, (names[n],), None, k)) for n, k in zip(dropped, kk, strict=True)]
        outs = [names[r] for r in results[start:stop].tolist()]
        if rule == _SERIES:
            ids = members[2 * start : 2 * stop].tolist()
            return [
                new(Step, (label, (names[x], names[y]), r, k))
                for x, y, r, k in zip(ids[0::2], ids[1::2], outs, kk, strict=True)
            ]
        cuts = offsets[start : stop + 1].tolist()
        flat = [names[m] for m in members[cuts[0] : cuts[-1]].tolist()]
        base = cuts[0]
        return [
            new(Step, (label, tuple(flat[i - base : j - base]), r, k))
            for i, j, r, k in zip(cuts[:-1], cuts[1:], outs, kk, strict=True)
        ]

    def __iter__(self) -> Iterator[Step]:
        yield from self._head
        for chunk in self._chunks:
            yield from self._made(chunk)
        yield from self._tail

    @overload
    def __getitem__(self, index: int) -> Step: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[Step, ...]: ...

    def __getitem__(self, index: int | slice) -> Step | tuple[Step, ...]:
        n = len(self)
        if isinstance(index, slice):
            start, stop, step = index.indices(n)
            if step != 1:
                return tuple(self)[index]
            return tuple(islice(self._from(start), max(stop - start, 0)))
        i = index + n if index < 0 else index
        if not 0 <= i < n:
            raise IndexError("step index out of range")
        return next(self._from(i))

    def _from(self, i: int) -> Iterator[Step]:
        """The steps from position ``i`` on."""
        head = self._head
        if i < len(head):
            yield from head[i:]
            i = 0
        else:
            i -= len(head)
        for chunk, size in zip(self._chunks, self._sizes, strict=True):
            if i >= size:
                i -= size
                continue
            for start in range(i, size, 4096):  # made a few thousand at a time
                yield from self._made(chunk, start, min(start + 4096, size))
            i = 0
        yield from self._tail[i:]

    def __eq__(self, other: object) -> bool:
        if isinstance(other, (tuple, StepArrays)):
            return len(self) == len(other) and tuple(self) == tuple(other)
        return NotImplemented

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __add__(self, other: tuple[Step, ...]) -> tuple[Step, ...]:
        return (*self, *other)

    def __repr__(self) -> str:
        return f"<{len(self)} reduction steps>"

    def dicts(self) -> list[dict[str, Any]]:
        """The steps' JSON objects, as :func:`springnet.model.step_dicts` makes them."""
        names = np.array(self._names.tolist(), dtype=object)
        out = step_dicts(self._head)
        for rule, results, members, offsets, ks in self._chunks:
            label = _RULES[rule]
            kk = ks.tolist()
            if rule == _DEAD:
                out += [
                    {"rule": label, "springs": (n,), "result": None, "k": k}
                    for n, k in zip(names[members].tolist(), kk, strict=True)
                ]
                continue
            outs = names[results].tolist()
            if rule == _SERIES:
                flat = names[members].tolist()
                out += [
                    {"rule": label, "springs": (x, y), "result": r, "k": k}
                    for x, y, r, k in zip(flat[0::2], flat[1::2], outs, kk, strict=True)
                ]
                continue
            flat = names[members].tolist()
            cuts = offsets.tolist()
            out += [
                {"rule": label, "springs": tuple(flat[i:j]), "result": r, "k": k}
                for i, j, r, k in zip(cuts[:-1], cuts[1:], outs, kk, strict=True)
            ]
        return out + step_dicts(self._tail)

    def json_bytes(self) -> bytes:
        """The steps' JSON array, byte for byte what orjson writes of :meth:`dicts`: each
        chunk's objects put together from its arrays (names and numbers encoded by orjson,
        once each; the objects by NumPy's string functions, on fixed-width bytes)."""
        import orjson

        coded = self._names.coded()
        if coded is None:  # a long name: fixed widths would waste memory
            return orjson.dumps(self.dicts())
        parts = [orjson.dumps(step_dicts(self._head))[1:-1]] if self._head else []
        for chunk in self._chunks:
            if len(chunk[4]):
                parts.append(self._records(chunk, coded))
        if self._tail:
            parts.append(orjson.dumps(step_dicts(self._tail))[1:-1])
        if not parts:
            return b"[]"
        pieces = [b","] * (2 * len(parts) + 1)  # one join: 78 MB copied once, not three times
        pieces[0], pieces[-1] = b"[", b"]"
        pieces[1:-1:2] = parts
        return b"".join(pieces)

    @staticmethod
    def _records(chunk: _Chunk, coded: Any) -> bytes:
        """The steps' JSON objects of ``chunk``, comma-separated (``coded``: each name's
        JSON, unquoted): see :func:`_glued`."""
        import orjson

        rule, results, members, offsets, ks = chunk
        text = orjson.dumps(ks.tolist())  # [k, k, …]: each k's JSON between its commas
        commas = np.flatnonzero(np.frombuffer(text, dtype=np.uint8) == 44)
        numbers = windows(text, np.append(1, commas + 1), np.append(commas, len(text) - 1))
        if rule == _DEAD:
            return _glued(b'{"rule":"dead-end","springs":["', coded[members], b'"],"result":null,"k":', numbers, b"}")
        label = _RULES[rule].encode()
        if rule == _SERIES:
            springs: list[Any] = [coded[members[0::2]], b'","', coded[members[1::2]]]
            big: list[int] = []
        else:  # each group's members, a member a column; past a group's last, NULs
            lead, sizes = offsets[:-1], np.diff(offsets)
            springs = [coded[members[lead]]]
            comma, none = np.array(b'","', dtype="S3"), np.array(b"", dtype="S3")
            for j in range(1, min(int(sizes.max()), _VECTOR_MEMBERS)):
                on = sizes > j
                name = coded[members[np.minimum(lead + j, len(members) - 1)]]
                springs += [np.where(on, comma, none), np.where(on, name, b"")]
            big = np.flatnonzero(sizes > _VECTOR_MEMBERS).tolist()
        parts = [b'{"rule":"' + label + b'","springs":["', *springs, b'"],"result":"', coded[results], b'","k":']
        if not big:
            return _glued(*parts, numbers, b"}")
        # Longer groups: their objects made one at a time, put in their places.
        blob, length = _glued(*parts, numbers, b"}", lengths=True)
        ends = np.cumsum(length + 1)  # each object's end in the blob, and its comma's
        pieces, done = [], 0
        for g in big:
            joined = b'","'.join(coded[members[offsets[g] : offsets[g + 1]]].tolist())
            start = int(ends[g] - length[g] - 1)
            pieces.append(blob[done:start])
            pieces.append(
                b'{"rule":"parallel","springs":["%b"],"result":"%b","k":%b}' % (joined, coded[results[g]], numbers[g])
            )
            done = int(ends[g]) - 1
        pieces.append(blob[done:])
        return b"".join(pieces)


def _glued(*parts: Any, lengths: bool = False) -> Any:
    """Rows of text side by side, the rows joined by commas: ``parts[0]`` is bytes (the
    same in every row), each other part bytes too or a fixed-width ``S`` array (a row
    each, NUL-padded). With ``lengths``, also each row's length (without its comma).

    No Python object is made for each row, and no NUL is searched for: each part is
    written, for every row at once, at its place in the output (each row's place from the
    lengths of its parts), through a view of the output as fixed-width fields starting at
    every byte. A field's padding runs on past its text, over what follows it, which is
    written after it; past the row's end, over the next row's first part, which is written
    last of all. (10^6 steps: 0.25 s; NumPy's string functions and a join took 0.9 s.)
    """
    head = parts[0]
    n = next(len(p) for p in parts if not isinstance(p, bytes))
    sizes = [len(p) if isinstance(p, bytes) else np.strings.str_len(p).astype(np.int64) for p in parts]
    row = sum(sizes[1:], np.full(n, len(head) + 1, dtype=np.int64))  # (and a comma)
    ends = np.cumsum(row)
    total = int(ends[-1])
    spare = max([p.dtype.itemsize for p in parts if not isinstance(p, bytes)] + [len(p) for p in parts])
    places, at, spill = [], ends - row + len(head), 0  # where each row's second part goes, …
    for part, size in zip(parts[1:], sizes[1:], strict=True):
        places.append(at)
        if not isinstance(part, bytes):
            spill = max(spill, int(np.max(at + part.dtype.itemsize - ends)))
        at = at + size
    if spill > len(head):  # a long name's padding would run past the next row's first part
        blob = _squeezed(n, parts)
    else:
        out = np.zeros(total + spare, dtype=np.uint8)
        for part, place in zip([*parts[1:], b",", head], [*places, at, ends - row], strict=True):
            if isinstance(part, bytes):
                if part:
                    fields(out, len(part))[place] = np.array(part, dtype=f"S{len(part)}")
            else:
                fields(out, part.dtype.itemsize)[place] = part
        blob = out[: total - 1].tobytes()
    return (blob, row - 1) if lengths else blob


def _squeezed(n: int, parts: tuple[Any, ...]) -> bytes:
    """What :func:`_glued` writes, made the plain way: the parts side by side in a matrix,
    a row each, the NULs of their padding deleted (for names so long that their padding
    would run past the next row's first part)."""
    out = []
    for start in range(0, n, 1 << 18):
        stop = min(n, start + (1 << 18))
        blocks = [
            np.broadcast_to(np.frombuffer(p, dtype=np.uint8), (stop - start, len(p)))
            if isinstance(p, bytes)
            else p[start:stop].view(np.uint8).reshape(stop - start, p.dtype.itemsize)
            for p in (*parts, b",")
        ]
        out.append(np.concatenate(blocks, axis=1).tobytes().translate(None, b"\0"))
    return b"".join(out)[:-1]


#: Names longer than this (in JSON) are not put in fixed-width arrays.
_WIDE_NAME = 64
#: Parallel groups of up to this many springs have their JSON made by NumPy.
_VECTOR_MEMBERS = 8


def components(n: int, a: Any, b: Any) -> Any:
    """A label for each of the ``n`` nodes, the same for two nodes exactly when the edges
    (a, b) join them: the least node of its part. Each round, every part's root is hooked
    under the least root it has an edge to, then every node is pointed at its root (by
    pointer jumping): the parts at least halve a round, so the rounds are at most
    log₂ n, each over the edges (10^6 springs: 5 rounds, 0.1 s, against 0.16 s to import
    SciPy's and 0.08 s to run it)."""
    parent = np.arange(n, dtype=np.int64)
    while True:
        pa, pb = parent[a], parent[b]
        apart = pa != pb
        if not apart.any():
            return parent
        pa, pb = pa[apart], pb[apart]
        np.minimum.at(parent, np.maximum(pa, pb), np.minimum(pa, pb))
        while True:
            up = parent[parent]
            if np.array_equal(up, parent):
                break
            parent = up


def main_block(n: int, a: Any, b: Any) -> Any:
    """Which edges (a, b) lie in the biconnected block of nodes 0 and 1 with an edge 0–1
    added (a spring carries load only if it lies on a path from the mass to the ground that
    repeats no node). No edge may join a node to itself or repeat another.

    A depth-first tree from node 1: every other edge joins a node to one of its ancestors.
    The edge into a node v and the edge into its parent p are in one block if an edge from
    v's subtree reaches above p (the least preorder number an edge from the subtree
    reaches, by range minima over the subtree's preorder span); every other edge is in the
    block of the edge into its deeper end.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components, depth_first_order

    m = len(a)
    joined = bool(np.any(((a == 0) & (b == 1)) | ((a == 1) & (b == 0))))
    ga = a if joined else np.append(a, 0)
    gb = b if joined else np.append(b, 1)
    graph = coo_matrix((np.ones(len(ga), dtype=np.int8), (ga, gb)), shape=(n, n)).tocsr()
    order, pred = depth_first_order(graph, 1, directed=False, return_predecessors=True)
    size = len(order)
    pre = np.full(n, -1, dtype=np.int64)
    pre[order] = np.arange(size)
    # Each node's subtree ends where the first of it and its ancestors with a next sibling
    # has that sibling (by pointer jumping up the tree).
    parent = pred[order].astype(np.int64)  # by preorder position; -9999 at the root
    parent_pos = np.where(parent >= 0, pre[np.maximum(parent, 0)], -1)
    # the next sibling: the next position with the same parent, after this subtree
    by_parent = np.lexsort((np.arange(size), parent_pos))
    same = np.zeros(size, dtype=bool)
    same[:-1] = parent_pos[by_parent[1:]] == parent_pos[by_parent[:-1]]
    next_sib = np.full(size, -1, dtype=np.int64)
    next_sib[by_parent[:-1][same[:-1]]] = by_parent[1:][same[:-1]]
    jump = np.where(next_sib >= 0, np.arange(size), parent_pos)
    jump[0] = 0
    while True:
        settled = (next_sib[jump] >= 0) | (jump == 0)
        nxt = np.where(settled, jump, jump[jump])
        if np.array_equal(nxt, jump):
            break
        jump = nxt
    end = np.where(next_sib[jump] >= 0, next_sib[jump], size)
    # The least preorder number each node reaches by one edge (itself included).
    pa, pb = pre[ga], pre[gb]
    local = np.arange(size, dtype=np.int64)
    np.minimum.at(local, pa, pb)
    np.minimum.at(local, pb, pa)
    # Range minima over [pos, end): a sparse table.
    tables = [local]
    span = 1
    while 2 * span <= size:
        prev = tables[-1]
        tables.append(np.minimum(prev[:-span], prev[span:]))
        span *= 2
    pos = np.arange(size)
    length = end - pos
    level = np.frexp(length.astype(np.float64))[1].astype(np.int64) - 1  # floor(log2(length))
    low = np.empty(size, dtype=np.int64)
    for t in np.unique(level).tolist():
        at = np.flatnonzero(level == t)
        table = tables[t]
        low[at] = np.minimum(table[pos[at]], table[end[at] - (1 << t)])
    # Tree edge into position v joins the one into its parent p when p is not the root
    # and the subtree of v reaches above p.
    link = (parent_pos > 0) & (low < np.maximum(parent_pos, 0))
    src = np.flatnonzero(link)
    aux = coo_matrix((np.ones(src.size, dtype=np.int8), (src, parent_pos[src])), shape=(size, size))
    _, block = connected_components(aux, directed=False)
    deeper = np.maximum(pa[:m], pb[:m])
    return block[deeper] == block[pre[0]]


def reduce_arrays(system: System, method: str) -> Reduction:
    """:func:`springnet.reduce.reduce_system` on arrays; the same errors, the same
    ``keq`` (to rounding), ``unused`` and ``method``, and a trace of the same rules."""
    from .reduce import _not_series_parallel, _reduce

    net = _Rounds(system)
    try:
        net.reduce(method)
    except _Abandon:
        return _reduce(system, method)
    unused = net.unused()
    names = net.names
    if len(net.a) == 1 and method != "nodal":
        return Reduction(keq=float(net.k[0]), steps=net.steps(), unused=unused, spring=names[int(net.name[0])])
    left = names.take(net.name)
    nodes = net.nodes
    if method == "series-parallel":
        adj: dict[Node, dict[Node, int]] = {}
        for e, (x, y) in enumerate(zip(net.a.tolist(), net.b.tolist(), strict=True)):
            adj.setdefault(nodes[x], {})[nodes[y]] = e
            adj.setdefault(nodes[y], {})[nodes[x]] = e
        raise _not_series_parallel(system, adj, left)
    keq = _core_keq(system, net)
    core = tuple(
        zip(
            left,
            map(nodes.__getitem__, net.a.tolist()),
            map(nodes.__getitem__, net.b.tolist()),
            net.k.tolist(),
            strict=True,
        )
    )
    applied = method != "nodal" and any(len(ks) for *_, ks in net.chunks)
    name = net.namer.next("N")
    steps = net.steps((Step("nodal", tuple(left), name, keq),))
    return Reduction(
        keq=keq,
        steps=steps,
        unused=unused,
        method="series-parallel+nodal" if applied else "nodal",
        core=core,
        spring=name,
    )


def _core_keq(system: System, net: _Rounds) -> float:
    """keq of the springs left by nodal analysis: the mass node 0, the ground -1."""
    from . import nodal
    from .units import si_label, stiffness_of

    used = np.zeros(net.count, dtype=bool)
    used[net.a] = used[net.b] = True
    used[1] = True
    used[0] = False
    index = np.full(net.count, -1, dtype=np.int64)
    inner = np.flatnonzero(used)  # the mass (1) first, then the others in id order
    index[inner] = np.arange(inner.size)
    unit = si_label(stiffness_of(system.kind))
    try:
        return nodal.keq_indexed(int(inner.size), index[net.a], index[net.b], net.k, unit=unit)
    except UnsolvableError as exc:
        raise UnsolvableError(exc.message, file=system.file, line=system.line, field="springs") from None
