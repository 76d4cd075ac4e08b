"""Forced vibration's core (springnet.forced), against the textbook's closed forms and a
complex solve written here."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from springnet import forced
from springnet.condense import condense
from springnet.loader import load
from springnet.model import MultiMass


def single(k: float, m: float, c: float) -> forced.Network:
    return forced.network(np.array([[k]]), [m], np.array([[c]]) if c else None)


def textbook(r: float, zeta: float) -> tuple[float, float, float]:
    """X·k/F, the phase lag, and T, as a first course writes them."""
    d = math.sqrt((1 - r * r) ** 2 + (2 * zeta * r) ** 2)
    return 1 / d, math.atan2(2 * zeta * r, 1 - r * r), math.sqrt(1 + (2 * zeta * r) ** 2) / d


@settings(max_examples=300, deadline=None)
@given(
    st.floats(1e-2, 1e7),
    st.floats(1e-3, 1e4),
    st.floats(0.0, 2.0),
    st.floats(0.01, 20.0).filter(lambda r: abs(r - 1) > 1e-6),
)
def test_one_mass_is_the_closed_form(k: float, m: float, zeta: float, r: float) -> None:
    c = 2 * zeta * math.sqrt(k * m)
    omega = r * math.sqrt(k / m)
    amplification, lag, T = textbook(r, zeta)
    net = single(k, m, c)
    pushed = forced.under_force(net, omega, [1.0])
    (X,) = pushed.displacement
    assert abs(X) * k == pytest.approx(amplification, rel=1e-9)
    assert -np.angle(X) % (2 * math.pi) == pytest.approx(lag, rel=1e-9, abs=1e-12)
    assert abs(pushed.transmitted) == pytest.approx(T, rel=1e-9)  # of a 1 N force
    shaken = forced.under_base_motion(net, omega, 1.0)
    assert abs(shaken.displacement[0]) == pytest.approx(T, rel=1e-9)  # of a 1 m motion
    assert forced.one_mass(k, m, c, omega) == pytest.approx(exact_one_mass(k, m, c, omega), rel=1e-13, abs=1e-15)


def exact_one_mass(k: float, m: float, c: float, omega: float) -> tuple[float, float, float]:
    """The closed forms at 50 digits from the floats k, m, c, ω themselves (r rounded once
    would already be 1e-16 off, which 1/(1 − r²) magnifies to 1e-11 at r = 0.99999)."""
    import mpmath

    with mpmath.workdps(50):
        K, M, C, W = (mpmath.mpf(v) for v in (k, m, c, omega))
        Z = mpmath.mpc(K - M * W**2, C * W)
        return (
            float(K / abs(Z)),
            float(mpmath.atan2(C * W, K - M * W**2)),
            float(abs(mpmath.mpc(K, C * W)) / abs(Z)),
        )


@settings(max_examples=200, deadline=None)
@given(st.floats(1e-3, 1e7), st.floats(1e-3, 1e4), st.floats(-1e-6, 1e-6))
def test_one_mass_near_resonance_keeps_its_digits(k: float, m: float, detune: float) -> None:
    """Undamped, at r = 1 + ε: 1/|1 − r²| to 1e-13 however small ε, against 50 digits; a
    resonance said exactly where k − mω² is 0."""
    from fractions import Fraction

    omega = math.sqrt(k / m) * (1 + detune)
    if Fraction(k) == Fraction(m) * Fraction(omega) ** 2:
        with pytest.raises(forced.Resonance):
            forced.one_mass(k, m, 0.0, omega)
        return
    got = forced.one_mass(k, m, 0.0, omega)
    assert got[0] == pytest.approx(exact_one_mass(k, m, 0.0, omega)[0], rel=1e-13)
    assert got[2] == pytest.approx(exact_one_mass(k, m, 0.0, omega)[2], rel=1e-13)


def test_an_isolator_on_25_mm_of_static_deflection() -> None:
    """δ = 25 mm gives fₙ = √(g/δ)/2π = 3.15 Hz; at 1500 rpm with ζ = 0.05, T = 0.0206: 97.9%."""
    g, delta, m = 9.80665, 0.025, 100.0
    k = m * g / delta
    assert math.sqrt(k / m) / (2 * math.pi) == pytest.approx(3.15, abs=0.005)
    c = 2 * 0.05 * math.sqrt(k * m)
    T = abs(forced.under_force(single(k, m, c), 1500 / 60 * 2 * math.pi, [1.0]).transmitted)
    assert T == pytest.approx(0.0206, abs=5e-5)
    assert 1 - T == pytest.approx(0.979, abs=5e-4)


def test_undamped_at_resonance_is_said_not_written_as_a_number() -> None:
    with pytest.raises(forced.Resonance, match="at resonance"):
        forced.under_force(single(400.0, 1.0, 0.0), 20.0, [1.0])


@st.composite
def networks(draw: st.DrawFn) -> str:
    n = draw(st.integers(2, 6))
    masses = {f"m{i}": draw(st.floats(0.5, 50.0)) for i in range(n)}
    names = [*masses, "x", "ground"]
    springs = [("ground", "m0", draw(st.floats(10, 1e4)))]
    springs += [(f"m{i - 1}", f"m{i}", draw(st.floats(10, 1e4))) for i in range(1, n)]
    springs += [
        (a, b, k)
        for a, b, k in draw(
            st.lists(st.tuples(st.sampled_from(names), st.sampled_from(names), st.floats(10, 1e4)), max_size=6)
        )
        if a != b
    ]
    dampers = [
        (a, b, c)
        for a, b, c in draw(
            st.lists(
                st.tuples(
                    st.sampled_from([*masses, "ground"]), st.sampled_from([*masses, "ground"]), st.floats(0.1, 50.0)
                ),
                min_size=1,
                max_size=4,
            )
        )
        if a != b
    ]
    lines = ["masses: {" + ", ".join(f"{k}: {v!r}" for k, v in masses.items()) + "}", "springs:"]
    lines += [f"  - [{a}, {b}, {k!r}]" for a, b, k in springs]
    if dampers:
        lines.append("dampers:")
        lines += [f"  - [{a}, {b}, {c!r}]" for a, b, c in dampers]
    return "\n".join(lines) + "\n"


@settings(max_examples=80, deadline=None)
@given(networks(), st.floats(0.1, 200.0))
def test_several_masses_match_a_complex_solve_written_here(text: str, omega: float) -> None:
    (system,) = load(text, "f.yaml")
    assert isinstance(system, MultiMass)
    c = condense(system)
    K = c.stiffness.toarray()
    C = c.damping.toarray() if c.damping is not None else np.zeros_like(K)
    M = np.diag(c.masses)
    F = np.zeros(len(c.nodes), dtype=complex)
    F[-1] = 3.0
    Z = K - omega**2 * M + 1j * omega * C
    expected = np.linalg.solve(Z, F)
    net = forced.network(c.stiffness, c.masses, c.damping)
    got = forced.under_force(net, omega, F)
    assert np.allclose(got.displacement, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
    # What the supports take: the forces of the springs and dampers to them.
    kg, cg = K.sum(axis=1), C.sum(axis=1)
    assert got.transmitted == pytest.approx(complex(np.sum((kg + 1j * omega * cg) * expected)), rel=1e-8)


def test_the_sparse_path_is_the_dense_one() -> None:
    n = forced.DENSE_MAX + 50
    names = [f"m{i}" for i in range(n)]
    springs = "".join(f"  - [{'ground' if i == 0 else names[i - 1]}, {names[i]}, {1000.0 + i}]\n" for i in range(n))
    text = "masses: {" + ", ".join(f"{x}: 1.5" for x in names) + "}\nsprings:\n" + springs
    text += f"dampers: [[ground, m0, 3.0], [{names[-1]}, ground, 2.0]]\n"
    (system,) = load(text, "c.yaml")
    assert isinstance(system, MultiMass)
    c = condense(system)
    F = np.zeros(n, dtype=complex)
    F[n // 2] = 1.0
    Z = c.stiffness.toarray() - 4.0 * np.diag(c.masses) + 2j * c.damping.toarray()
    got = forced.under_force(forced.network(c.stiffness, c.masses, c.damping), 2.0, F).displacement
    assert np.allclose(got, np.linalg.solve(Z, F), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("zeta", [0.005, 0.01, 0.02, 0.05])
def test_half_power_points_give_the_damping_of_a_light_system(zeta: float) -> None:
    k, m = 1.0e4, 2.0
    wn = math.sqrt(k / m)
    net = single(k, m, 2 * zeta * math.sqrt(k * m))

    def magnitude(w: float) -> float:
        return abs(forced.under_force(net, w, [1.0]).displacement[0])

    grid = forced.refined(forced.band(0.1 * wn, 10 * wn, 200), [wn], [zeta])
    (peak,) = forced.peaks(grid, [magnitude(w) for w in grid], magnitude)
    assert peak.damping_ratio == pytest.approx(zeta, rel=0.01)
    # Where a smooth maximum is, is known to about √eps of it (the top is flat): 1e-7.
    assert peak.frequency == pytest.approx(wn * math.sqrt(1 - 2 * zeta**2) / (2 * math.pi), rel=1e-7)
    assert peak.magnitude * k == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=1e-9)
    assert peak.quality_factor == pytest.approx(1 / (2 * peak.damping_ratio))


def test_refinement_puts_points_on_a_sharp_peak_a_coarse_grid_misses() -> None:
    wn, zeta = 123.456, 1e-4
    coarse = forced.band(1.0, 1000.0, 20)
    fine = forced.refined(coarse, [wn], [zeta])
    assert wn in fine and np.all(np.diff(fine) > 0)
    assert fine[0] == coarse[0] and fine[-1] == coarse[-1]
