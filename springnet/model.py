"""The values that pass between springnet's stages: frozen, plain, and free of I/O."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import count
from typing import Any, NamedTuple, overload

from .errors import SpringnetError, bare
from .parts import Part


class Spring(NamedTuple):
    """A linear spring of stiffness ``k`` (N/m) between nodes ``a`` and ``b``.

    Springs and steps are named tuples, not frozen dataclasses: as immutable, and a third
    of the cost to make, which counts at 10^5 of them.
    """

    name: str
    a: str
    b: str
    k: float


class SpringTable(Sequence[Spring]):
    """Springs held as columns: a large network's short-form springs (``[a, b, k]``), as
    the loader reads them for the array engine (:mod:`springnet.engine`), which takes the
    columns as they are.

    ``nodes`` names each end once, in order of first appearance (a spring's a before its
    b); ``ends`` holds each spring's two ends as indices into ``nodes`` (a, b, a, b, …);
    ``k`` the stiffnesses (NumPy arrays both). The springs are named by position, k1, k2, …
    The :class:`Spring` values are made the first time anything reads them, then kept: the
    table reads as the tuple of the same springs (the same values each time), and is equal
    to it.
    """

    __slots__ = ("_made", "ends", "k", "nodes")

    def __init__(self, nodes: list[str], ends: Any, k: Any) -> None:
        self.nodes = nodes
        self.ends = ends
        self.k = k
        self._made: tuple[Spring, ...] | None = None

    def __len__(self) -> int:
        return len(self.k)

    def springs(self) -> tuple[Spring, ...]:
        """The springs as a tuple (made once)."""
        if self._made is None:
            nodes, new = self.nodes, tuple.__new__
            ends = self.ends.tolist()
            self._made = tuple(
                new(Spring, (f"k{i}", nodes[a], nodes[b], k))
                for i, a, b, k in zip(count(1), ends[0::2], ends[1::2], self.k.tolist())
            )
        return self._made

    def __iter__(self) -> Iterator[Spring]:
        return iter(self.springs())

    @overload
    def __getitem__(self, index: int) -> Spring: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[Spring, ...]: ...

    def __getitem__(self, index: int | slice) -> Spring | tuple[Spring, ...]:
        return self.springs()[index]

    def __contains__(self, value: object) -> bool:
        return value in self.springs()

    @property
    def names(self) -> list[str]:
        """The springs' names: k1, k2, …"""
        return [f"k{i}" for i in range(1, len(self) + 1)]

    def __eq__(self, other: object) -> bool:
        if isinstance(other, SpringTable):
            other = other.springs()
        return self.springs() == other if isinstance(other, tuple) else NotImplemented

    def __hash__(self) -> int:
        return hash(self.springs())

    def __add__(self, other: tuple[Spring, ...]) -> tuple[Spring, ...]:
        return self.springs() + other

    def __radd__(self, other: tuple[Spring, ...]) -> tuple[Spring, ...]:
        return other + self.springs()

    def __getstate__(self) -> tuple[Any, Any, Any]:
        return self.nodes, self.ends, self.k  # not the springs made from them

    def __setstate__(self, state: tuple[Any, Any, Any]) -> None:
        self.nodes, self.ends, self.k = state
        self._made = None

    def __repr__(self) -> str:
        return f"<{len(self)} springs>"


class Lever(NamedTuple):
    """A rigid bar turning about ``pivot`` (a support): each node of ``arms`` moves x = d·θ,
    d its signed distance from the pivot (m). ``inertia`` is the bar's own moment of inertia
    about the pivot (kg·m²)."""

    name: str
    pivot: str
    arms: tuple[tuple[str, float], ...]
    inertia: float = 0.0


@dataclass(frozen=True, slots=True)
class Excitation:
    """A harmonic drive: a force at a node (``kind`` "force", ``amplitude`` in N, or N·m on
    a rotor), or motion of every support (``kind`` "base": ``quantity`` displacement,
    velocity or acceleration, ``amplitude`` in m, m/s or m/s²; rad and rad/s on a rotor).
    ``frequency`` (Hz) is the running frequency, if given."""

    kind: str
    amplitude: float
    quantity: str = "force"
    at: str | None = None
    frequency: float | None = None


class DampingGiven(NamedTuple):
    """A one-mass system's ``damping:``: the damping ratio ζ it comes to, and the input's
    form with its numbers, e.g. ``(("log_decrement", 0.3),)`` or
    ``(("amplitude_ratio", 0.5), ("cycles", 3.0))``. c = 2ζ√(keq·m) is found once keq is."""

    ratio: float
    given: tuple[tuple[str, float], ...]


@dataclass(frozen=True, slots=True)
class System:
    """One inertia on a network of springs, as the input describes it.

    ``kind`` is ``translational`` (a mass in kg on springs in N/m) or ``torsional`` (a
    rotor's moment of inertia in kg·m² on torsional springs in N·m/rad): ``mass`` holds the
    inertia either way, at node ``mass_node``. ``ground`` lists the fixed supports; all of
    them are one fixed node. ``dampers`` (N·s/m, or N·m·s/rad) are edges like the springs.
    ``initial`` is (x0, v0), ``gravity`` (m/s²) gives the static deflection.
    ``static_deflection`` (m) is set when the input gave it in place of the springs (the one
    spring k = m·g/δ); ``damping`` when it gave ``damping:`` in place of dampers. ``source`` is
    ``file#n`` (the n-th system in the file), ``line`` the line where the system starts;
    where finding that line costs a second parse, ``locate(path)`` finds it on demand
    instead, for the system (``path=()``) or any part of it (``("dampers", 2)``).
    ``levers`` tie nodes to a pivot's rotation, ``spring_masses`` give springs (by name) their
    own mass (kg): both are solved by :mod:`springnet.levers`.
    """

    name: str
    mass: float
    springs: tuple[Spring, ...] | SpringTable  # a table: a large network's, read from a file
    mass_node: str = "mass"
    ground: tuple[str, ...] = ("ground",)
    source: str = "<input>#1"
    file: str | None = None
    line: int | None = None
    force: float = 1.0  # N (N·m when torsional): the static load at the mass for --loads
    kind: str = "translational"
    dampers: tuple[Spring, ...] = ()
    initial: tuple[float, float] | None = None
    gravity: float | None = None
    locate: Callable[..., int | None] | None = field(default=None, compare=False, repr=False)
    origin: Any = field(default=None, compare=False, repr=False)  # loader.Origin: to build it anew
    excitation: Excitation | None = None
    static_deflection: float | None = None
    damping: DampingGiven | None = None
    parts: tuple[Part, ...] = ()  # where the springs given as parts (or at an angle) got their k
    levers: tuple[Lever, ...] = ()
    spring_masses: tuple[tuple[str, float], ...] = ()  # (spring's name, its own mass in kg)


@dataclass(frozen=True, slots=True)
class MultiMass:
    """Several inertias on one network of springs (``masses:`` or ``inertias:``).

    ``masses`` is (node, mass) for each mass node, in input order (kg, or kg·m² when
    ``kind`` is torsional); the other nodes are massless. ``initial`` is (node, x0, v0)
    for each node given in ``initial:`` (the others start at rest at 0). ``damping`` is a
    model of damping besides the dampers: ``("modal", ζ)``, ``("rayleigh", α, β)``,
    ``("rayleigh-band", ζ, ω1, ω2)`` (the α and β giving ζ at both ω), or ``None``. The rest is as in :class:`System`
    (with levers or springs' own mass, the modes are over their coordinates: :mod:`springnet.levers`).
    """

    name: str
    masses: tuple[tuple[str, float], ...]
    springs: tuple[Spring, ...] | SpringTable
    ground: tuple[str, ...] = ("ground",)
    source: str = "<input>#1"
    file: str | None = None
    line: int | None = None
    kind: str = "translational"
    dampers: tuple[Spring, ...] = ()
    initial: tuple[tuple[str, float, float], ...] = ()
    damping: tuple[Any, ...] | None = None
    locate: Callable[..., int | None] | None = field(default=None, compare=False, repr=False)
    origin: Any = field(default=None, compare=False, repr=False)
    excitation: Excitation | None = None
    parts: tuple[Part, ...] = ()  # as in System
    levers: tuple[Lever, ...] = ()
    spring_masses: tuple[tuple[str, float], ...] = ()

    @property
    def mass(self) -> float:
        """The total mass (inertia)."""
        return math.fsum(m for _, m in self.masses)


@dataclass(frozen=True, slots=True)
class Pendulum:
    """A simple pendulum (``kind: pendulum``) or a physical one (``kind: compound``).

    Both swing under gravity: ω = √(m·g·r / J) about the pivot, which for a point mass on
    a string of length l (r = l, J = m·l²) is √(g/l). ``mass``, ``pivot_to_cm`` (r) and
    ``inertia_pivot`` (J) are those of the compound pendulum; a simple one has ``length``.
    ``initial`` is (θ0 in rad, θ'0 in rad/s).
    """

    name: str
    kind: str
    gravity: float
    length: float | None = None
    mass: float | None = None
    pivot_to_cm: float | None = None
    inertia_pivot: float | None = None
    initial: tuple[float, float] | None = None
    source: str = "<input>#1"
    file: str | None = None
    line: int | None = None
    locate: Callable[..., int | None] | None = field(default=None, compare=False, repr=False)
    origin: Any = field(default=None, compare=False, repr=False)  # loader.Origin: to build it anew

    @property
    def restoring(self) -> float:
        """The restoring coefficient: m·g·r (N·m/rad); g for a simple pendulum (per unit m·l)."""
        if self.kind == "pendulum":
            return self.gravity
        return self.mass * self.gravity * self.pivot_to_cm  # type: ignore[operator]

    @property
    def inertia(self) -> float:
        """The inertia matching :attr:`restoring`: J about the pivot; l for a simple pendulum."""
        return self.length if self.kind == "pendulum" else self.inertia_pivot  # type: ignore[return-value]


@dataclass(frozen=True, slots=True)
class EnergySystem:
    """A system given by its energies (``kind: energy``; the course's section 2.6).

    ``coordinate`` is the generalised coordinate's name (its rate is that name + ``dot``),
    an angle in rad when ``angular``, else a length in m. ``kinetic``, ``potential`` and
    ``dissipation`` (Rayleigh's function, or ``None``) are expressions as
    :func:`springnet.energy.parse` reads them (trees of tuples; ``texts`` holds what the file
    wrote). ``parameters`` are (name, value in SI), ``g`` among them when the expressions
    name it and the file does not (``standard_gravity``). ``equilibrium`` is where the search
    for q₀ starts; ``initial`` is (q(0), q̇(0)), q(0) ``None`` for the equilibrium itself.
    """

    name: str
    coordinate: str
    angular: bool
    parameters: tuple[tuple[str, float], ...]
    kinetic: tuple[Any, ...]
    potential: tuple[Any, ...]
    dissipation: tuple[Any, ...] | None = None
    texts: tuple[tuple[str, str], ...] = ()
    equilibrium: float = 0.0
    initial: tuple[float | None, float] | None = None
    standard_gravity: bool = False
    kind: str = "energy"
    source: str = "<input>#1"
    file: str | None = None
    line: int | None = None
    locate: Callable[..., int | None] | None = field(default=None, compare=False, repr=False)
    origin: Any = field(default=None, compare=False, repr=False)  # loader.Origin: to build it anew

    @property
    def family(self) -> str:
        """The kind whose units its figures are in: a mass on springs' (a length
        coordinate: N/m, kg) or a rotor's (an angle: N·m/rad, kg·m²)."""
        return "torsional" if self.angular else "translational"


class Note(NamedTuple):
    """A note on a result whose quantities are written in the output's units.

    ``template`` has ``{0}``, ``{1}``, … where ``values`` go: each an SI magnitude and its
    dimension (a name of :data:`springnet.units.DIMENSIONS`).
    """

    template: str
    values: tuple[tuple[float, str], ...] = ()

    def text(self, units: Any = None) -> str:
        from .units import quantity_text

        return self.template.format(*(quantity_text(v, d, units) for v, d in self.values))


def note_text(note: Note | str, units: Any = None) -> str:
    """A note as text, its quantities in ``units`` (SI without)."""
    return note if isinstance(note, str) else note.text(units)


class Step(NamedTuple):
    """One application of a reduction rule.

    ``rule`` is ``rigid``, ``parallel``, ``series``, ``dead-end`` or ``nodal``; ``springs``
    are the inputs, ``result`` the name of the spring they become (``None`` for a dead end,
    which is dropped, and for a rigid link, which joins its two nodes into one), ``k`` the
    stiffness of the result (of the dropped spring for a dead end; ``None`` when rigid).
    """

    rule: str
    springs: tuple[str, ...]
    result: str | None
    k: float | None

    def to_dict(self) -> dict[str, Any]:
        return step_dicts((self,))[0]


def step_dicts(steps: Sequence[Step]) -> list[dict[str, Any]]:
    """The steps as JSON objects. Dict displays in one comprehension, not a method call a
    step: 0.3 s instead of 0.8 s for 10^6 steps. ``springs`` stays a tuple: JSON writes it
    as a list. The array engine's steps (:class:`springnet.engine.StepArrays`) make theirs
    from their arrays."""
    if not isinstance(steps, tuple):
        dicts = getattr(steps, "dicts", None)
        if dicts is not None:
            return dicts()
    return [{"rule": r, "springs": s, "result": n, "k": k} for r, s, n, k in steps]


@dataclass(frozen=True, slots=True)
class Reduction:
    """The network reduced to one spring ``keq`` between the mass and the fixed node.

    ``core`` holds the springs the rules could not reduce, solved by nodal analysis, as
    (name, a, b, k), the fixed node being ``reduce.GROUND``; empty when the rules sufficed.
    ``steps`` is a tuple of :class:`Step`, or for a network the array engine reduced a
    :class:`springnet.engine.StepArrays`: a sequence of the same steps, made as they are
    read, equal to their tuple.
    """

    keq: float
    steps: Sequence[Step]
    unused: tuple[str, ...] = ()
    method: str = "series-parallel"
    core: tuple[tuple[str, Any, Any, float], ...] = ()
    spring: str = ""  # the name of the one spring left: the last step's result, or an input's


@dataclass(frozen=True, slots=True)
class Oscillation:
    """Free undamped oscillation: ω (rad/s), f (Hz) and T (s)."""

    omega: float
    frequency: float
    period: float


@dataclass(frozen=True, slots=True)
class Damping:
    """Viscous damping c (the dampers reduced to one at the mass) and what it does.

    With γ = c/m and ω₀² = k/m: ζ = c / (2√(k·m)), β = γ/2; underdamped when ζ < 1, with
    ω_d = √(ω₀² − β²). ``steps`` and ``unused`` tell how the dampers were reduced.
    """

    c: float
    ratio: float  # ζ
    critical: float  # c_c = 2√(k·m)
    regime: str  # underdamped, critically damped or overdamped
    decay_rate: float  # β = c / 2m (1/s)
    quality_factor: float  # Q = 1 / 2ζ
    damped_omega: float | None = None
    damped_frequency: float | None = None
    damped_period: float | None = None
    log_decrement: float | None = None
    steps: tuple[Step, ...] = ()
    unused: tuple[str, ...] = ()
    given: tuple[tuple[str, float], ...] = ()  # from ``damping:`` (see DampingGiven), not dampers

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "damping": self.c,
            "damping_ratio": self.ratio,
            "critical_damping": self.critical,
            "regime": self.regime,
            "decay_rate": self.decay_rate,
        }
        if self.damped_omega is not None:
            out["damped_omega"] = self.damped_omega
            out["damped_frequency"] = self.damped_frequency
            out["damped_period"] = self.damped_period
            out["log_decrement"] = self.log_decrement
        out["quality_factor"] = self.quality_factor
        if self.given:
            out["damping_from"] = dict(self.given)
        return out


@dataclass(frozen=True, slots=True)
class Motion:
    """Free motion from x(0) = x0, x'(0) = v0, in closed form.

    Undamped: x = A cos(ω₀t − φ); underdamped: x = A e^(−βt) cos(ω_d t − φ); critically
    damped: x = (C1 + C2 t) e^(−βt); overdamped: x = C1 e^(s1 t) + C2 e^(s2 t).
    """

    x0: float
    v0: float
    regime: str  # undamped, or the damping regime
    omega: float  # ω₀
    decay_rate: float = 0.0  # β
    damped_omega: float | None = None  # ω_d when underdamped
    amplitude: float | None = None
    phase: float | None = None
    constants: dict[str, float] | None = None
    # The course's kinematics (§2.3), where there is an amplitude A: ω₀A, ω₀²A and ½·k·A²
    # (see springnet.dynamics.kinematics); a pendulum's are those of its true swing.
    velocity_amplitude: float | None = None
    acceleration_amplitude: float | None = None
    total_energy: float | None = None

    def to_dict(self) -> dict[str, Any]:
        if self.constants is not None:
            return {"constants": dict(self.constants)}
        out: dict[str, Any] = {"amplitude": self.amplitude, "phase": self.phase}
        for key in ("velocity_amplitude", "acceleration_amplitude", "total_energy"):
            value = getattr(self, key)
            if value is not None:
                out[key] = value
        return out


@dataclass(frozen=True, slots=True)
class Result:
    """A solved system; ``loads`` and ``formula`` when they were asked for.

    ``reduction`` is ``None`` for a pendulum (no network to reduce); ``damping`` is set when
    the system has dampers, ``motion`` when it has initial conditions, and ``extra`` holds
    the figures of its kind (static deflection, centre of percussion, …) in output order.
    """

    system: Any  # System or Pendulum
    reduction: Reduction | None
    oscillation: Oscillation
    loads: Any = None  # springnet.loads.Loads
    formula: Any = None  # springnet.formula.Formula
    sensitivity_only: bool = False  # report the sensitivities without each spring's loads
    damping: Damping | None = None
    motion: Motion | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    notes: tuple[Note | str, ...] = ()
    warnings: tuple[str, ...] = ()  # likely mistakes: springs that carry no load, and why
    ok: bool = field(default=True, init=False)

    @property
    def name(self) -> str:
        return self.system.name

    @property
    def source(self) -> str:
        return self.system.source

    @property
    def kind(self) -> str:
        return str(self.system.kind)

    @property
    def equivalent_mass(self) -> float:
        """The inertia that ω is found with: the mass, or where levers or springs' own mass
        add to it, the equivalent mass at the mass (``extra["equivalent_mass"]``)."""
        return float(self.extra.get("equivalent_mass", self.system.mass))

    def to_dict(self, *, steps: bool = True) -> dict[str, Any]:
        """The result object of the JSON formats (SI units, plain numbers)."""
        system = self.system
        out: dict[str, Any] = {"name": system.name, "source": system.source}
        if self.kind == "energy":
            return self._energy_dict(out)
        if self.kind != "translational":
            out["kind"] = self.kind
        if self.reduction is not None:
            out["keq"] = self.reduction.keq
            out["inertia" if self.kind == "torsional" else "mass"] = system.mass
        elif self.kind == "pendulum":
            out["length"] = system.length
            out["gravity"] = system.gravity
        else:
            out["mass"] = system.mass
            out["pivot_to_cm"] = system.pivot_to_cm
            out["gravity"] = system.gravity
        out["omega"] = self.oscillation.omega
        out["frequency"] = self.oscillation.frequency
        out["period"] = self.oscillation.period
        out.update(self.extra)
        if self.damping is not None:
            out.update(self.damping.to_dict())
        if self.motion is not None:
            out.update(self.motion.to_dict())
        if self.notes:
            out["notes"] = [note_text(n) for n in self.notes]
        if self.warnings:
            out["warnings"] = list(self.warnings)
        if self.reduction is None:
            return out
        out["method"] = self.reduction.method
        if steps:
            out["steps"] = step_dicts(self.reduction.steps)
        out["unused"] = list(self.reduction.unused)
        if system.parts:
            out["parts"] = [p.to_dict() for p in system.parts]
        if self.loads is not None:
            if not self.sensitivity_only:
                out["force"] = self.loads.force
                out["displacement"] = self.loads.displacement
                out["springs"] = [s.to_dict() for s in self.loads.springs]
            out["sensitivity"] = dict(self.loads.sensitivity)
        if self.formula is not None:
            out["formula"] = self.formula.text
            if self.formula.note:
                out["formula_note"] = self.formula.note
            if self.formula.parts:
                out["formula_parts"] = dict(self.formula.parts)
        return out

    def _energy_dict(self, out: dict[str, Any]) -> dict[str, Any]:
        """The object of an energy system: its equilibrium and whether it is stable, K and M
        there (``keq`` and ``mass``, or ``inertia`` when the coordinate is an angle), ω, f and
        T (``null`` when unstable, with the ``growth_rate`` of a disturbance instead), the
        linearised and the nonlinear equations, then damping and motion as for one mass."""
        system, extra = self.system, self.extra
        stable = extra["stable"]
        out["kind"] = "energy"
        out["coordinate"] = system.coordinate
        out["equilibrium"] = extra["equilibrium"]
        out["stable"] = stable
        out["keq"] = extra["keq"]
        out["inertia" if system.angular else "mass"] = extra["inertia"]
        out["omega"] = self.oscillation.omega if stable else None
        out["frequency"] = self.oscillation.frequency if stable else None
        out["period"] = self.oscillation.period if stable else None
        if not stable:
            out["growth_rate"] = extra["growth_rate"]
        out["equation"] = extra["equation"]
        out["nonlinear_equation"] = extra["nonlinear_equation"]
        if self.damping is not None:
            out.update(self.damping.to_dict())
        elif "damping" in extra:  # no ζ about an unstable equilibrium, or with c = 0
            out["damping"] = extra["damping"]
        if self.motion is not None:
            out.update(self.motion.to_dict())
        if self.notes:
            out["notes"] = [note_text(n) for n in self.notes]
        if self.warnings:
            out["warnings"] = list(self.warnings)
        return out


@dataclass(frozen=True, slots=True)
class ModalResult:
    """A solved system of several masses: its condensed network and its modes.

    ``condensation`` is a :class:`springnet.condense.Condensation` (K and C between the
    mass nodes, and the steps), ``modes`` a :class:`springnet.modes.Modes`. The figures of
    the fundamental (the first mode that is not rigid-body) stand for the system where one
    number is asked for: ``omega``, ``frequency``, ``period``.
    """

    system: MultiMass
    condensation: Any
    modes: Any
    notes: tuple[Note | str, ...] = ()
    warnings: tuple[str, ...] = ()
    steady_state: dict[str, Any] | None = None  # at the excitation's running frequency
    ok: bool = field(default=True, init=False)

    @property
    def name(self) -> str:
        return self.system.name

    @property
    def source(self) -> str:
        return self.system.source

    @property
    def kind(self) -> str:
        return self.system.kind

    @property
    def fundamental(self) -> Any:
        """The first mode with ω > 0, or ``None`` when every mode computed is rigid-body."""
        return next((m for m in self.modes.modes if not m.rigid), None)

    def to_dict(
        self, *, steps: bool = True, matrices: bool = False, shape: Callable[[Any], Any] | None = None
    ) -> dict[str, Any]:
        """The result object of the JSON formats (SI units, plain numbers). ``shape``, where
        given, makes each mode's ``shape`` from its values (in place of a dict of them)."""
        system = self.system
        out: dict[str, Any] = {"name": system.name, "source": system.source}
        if self.kind != "translational":
            out["kind"] = self.kind
        out["keq"] = None
        out["inertia" if self.kind == "torsional" else "mass"] = system.mass
        first = self.fundamental
        out["omega"] = first.omega if first is not None else 0.0
        out["frequency"] = first.omega / (2 * math.pi) if first is not None else 0.0
        out["period"] = 2 * math.pi / first.omega if first is not None else None
        if first is not None and first.damping_ratio is not None:
            out["damping_ratio"] = first.damping_ratio
        out["damping_method"] = self.modes.damping
        out["modes"] = [mode_dict(m, self.modes.nodes, shape) for m in self.modes.modes]
        if self.steady_state is not None:
            out["steady_state"] = self.steady_state
        if self.notes:
            out["notes"] = [note_text(n) for n in self.notes]
        if self.warnings:
            out["warnings"] = list(self.warnings)
        condensation = self.condensation
        out["method"] = condensation.method
        if steps:
            out["steps"] = step_dicts(condensation.steps)
        out["unused"] = list(condensation.unused)
        if system.parts:
            out["parts"] = [p.to_dict() for p in system.parts]
        if matrices:
            constrained = getattr(condensation, "constrained", None)  # levers, springs' own mass: M may be full
            out["matrices"] = {
                "nodes": list(condensation.nodes),
                "stiffness": matrix_json(condensation.stiffness),
                "mass": list(condensation.masses)
                if constrained is None or constrained.diagonal
                else constrained.mass.tolist(),
                "damping": matrix_json(condensation.damping) if condensation.damping is not None else None,
            }
        return out


#: Matrices up to this size are written whole (rows of numbers); larger ones by their entries.
DENSE_MATRIX_MAX = 1000


def matrix_json(matrix: Any) -> Any:
    """A sparse matrix for JSON: its rows when small, else ``{rows, cols, values}`` of the
    entries that are not zero (the upper triangle and diagonal: it is symmetric)."""
    if matrix.shape[0] <= DENSE_MATRIX_MAX:
        return matrix.toarray().tolist()
    import scipy.sparse as sp

    upper = sp.triu(matrix, format="coo")
    return {
        "shape": list(matrix.shape),
        "symmetric": True,
        "rows": upper.row.tolist(),
        "cols": upper.col.tolist(),
        "values": upper.data.tolist(),
    }


def _no_negative_zero(values: tuple[float, ...]) -> list[float]:
    """``values`` with -0.0 written 0.0 (x + 0.0 does it; in NumPy, for a million at once)."""
    import numpy as np

    return (np.asarray(values, dtype=float) + 0.0).tolist()


def mode_dict(mode: Any, nodes: tuple[str, ...], shape: Callable[[Any], Any] | None = None) -> dict[str, Any]:
    """One mode as a JSON object (SI); ``shape(values)``, where given, makes its shape."""
    out: dict[str, Any] = {
        "mode": mode.index,
        "omega": mode.omega,
        "frequency": mode.omega / (2 * math.pi),
        "period": 2 * math.pi / mode.omega if mode.omega > 0 else None,
        "shape": dict(zip(nodes, _no_negative_zero(mode.shape), strict=True)) if shape is None else shape(mode.shape),
        "participation": mode.participation + 0.0,  # no -0.0 (a mode the support's motion does not excite)
        "effective_mass": mode.effective_mass,
        "effective_mass_share": mode.effective_mass_share,
    }
    if mode.damping_ratio is not None:
        out["damping_ratio"] = mode.damping_ratio
        out["damped_omega"] = mode.damped_omega
        if mode.natural_omega is not None and mode.natural_omega != mode.omega:
            out["natural_omega"] = mode.natural_omega  # |λ| of the complex mode (non-proportional damping)
    if mode.rigid:
        out["rigid_body"] = True
    if mode.repeated:
        out["repeated"] = True
    return out


@dataclass(frozen=True, slots=True)
class Failure:
    """A system (or a whole file) that could not be solved, and why."""

    name: str | None
    source: str
    error: SpringnetError
    ok: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        bare(self.error)  # its message and place are kept, not the frames it came from

    def to_dict(self, *, steps: bool = True) -> dict[str, Any]:
        return {"name": self.name, "source": self.source, "error": str(self.error)}


Outcome = Result | ModalResult | Failure
