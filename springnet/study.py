"""Tolerance and parameter studies: a system's figures over random samples of its parameters.

A study draws ``samples`` values of each varied parameter from its distribution and solves
the system at every sample: keq, ω, f, T, ζ (and the modes of several masses); then the
spread of each figure (mean, standard deviation, percentiles, min and max), the share of
samples outside the limits given, and each parameter's share of the variance.

Reproducible. The samples are cut into partitions of :data:`PARTITION` samples (of
:data:`PARTITION_ALONE` where each sample is solved alone: a constant of the system and its
parameters, never of the scheduler or the number of workers); partition ``i`` draws its samples from
``numpy.random.SeedSequence(seed, spawn_key=(i,))`` (what ``SeedSequence(seed).spawn`` gives
as its i-th child), one stream a parameter. A partition's figures are a pure function of
(the system's input, the distributions, the seed, its index): :func:`partition`. Run here,
on local processes or on a Dask cluster, the partitions come back in any order and are put
in place by index, so the gathered arrays, and every statistic computed from them, are the
same to the last bit.

Vectorised. A system of one mass is evaluated over whole arrays of samples: its
reduction's steps, recorded once, are replayed with NumPy arrays in place of floats (a
sum of several springs correctly rounded as ``math.fsum`` rounds it, :func:`fsum`); a core
the rules leave (a bridge) is eliminated node by node over the arrays, as
:mod:`springnet.nodal` eliminates it; then ω, f, T and ζ by the formulas of
:mod:`springnet.dynamics`. Each sample's figures are those ``solve`` gives the system built
with its values, bit for bit; a sample where a figure leaves the range the plain formulas
serve (values hundreds of orders of magnitude apart) is solved alone, as ``solve`` would.
A system of several masses is condensed and its modes found over the samples by
:mod:`springnet.study_modes` (its condensation's steps replayed, the eigenproblems a sample
at a time by the LAPACK calls ``solve`` makes), again bit for bit what ``solve`` gives.
A part's fields (a coil's G, d, D and n, a bar's E, A and length, a beam's E, I, section,
length and load point, a shaft's G, d, d_inner and length) and a spring's angle give each
sample's k by the formulas of :mod:`springnet.parts` over arrays, in their order of
operations (:class:`_Derived`): the loader's k, bit for bit; a sample the loader would
refuse (a wire as thick as its coil) is built alone, and fails with its message.
Parameters with no vectorised path (a shape's radius, a compound pendulum's r), and what
:mod:`springnet.study_modes` does not batch, are solved a sample at a time: the system
built again from its input with the sample's values (or, for several masses, with its
masses and edges replaced), and solved (slower, by 10^2 or more).

Statistics. The gathered float64 arrays (8 bytes a sample a figure) give the mean, the
standard deviation (n − 1), NumPy's linear-interpolation percentiles, min and max. A
parameter's share of a figure's variance is the first-order index Var(E[Y|X])/Var(Y),
estimated by cutting X into equally likely bins (by its distribution's quantiles) and
fitting Y by a straight line in each, so that a linear dependence is caught whole; the
fit's own noise (two coefficients a bin) is taken off.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any, cast

from . import parts
from .errors import InputError, SpringnetError, UnsolvableError
from .parts import PARTS, TORSION_PARTS

_PART_KEYS = (*TORSION_PARTS, *PARTS)

#: Samples a partition: the unit of work, and of the random streams. Changing it changes
#: the samples a seed gives.
PARTITION = 1 << 14
#: Samples a partition where each is solved alone (several masses, a parameter with no
#: vectorised path): small enough to share out and to show progress.
PARTITION_ALONE = 1 << 8
#: Several masses vectorised, at most this many for partitions of :data:`PARTITION` (more:
#: each sample's eigenproblem takes a millisecond or so, and partitions of
#: :data:`PARTITION_ALONE` share out and show progress).
FEW_MASSES = 10
#: The most samples a study may ask for: its figures are held in memory (8 bytes a sample
#: each), so that percentiles are exact.
MAX_SAMPLES = 10_000_000
#: Several masses: the lowest modes reported.
MODES = 10
#: Bins of a parameter for its share of the variance, at most; fewer for few samples.
BINS = 50

_TINY = 2.2250738585072014e-308  # the smallest normal float
#: Where the plain formulas serve: within these bounds nothing over- or underflows.
_LOW, _HIGH = 2.0**-300, 2.0**300


# --- distributions -------------------------------------------------------------------

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_CALL = re.compile(r"\s*([a-z]+)\s*\((.*)\)\s*(.*?)\s*", re.S)
_ARG = re.compile(rf"\s*({_NUMBER})\s*(%|.*?)\s*", re.S)
_BARE = re.compile(rf"\s*(?:±|\+-|\+/-)?\s*({_NUMBER})\s*%\s*")

#: Each distribution, its arguments, and the one that may be a percentage (of the first).
KINDS: dict[str, tuple[tuple[str, ...], int | None]] = {
    "normal": (("mean", "sd"), 1),
    "lognormal": (("median", "sd of ln"), 1),
    "uniform": (("low", "high"), None),
    "triangular": (("low", "mode", "high"), None),
}
FORMS = (
    "normal(mean, sd or %), lognormal(median, %), uniform(low, high) or triangular(low, mode, high) (a unit "
    "with each number, or one after the brackets), or a bare % such as 5%"
)


@dataclass(frozen=True)
class Written:
    """A distribution as written, read but not yet converted: its kind, and each argument
    as (number, unit or '%' or '')."""

    kind: str
    args: tuple[tuple[float, str], ...]
    text: str
    bare: bool = False  # '5%': a normal spread about the value written

    def si(self, dimension: str, nominal: float | None = None) -> Distribution:
        """The distribution in SI: each unit converted as a value of ``dimension``; a bare
        percentage about ``nominal``. Raises :class:`InputError` saying what is wrong."""
        if self.bare:
            if nominal is None:
                raise InputError(f"{self.text!r} is a spread about the value written; give normal(mean, sd) instead")
            return _checked(Distribution("normal", (nominal, abs(nominal) * self.args[0][0] / 100.0), self.text))
        names, percent_at = KINDS[self.kind]
        values: list[float] = []
        for i, (number, unit) in enumerate(self.args):
            if unit == "%":
                if i != percent_at:
                    raise InputError(f"{self.text}: the {names[i]} cannot be a percentage")
                values.append(number / 100.0 if self.kind == "lognormal" else abs(values[0]) * number / 100.0)
                continue
            if self.kind == "lognormal" and i == 1:
                raise InputError(
                    f"{self.text}: a lognormal's spread is a percentage, the standard deviation of the "
                    "logarithm: lognormal(1000, 5%) has σ(ln k) = 0.05"
                )
            values.append(_in_si(number, unit, dimension, self.text))
        return _checked(Distribution(self.kind, tuple(values), self.text))


def _plain_si(unit: str, dimension: str) -> bool:
    """Whether ``unit`` is the SI unit of ``dimension`` as written (``Hz``, ``N/m``, ``kg``):
    its number is the value, and pint (a third of a second to load) is not needed."""
    from .units import DIMENSIONS, unit_label

    si = DIMENSIONS[dimension].si if dimension in DIMENSIONS else None
    return si is not None and unit.replace(" ", "") in (si, unit_label(si))


def _in_si(number: float, unit: str, dimension: str, text: str) -> float:
    if not unit or _plain_si(unit, dimension):
        return number
    from .units import UnitError, to_si

    written = repr(number).removesuffix(".0")  # (as written: 1000 kg, not 1000.0 kg)
    try:
        return to_si(f"{written} {unit}", dimension)
    except UnitError as exc:
        raise InputError(f"{text}: {exc}") from None


def read_distribution(text: Any) -> Written:
    """``normal(1000, 5%)``, ``uniform(1.9 kg, 2.1 kg)``, ``triangular(1, 2, 4) kN/m`` (a unit
    after the brackets is that of every argument without one), or a bare ``5%``/``±5%``.
    The syntax only: units are converted by :meth:`Written.si`. Raises :class:`InputError`."""
    if not isinstance(text, str):
        raise InputError(f"a distribution is text such as '5%' or 'normal(1000, 5%)', got {text!r}")
    shown = text.strip()
    bare = _BARE.fullmatch(text)
    if bare:
        return Written("normal", ((float(bare.group(1)), "%"),), shown, bare=True)
    call = _CALL.fullmatch(text)
    if call is None or call.group(1) not in KINDS:
        name = call.group(1) if call is not None else None
        unknown = f"unknown distribution {name!r}; " if name is not None else ""
        raise InputError(f"{unknown}a distribution is {FORMS}; got {shown!r}")
    kind, inner, after = call.group(1), call.group(2), call.group(3)
    names, _ = KINDS[kind]
    parts = inner.split(",")
    if len(parts) != len(names):
        raise InputError(f"{kind}({', '.join(names)}) takes {len(names)} arguments, got {len(parts)}: {shown!r}")
    args = []
    for name, part in zip(names, parts, strict=True):
        match = _ARG.fullmatch(part)
        if match is None:
            raise InputError(f"{shown}: the {name} must be a number (with a unit, or %), got {part.strip()!r}")
        number = float(match.group(1))
        if not math.isfinite(number):
            raise InputError(f"{shown}: the {name} must be finite")
        args.append((number, match.group(2) or after))
    return Written(kind, tuple(args), shown)


@dataclass(frozen=True)
class Distribution:
    """A parameter's distribution, in SI: ``normal`` (mean, sd), ``lognormal`` (median, σ of
    ln), ``uniform`` (low, high), ``triangular`` (low, mode, high)."""

    kind: str
    args: tuple[float, ...]
    text: str = ""

    def draw(self, rng: Any, n: int) -> Any:
        """``n`` samples from the generator ``rng``."""
        import numpy as np

        a = self.args
        if self.kind == "normal":
            return a[0] + a[1] * rng.standard_normal(n)
        if self.kind == "lognormal":
            with np.errstate(over="ignore", under="ignore"):  # (beyond the floats: said as not positive)
                return a[0] * np.exp(a[1] * rng.standard_normal(n))
        if self.kind == "uniform":
            return a[0] + (a[1] - a[0]) * rng.random(n)
        if a[0] == a[2]:
            return np.full(n, a[0])
        return rng.triangular(a[0], a[1], a[2], n)

    def quantile(self, q: float) -> float:
        """The value below which a share ``q`` (0 < q < 1) of the distribution lies."""
        from statistics import NormalDist

        a = self.args
        if self.kind in ("normal", "lognormal"):
            z = NormalDist().inv_cdf(q)
            return a[0] + a[1] * z if self.kind == "normal" else a[0] * math.exp(a[1] * z)
        if self.kind == "uniform":
            return a[0] + (a[1] - a[0]) * q
        low, mode, high = a
        if high == low:
            return low
        split = (mode - low) / (high - low)
        if q < split:
            return low + math.sqrt(q * (high - low) * (mode - low))
        return high - math.sqrt((1.0 - q) * (high - low) * (high - mode))


def _checked(d: Distribution) -> Distribution:
    a = d.args
    if not all(math.isfinite(x) for x in a):
        raise InputError(f"{d.text}: beyond the range of floating-point numbers")
    if d.kind == "normal" and a[1] < 0:
        raise InputError(f"{d.text}: the standard deviation must be at least 0")
    if d.kind == "lognormal" and not (a[0] > 0 and a[1] >= 0):
        raise InputError(f"{d.text}: a lognormal's median is positive and its spread at least 0")
    if d.kind == "uniform" and not a[0] <= a[1]:
        raise InputError(f"{d.text}: the low end must not be above the high end")
    if d.kind == "triangular" and not a[0] <= a[1] <= a[2]:
        raise InputError(f"{d.text}: low ≤ mode ≤ high")
    return d


@dataclass(frozen=True)
class Varied:
    """A parameter (as ``--vary`` names it) and its distribution."""

    name: str
    distribution: Distribution


# --- limits --------------------------------------------------------------------------

_LIMIT = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(>=|<=|≥|≤|>|<)\s*(.+?)\s*")
_OPERATORS = {"≥": ">=", "≤": "<="}


@dataclass(frozen=True)
class Limit:
    """``frequency>=12 Hz``: a quantity, a comparison and a value (SI once converted)."""

    quantity: str
    operator: str
    value: float
    text: str

    def within(self, values: Any) -> Any:
        """Which of ``values`` meet the limit."""
        op = self.operator
        if op == ">=":
            return values >= self.value
        if op == ">":
            return values > self.value
        if op == "<=":
            return values <= self.value
        return values < self.value


@dataclass(frozen=True)
class WrittenLimit:
    quantity: str
    operator: str
    value: str
    text: str

    def si(self, kind: str) -> Limit:
        """The limit with its value in SI, for a system of ``kind``."""
        dimension = dimension_of(self.quantity, kind)
        try:
            number = float(self.value)
        except ValueError:
            if dimension is None:
                plain = f"{self.quantity} is a plain number, got {self.value!r}"
                raise InputError(f"--limit {self.text}: {plain}") from None
            match = _ARG.fullmatch(self.value)
            if match is not None and match.group(2) != "%" and _plain_si(match.group(2), dimension):
                number = float(match.group(1))
            else:
                from .units import UnitError, to_si

                try:
                    number = to_si(self.value, dimension)
                except UnitError as exc:
                    raise InputError(f"--limit {self.text}: {exc}") from None
        if not math.isfinite(number):
            raise InputError(f"--limit {self.text}: the limit must be a finite number")
        return Limit(self.quantity, self.operator, number, self.text)


def read_limit(text: str) -> WrittenLimit:
    """``frequency>=12 Hz``, ``keq<2 kN/m``, ``damping_ratio>0.05``. Raises :class:`InputError`."""
    match = _LIMIT.fullmatch(text)
    if match is None:
        raise InputError(f"a limit is QUANTITY>=VALUE (or >, <=, <), e.g. 'frequency>=12 Hz', got {text!r}")
    quantity, operator, value = match.groups()
    return WrittenLimit(quantity, _OPERATORS.get(operator, operator), value, text.strip())


def dimension_of(quantity: str, kind: str) -> str | None:
    """The dimension of a study's figure (``None``: a plain number, ζ)."""
    from .units import stiffness_of

    if quantity == "keq":
        return stiffness_of(kind)
    if quantity == "omega":
        return "angular velocity"
    if quantity == "period":
        return "time"
    if quantity == "frequency" or re.fullmatch(r"mode\d+_frequency", quantity):
        return "frequency"
    return None


# --- the vectorised primitives ---------------------------------------------------------


def _partials(xs: Iterable[float]) -> list[float]:
    """The exact sum of ``xs`` as non-overlapping floats (Shewchuk's, as ``math.fsum``)."""
    partials: list[float] = []
    for x in xs:
        i = 0
        for y in partials:
            if abs(x) < abs(y):
                x, y = y, x
            hi = x + y
            lo = y - (hi - x)
            if lo:
                partials[i] = lo
                i += 1
            x = hi
        partials[i:] = [x]
    return [p for p in partials if p]


def fsum(terms: Sequence[Any]) -> Any:
    """``math.fsum`` of ``terms`` (floats and NumPy arrays of one length), element by element:
    the exact sum, correctly rounded, bit for bit what ``math.fsum`` gives each sample. The
    floats are summed exactly first, so the work grows with the number of arrays."""
    import numpy as np

    arrays = [t for t in terms if isinstance(t, np.ndarray)]
    scalars = [float(t) for t in terms if not isinstance(t, np.ndarray)]
    if not arrays:
        return math.fsum(scalars)
    items: list[Any] = [*_partials(scalars), *arrays]
    # (+ 0.0: fsum never gives -0.0)
    if len(items) == 1:
        return items[0] + 0.0
    if len(items) == 2:  # one rounding of an exact sum: correctly rounded
        return items[0] + items[1] + 0.0
    n = len(arrays[0])
    slots = np.zeros((len(items), n))
    with np.errstate(all="ignore"):
        for t, term in enumerate(items):
            x = np.array(np.broadcast_to(term, n), dtype=float)
            for j in range(t):  # two-sum with each partial so far, as msum does (a 0 is none)
                y = slots[j]
                swap = np.abs(x) < np.abs(y)
                big, small = np.where(swap, y, x), np.where(swap, x, y)
                hi = big + small
                slots[j] = small - (hi - big)
                x = hi
            slots[t] = x
        # From the top down while the sum is exact; then round half-even across partials.
        hi = np.zeros(n)
        done = np.zeros(n, dtype=bool)
        lo_at = np.zeros(n)
        broke_at = np.full(n, -1)
        for j in range(len(items) - 1, -1, -1):
            y = slots[j]
            total = hi + y
            lo = y - (total - hi)
            active = ~done
            hi = np.where(active, total, hi)
            broke = active & (lo != 0.0)
            lo_at = np.where(broke, lo, lo_at)
            broke_at = np.where(broke, j, broke_at)
            done |= broke
        below = np.zeros(n)
        found = np.zeros(n, dtype=bool)
        for j in range(len(items) - 1, -1, -1):
            take = done & ~found & (j < broke_at) & (slots[j] != 0.0)
            below = np.where(take, slots[j], below)
            found |= take
        fix = found & (((lo_at < 0.0) & (below < 0.0)) | ((lo_at > 0.0) & (below > 0.0)))
        twice = lo_at * 2.0
        rounded = hi + twice
        return np.where(fix & (twice == rounded - hi), rounded, hi) + 0.0


def _series(k1: Any, k2: Any) -> Any:
    """:func:`springnet.reduce.series` as the replay writes it, over arrays."""
    import numpy as np

    if not isinstance(k1, np.ndarray) and not isinstance(k2, np.ndarray):
        return k1 / (1.0 + k1 / k2) if k1 < k2 else k2 / (1.0 + k2 / k1) if k1 else 0.0
    lo, hi = np.minimum(k1, k2), np.maximum(k1, k2)
    with np.errstate(all="ignore"):
        return np.where(lo == 0.0, 0.0, lo / (1.0 + lo / hi))


def _outside(value: Any, n: int) -> Any:
    """Where ``value`` (a float or an array) is beyond the range the plain formulas serve."""
    import numpy as np

    v = np.asarray(value)
    return np.broadcast_to(~((v >= _LOW) & (v <= _HIGH)), n)


class _Replay:
    """A reduction's steps, replayed with arrays (:func:`springnet.reduce._replay` over
    samples): the values in spring order, a step's result where its step puts it."""

    def __init__(self, reduction: Any, system: Any) -> None:
        from .reduce import _Plan

        self.plan = _Plan.of(reduction, system)
        self.reduction = reduction
        self.system = system
        at = {s.name: i for i, s in enumerate(system.springs)}
        for step, (_, _, out) in zip(reduction.steps, self.plan.ops, strict=True):
            if step.result is not None and out >= 0:
                at[step.result] = out
        self.place = at
        self.core: _Core | None = None
        if reduction.core:
            self.core = _Core(reduction.core, system.mass_node)

    def keq(self, ks: list[Any], n: int, hard: Any) -> Any:
        """keq of each sample; ``hard`` (a bool array) marks the samples to solve alone."""
        from .reduce import _COPY, _KEEP, _PAIR, _PARALLEL, _SERIES

        values: list[Any] = [*ks, *([0.0] * (self.plan.size - len(ks)))]
        for op, ins, out in self.plan.ops:
            if op == _SERIES:
                value = _series(values[ins[0]], values[ins[1]])
            elif op == _PAIR:
                value = values[ins[0]] + values[ins[1]]
            elif op == _PARALLEL:
                value = fsum([values[i] for i in ins])
            elif op in (_COPY, _KEEP):
                continue
            else:
                assert self.core is not None
                value = self.core.keq([values[self.place[name]] for name, *_ in self.reduction.core], n, hard)
            values[out] = value
            for i in ins:  # each value is used once: let it go
                if i != out:
                    values[i] = None
        return values[self.plan.spring]


class _Core:
    """The core the rules leave, eliminated node by node over arrays as
    :func:`springnet.nodal._eliminated` eliminates it (the same order, sums and products);
    without its scaling by a power of two, which changes no digit while every value stays
    well inside the floats: a sample where one does not is marked to be solved alone."""

    def __init__(self, core: Any, mass: Any) -> None:
        from . import nodal
        from .graph import GROUND

        net = nodal._Net.build([(a, b, k) for _, a, b, k in core], mass, GROUND, "")
        self.size = len(net.nodes)
        self.iu, self.iv = net.iu, net.iv
        self.small = self.size <= nodal.ELIMINATION_NODES

    def keq(self, ks: list[Any], n: int, hard: Any) -> Any:
        import heapq

        import numpy as np

        from .nodal import _NORMAL

        if not self.small:  # SuperLU's territory: each sample alone
            hard |= True
            return np.ones(n)
        for k in ks:
            hard |= _outside(k, n)
        size = self.size
        adj: list[dict[int, Any]] = [{} for _ in range(size)]
        g: list[Any] = [0.0] * size
        grounded = [False] * size
        for a, b, c in zip(self.iu, self.iv, ks, strict=True):
            if a == b:
                continue
            if a < 0:
                g[b] = g[b] + c
                grounded[b] = True
            elif b < 0:
                g[a] = g[a] + c
                grounded[a] = True
            else:
                row = adj[a]
                row[b] = adj[b][a] = row.get(b, 0.0) + c
        heap = [(0, len(adj[v]), v) for v in range(1, size)]
        heapq.heapify(heap)
        waiting = set(range(1, size))
        with np.errstate(all="ignore"):
            while heap:
                _, degree, v = heapq.heappop(heap)
                row = adj[v]
                if v not in waiting or len(row) != degree:
                    continue
                waiting.discard(v)
                items = list(row.items())
                gv = g[v]
                total = fsum([gv, *row.values()])
                shares = [(u, c, c / total) for u, c in items]
                for _, _, p in shares:
                    hard |= np.broadcast_to(p < _NORMAL, n)
                to_ground = gv / total
                if grounded[v]:
                    hard |= np.broadcast_to(to_ground < _NORMAL, n)
                for i, (u, cu) in enumerate(items):
                    ru = adj[u]
                    del ru[v]
                    if grounded[v]:
                        product = cu * to_ground
                        g[u] = g[u] + product
                        grounded[u] = True
                        hard |= _outside(product, n) | _outside(g[u], n)
                    for w, _, pw in shares[i + 1 :]:
                        product = cu * pw
                        value = ru.get(w, 0.0) + product
                        hard |= _outside(product, n) | _outside(value, n)
                        ru[w] = adj[w][u] = value
                for u, _ in items:
                    if u in waiting:
                        heapq.heappush(heap, (0, len(adj[u]), u))
                adj[v] = {}
        return np.broadcast_to(g[0], n)


# --- a system and how each parameter reaches it --------------------------------------


@dataclass(frozen=True)
class StudySpec:
    """What a study's partitions are a pure function of: the input's text, the system
    (its source, ``file#n``), the distributions, the number of samples, the seed and the
    partition size."""

    text: str
    file: str
    source: str
    varied: tuple[Varied, ...]
    samples: int
    seed: int
    partition_size: int = PARTITION

    @property
    def partitions(self) -> int:
        return -(-self.samples // self.partition_size)

    def size_of(self, index: int) -> int:
        return min(self.partition_size, self.samples - index * self.partition_size)


@dataclass
class Part:
    """One partition's samples and figures, and the samples it could not solve."""

    index: int
    samples: dict[str, Any]
    values: dict[str, Any]
    invalid: dict[str, int] = field(default_factory=dict)  # parameter → samples not positive
    failed: int = 0
    first_failure: tuple[int, str] | None = None  # (sample number, message)
    alone: int = 0  # samples solved alone (where the vectorised path does not serve)


def _system_of(spec: StudySpec) -> Any:
    from .loader import iter_systems
    from .model import Failure

    for item in iter_systems(spec.text, spec.file):
        if not isinstance(item, Failure) and item.source == spec.source:
            return item
    raise InputError(f"no system {spec.source} in {spec.file}")


def prepared(spec: StudySpec) -> Model:
    """The model a partition evaluates (kept, per process, for the partitions that follow)."""
    return _model(spec.text, spec.file, spec.source, spec.varied)


@lru_cache(maxsize=8)
def _model(text: str, file: str, source: str, varied: tuple[Varied, ...]) -> Model:
    return Model(_system_of(StudySpec(text, file, source, varied, 1, 0)), varied)


def size_for(text: str, file: str, source: str, varied: tuple[Varied, ...]) -> int:
    """The partition size of a study of this system and these parameters: :data:`PARTITION`
    where it is vectorised, :data:`PARTITION_ALONE` where each sample is solved alone or
    costs as much (more than :data:`FEW_MASSES` masses, each an eigenproblem of its own)."""
    model = _model(text, file, source, varied)
    few = not model.several or len(model.system.masses) <= FEW_MASSES
    return PARTITION if model.vectorised and few else PARTITION_ALONE


def _stripped(system: Any) -> Any:
    """The system without what a study does not report: its free motion, its steady
    state and (one mass) its static deflection, so that none of them can fail a sample."""
    from .model import MultiMass, Pendulum

    if isinstance(system, MultiMass):
        return replace(system, initial=(), excitation=None)
    if isinstance(system, Pendulum):
        return replace(system, initial=None)
    return replace(system, initial=None, gravity=None, excitation=None)


class Model:
    """A system ready to be evaluated at samples of its varied parameters.

    ``slots`` says how each parameter reaches the model (``("spring", i)``, ``("damper",
    i)``, ``("mass",)``, ``("weight",)``, ``("gravity",)``, ``("length",)``, ``("mass at",
    node)``, ``("part", i, field)``, ``("angle", i)``); a parameter with none (a shape's
    radius, a compound pendulum's r) makes every sample a rebuild from the input.
    """

    def __init__(self, system: Any, varied: tuple[Varied, ...]) -> None:
        from .design import Variation, solve_any
        from .loader import INERTIA_KEYS
        from .model import MultiMass, Pendulum, System

        if not varied:
            raise InputError("nothing to vary: give --vary PARAMETER=DISTRIBUTION, or tolerances: in the file")
        self.system = system
        self.varied = varied
        self.variations = {}
        seen: dict[tuple[Any, ...], str] = {}
        for v in varied:
            variation = Variation(system, v.name)
            p = variation.parameter
            # A spring's k takes the place of its part (coil, bar, …), not of its angle or mass.
            where = (*p.path[:2], "part") if p.edge is not None else tuple(p.path)
            if p.edge is None and len(where) > 3 and where[0] == "springs" and where[2] in _PART_KEYS:
                where = (*where[:2], "part", *where[2:])
            for other_where, other in seen.items():
                if where[: len(other_where)] == other_where or other_where[: len(where)] == where:
                    raise _about(system, f"{v.name} and {other} are the same part of the system: vary one of them")
            seen[where] = v.name
            self.variations[v.name] = variation
        for group in (("mass", "weight"), INERTIA_KEYS):
            both = [v.name for v in varied if v.name in group]
            if len(both) > 1:
                raise _about(system, f"{' and '.join(both)} say the same thing: vary one of them")
        self.nominal: Any = cast(Any, solve_any(_stripped(system)))
        self.slots = {v.name: self._slot(self.variations[v.name]) for v in varied}
        direct = all(slot is not None for slot in self.slots.values())
        self.derived: dict[int, _Derived] = self._derived() if direct else {}
        # A part's field or an angle is the input's: a sample solved alone is built again from it.
        self.rebuilt = not direct or any(slot[0] in ("part", "angle") for slot in self.slots.values() if slot)
        self.several = isinstance(system, MultiMass)
        if isinstance(system, Pendulum):
            self.quantities: tuple[str, ...] = ("omega", "frequency", "period")
            self.vectorised = direct and system.kind == "pendulum"
        elif self.several:
            first = self.nominal.fundamental
            self.modes = min(MODES, len(self.nominal.modes.modes))
            ratio = ("damping_ratio",) if first is not None and first.damping_ratio is not None else ()
            modes = tuple(f"mode{i + 1}_frequency" for i in range(self.modes))
            self.quantities = ("omega", "frequency", "period", *ratio, *modes)
            self.batched: Any = None
            if direct:
                from .study_modes import plan_of

                self.batched = plan_of(system, self.nominal, self.modes)
            self.vectorised = self.batched is not None and (not ratio or self.batched.damped)
        else:
            ratio = ("damping_ratio",) if system.dampers else ()
            self.quantities = ("keq", "omega", "frequency", "period", *ratio)
            self.vectorised = direct
            if direct:
                self._one_mass()
        self.direct = direct
        self.weighed = False
        if direct and not self.several and isinstance(system, System):
            self._weighed()
        self.evaluation = "vectorised" if self.vectorised else "rebuilt per sample" if self.rebuilt else "per sample"

    # How each parameter reaches the model.
    def _slot(self, variation: Any) -> tuple[Any, ...] | None:
        from .design import _edge_names
        from .model import MultiMass, Pendulum

        system, p = self.system, variation.parameter
        data = variation.data()
        if p.edge is not None and len(p.path) == 3 and p.path[2] in ("k", "c"):
            prefix = "k" if p.edge == "springs" else "c"
            name = _edge_names(data[p.edge], prefix)[int(p.path[1])]
            edges = system.springs if p.edge == "springs" else system.dampers
            index = next((i for i, e in enumerate(edges) if e.name == name), None)
            return None if index is None else ("spring" if p.edge == "springs" else "damper", index)
        if p.edge is None and p.path[0] == "springs" and len(p.path) >= 3 and not isinstance(system, Pendulum):
            name = _edge_names(data["springs"], "k")[int(p.path[1])]
            index = next((i for i, e in enumerate(system.springs) if e.name == name), None)
            if index is None:
                return None
            if p.path[2:] == ("angle",):
                return ("angle", index)
            if len(p.path) >= 4 and p.path[2] in _PART_KEYS and p.dimension and p.path[-1] in DERIVED:
                return ("part", index, str(p.path[-1]))
            return None
        if isinstance(system, Pendulum):
            if system.kind == "pendulum" and p.name in ("length", "gravity"):
                return (p.name,)
            return None
        if p.path[0] in ("masses", "inertias") and len(p.path) in (2, 3) and p.path[2:] in ((), ("value",)):
            return ("mass at", str(p.path[1])) if isinstance(system, MultiMass) else ("mass",)
        if isinstance(system, MultiMass):
            return None
        if p.name in ("mass", "inertia") and len(p.path) <= 2:
            return ("mass",)
        if p.name in ("weight", "gravity") and system.kind == "translational":
            return (p.name,)
        return None

    def _derived(self) -> dict[int, _Derived]:
        """Each spring whose k is worked out from samples: a part's fields or its angle
        varied, or a k varied that lies at an angle to the motion."""
        from .design import _edge_names, _value_at
        from .parts import Part
        from .units import cosine as cosine_of

        system = self.system
        out: dict[int, _Derived] = {}
        for name, slot in self.slots.items():
            assert slot is not None
            if slot[0] not in ("spring", "part", "angle"):
                continue
            spring = system.springs[slot[1]]
            part = next((x for x in getattr(system, "parts", ()) if x.spring == spring.name), None)
            if slot[0] == "spring" and (part is None or part.angle is None):
                continue
            if slot[1] not in out:
                assert part is not None
                data = self.variations[name].data()
                i = _edge_names(data["springs"], "k").index(spring.name)
                given = part.part == "beam" and _value_at(data, ("springs", i, "beam", "at")) is not None
                written = _value_at(data, ("springs", i, "angle"))
                cosine = cosine_of(written, part.angle) if isinstance(written, str) and part.angle is not None else None
                out[slot[1]] = _Derived(cast(Part, part), at_given=given, cosine=cosine)
        return out

    def _springs(self, samples: dict[str, Any], n: int, hard: Any) -> list[Any]:
        """Each spring's k along the motion: its value, its samples, or worked out from
        its part's and angle's samples as the loader works it out (``hard`` set where the
        loader would refuse the sample: it is then built again alone, and says why)."""
        ks: list[Any] = [s.k for s in self.system.springs]
        given: dict[int, dict[str, Any]] = {i: {} for i in self.derived}
        for name, slot in self.slots.items():
            assert slot is not None
            if slot[0] == "spring":
                if slot[1] in given:
                    given[slot[1]]["k"] = samples[name]
                else:
                    ks[slot[1]] = samples[name]
            elif slot[0] == "part":
                given[slot[1]][slot[2]] = samples[name]
            elif slot[0] == "angle":
                given[slot[1]]["angle"] = samples[name]
        for i, fields in given.items():
            ks[i] = self.derived[i].along(fields, n, hard)
        return ks

    # The vectorised system of one mass.
    def _one_mass(self) -> None:
        from .graph import GROUND, node_map
        from .reduce import reduce_system

        system = self.system
        self.springs = _Replay(self.nominal.reduction, system)
        self.dampers: _Replay | None = None
        if system.dampers:
            where = node_map(system)
            fixed = system.ground[0]
            dampers = []
            for d in system.dampers:
                a, b = where(d.a), where(d.b)
                dampers.append(d._replace(a=fixed if a is GROUND else str(a), b=fixed if b is GROUND else str(b)))
            network = replace(system, springs=tuple(dampers), dampers=(), mass_node=str(where(system.mass_node)))
            self.dampers = _Replay(reduce_system(network), network)

    def _weighed(self) -> None:
        """The weight varied (the mass then W/g, as the loader finds it), or gravity with a
        mass given as a weight."""
        from .design import Variation
        from .loader import STANDARD_GRAVITY

        data = self.variations[self.varied[0].name].data()
        given = isinstance(data, dict) and "weight" in data
        self.weighed = not self._names("mass") and bool(self._names("weight") or (given and self._names("gravity")))
        if self.weighed:
            self.weight = Variation(self.system, "weight").start
            self.gravity = Variation(self.system, "gravity").start if "gravity" in data else STANDARD_GRAVITY

    def _names(self, kind: str) -> list[str]:
        return [name for name, slot in self.slots.items() if slot is not None and slot[0] == kind]

    def evaluate(self, samples: dict[str, Any], n: int, first: int = 0) -> Part:
        """The figures of ``n`` samples (``first``: the number of the first, for messages)."""
        import numpy as np

        invalid = {}
        bad = np.zeros(n, dtype=bool)
        for name, values in samples.items():
            if self.variations[name].parameter.dimension == "angle":  # either way from the axis
                wrong = ~np.isfinite(values)
            else:
                wrong = ~((values > 0.0) & (values < math.inf))
            if wrong.any():
                invalid[name] = int(wrong.sum())
                bad |= wrong
        if self.vectorised:
            values, hard = self._vectorised(samples, n)
            hard &= ~bad
        else:
            values = {q: np.full(n, np.nan) for q in self.quantities}
            hard = ~bad
        failed, first_failure = 0, None
        for i in np.flatnonzero(hard):
            try:
                figures = self._one(samples, int(i))
            except SpringnetError as exc:
                failed += 1
                if first_failure is None:
                    first_failure = (first + int(i), exc.message)
                for q in self.quantities:
                    values[q][i] = np.nan
                continue
            for q in self.quantities:
                values[q][i] = figures[q]
        for q in self.quantities:
            values[q][bad] = np.nan
        return Part(0, samples, values, invalid, failed, first_failure, int(np.count_nonzero(hard)))

    def _vectorised(self, samples: dict[str, Any], n: int) -> tuple[dict[str, Any], Any]:
        import numpy as np

        system = self.system
        hard = np.zeros(n, dtype=bool)
        if system.kind == "pendulum":
            g = samples.get(self._first("gravity"), system.gravity)
            length = samples.get(self._first("length"), system.length)
            omega, period, frequency = _natural(g, length, n, hard)
            return {"omega": omega, "frequency": frequency, "period": period}, hard
        ks = self._springs(samples, n, hard)
        cs: list[Any] = [d.k for d in system.dampers]
        m: Any = system.mass
        masses: dict[str, Any] = dict(system.masses) if self.several else {}
        for name, slot in self.slots.items():
            assert slot is not None
            if slot[0] == "damper":
                cs[slot[1]] = samples[name]
            elif slot[0] == "mass":
                m = samples[name]
            elif slot[0] == "mass at":
                masses[slot[1]] = samples[name]
        if self.several:
            return self._several(ks, cs, list(masses.values()), n, hard), hard
        if self.weighed:
            weight = samples.get(self._first("weight"), self.weight)
            gravity = samples.get(self._first("gravity"), self.gravity)
            m = weight / gravity
        with np.errstate(all="ignore"):
            keq = np.broadcast_to(self.springs.keq(ks, n, hard), n)
            hard |= ~((keq > 0.0) & (keq < math.inf))
            mass = np.asarray(m)
            hard |= np.broadcast_to(~((mass > 0.0) & (mass < math.inf)), n)
            omega, period, frequency = _natural(keq, m, n, hard)
            out = {"keq": np.array(keq, dtype=float), "omega": omega, "frequency": frequency, "period": period}
            if self.dampers is not None:
                c = np.broadcast_to(self.dampers.keq(cs, n, hard), n)
                hard |= _outside(c, n) | _outside(keq, n) | _outside(m, n)
                out["damping_ratio"] = np.array(0.5 * c / np.sqrt(keq * m), dtype=float)
        return out, hard

    def _several(self, ks: list[Any], cs: list[Any], ms: list[Any], n: int, hard: Any) -> dict[str, Any]:
        """Several masses over the samples (:mod:`springnet.study_modes`): the modes'
        frequencies as ``solve`` finds them, to about 10⁻¹² (``hard`` set where a sample
        must be solved alone to be that)."""
        omega, zeta = self.batched.figures(ks, cs, ms, n, hard)
        first = omega[:, 0]
        out = {"omega": first, "frequency": first / (2 * math.pi), "period": 2 * math.pi / first}
        if "damping_ratio" in self.quantities:
            out["damping_ratio"] = zeta
        for k in range(self.modes):
            out[f"mode{k + 1}_frequency"] = omega[:, k] / (2 * math.pi)
        return out

    def _first(self, kind: str) -> str:
        names = self._names(kind)
        return names[0] if names else ""

    def _one(self, samples: dict[str, Any], i: int) -> dict[str, float]:
        """One sample's figures, solved alone: ``solve``'s own path."""
        from .design import frequency_of, ratio_of, solve_any

        values = {name: float(samples[name][i]) for name in samples}
        system = self.system_at(values)
        if self.several:
            from .pipeline import Options, solve_several
            from .study_modes import MAX_MASSES

            # As solve solves it (every mode); a large system's lowest modes only.
            few = len(system.masses) > MAX_MASSES
            r: Any = solve_several(system, Options(count=self.modes) if few else None)
        else:
            r = solve_any(system)
        f = frequency_of(r)
        if f is None:
            raise UnsolvableError("every mode is rigid-body: there is no natural frequency")
        out = {"frequency": f}
        if self.several:
            first = r.fundamental
            out["omega"], out["period"] = first.omega, 2 * math.pi / first.omega
            for k in range(self.modes):
                out[f"mode{k + 1}_frequency"] = r.modes.modes[k].omega / (2 * math.pi)
        else:
            out["omega"], out["period"] = r.oscillation.omega, r.oscillation.period
            if r.reduction is not None:
                out["keq"] = r.reduction.keq
        if "damping_ratio" in self.quantities:
            ratio = ratio_of(r)
            out["damping_ratio"] = ratio if ratio is not None else math.nan
        return out

    def system_at(self, values: dict[str, float]) -> Any:
        """The system with each varied parameter at its value (SI): the model's values
        replaced where each reaches it directly, else built again from the input."""
        if self.rebuilt:
            first = self.variations[self.varied[0].name]
            data = first.data()
            for name, value in values.items():
                self.variations[name].edit(data, value)
            return _stripped(first.origin.build(data))
        system = _stripped(self.system)
        springs, dampers = list(system.springs), list(system.dampers)
        changes: dict[str, Any] = {}
        masses = dict(system.masses) if self.several else None
        for name, value in values.items():
            slot = self.slots[name]
            assert slot is not None
            if slot[0] == "spring":
                springs[slot[1]] = springs[slot[1]]._replace(k=value)
            elif slot[0] == "damper":
                dampers[slot[1]] = dampers[slot[1]]._replace(k=value)
            elif slot[0] == "mass at":
                assert masses is not None
                masses[slot[1]] = value
            else:
                changes[slot[0]] = value
        if self.several:
            assert masses is not None
            return replace(system, springs=tuple(springs), dampers=tuple(dampers), masses=tuple(masses.items()))
        if system.kind == "pendulum":
            return replace(system, **changes)
        if "mass" not in changes and self.weighed and ("weight" in changes or "gravity" in changes):
            changes["mass"] = changes.get("weight", self.weight) / changes.get("gravity", self.gravity)
        mass = changes.get("mass", system.mass)
        if not 0.0 < mass < math.inf:
            raise UnsolvableError(f"the mass W/g is beyond the range of floating-point numbers ({mass!r})")
        return replace(system, springs=tuple(springs), dampers=tuple(dampers), mass=mass)


#: The fields of a part that a study works out k from over arrays (:class:`_Derived`).
DERIVED = ("G", "E", "d", "D", "n", "A", "length", "I", "at", "b", "h", "d_inner")


def _ratio(up: Sequence[Any], down: Sequence[Any] = ()) -> Any:
    """:func:`springnet.parts._ratio` over arrays: ∏up/∏down as mantissas and exponents,
    in its order of operations, so bit for bit its value for each sample."""
    import numpy as np

    mantissa: Any = 1.0
    exponent: Any = 0
    vanished: Any = False  # a factor below rounded to 0: past the floats, as parts says
    with np.errstate(all="ignore"):
        for x in up:
            m, e = np.frexp(x)
            mantissa, exponent = mantissa * m, exponent + e
        for x in down:
            m, e = np.frexp(x)
            vanished = vanished | (m == 0.0)
            mantissa, exponent = mantissa / m, exponent - e
        m, e = np.frexp(mantissa)
        return np.where(vanished, math.inf, np.ldexp(m, exponent + e))


class _Derived:
    """A spring whose k a study works out from samples: its part's fields (a coil, bar,
    beam or shaft, by the formulas of :mod:`springnet.parts` in their order of operations)
    and its angle to the motion (k·cos²θ), over arrays, bit for bit as the loader works
    them out for each sample."""

    def __init__(self, part: Any, at_given: bool, cosine: float | None = None) -> None:
        self.kind: str | None = part.part
        self.fields: dict[str, Any] = dict(part.fields)
        self.k = part.k
        self.angle = part.angle
        self.at_given = at_given  # a beam's load point given (else its default, from the length)
        self.cosine = cosine  # cos θ as the loader takes it from the angle written (else cos θ)

    def along(self, given: dict[str, Any], n: int, hard: Any) -> Any:
        """k along the motion from the fields ``given`` (samples; ``k`` for the k itself,
        ``angle``) and the others' values; ``hard`` set where the loader refuses a sample."""
        import numpy as np

        with np.errstate(all="ignore"):
            if "k" in given or self.kind is None or given.keys() <= {"angle"}:
                k = given.get("k", self.k)
            else:
                k = self._part({**self.fields, **given}, n, hard)
            hard |= _outside_floats(k, n)
            angle = given.get("angle", self.angle)
            if angle is None:
                return k
            if isinstance(angle, np.ndarray):  # math.cos, sample by sample: the loader's digits
                hard |= ~(np.abs(angle) < math.pi / 2)
                c: Any = np.fromiter((math.cos(x) for x in angle.tolist()), dtype=float, count=len(angle))
            else:
                c = math.cos(angle) if self.cosine is None else self.cosine
            out = k * c * c
            hard |= _outside_floats(out, n)
        return out

    def _part(self, f: dict[str, Any], n: int, hard: Any) -> Any:
        import numpy as np

        kind = self.kind
        if kind == "coil":
            G, d, D, count = f["G"], f["d"], f["D"], f["n"]
            hard |= np.broadcast_to(np.asarray(d) >= D, n)
            return _ratio((G, d, d, d, d), (8.0, D, D, D, count))
        if kind == "bar":
            return _ratio((f["E"], f["A"]), (f["length"],))
        if kind == "shaft":
            G, d, length = f["G"], f["d"], f["length"]
            inner = f.get("d_inner", 0.0)
            if "d_inner" in f:
                hard |= np.broadcast_to(np.asarray(inner) >= d, n)
            return _ratio((G, math.pi, *parts._annulus(d, inner)), (32.0, length))
        # A beam: its second moment of area (given, or its section's), and where the load is.
        section = f.get("section")
        if section == "rectangle":
            h = f["h"]
            inertia = _ratio((f["b"], h, h, h), (12.0,))
        elif section == "circle":
            d = f["d"]
            inertia = _ratio((math.pi, d, d, d, d), (64.0,))
        elif section == "tube":
            d, inner = f["d"], f["d_inner"]
            hard |= np.broadcast_to(np.asarray(inner) >= d, n)
            inertia = _ratio((math.pi, *parts._annulus(d, inner)), (64.0,))
        else:
            inertia = f["I"]
        hard |= _outside_floats(inertia, n)
        E, L, support = f["E"], f["length"], f["support"]
        if self.at_given:
            a = f["at"]
            too_far = np.asarray(a) > L if support == "cantilever" else np.asarray(a) >= L
            hard |= np.broadcast_to(too_far, n)
        else:
            a = L if support == "cantilever" else L / 2.0
        b = L - a
        if support == "cantilever":
            return _ratio((3.0, E, inertia), (a, a, a))
        if support == "simply-supported":
            return _ratio((3.0, E, inertia, L), (a, a, b, b))
        if support == "fixed-fixed":
            return _ratio((3.0, E, inertia, L, L, L), (a, a, a, b, b, b))
        return _ratio((12.0, E, inertia, L, L, L), (a, a, a, b, b, 3.0 * L + b))


def _outside_floats(value: Any, n: int) -> Any:
    """Where ``value`` is not a positive finite number (the loader's range for a k)."""
    import numpy as np

    v = np.asarray(value)
    return np.broadcast_to(~((v > 0.0) & (v < math.inf)), n)


def _natural(k: Any, m: Any, n: int, hard: Any) -> tuple[Any, Any, Any]:
    """ω, T and f as :func:`springnet.dynamics.natural` finds them, over arrays; ``hard``
    marks where it would say a figure is beyond the floats."""
    import numpy as np

    with np.errstate(all="ignore"):
        ratio = np.broadcast_to(k / m, n)
        plain = (ratio >= _TINY) & (ratio < math.inf)
        omega = np.where(plain, np.sqrt(ratio), np.sqrt(k) / np.sqrt(m))
        hard |= ~((omega >= _TINY) & (omega < math.inf))
        period = 2.0 * math.pi / omega
        frequency = omega / (2.0 * math.pi)
        hard |= ~((period < math.inf) & (frequency >= _TINY))
    return omega, period, frequency


def _about(system: Any, message: str) -> InputError:
    line = system.line if system.line is not None else system.locate() if system.locate is not None else None
    return InputError(message, file=system.file, line=line)


# --- partitions ----------------------------------------------------------------------


def draws(spec: StudySpec, index: int) -> dict[str, Any]:
    """Partition ``index``'s samples of each parameter: its own SeedSequence, spawned by
    index from the seed, and one child of that a parameter, in the order they are varied."""
    import numpy as np

    n = spec.size_of(index)
    streams = np.random.SeedSequence(spec.seed, spawn_key=(index,)).spawn(len(spec.varied))
    return {
        v.name: np.asarray(v.distribution.draw(np.random.Generator(np.random.PCG64(s)), n), dtype=float)
        for v, s in zip(spec.varied, streams, strict=True)
    }


def partition(spec: StudySpec, index: int) -> Part:
    """Partition ``index`` of the study: its samples drawn and the system solved at each.
    A pure function of its arguments (run anywhere, it gives the same bytes)."""
    if not 0 <= index < spec.partitions:
        raise ValueError(f"partition {index} of {spec.partitions}")
    model = prepared(spec)
    part = model.evaluate(draws(spec, index), spec.size_of(index), index * spec.partition_size)
    part.index = index
    return part


Mapper = Callable[[StudySpec, list[int]], Iterable[Part]]


def here(spec: StudySpec, indices: list[int]) -> Iterator[Part]:
    """The partitions computed in this process, one after another."""
    for i in indices:
        yield partition(spec, i)


# --- statistics ----------------------------------------------------------------------


@dataclass(frozen=True)
class Figure:
    """One figure's spread over the samples (SI)."""

    quantity: str
    mean: float
    std: float
    minimum: float
    maximum: float
    percentiles: tuple[tuple[float, float], ...]  # (percent, value)
    shares: tuple[tuple[str, float | None], ...]  # each parameter's share of the variance
    outside: float | None  # the share outside this figure's limits (None without one)


@dataclass(frozen=True)
class Summary:
    """A study of one system: every figure's spread, the limits' shares outside, and
    the samples themselves (``values``, ``samples``: for pictures; not in the output)."""

    name: str
    source: str
    kind: str
    samples: int
    seed: int
    partition_size: int
    evaluation: str
    varied: tuple[Varied, ...]
    dimensions: dict[str, str]  # each parameter's dimension
    nominal: dict[str, float]  # each parameter's value as the input gives it
    figures: tuple[Figure, ...]
    limits: tuple[tuple[Limit, float], ...]  # each limit and the share outside it
    outside: float | None  # the share outside any limit
    parameters: dict[str, tuple[float, float]] = field(repr=False)  # each parameter's sample mean and sd
    values: dict[str, Any] = field(repr=False, compare=False, default_factory=dict)
    drawn: dict[str, Any] = field(repr=False, compare=False, default_factory=dict)


class StudyError(SpringnetError, ArithmeticError):
    """Samples that cannot be solved: a distribution that reaches where the system has no
    natural frequency, or below zero."""


def gather(spec: StudySpec, parts: Iterable[Part], quantities: Sequence[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """The partitions' figures and samples in place, in arrays of every sample (each part
    where its index puts it, whatever order they come in); a :class:`StudyError` if any
    sample could not be solved."""
    import numpy as np

    values = {q: np.empty(spec.samples) for q in quantities}
    samples = {v.name: np.empty(spec.samples) for v in spec.varied}
    invalid: dict[str, int] = {}
    failed, first = 0, None
    seen = set()
    for part in parts:
        start = part.index * spec.partition_size
        stop = start + spec.size_of(part.index)
        if part.index in seen:
            continue
        seen.add(part.index)
        for q in quantities:
            values[q][start:stop] = part.values[q]
        for name in samples:
            samples[name][start:stop] = part.samples[name]
        for name, count in part.invalid.items():
            invalid[name] = invalid.get(name, 0) + count
        failed += part.failed
        if part.first_failure is not None and (first is None or part.first_failure[0] < first[0]):
            first = part.first_failure
    if len(seen) != spec.partitions:
        raise StudyError(f"{spec.partitions - len(seen)} partitions of the study did not come back")
    if invalid:
        name, count = next(iter(invalid.items()))
        d = next(v.distribution for v in spec.varied if v.name == name)
        raise StudyError(
            f"{name}: {count:,} of {spec.samples:,} samples of {d.text} are not positive finite numbers, as {name} "
            "must be: a lognormal, or a narrower spread, keeps every sample positive"
        )
    if failed:
        assert first is not None
        raise StudyError(
            f"{failed:,} of {spec.samples:,} samples cannot be solved; the first (sample {first[0]:,}): {first[1]}"
        )
    return values, samples


def _bins(n: int) -> int:
    return max(1, min(BINS, n // 400))


def _binned(x: Any, d: Distribution, count: int, scratch: Any) -> Any:
    """Each sample's bin: ``count`` bins, the first and last the tails beyond the
    distribution's 1/count and 1 − 1/count quantiles, the rest of one width between
    (``scratch``: a float array of x's length, overwritten)."""
    import numpy as np

    if count < 3:
        if count == 1:
            return np.zeros(len(x), dtype=np.intp)
        return (x > d.quantile(0.5)).astype(np.intp)
    lo, hi = d.quantile(1.0 / count), d.quantile(1.0 - 1.0 / count)
    if not hi > lo:
        return np.zeros(len(x), dtype=np.intp)
    t = np.subtract(x, lo, out=scratch)
    t *= (count - 2) / (hi - lo)
    np.floor(t, out=t)
    np.clip(t, -1, count - 2, out=t)
    t += 1
    return t.astype(np.intp)


def shares(samples: dict[str, Any], values: dict[str, Any], varied: Sequence[Varied]) -> dict[str, list[Any]]:
    """Each parameter's first-order share of the variance of each figure, Var(E[y|x])/Var(y):
    E[y|x] fitted by a line in each of B bins of x (:func:`_binned`), less the fit's own
    expected share of the noise, (p − 1)/n of the rest for p coefficients. A figure that
    does not vary has none (``None``)."""
    import numpy as np

    out: dict[str, list[Any]] = {q: [] for q in values}
    centred: dict[str, tuple[Any, float] | None] = {}
    for q, y in values.items():
        if len(y) < 3 or np.min(y) == np.max(y):
            centred[q] = None
            continue
        dy = y - np.mean(y)
        centred[q] = (dy, float(np.dot(dy, dy)))
    if not varied:
        return out
    n = len(samples[varied[0].name])
    scratch, dx = np.empty(n), np.empty(n)  # (written over for each parameter: no new pages)
    for v in varied:
        x = samples[v.name]
        count = _bins(n)
        b = _binned(x, v.distribution, count, scratch)
        nb = np.bincount(b, minlength=count).astype(float)
        used = nb > 0
        with np.errstate(all="ignore"):
            xb = np.where(used, np.bincount(b, x, minlength=count) / nb, 0.0)
            np.take(xb, b, out=dx)
            np.subtract(x, dx, out=dx)
            sxx = np.bincount(b, np.multiply(dx, dx, out=scratch), minlength=count)
        sloped = sxx > 0.0
        terms = int(used.sum() + sloped.sum())
        for q in values:
            given = centred[q]
            if given is None:
                out[q].append((v.name, None))
                continue
            dy, total = given
            with np.errstate(all="ignore"):
                yb = np.where(used, np.bincount(b, dy, minlength=count) / nb, 0.0)
                sxy = np.bincount(b, np.multiply(dx, dy, out=scratch), minlength=count)
                fitted = np.where(sloped, sxy * sxy / sxx, 0.0)
            explained = float(np.dot(nb, yb * yb) + fitted.sum())
            rest = max(total - explained, 0.0) / max(n - terms, 1)
            share = (explained - (terms - 1) * rest) / total
            out[q].append((v.name, min(max(share, 0.0), 1.0)))
    return out


def _outside_count(s: Any, limit: Limit) -> int:
    """How many of the sorted values ``s`` fail ``limit``."""
    import numpy as np

    op, v, n = limit.operator, limit.value, len(s)
    if op == ">=":
        return int(np.searchsorted(s, v, side="left"))
    if op == ">":
        return int(np.searchsorted(s, v, side="right"))
    if op == "<=":
        return n - int(np.searchsorted(s, v, side="right"))
    return n - int(np.searchsorted(s, v, side="left"))


def summarize(
    spec: StudySpec,
    model: Model,
    values: dict[str, Any],
    samples: dict[str, Any],
    percentiles: Sequence[float] = (5.0, 50.0, 95.0),
    limits: Sequence[Limit] = (),
) -> Summary:
    """Every figure's statistics from the gathered arrays: each figure sorted once for its
    percentiles, min, max and the shares outside its limits."""
    import numpy as np

    _check_limits(model, limits)
    n = spec.samples
    limited: dict[Limit, float] = {}
    figures = []
    split = shares(samples, values, spec.varied)
    for q in model.quantities:
        y = values[q]
        s = np.sort(y)
        points = np.percentile(s, list(percentiles)) if percentiles else []
        own = [limit for limit in limits if limit.quantity == q]
        for limit in own:
            limited[limit] = _outside_count(s, limit) / n
        if len(own) > 1:
            ok = np.ones(n, dtype=bool)
            for limit in own:
                ok &= limit.within(y)
            outside: float | None = float((n - np.count_nonzero(ok)) / n)
        else:
            outside = limited[own[0]] if own else None
        constant = s[0] == s[-1]  # (a mean by sums might differ from it in the last place)
        figures.append(
            Figure(
                quantity=q,
                mean=float(s[0]) if constant else float(np.mean(y)),
                std=0.0 if constant or n < 2 else float(np.std(y, ddof=1)),
                minimum=float(s[0]),
                maximum=float(s[-1]),
                percentiles=tuple((float(p), float(x)) for p, x in zip(percentiles, points, strict=True)),
                shares=tuple(split[q]),
                outside=outside,
            )
        )
        del s
    overall: float | None = None
    if len({limit.quantity for limit in limits}) > 1:
        ok = np.ones(n, dtype=bool)
        for limit in limits:
            ok &= limit.within(values[limit.quantity])
        overall = float((n - np.count_nonzero(ok)) / n)
    elif limits:
        overall = next(f.outside for f in figures if f.quantity == limits[0].quantity)
    system = model.system
    return Summary(
        name=system.name,
        source=system.source,
        kind=system.kind,
        samples=n,
        seed=spec.seed,
        partition_size=spec.partition_size,
        evaluation=model.evaluation,
        varied=spec.varied,
        dimensions={v.name: model.variations[v.name].parameter.dimension for v in spec.varied},
        nominal={v.name: model.variations[v.name].start for v in spec.varied},
        figures=tuple(figures),
        limits=tuple((limit, limited[limit]) for limit in limits),
        outside=overall,
        parameters={name: _spread(x) for name, x in samples.items()},
        values=values,
        drawn=samples,
    )


def _spread(x: Any) -> tuple[float, float]:
    """The mean and the standard deviation (n − 1) of ``x``: of a constant, it and 0."""
    import numpy as np

    low, high = float(np.min(x)), float(np.max(x))
    if low == high or len(x) < 2:
        return low, 0.0
    return float(np.mean(x)), float(np.std(x, ddof=1))


def _check_limits(model: Model, limits: Sequence[Limit] | Sequence[WrittenLimit]) -> None:
    for limit in limits:
        if limit.quantity not in model.quantities:
            raise InputError(
                f"--limit {limit.text}: there is no {limit.quantity}; a study gives {', '.join(model.quantities)}"
            )


def run(
    spec: StudySpec,
    *,
    mapper: Mapper = here,
    percentiles: Sequence[float] = (5.0, 50.0, 95.0),
    limits: Sequence[WrittenLimit] = (),
    progress: Callable[[Iterable[Part]], Iterable[Part]] | None = None,
) -> Summary:
    """The study: its partitions computed by ``mapper`` (here, by default), gathered and
    summarised. Raises a :class:`SpringnetError` for a parameter the system does not have,
    a distribution or limit that does not fit it, or samples that cannot be solved."""
    model = prepared(spec)
    _check_limits(model, limits)  # before any sample is solved
    converted = [limit.si(model.system.kind) for limit in limits]
    parts: Iterable[Part] = mapper(spec, list(range(spec.partitions)))
    if progress is not None:
        parts = progress(parts)
    values, samples = gather(spec, parts, model.quantities)
    return summarize(spec, model, values, samples, percentiles, converted)


# --- the study's parameters, from the command line and the file ------------------------


def tolerances_of(system: Any) -> list[tuple[str, Written]]:
    """The ``tolerances:`` of a system's input, read (each checked by the loader already)."""
    if system.origin is None:
        return []
    data = system.origin.data()
    given = data.get("tolerances") if isinstance(data, dict) else None
    if not isinstance(given, dict):
        return []
    return [(str(name), read_distribution(text)) for name, text in given.items()]


def varied_of(system: Any, written: Sequence[tuple[str, Written]]) -> tuple[Varied, ...]:
    """The system's ``tolerances:``, then ``written`` (``--vary``; one of a name the file
    also gives takes its place), each in SI for its parameter. Raises :class:`InputError`
    at the file's line for a tolerance, for the system for a ``--vary``."""
    from .design import Variation

    chosen: dict[str, tuple[Written, bool]] = {name: (w, True) for name, w in tolerances_of(system)}
    for name, w in written:
        chosen[name] = (w, False)
    out = []
    for name, (w, in_file) in chosen.items():
        variation = None
        try:
            variation = Variation(system, name)
            out.append(Varied(name, w.si(variation.parameter.dimension, variation.start)))
        except SpringnetError as exc:
            if not in_file and variation is not None:  # (the distribution: say which --vary)
                raise InputError(f"--vary {name}: {exc.message}") from None
            if not in_file:
                raise
            line = system.locate(("tolerances", name)) if system.locate is not None else None
            raise InputError(exc.message, file=system.file, line=line, field=f"tolerances.{name}") from None
    return tuple(out)


def spec_of(
    text: str,
    vary: Sequence[tuple[str, str]] | dict[str, str] = (),
    *,
    samples: int = 10_000,
    seed: int = 0,
    file: str = "<input>",
    system: str | None = None,
    partition_size: int | None = None,
) -> StudySpec:
    """A study of the system named ``system`` (else the first) of ``text``: the file's
    tolerances and ``vary`` (name → distribution, as ``--vary`` writes it); partitions of
    :func:`size_for` unless given."""
    from .loader import load

    systems = load(text, file)
    chosen = next((s for s in systems if system is None or s.name == system), None)
    if chosen is None:
        raise InputError(f"no system {system!r} in {file}")
    pairs = vary.items() if isinstance(vary, dict) else vary
    varied = varied_of(chosen, [(name, read_distribution(d)) for name, d in pairs])
    if not 1 <= samples <= MAX_SAMPLES:
        raise InputError(f"a study has from 1 to {MAX_SAMPLES:,} samples, not {samples:,}")
    size = partition_size or size_for(text, file, chosen.source, varied)
    return StudySpec(text, file, chosen.source, varied, samples, seed, size)


# --- output --------------------------------------------------------------------------


def _key(percent: float) -> str:
    """A percentile's name: ``5``, ``2.5``, ``99.99`` (its shortest digits)."""
    return repr(float(percent)).removesuffix(".0")


def to_dict(summary: Summary, units: Any = None) -> dict[str, Any]:
    """The study's JSON object: SI numbers, or in ``units`` with a ``units`` map."""
    factor, unit = _converters(summary, units)
    figures: dict[str, Any] = {}
    for f in summary.figures:
        x = factor(f.quantity)
        figures[f.quantity] = {
            "mean": f.mean * x,
            "std": f.std * x,
            "min": f.minimum * x,
            "max": f.maximum * x,
            "percentiles": {_key(p): v * x for p, v in f.percentiles},
            "outside": f.outside,
            "variance_share": dict(f.shares),
        }
    out: dict[str, Any] = {
        "name": summary.name,
        "source": summary.source,
        **({"kind": summary.kind} if summary.kind != "translational" else {}),  # (as solve's JSON)
        "samples": summary.samples,
        "seed": summary.seed,
        "partition_size": summary.partition_size,
        "evaluation": summary.evaluation,
        "parameters": {
            v.name: {
                "distribution": v.distribution.text,
                "nominal": summary.nominal[v.name] * factor(v.name),
                "mean": summary.parameters[v.name][0] * factor(v.name),
                "std": summary.parameters[v.name][1] * factor(v.name),
            }
            for v in summary.varied
        },
        "quantities": figures,
        "limits": [
            {
                "limit": limit.text,
                "quantity": limit.quantity,
                "operator": limit.operator,
                "value": limit.value * factor(limit.quantity),
                "outside": share,
            }
            for limit, share in summary.limits
        ],
        "outside": summary.outside,
    }
    if units is not None:
        out["units"] = {k: unit(k) for k in [*figures, *out["parameters"]] if unit(k)}
    return out


def _converters(summary: Summary, units: Any) -> tuple[Callable[[str], float], Callable[[str], str]]:
    """For each figure or parameter: the factor from SI to the output unit, and the unit."""
    from .units import si_label, unit_label

    def dimension(key: str) -> str | None:
        return summary.dimensions.get(key) or dimension_of(key, summary.kind)

    def factor(key: str) -> float:
        d = dimension(key)
        return units.factor(d) if units is not None and d else 1.0

    def unit(key: str) -> str:
        d = dimension(key)
        if not d:
            return ""
        return unit_label(units.unit(d)) if units is not None else si_label(d)

    return factor, unit


def columns(summary_percentiles: Sequence[float], varied_names: Sequence[str]) -> list[str]:
    """The table's and CSV's columns."""
    return [
        "name",
        "quantity",
        "unit",
        "mean",
        "std",
        "min",
        *[f"p{_key(p)}" for p in summary_percentiles],
        "max",
        "outside",
        *[f"share_{n}" for n in varied_names],
    ]


def rows(summary: Summary, units: Any = None) -> list[dict[str, Any]]:
    """A row a figure (and one for the share outside any limit), for a table or CSV."""
    factor, unit = _converters(summary, units)
    out = []
    for f in summary.figures:
        x = factor(f.quantity)
        row: dict[str, Any] = {
            "name": summary.name,
            "quantity": f.quantity,
            "unit": unit(f.quantity),
            "mean": f.mean * x,
            "std": f.std * x,
            "min": f.minimum * x,
            **{f"p{_key(p)}": v * x for p, v in f.percentiles},
            "max": f.maximum * x,
            "outside": f.outside,
            **{f"share_{name}": share for name, share in f.shares},
        }
        out.append(row)
    if summary.outside is not None:
        out.append({"name": summary.name, "quantity": "any limit", "outside": summary.outside})
    return out
