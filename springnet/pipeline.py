"""The whole job for one system or one text: load → reduce → dynamics."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from .dynamics import (
    damping,
    damping_from_ratio,
    free_motion,
    kinematics,
    natural,
    pendulum_amplitude,
    pendulum_kinematics,
    period_at_amplitude,
    sample,
)
from .errors import FreeBodyError, InputError, SpringnetError, StrictError, UnsolvableError, clipped
from .loader import iter_systems
from .model import (
    Damping,
    EnergySystem,
    Failure,
    ModalResult,
    MultiMass,
    Note,
    Oscillation,
    Outcome,
    Pendulum,
    Reduction,
    Result,
    Spring,
    System,
)
from .parts import quotient
from .reduce import GROUND, node_map, reduce_system
from .units import si_label, stiffness_of


@dataclass(frozen=True)
class Options:
    """What to work out beyond keq and the natural frequency."""

    method: str = "auto"  # see reduce.reduce_system
    loads: bool = False  # each spring's deflection, force and energy, and the sensitivities
    sensitivity: bool = False  # the sensitivities alone
    formula: bool = False  # keq as a formula in the springs' names
    strict: bool = False  # a warning (springs that carry no load) fails the system
    count: int | None = None  # several masses: how many of the lowest modes (None: all, or 10 of a large system)
    normalize: str = "max"  # several masses: mode shapes with max |φ| = 1, or "mass" (φᵀMφ = 1)


_DEFAULTS = Options()


def solve_several(system: MultiMass, options: Options | None = None) -> ModalResult:
    """Condense the network to its masses and find the modes; raises a ``SpringnetError``."""
    import numpy as np

    from .condense import condense
    from .modes import natural_modes

    options = options or _DEFAULTS
    count = options.count
    if count is not None and (isinstance(count, bool) or not isinstance(count, int) or count < 1):
        raise InputError(f"the number of modes must be a whole number ≥ 1, got {count!r}")
    if options.normalize not in ("max", "mass"):
        raise InputError(f"mode shapes are normalised by 'max' or 'mass', got {options.normalize!r}")
    condensed = condense(system)  # with levers or springs' own mass, over their coordinates
    masses = np.array(condensed.masses)
    with np.errstate(all="ignore"):
        scale = condensed.stiffness.diagonal() / masses
    bad = np.flatnonzero(~np.isfinite(scale))
    if len(bad):
        node = condensed.nodes[int(bad[0])]
        raise UnsolvableError(
            f"the stiffness at {node!r} over its mass, k/m, is beyond the largest floating-point number",
            field=f"masses.{node}",
            line=system.locate(("masses", node)) if system.locate is not None else None,
        )
    with np.errstate(all="ignore"):
        if condensed.constrained is not None:
            from .levers import constrained_modes

            found = constrained_modes(condensed, count=count, normalize=options.normalize, **_damping_model(system))
        else:
            found = natural_modes(
                condensed.stiffness,
                masses,
                nodes=condensed.nodes,
                C=condensed.damping,
                count=count,
                normalize=options.normalize,
                rigid=condensed.rigid,
                ground=condensed.ground,
                **_damping_model(system),
            )
    _finite_modes(found)
    notes: list[Note | str] = list(condensed.constrained.notes) if condensed.constrained is not None else []
    rigid = sum(m.rigid for m in found.modes)
    if rigid:
        parts = "a part" if condensed.rigid <= 1 else f"{condensed.rigid} parts"
        notes.append(f"{parts} of the network can move with no spring to a support: rigid-body modes (ω = 0)")
    if found.damping == "projected":
        notes.append(
            "damping ratios from each mode's own share of the damping (φᵀCφ): the dampers are not "
            "proportional, and the coupling they make between modes is left out above "
            f"{_state_space_max()} masses"
        )
    if any(m.repeated for m in found.modes):
        notes.append("repeated frequencies: their mode shapes are one M-orthonormal choice of many")
    warnings = _warnings(system, condensed.unused) if condensed.unused else ()
    return ModalResult(system=system, condensation=condensed, modes=found, notes=tuple(notes), warnings=warnings)


def _state_space_max() -> int:
    from .modes import STATE_SPACE_MAX

    return STATE_SPACE_MAX


def _finite_modes(found: Any) -> None:
    """Every figure of every mode a finite number: JSON has no infinity, and none is right."""
    for mode in found.modes:
        for what, value in (
            ("the damping ratio", mode.damping_ratio),
            ("the damped angular frequency", mode.damped_omega),
            ("the participation factor", mode.participation),
            ("the effective mass", mode.effective_mass),
        ):
            if value is not None and not math.isfinite(value):
                raise UnsolvableError(
                    f"{what} of mode {mode.index} is beyond the largest floating-point number",
                    field="damping" if "damp" in what else "masses",
                )


def _damping_model(system: MultiMass) -> dict[str, Any]:
    """The keywords of :func:`springnet.modes.natural_modes` for the system's damping model."""
    from .modes import rayleigh_coefficients

    model = system.damping
    if model is None:
        return {}
    if model[0] == "modal":
        return {"modal_ratio": model[1]}
    if model[0] == "rayleigh-band":
        return {"rayleigh": rayleigh_coefficients(*model[1:])}
    return {"rayleigh": (model[1], model[2])}


def solve_system(system: System | Pendulum | EnergySystem, options: Options | None = None) -> Result:
    """Reduce the network and find the natural frequency (and, where the input has them,
    the damping, the static deflection and the free motion); raises a ``SpringnetError``."""
    options = options or _DEFAULTS
    if isinstance(system, Pendulum):
        return _pendulum(system)
    if isinstance(system, EnergySystem):
        return _energy(system)
    reduction = reduce_system(system, options.method)
    if not 0.0 < reduction.keq < math.inf:
        # The rules refuse a parallel sum beyond the floats and nodal analysis a keq beyond
        # them, each with its value: what is left is a series result below the floats.
        raise UnsolvableError(
            (
                "keq is beyond the largest floating-point number (1.8e+308 {0})"
                if reduction.keq == math.inf
                else "keq is too small for floating-point numbers: springs in series combine to less than "
                "the smallest positive one (4.94e-324 {0})"
            ).format(si_label(stiffness_of(system.kind))),
            file=system.file,
            line=system.line,
            field="springs",
        )
    extra: dict[str, float] = {}
    notes: list[Note | str] = []
    inertia = system.mass
    if system.levers or system.spring_masses:  # the equivalent mass at the mass
        from .levers import equivalent_mass

        found = equivalent_mass(system, reduction.keq)
        inertia, extra, notes = found.mass, dict(found.extra), list(found.notes)
        _representable(system, extra)
    oscillation = _natural(system, reduction.keq, inertia, "mass" if system.kind == "translational" else "inertia")
    if system.static_deflection is not None and system.gravity is not None:
        notes.append(
            Note(
                "k = m·g/δ = {0} from the static deflection δ = {1} (g = {2})",
                ((reduction.keq, "stiffness"), (system.static_deflection, "length"), (system.gravity, "acceleration")),
            )
        )
    if system.gravity is not None:
        delta = (  # the deflection given, or m·g/keq with no overflow on the way
            system.static_deflection
            if system.static_deflection is not None
            else quotient((system.mass, system.gravity), (reduction.keq,))
        )
        extra["static_deflection"] = delta
        if inertia == system.mass:
            notes.append(Note("under gravity the mass settles {0} lower; ω = √(g/δ)", ((delta, "length"),)))
        else:  # ω is not √(g/δ): the lever's and the springs' inertia move too, their weight is left out
            notes.append(Note("under gravity the mass settles {0} lower (its own weight alone)", ((delta, "length"),)))
        _representable(system, extra)
    damped = _damping(system, reduction, inertia) if system.dampers else None
    if system.damping is not None:
        damped = _given_damping(system, reduction, inertia)
        notes.append(_given_damping_note(system, damped))
    idle_dampers = damped.unused if damped is not None else ()
    warnings = _warnings(system, reduction.unused, idle_dampers) if reduction.unused or idle_dampers else ()
    motion = None
    if system.initial is not None:
        motion, beyond = kinematics(free_motion(oscillation.omega, *system.initial, damped), reduction.keq)
        notes += [f"{why}: left out" for why in beyond]
    loads = formula = None
    if options.loads or options.sensitivity:
        from .loads import static_loads

        loads = static_loads(system, reduction, oscillation)
    if options.formula:
        from .formula import keq_formula

        formula = keq_formula(system, reduction)
    return Result(
        system=system,
        reduction=reduction,
        oscillation=oscillation,
        loads=loads,
        formula=formula,
        sensitivity_only=options.sensitivity and not options.loads,
        damping=damped,
        motion=motion,
        extra=extra,
        notes=tuple(notes),
        warnings=warnings,
    )


def _warnings(
    system: System | MultiMass, unused_springs: tuple[str, ...], unused_dampers: tuple[str, ...] = ()
) -> tuple[str, ...]:
    """What looks like a mistake: springs (or dampers) that carry no load and are left
    out, each node at their ends that looks like a misspelled support or mass named."""
    out = []
    for what, edges, unused in (
        ("spring", system.springs, unused_springs),
        ("damper", system.dampers, unused_dampers),
    ):
        if not unused:
            continue
        shown = [clipped(u, 40) for u in unused]
        names = ", ".join(shown) if len(shown) <= 8 else ", ".join(shown[:8]) + f" and {len(shown) - 8} more"
        plural = f"{len(unused)} {what}s carry" if len(unused) > 1 else f"{what} {names} carries"
        head = f"{plural} no load and {'are' if len(unused) > 1 else 'is'} left out" + (
            f": {names}" if len(unused) > 1 else ""
        )
        out.append("; ".join([head, *_hints(system, edges, set(unused))]))
    return tuple(out)


def _mass_nodes(system: System | MultiMass) -> tuple[str, ...]:
    return tuple(n for n, _ in system.masses) if isinstance(system, MultiMass) else (system.mass_node,)


def _hints(system: System | MultiMass, edges: Sequence[Spring], idle: set[str]) -> list[str]:
    """For the ``idle`` edges: each end node that looks like a misspelled support or mass
    (``did you mean 'ground'?``), or that holds that edge alone (a support left out of
    ``ground:``); four at most, found in bounded work."""
    import difflib

    supports = set(system.ground)
    supports |= {n for lever in system.levers for n, _ in lever.arms}  # on a lever: held by it, no hint
    masses = _mass_nodes(system)
    known = [*system.ground, *masses]
    degree: dict[str, int] = {}
    for e in edges:
        for n in {e.a, e.b}:
            degree[n] = degree.get(n, 0) + 1
    hints: list[str] = []
    seen: set[str] = set()
    for e in edges:
        if e.name not in idle:
            continue
        if len(hints) >= 4 or len(seen) >= 64:  # a few hints say enough; more would cost
            break
        for n in dict.fromkeys((e.a, e.b)):
            if n in supports or n in masses or n in seen:
                continue
            seen.add(n)
            close = difflib.get_close_matches(n, known, n=1, cutoff=0.6)
            node = repr(clipped(n, 40))
            if close:
                hints.append(f"node {node} is not a support or the mass: did you mean {clipped(close[0], 40)!r}?")
            elif degree.get(n) == 1:
                hints.append(f"node {node} holds only {clipped(e.name, 40)}: if it is fixed, list it in 'ground'")
    return hints


def _line_of(system: System, path: tuple[str | int, ...]) -> int | None:
    """The line of a part of the system, where the loader can find it; else the system's."""
    found = system.locate(path) if system.locate is not None else None
    return found if found is not None else system.line


def _natural(system: System | Pendulum | EnergySystem, restoring: float, inertia: float, field: str) -> Oscillation:
    try:
        return natural(restoring, inertia)
    except UnsolvableError as exc:
        raise UnsolvableError(exc.message, file=system.file, line=system.line, field=field) from None


def _damping(system: System, reduction: Reduction, inertia: float | None = None) -> Damping:
    """The dampers reduced, by the springs' own rules, to one at the mass, and what it does.

    The damper network must join the mass to the supports on its own: a damper that meets
    a loaded spring at a node with no mass puts the two in series, which is not a system of
    one degree of freedom. Nodes joined by rigid links are one node for the dampers too.
    """
    where = node_map(system)
    mass = where(system.mass_node)
    body = where
    if system.levers:  # a node on a lever moves with it: with the mass, if the mass is on it
        from .levers import body_map

        body = body_map(system, where)
    spring_at: dict[Any, str] = {}
    for s in system.springs:
        # Even a spring that carries no static load counts: with a damper it is a
        # spring-and-damper in series, which moves.
        if math.isfinite(s.k):
            for n in (body(s.a), body(s.b)):
                spring_at.setdefault(n, s.name)
    dampers = []
    for i, d in enumerate(system.dampers):
        a, b = where(d.a), where(d.b)
        for n in (body(d.a), body(d.b)):
            if n is not GROUND and n != mass and n in spring_at:
                place = f"lever {n[1]!r}" if isinstance(n, tuple) else f"node {_node_name(n)!r}"  # (a lever's body)
                raise UnsolvableError(
                    f"damper {d.name} and spring {spring_at[n]} meet at {place}, which has no mass: "
                    "a spring and a damper in series are not a single-degree-of-freedom system",
                    file=system.file,
                    line=_line_of(system, ("dampers", i)),
                    field=f"dampers[{i}]",
                )
        fixed = system.ground[0]  # every node a rigid link joined is named after one of its own
        dampers.append(d._replace(a=fixed if a is GROUND else str(a), b=fixed if b is GROUND else str(b)))
    network = replace(system, springs=tuple(dampers), dampers=(), mass_node=str(mass))
    try:
        reduced = reduce_system(network)
    except FreeBodyError:
        hints = _hints(system, system.dampers, {d.name for d in system.dampers})
        raise UnsolvableError(
            "the dampers do not join the mass to a support on their own: give each damper's path "
            "from the mass to the ground" + "".join(f"; {h}" for h in hints),
            file=system.file,
            line=system.line,
            field="dampers",
        ) from None
    found = damping(reduction.keq, system.mass if inertia is None else inertia, reduced.keq)
    return replace(found, steps=tuple(reduced.steps), unused=reduced.unused)


def _given_damping(system: System, reduction: Reduction, mass: float) -> Damping:
    """The damping that ``damping:`` gives: c = 2ζ√(keq·m), m the (equivalent) mass, and what it does."""
    assert system.damping is not None
    try:
        found = damping_from_ratio(reduction.keq, mass, system.damping.ratio)
    except UnsolvableError as exc:
        raise UnsolvableError(
            exc.message, file=system.file, line=_line_of(system, ("damping",)), field="damping"
        ) from None
    given = dict(system.damping.given)
    if "log_decrement" in given and found.log_decrement is not None:
        found = replace(found, log_decrement=given["log_decrement"])  # δ as given, not 2πζ/√(1 − ζ²) rounded
    return replace(found, given=system.damping.given)


def _given_damping_note(system: System, found: Damping) -> Note:
    """How c came from ``damping:``: ζ (from δ, from the amplitude ratio), then c = 2ζ√(keq·m)."""
    assert system.damping is not None
    given, zeta = dict(system.damping.given), system.damping.ratio
    torsional = system.kind == "torsional"
    if "log_decrement" in given:
        head = f"ζ = δ/√(4π² + δ²) = {zeta:.6g} from the logarithmic decrement δ = {given['log_decrement']:.6g}; "
    elif "amplitude_ratio" in given:
        ratio, cycles = given["amplitude_ratio"], given["cycles"]
        head = (
            f"the amplitude falls to {ratio:.6g} of itself in {cycles:.6g} cycles: δ = ln(1/{ratio:.6g})/{cycles:.6g} "
            f"= {-math.log(ratio) / cycles:.6g}, ζ = δ/√(4π² + δ²) = {zeta:.6g}; "
        )
    else:
        head = f"ζ = {zeta:.6g}: "
    c = "torsional damping coefficient" if torsional else "damping coefficient"
    return Note(head + f"c = 2ζ√(keq·{'J' if torsional else 'm'}) = {{0}}, {found.regime}", ((found.c, c),))


def _node_name(node: Any) -> str:
    return "ground" if node is GROUND else str(node)


def _pendulum(p: Pendulum) -> Result:
    """A simple or compound pendulum: ω = √(m·g·r / J), and its exact period at amplitude."""
    oscillation = _natural(p, p.restoring, p.inertia, "gravity")
    extra: dict[str, float] = {}
    notes: list[Note | str] = []
    if p.kind == "compound":
        assert p.mass is not None and p.pivot_to_cm is not None and p.inertia_pivot is not None
        extra["inertia_pivot"] = p.inertia_pivot
        extra["center_of_percussion"] = p.inertia_pivot / (p.mass * p.pivot_to_cm)
        extra["radius_of_gyration"] = math.sqrt(p.inertia_pivot / p.mass)
    motion = None
    if p.initial is not None:
        try:
            theta = pendulum_amplitude(oscillation.omega, *p.initial)
        except UnsolvableError as exc:
            raise UnsolvableError(exc.message, file=p.file, line=p.line, field="initial") from None
        extra["amplitude_angle"] = theta
        extra["period_at_amplitude"] = period_at_amplitude(oscillation.omega, theta, *p.initial)
        notes.append(
            Note(
                "period is the small-angle approximation; at the amplitude the motion reaches, "
                "{0}, the exact period is {1}",
                ((theta, "angle"), (extra["period_at_amplitude"], "time")),
            )
        )
        restoring = p.restoring if p.kind == "compound" else None  # a simple pendulum's mass is not given
        motion, beyond = pendulum_kinematics(
            free_motion(oscillation.omega, *p.initial), oscillation.omega, *p.initial, restoring
        )
        notes += [f"{why}: left out" for why in beyond]
    _representable(p, extra)
    return Result(system=p, reduction=None, oscillation=oscillation, motion=motion, extra=extra, notes=tuple(notes))


def _energy(system: EnergySystem) -> Result:
    """The energy method: the equilibrium, and M, K (and C) there, from the energies'
    derivatives (:mod:`springnet.energy`); then ω, the damping and the free motion about the
    equilibrium as for one mass. An unstable equilibrium (K < 0) has no ω: its result has
    the rate at which a disturbance grows instead, and a warning."""
    from .energy import AnalysisError, analyse
    from .extras import need

    need("formula", "kind: energy needs")
    try:
        found = analyse(system)
    except AnalysisError as exc:
        line = system.locate((exc.field,)) if system.locate is not None else None
        raise UnsolvableError(exc.message, file=system.file, line=line or system.line, field=exc.field) from None
    q0, K, M, C = found.equilibrium, found.stiffness, found.inertia, found.damping
    stable = K > 0.0
    extra: dict[str, Any] = {"equilibrium": q0, "stable": stable, "keq": K, "inertia": M}
    notes: list[Note | str] = list(found.notes)
    if system.standard_gravity:
        notes.append("g = 9.80665 m/s² (standard gravity): the energies name g, and the parameters do not give it")
    warnings: tuple[str, ...] = ()
    damped = motion = None
    if stable:
        oscillation = _natural(system, K, M, "kinetic")
        if C:
            damped = damping(K, M, C)
        if system.initial is not None:
            x0, v0 = system.initial
            motion = free_motion(oscillation.omega, (x0 if x0 is not None else q0) - q0, v0, damped)
    else:
        oscillation = Oscillation(math.nan, math.nan, math.nan)  # none: to_dict writes null
        c = C or 0.0
        # The positive root of M·s² + C·s + K = 0, s = 2|K| / (C + √(C² + 4M|K|)): no cancellation.
        growth = 2.0 * -K / (c + math.sqrt(c * c + 4.0 * M * -K))
        extra["growth_rate"] = growth
        unit = "rad" if system.angular else "m"
        stiffness = si_label(stiffness_of(system.family))
        warnings = (
            f"the equilibrium at {system.coordinate} = {q0:.6g} {unit} is unstable (∂²V/∂{system.coordinate}² = "
            f"{K:.6g} {stiffness} < 0): it does not oscillate; a small disturbance grows as e^({growth:.6g}·t)",
        )
    if C is not None and damped is None:
        extra["damping"] = C
    extra["equation"] = found.equation
    extra["nonlinear_equation"] = found.nonlinear_equation
    _representable(system, {k: v for k, v in extra.items() if isinstance(v, float)})
    return Result(
        system=system,
        reduction=None,
        oscillation=oscillation,
        damping=damped,
        motion=motion,
        extra=extra,
        notes=tuple(notes),
        warnings=warnings,
    )


def _representable(system: System | Pendulum | EnergySystem, extra: dict[str, float]) -> None:
    """Each derived figure a float can hold, or an error saying which is not (never an
    ``inf`` that JSON would write as null)."""
    for key, value in extra.items():
        if not math.isfinite(value):
            raise UnsolvableError(
                f"{key.replace('_', ' ')} is beyond the range of floating-point numbers ({value!r})",
                file=system.file,
                line=system.line,
            )


def solve_text(text: str | Iterable[str], file: str = "<input>", options: Options | None = None) -> Iterator[Outcome]:
    """Every system in ``text`` (the text, or a stream of its lines), solved, or a
    :class:`Failure` saying why not; from a stream, each as soon as it has been read.

    A user's mistake in one system never stops the others; nothing here raises for one.
    """
    return solve_items(iter_systems(text, file), options)


def solve_items(
    items: Iterable[System | Pendulum | MultiMass | EnergySystem | Failure], options: Options | None = None
) -> Iterator[Outcome]:
    """Each loaded system solved (or its failure passed on), as :func:`solve_text` does."""
    for item in items:
        outcome = solve_item(item, options)
        del item  # neither is held while the next system is read
        yield outcome
        del outcome


def solve_item(item: System | Pendulum | MultiMass | EnergySystem | Failure, options: Options | None = None) -> Outcome:
    """A loaded system solved, or its failure; never raises for a user's system."""
    if isinstance(item, Failure):
        return item
    try:
        result = solve_several(item, options) if isinstance(item, MultiMass) else solve_system(item, options)
        excitation = getattr(item, "excitation", None)
        if excitation is not None and excitation.frequency is not None:
            result = _with_steady_state(result, excitation.frequency)
        if result.warnings and options is not None and options.strict:
            raise _strict(item, result)
        return result
    except SpringnetError as exc:
        error = exc
    except Exception as exc:  # noqa: BLE001 - a bug must cost this system alone, never the batch
        error = UnsolvableError(f"internal error ({type(exc).__name__}: {clipped(str(exc), 120)}); please report it")
    # Errors from deep in the solve know nothing of the file: say where the system is.
    if error.file is None:
        error.file = item.file
    if error.line is None:
        error.line = item.line if item.line is not None else item.locate() if item.locate else None
    return Failure(name=item.name, source=item.source, error=error)


def _strict(system: System | Pendulum | MultiMass | EnergySystem, result: Result | ModalResult) -> StrictError:
    """With --strict, a system's warnings as its error, at the first spring (or damper)
    they name (an energy system's: at its potential energy)."""
    if isinstance(system, EnergySystem):
        line = system.locate(("potential",)) if system.locate is not None else None
        return StrictError("; ".join(result.warnings) + " (--strict)", file=system.file, line=line, field="potential")
    assert not isinstance(system, Pendulum)
    if isinstance(result, ModalResult):
        key, unused = "springs", result.condensation.unused
    else:
        assert result.reduction is not None
        key, unused = ("springs", result.reduction.unused) if result.reduction.unused else ("dampers", ())
        if key == "dampers" and result.damping is not None:
            unused = result.damping.unused
    edges = system.springs if key == "springs" else system.dampers
    index = next((i for i, e in enumerate(edges) if unused and e.name == unused[0]), None)
    line = system.locate((key, index)) if system.locate is not None and index is not None else None
    field = f"{key}[{index}]" if index is not None else key
    return StrictError("; ".join(result.warnings) + " (--strict)", file=system.file, line=line, field=field)


@dataclass(frozen=True)
class Trajectory:
    """A system's free motion sampled in time: t (s), x, v and a (NumPy arrays).

    ``motion`` says how it was found: ``linear, closed form (<regime>)`` for a spring
    network, and for a pendulum ``nonlinear: θ'' = −ω₀² sin θ, integrated (DOP853)`` or,
    for a swing too small for that to show, ``linear (small-angle), closed form``.
    """

    name: str
    source: str
    kind: str
    t: Any
    x: Any
    v: Any
    a: Any
    motion: str = "linear, closed form"
    nodes: tuple[str, ...] = ()  # the mass node (several: x, v and a have a column for each); none for a pendulum

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "source": self.source, "motion": self.motion}
        if self.x.ndim == 2:  # several masses: x[i][j] is node j's at t[i]
            out["nodes"] = list(self.nodes)
        return {**out, "t": self.t, "x": self.x, "v": self.v, "a": self.a}


#: Without --duration, a response runs this many periods (a pendulum's, at its amplitude).
DEFAULT_PERIODS = 5


def _several_motion(result: ModalResult, duration: float | None, points: int) -> Trajectory:
    """Every mass node's free motion from ``initial:`` (modal superposition; the state
    space when the damping is not proportional)."""
    import numpy as np

    from .modes import FREE_RESPONSE_MAX, free_response

    system = result.system
    c = result.condensation
    if c.constrained is not None:
        raise InputError(
            "the free motion of several masses is not sampled with levers or springs' own mass: ask for the modes",
            file=system.file,
            line=system.line,
        )
    if not system.initial:
        raise InputError(
            f"no initial conditions to start the motion from: give e.g. 'initial: {{{c.nodes[0]}: {{x0: 0.01}}}}'",
            file=system.file,
            line=system.line,
            field="initial",
        )
    if len(c.nodes) > FREE_RESPONSE_MAX:
        raise UnsolvableError(
            f"the free motion of {len(c.nodes)} masses is beyond what springnet samples "
            f"({FREE_RESPONSE_MAX} at most): ask for the modes instead",
            file=system.file,
            line=system.line,
        )
    first = result.fundamental
    if duration is None and first is None:
        raise InputError(
            "every mode is rigid-body (ω = 0): there is no period to run for; give --duration",
            file=system.file,
            line=system.line,
        )
    if duration is not None and not (0.0 < duration < math.inf):
        raise InputError(f"the duration must be a positive finite number of seconds, got {duration!r}")
    span = duration if duration is not None else DEFAULT_PERIODS * 2 * math.pi / first.omega
    at = {n: i for i, n in enumerate(c.nodes)}
    x0, v0 = np.zeros(len(c.nodes)), np.zeros(len(c.nodes))
    for node, start, rate in system.initial:
        x0[at[node]], v0[at[node]] = start, rate
    t = np.linspace(0.0, span, points)
    damping = _damping_model(system)
    try:
        with np.errstate(all="ignore"):
            x, v, a = free_response(
                c.stiffness, np.array(c.masses), c.damping, x0, v0, t, rigid=c.rigid, ground=c.ground, **damping
            )
    except SpringnetError as exc:
        exc.file = exc.file or system.file
        exc.line = exc.line or system.line
        raise
    how = "state space" if result.modes.damping == "non-proportional" else "modal superposition"
    return Trajectory(system.name, system.source, system.kind, t, x, v, a, f"linear, {how}", nodes=c.nodes)


def _forced_motion(result: Result | ModalResult, excitation: Any, duration: float | None, points: int) -> Trajectory:
    """The whole motion under a harmonic drive, from the initial conditions (at rest without
    them): the steady state Re(X e^{iωt}) plus the free motion that starts from what the
    steady state leaves of the initial conditions (each mode's closed form, or the state
    space when the damping is not proportional)."""
    import numpy as np

    from . import forced
    from .modes import FREE_RESPONSE_MAX, NotClassical

    system = result.system
    nodes, _ = _drive_nodes(result)
    if len(nodes) > FREE_RESPONSE_MAX:
        raise UnsolvableError(
            f"the motion of {len(nodes)} masses is beyond what springnet samples ({FREE_RESPONSE_MAX} at most)",
            file=system.file,
            line=system.line,
        )
    if duration is not None and not (0.0 < duration < math.inf):
        raise InputError(f"the duration must be a positive finite number of seconds, got {duration!r}")
    omega = 2.0 * math.pi * excitation.frequency
    net = forced_network(result)
    try:
        X = _driven(net, nodes, excitation, excitation.frequency)[0].displacement
    except forced.Resonance:
        X = None
    x0, v0 = np.zeros(len(nodes)), np.zeros(len(nodes))
    if isinstance(result, ModalResult):
        at = {n: i for i, n in enumerate(nodes)}
        for node, start, rate in result.system.initial:
            x0[at[node]], v0[at[node]] = start, rate
        first = result.fundamental
        natural = 2 * math.pi / first.omega if first is not None else 0.0
        rigid, model = result.condensation.rigid, _damping_model(result.system)
    else:
        if system.initial is not None:
            x0[0], v0[0] = system.initial
        natural, rigid, model = result.oscillation.period, 0, {}
    span = duration if duration is not None else DEFAULT_PERIODS * max(natural, 2 * math.pi / omega)
    t = np.linspace(0.0, span, points)
    # The free part: the dampers' C, with the damping model (if any) as free_response takes it.
    C = result.condensation.damping if isinstance(result, ModalResult) else net.damping
    if X is None and (model or (C is not None and np.any(C.toarray() if hasattr(C, "toarray") else C))):
        raise UnsolvableError(
            "driven at the frequency of a mode that its dampers do not reach: the motion grows "
            "without bound; add damping to that mode, or drive it at another frequency",
            file=system.file,
            line=system.line,
        )
    if excitation.kind == "base":  # the force the moving supports exert, as the steady state has it
        Y = _support_displacement(excitation, excitation.frequency)
        f = (net.ground_stiffness + 1j * omega * net.ground_damping) * Y
    else:
        f = np.zeros(len(nodes), dtype=complex)
        f[nodes.index(excitation.at) if excitation.at in nodes else 0] = excitation.amplitude
    try:  # each mode in closed form (at or near resonance too): no huge, opposite steady and free parts
        x, v, a = _driven_free(net, C, model, rigid, f, omega, x0, v0, t)
    except NotClassical:  # the state space: the steady state plus the free motion it leaves
        assert X is not None
        x, v, a = _steady_plus_free(net, C, model, rigid, X, omega, x0, v0, t)
    if X is None:  # undamped, at a natural frequency: the resonant mode's amplitude grows as t
        how = f"linear, undamped and driven at a natural frequency ({excitation.frequency:.6g} Hz): grows as t"
    else:
        how = f"linear, steady state at {excitation.frequency:.6g} Hz plus the free motion"
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a))):
        raise UnsolvableError(
            "the motion is beyond the range of floating-point numbers", file=system.file, line=system.line
        )
    if isinstance(result, ModalResult):
        return Trajectory(system.name, system.source, system.kind, t, x, v, a, how, nodes=nodes)
    return Trajectory(system.name, system.source, system.kind, t, x[:, 0], v[:, 0], a[:, 0], how, nodes=nodes)


def _steady_plus_free(
    net: Any, C: Any, model: dict[str, Any], rigid: int, X: Any, omega: float, x0: Any, v0: Any, t: Any
) -> tuple[Any, Any, Any]:
    """x, v, a (each (len(t), n)): the steady state Re(X e^{iωt}) plus the free motion from
    what it leaves of x0, v0."""
    import numpy as np

    from .modes import free_response

    K = net.stiffness
    with np.errstate(all="ignore"):
        xh, vh, ah = free_response(
            K,
            net.masses,
            C,
            x0 - X.real,
            v0 - (1j * omega * X).real,
            t,
            rigid=rigid,
            ground=net.ground_stiffness,
            **model,
        )
        turn = np.exp(1j * omega * t)[:, None] * X[None, :]
        return xh + turn.real, vh + (1j * omega * turn).real, ah - omega * omega * turn.real


def _driven_free(
    net: Any, C: Any, model: dict[str, Any], rigid: int, f: Any, omega: float, x0: Any, v0: Any, t: Any
) -> tuple[Any, Any, Any]:
    """x, v, a (each (len(t), n)) of M ẍ + C ẋ + K x = Re(f e^{iωt}) from x0, v0, mode by mode
    in closed form (:func:`springnet.modes.free_response` with its drive); ``NotClassical``
    when the damping couples the modes."""
    import numpy as np

    from .modes import free_response

    with np.errstate(all="ignore"):
        return free_response(
            net.stiffness,
            net.masses,
            C,
            x0,
            v0,
            t,
            rigid=rigid,
            ground=net.ground_stiffness,
            drive=(f, omega),
            **model,
        )


def response(result: Result | ModalResult, duration: float | None = None, points: int = 500) -> Trajectory:
    """x(t), v(t), a(t) of a solved system from its initial conditions.

    A spring network follows its closed form, in any damping regime. A pendulum swings by
    θ'' = −ω₀² sin θ, integrated (:func:`springnet.dynamics.pendulum_motion`), unless its
    swing is so small that the small-angle closed form is as exact over the duration
    (:func:`springnet.dynamics.small_angle_enough`); ``Trajectory.motion`` says which.
    ``duration`` defaults to five periods: a pendulum's exact period at its amplitude.
    Raises :class:`InputError` for a system without initial conditions.
    """
    import numpy as np

    from . import dynamics

    excitation = getattr(result.system, "excitation", None)
    if excitation is not None and excitation.frequency is not None:
        return _forced_motion(result, excitation, duration, points)
    if isinstance(result, ModalResult):
        return _several_motion(result, duration, points)
    system = result.system
    if isinstance(system, EnergySystem):
        return _energy_motion(result, duration, points)
    if result.motion is None:
        raise InputError(
            "no initial conditions to start the motion from: give 'initial: {x0: ..., v0: ...}'",
            file=system.file,
            line=system.line,
            field="initial",
        )
    if not isinstance(system, Pendulum):
        span = DEFAULT_PERIODS * result.oscillation.period if duration is None else duration
        t = np.linspace(0.0, span, points)
        x, v, a = sample(result.motion, t)
        motion = f"linear, closed form ({result.motion.regime})"
        return Trajectory(system.name, system.source, result.kind, t, x, v, a, motion, nodes=(system.mass_node,))
    omega, theta0, rate0 = result.oscillation.omega, result.motion.x0, result.motion.v0
    period = result.extra.get("period_at_amplitude", result.oscillation.period)
    span = DEFAULT_PERIODS * period if duration is None else duration
    t = np.linspace(0.0, span, points)
    if abs(theta0) == math.pi and rate0 == 0.0:
        motion = dynamics.MOTION_UPSIDE_DOWN
    elif dynamics.small_angle_enough(dynamics.pendulum_amplitude(omega, theta0, rate0), omega, span):
        x, v, a = sample(result.motion, t)
        return Trajectory(system.name, system.source, result.kind, t, x, v, a, dynamics.MOTION_SMALL_ANGLE)
    else:
        motion = dynamics.MOTION_NONLINEAR
    x, v, a = dynamics.pendulum_motion(omega, theta0, rate0, t)
    return Trajectory(system.name, system.source, result.kind, t, x, v, a, motion)


def _energy_motion(result: Result, duration: float | None, points: int) -> Trajectory:
    """An energy system's motion from ``initial:``, linearised about its equilibrium q₀:
    q = q₀ + the one-mass closed form of M·q̈ + C·q̇ + K·(q − q₀) = 0."""
    import numpy as np

    system = result.system
    where = {"file": system.file, "line": system.line, "field": "initial"}
    if not result.extra["stable"]:
        raise UnsolvableError(
            "the equilibrium is unstable: there is no oscillation about it to follow (the linearised motion grows "
            "without bound)",
            **where,
        )
    if result.motion is None:
        raise InputError("no initial conditions to start the motion from: give 'initial: {x0: ..., v0: ...}'", **where)
    span = DEFAULT_PERIODS * result.oscillation.period if duration is None else duration
    t = np.linspace(0.0, span, points)
    x, v, a = sample(result.motion, t)
    motion = f"linearised about the equilibrium, closed form ({result.motion.regime})"
    # The kind of a rotor's trajectory or a mass's, by the coordinate: its samples' units follow it.
    return Trajectory(
        system.name,
        system.source,
        system.family,
        t,
        x + result.extra["equilibrium"],
        v,
        a,
        motion,
        nodes=(system.coordinate,),
    )


# Forced vibration: the glue between a solved system and springnet.forced.

QUANTITIES = ("receptance", "mobility", "accelerance", "transmissibility")


def _with_steady_state(result: Result | ModalResult, frequency: float) -> Result | ModalResult:
    """``result`` with its steady state at the running frequency (``steady_state``)."""
    from dataclasses import replace

    state = steady_state(result, frequency)
    notes = result.notes
    if state.get("resonance"):
        notes = (
            *notes,
            Note(
                "undamped and driven at {0}, a natural frequency: no steady state, the amplitude grows without bound",
                ((frequency, "frequency"),),
            ),
        )
    for key in ("transmitted_force", "transmitted_torque", "amplification"):
        if key in state and not math.isfinite(state[key]):
            raise UnsolvableError(f"the steady state's {key.replace('_', ' ')} is beyond the floats")
    if isinstance(result, ModalResult):
        return replace(result, steady_state=state, notes=notes)
    return replace(result, extra={**result.extra, "steady_state": state}, notes=notes)


def forced_network(result: Result | ModalResult) -> Any:
    """The matrices of a solved system, as :mod:`springnet.forced` takes them (SI)."""
    import numpy as np

    from . import forced

    system = result.system
    one = isinstance(system, System) and bool(system.levers or system.spring_masses)
    if one or (isinstance(result, ModalResult) and result.condensation.constrained is not None):
        raise InputError(
            "forced vibration is not solved with levers or springs' own mass: the support forces are not "
            "those of one spring at the mass"
        )
    if isinstance(result, ModalResult):
        c = result.condensation
        K, masses = c.stiffness, np.array(c.masses)
        C = c.damping.toarray() if c.damping is not None else None
        extra = _model_damping(result)
        if extra is not None:
            C = extra if C is None else C + extra
        return forced.network(K, masses, C, c.ground)
    system = result.system
    if isinstance(system, Pendulum) or result.reduction is None:
        what = "an energy system" if isinstance(system, EnergySystem) else "a pendulum"
        raise InputError(f"{what} is not driven here: forced vibration is for spring networks")
    k, m = result.reduction.keq, system.mass
    damping = result.damping.c if result.damping is not None else 0.0
    return forced.network(np.array([[k]]), [m], np.array([[damping]]) if damping else None, [k], [damping])


def _model_damping(result: ModalResult) -> Any:
    """The damping matrix of a damping model (``damping:``), or ``None``: αM + βK (Rayleigh),
    or M Φ diag(2ζω) Φᵀ M from every mode (modal)."""
    import numpy as np

    from .modes import natural_modes

    model = _damping_model(result.system)
    c = result.condensation
    if "rayleigh" in model:
        alpha, beta = model["rayleigh"]
        return alpha * np.diag(c.masses) + beta * c.stiffness.toarray()
    if "modal_ratio" in model:
        n = len(c.nodes)
        if n > 1000:
            raise UnsolvableError("modal damping of more than 1000 masses is not built for a forced response")
        every = natural_modes(
            c.stiffness, np.array(c.masses), nodes=c.nodes, normalize="mass", rigid=c.rigid, ground=c.ground
        )
        M = np.array(c.masses)
        Phi = np.array([mode.shape for mode in every.modes]).T  # φᵀMφ = 1
        weights = np.array([2.0 * model["modal_ratio"] * mode.omega for mode in every.modes])
        MPhi = M[:, None] * Phi
        return (MPhi * weights) @ MPhi.T
    return None


def _drive_nodes(result: Result | ModalResult) -> tuple[tuple[str, ...], Any]:
    """(the mass nodes, the excitation) of a solved system."""
    if isinstance(result, ModalResult):
        return result.condensation.nodes, result.system.excitation
    system = result.system
    if not isinstance(system, System):
        what = "an energy system" if isinstance(system, EnergySystem) else "a pendulum"
        raise InputError(f"{what} is not driven here: forced vibration is for spring networks")
    return (system.mass_node,), system.excitation


def _support_displacement(excitation: Any, frequency: float) -> complex:
    """Y of the supports' motion y = Re(Y e^{iωt}) from what the file gives: the displacement,
    a velocity V (Y = V/iω) or an acceleration A (Y = −A/ω²); computed only as asked."""
    omega = 2.0 * math.pi * frequency
    if excitation.quantity == "velocity":
        Y = excitation.amplitude / (1j * omega)
    elif excitation.quantity == "acceleration":
        Y = complex(-excitation.amplitude / omega / omega)
    else:
        Y = complex(excitation.amplitude)
    if not (0.0 < abs(Y) < math.inf):
        over = "ω²" if excitation.quantity == "acceleration" else "ω"
        raise UnsolvableError(
            f"the supports' displacement, {excitation.quantity} / {over} at {frequency!r} Hz, "
            "is beyond the range of floating-point numbers"
        )
    return Y


def _unit_force(nodes: tuple[str, ...], excitation: Any) -> Any:
    """1 N at the node the excitation names (else at the first mass)."""
    import numpy as np

    F = np.zeros(len(nodes), dtype=complex)
    F[nodes.index(excitation.at) if excitation is not None and excitation.at in nodes else 0] = 1.0
    return F


def _driven(net: Any, nodes: tuple[str, ...], excitation: Any, frequency: float, *, unit: bool = False) -> Any:
    """(the steady state at ``frequency`` Hz under the system's drive, the supports' complex
    displacement Y, or ``None`` under a force). ``unit``: per unit of the drive (1 N at its
    node, 1 m of support motion), as a frequency response is; without an excitation, a unit
    force at the first mass. Raises :class:`springnet.forced.Resonance` at an undamped one."""
    import numpy as np

    from . import forced

    omega = 2.0 * math.pi * frequency
    if excitation is not None and excitation.kind == "base":
        Y = 1.0 + 0j if unit else _support_displacement(excitation, frequency)
        return forced.under_base_motion(net, omega, Y), Y
    F = np.zeros(len(nodes), dtype=complex)
    at = nodes.index(excitation.at) if excitation is not None and excitation.at in nodes else 0
    F[at] = 1.0 if unit or excitation is None else excitation.amplitude
    return forced.under_force(net, omega, F), None


def _derived(X: Any, omega: Any, quantity: str) -> Any:
    if quantity == "mobility":
        return 1j * omega * X
    if quantity == "accelerance":
        return -(omega * omega) * X
    return X


def steady_state(result: Result | ModalResult, frequency: float) -> dict[str, Any]:
    """The steady state at ``frequency`` (Hz) under the system's excitation: each mass
    node's amplitude and phase lag, the force passed to the supports (``transmitted_force``;
    a rotor's ``transmitted_torque``), the transmissibility
    and the isolation (1 − T); ``{"frequency", "resonance": true}`` for an undamped system
    driven at a natural frequency."""
    import numpy as np

    from . import forced

    nodes, excitation = _drive_nodes(result)
    assert excitation is not None
    net = forced_network(result)
    out: dict[str, Any] = {"frequency": frequency, "excitation": excitation.kind}
    try:
        steady, Y = _driven(net, nodes, excitation, frequency)
    except forced.Resonance:
        return {**out, "resonance": True}
    T = abs(steady.transmitted) / excitation.amplitude if Y is None else None
    X = steady.displacement
    out["amplitude"] = {n: float(abs(x)) for n, x in zip(nodes, X, strict=True)}
    drive = X if Y is None else X / Y  # the lag behind the force, or behind the supports' displacement
    out["phase"] = {n: float(-np.angle(x)) + 0.0 for n, x in zip(nodes, drive, strict=True)}
    out["transmitted_torque" if result.system.kind == "torsional" else "transmitted_force"] = abs(steady.transmitted)
    if T is not None:
        at = nodes.index(excitation.at or nodes[0])
        if len(nodes) == 1 and abs(X[at]) > 0:  # X·k/F, with no F/k past the floats on the way
            k = float(net.ground_stiffness.sum())
            out["amplification"] = quotient((float(abs(X[at])), k), (excitation.amplitude,))
        out["transmissibility"] = T
        out["isolation"] = 1.0 - T
    else:
        assert Y is not None
        out["transmissibility"] = {n: float(abs(x)) / abs(Y) for n, x in zip(nodes, X, strict=True)}
        out["isolation"] = {n: 1.0 - float(abs(x)) / abs(Y) for n, x in zip(nodes, X, strict=True)}
    return out


class _Peaks(Mapping[str, list[Any]]):
    """Each node's resonance peaks, found when first asked for (a CSV of the curve never
    asks: the search solves the system again about each peak)."""

    def __init__(self, nodes: tuple[str, ...], find: Callable[[str], list[Any]]) -> None:
        self._nodes, self._find = nodes, find
        self._found: dict[str, list[Any]] = {}

    def __getitem__(self, node: str) -> list[Any]:
        if node not in self._found:
            if node not in self._nodes:
                raise KeyError(node)
            self._found[node] = self._find(node)
        return self._found[node]

    def __iter__(self) -> Iterator[str]:
        return iter(self._nodes)

    def __len__(self) -> int:
        return len(self._nodes)

    def __reduce__(self) -> tuple[Any, ...]:  # pickled (to or from a worker) as the peaks found
        return (dict, (dict(self.items()),))


@dataclass(frozen=True)
class FrequencyResponse:
    """A system's complex response over a band: ``values[i, j]`` at ``frequency[i]`` (Hz)
    for ``nodes[j]``, per unit of the drive (see :func:`_driven`); each node's
    resonance peaks; and the frequencies left out as resonances of an undamped system."""

    name: str
    source: str
    quantity: str
    excitation: str
    nodes: tuple[str, ...]
    frequency: Any
    values: Any
    peaks: Mapping[str, list[Any]]
    skipped: tuple[float, ...] = ()
    beyond: tuple[float, ...] = ()  # frequencies whose response floats cannot hold: left out
    #: The output units (see :meth:`in_units`): the phase's factor from rad, and the unit of
    #: each converted key (the frequencies, the phase); the magnitudes stay SI.
    phase_scale: float = 1.0
    units: tuple[tuple[str, str], ...] = ()

    def in_units(self, units: Any) -> FrequencyResponse:
        """The same response with its frequencies (and the peaks', and the skipped ones) and
        its phase in ``units`` (an OutputUnits); ``self`` for plain SI."""
        from dataclasses import replace

        if units is None or units.plain:
            return self
        f, p = units.factor("frequency"), units.factor("angle")
        peaks = {node: [replace(k, frequency=k.frequency * f) for k in found] for node, found in self.peaks.items()}
        return replace(
            self,
            frequency=self.frequency * f,
            peaks=peaks,
            skipped=tuple(x * f for x in self.skipped),
            beyond=tuple(x * f for x in self.beyond),
            phase_scale=p,
            units=(("frequency", units.unit("frequency")), ("phase", units.unit("angle"))),
        )

    def to_dict(self) -> dict[str, Any]:
        import numpy as np

        response = {}
        for j, node in enumerate(self.nodes):
            column = self.values[:, j]
            response[node] = {
                "magnitude": np.abs(column),
                "phase": np.angle(column) * self.phase_scale if self.phase_scale != 1.0 else np.angle(column),
                "real": column.real.copy(),
                "imag": column.imag.copy(),
            }
        out: dict[str, Any] = {
            "name": self.name,
            "source": self.source,
            "quantity": self.quantity,
            "excitation": self.excitation,
            "nodes": list(self.nodes),
            "frequency": self.frequency,
            "response": response,
            "peaks": {
                node: [
                    {
                        "frequency": p.frequency,
                        "magnitude": p.magnitude,
                        "damping_ratio": p.damping_ratio,
                        "quality_factor": p.quality_factor,
                    }
                    for p in found
                ]
                for node, found in self.peaks.items()
            },
        }
        if self.skipped:
            out["resonances_skipped"] = list(self.skipped)
        if self.beyond:
            out["beyond_floats_skipped"] = list(self.beyond)
        if self.units:
            out["units"] = {**dict(self.units), "peaks.frequency": dict(self.units)["frequency"]}
        return out


#: Peaks are searched for on at most this many nodes of systems of at most this many masses:
#: on samples resolved about each pole and zero of the curve (some 70 each, in one batched
#: solve), so that every local maximum of |H| is found, then sharpened (golden section, and
#: bisection for the half-power points: some 200 solves a peak). Beyond, they are read from
#: the grid (each mode has points of its own), without a half-power ζ.
SHARPENED_NODES = 8
SHARPENED_SIZE = 50


def frequency_response(
    result: Result | ModalResult,
    low: float,
    high: float,
    points: int = 400,
    *,
    spacing: str = "log",
    quantity: str = "receptance",
    at: str | None = None,
) -> FrequencyResponse:
    """The response of ``result`` from ``low`` to ``high`` Hz: ``points`` frequencies (log or
    linear), with more about each natural frequency so that no peak falls between two."""
    import numpy as np

    from . import forced

    if quantity not in QUANTITIES:
        raise InputError(f"the quantity is one of {', '.join(QUANTITIES)}, got {quantity!r}")
    if not (0.0 < low < high < math.inf):
        raise InputError(f"the band must run from a positive frequency up to a higher one, got {low!r} to {high!r}")
    nodes, excitation = _drive_nodes(result)
    net = forced_network(result)
    if isinstance(result, ModalResult):
        natural = [m.omega for m in result.modes.modes if m.omega > 0]
        ratios = [m.damping_ratio for m in result.modes.modes if m.omega > 0]
    else:
        natural = [result.oscillation.omega]
        ratios = [result.damping.ratio if result.damping is not None else None]
    grid = forced.refined(forced.band(2 * math.pi * low, 2 * math.pi * high, points, spacing), natural, ratios)
    undamped = all(not z for z in ratios)
    if undamped:  # no steady state at the natural frequencies themselves
        skipped_at = [w / (2 * math.pi) for w in natural if 2 * math.pi * low <= w <= 2 * math.pi * high]
    else:
        skipped_at = []
    base = excitation is not None and excitation.kind == "base"

    unit = None if base else _unit_force(nodes, excitation)

    def at_omega(w: float) -> Any:
        if quantity == "transmissibility":
            steady, _ = _driven(net, nodes, excitation, w / (2.0 * math.pi), unit=True)
            return steady.displacement if base else np.array([steady.transmitted])
        # X alone, per unit of the drive (as _driven gives it, without the supports' force).
        drive = net.ground_stiffness + 1j * w * net.ground_damping if unit is None else unit
        return _derived(forced.displacement(net, w, drive), w, quantity)

    shown = ("supports",) if quantity == "transmissibility" and not base else nodes
    if at is not None:
        if at not in shown:
            if shown == ("supports",):
                raise InputError(f"--at {at}: a force's transmissibility is of the supports' force alone")
            raise InputError(f"--at {at}: not a mass node of {result.name} ({', '.join(shown[:6])})")
        pick = [shown.index(at)]
    else:
        pick = list(range(len(shown)))
    taken = slice(None) if len(pick) == len(shown) else np.array(pick)  # indexing by a list converts it each time
    kept: list[float] = []
    rows: list[Any] = []
    skipped: list[float] = list(skipped_at)
    beyond: list[float] = []
    for w in grid:
        try:
            rows.append(at_omega(float(w))[taken])
            kept.append(w)
        except forced.Resonance:
            skipped.append(float(w) / (2 * math.pi))
        except UnsolvableError:  # ω²m or the response past the floats there: left out, and said
            beyond.append(float(w) / (2 * math.pi))
    if beyond and not kept:
        raise UnsolvableError(
            f"the response is beyond the range of floating-point numbers at every frequency of the band "
            f"({low!r} to {high!r} Hz)"
        )
    omegas = np.array(kept)
    values = np.array(rows) if rows else np.zeros((0, len(pick)), dtype=complex)
    if values.size and not np.all(np.isfinite(values)):
        raise UnsolvableError("the response is beyond the range of floating-point numbers in this band")
    chosen = tuple(shown[j] for j in pick)
    sharpened = len(chosen) <= SHARPENED_NODES and net.size <= SHARPENED_SIZE

    def magnitude(w: float, index: int) -> float:
        try:
            return float(abs(at_omega(w)[index]))
        except forced.Resonance:
            return math.inf
        except UnsolvableError:
            return 0.0

    def rounding(w: float) -> float:
        """What the solve's rounding leaves of the response at ``w``: 10⁻¹³ of the largest
        motion (or, of the supports' force, of the largest spring or damper force to them)."""
        try:
            steady, _ = _driven(net, nodes, excitation, w / (2.0 * math.pi), unit=True)
        except UnsolvableError:
            return 0.0
        X = np.abs(steady.displacement)
        if quantity == "transmissibility" and not base:
            return 1e-13 * float(np.sum(np.abs(net.ground_stiffness + 1j * w * net.ground_damping) * X))
        return 1e-13 * float(np.max(np.abs(_derived(X, w, quantity))))

    searched: list[tuple[Any, Any]] = []

    def samples() -> tuple[Any, Any]:
        """The band's samples with, for a damped system, those of a search resolved about
        each pole (:func:`springnet.forced.resolved`), so that no peak lies between two."""
        if not searched:
            if undamped or len(omegas) < 2:  # |H| is unbounded at each pole: the grid has points by them
                searched.append((omegas, values))
            else:
                F = _unit_force(nodes, excitation)
                drive = (net.ground_stiffness, net.ground_damping) if base else (F.real, 0.0)
                singular = [forced.poles(net)]
                for j in pick:  # and where each curve dips (its zeros): it may turn about them too
                    output = np.zeros(net.size)
                    if shown == ("supports",):
                        output, rate = net.ground_stiffness, net.ground_damping
                    else:
                        output[j], rate = 1.0, 0.0
                    singular.append(forced.zeros(net, drive[0], output, drive[1], rate))
                fine = forced.resolved(float(grid[0]), float(grid[-1]), np.concatenate(singular))  # all the band
                X, transmitted, ok = forced.sweep(net, fine, None if base else F)
                if quantity == "transmissibility":
                    more = X if base else transmitted[:, None]
                else:
                    more = _derived(X, fine[:, None], quantity)
                w = np.concatenate([omegas, fine[ok]])
                v = np.concatenate([values, more[ok][:, pick]])
                order = np.argsort(w, kind="stable")  # the band's own samples first where both have one
                w, v = w[order], v[order]
                apart = np.concatenate([[True], np.diff(w) > 1e-12 * w[1:]])  # not two a rounding apart
                searched.append((w[apart], v[apart]))
        return searched[0]

    def find(node: str) -> list[Any]:
        column = chosen.index(node)
        if len(omegas) < 3:
            return []
        if sharpened:
            w, v = samples()
            peaks = forced.peaks(w, np.abs(v[:, column]), lambda x: magnitude(x, pick[column]), rounding)
        else:
            peaks = forced.peaks(omegas, np.abs(values[:, column]))
        if undamped:  # a peak of an undamped system is a resonance: no width, no ζ to measure
            peaks = [forced.Peak(p.frequency, p.magnitude, None, None) for p in peaks]
        return peaks

    return FrequencyResponse(
        name=result.name,
        source=result.source,
        quantity=quantity,
        excitation="base" if base else "force",
        nodes=chosen,
        frequency=omegas / (2 * math.pi),
        values=values,
        peaks=_Peaks(chosen, find),
        skipped=tuple(sorted(set(skipped))),
        beyond=tuple(beyond),
    )
