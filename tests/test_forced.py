"""Forced vibration's core (springnet.forced), against the textbook's closed forms and a
complex solve written here."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from springnet import forced
from springnet.condense import condense
from springnet.errors import UnsolvableError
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


# --- the band solve, the sweep, and the search for peaks --------------------------------


def _matrices(net: forced.Network) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    K = net.stiffness.toarray() if hasattr(net.stiffness, "toarray") else np.asarray(net.stiffness)
    C = net.damping.toarray() if hasattr(net.damping, "toarray") else np.asarray(net.damping)
    return K, np.diag(net.masses), C


@st.composite
def narrow(draw: st.DrawFn) -> forced.Network:
    """A damped network whose springs and dampers join masses at most 3 apart in some
    order, shuffled: a chain with short cuts (its band, once renumbered, is narrow)."""
    import scipy.sparse as sp

    n = draw(st.integers(1, 40))
    K, C = np.zeros((n, n)), np.zeros((n, n))

    def join(M: np.ndarray, a: int | None, b: int, value: float) -> None:
        M[b, b] += value
        if a is not None:
            M[a, a] += value
            M[a, b] -= value
            M[b, a] -= value

    join(K, None, 0, draw(st.floats(10, 1e4)))
    for i in range(1, n):
        join(K, i - 1, i, draw(st.floats(10, 1e4)))
    for a, gap, k in draw(
        st.lists(st.tuples(st.integers(0, n - 1), st.integers(1, 3), st.floats(10, 1e4)), max_size=6)
    ):
        if a + gap < n:
            join(K, a, a + gap, k)
    for a, gap, c in draw(
        st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, 3), st.floats(0.1, 50.0)), min_size=1, max_size=5)
    ):
        if gap == 0:  # to the ground
            join(C, None, a, c)
        elif a + gap < n:
            join(C, a, a + gap, c)
    order = np.array(draw(st.permutations(list(range(n)))))
    K, C = K[np.ix_(order, order)], C[np.ix_(order, order)]
    masses = [draw(st.floats(0.5, 50.0)) for _ in range(n)]
    return forced.network(sp.csr_matrix(K), masses, sp.csr_matrix(C))


@settings(max_examples=80, deadline=None)
@given(narrow(), st.floats(0.1, 300.0), st.integers(0, 39), st.booleans())
def test_the_band_solve_is_the_dense_one(net: forced.Network, omega: float, at: int, base: bool) -> None:
    """Banded LU (zgbsv, or zgtsv for a chain) and sparse LU give the dense solve's numbers,
    to 10⁻¹² of the largest times Z's condition number (three backward-stable solves)."""
    assert forced._band(net) is not None
    K, M, C = _matrices(net)
    Z = K - omega**2 * M + 1j * omega * C
    kappa = np.linalg.cond(Z)
    F = np.zeros(net.size, dtype=complex)
    F[at % net.size] = 2.5
    for how in ("banded", "sparse"):
        if base:
            got, plain = (
                forced.under_base_motion(net, omega, 1.0, how),
                forced.under_base_motion(net, omega, 1.0, "dense"),
            )
        else:
            got, plain = forced.under_force(net, omega, F, how), forced.under_force(net, omega, F, "dense")
        scale = np.abs(plain.displacement).max()
        assert np.abs(got.displacement - plain.displacement).max() <= 1e-12 * kappa * scale
    # And the dense solve is the one written here.
    rhs = (K.sum(axis=1) + 1j * omega * C.sum(axis=1)) if base else F
    expected = np.linalg.solve(Z, rhs)
    assert np.abs(plain.displacement - expected).max() <= 1e-12 * kappa * np.abs(expected).max()


def _chain(n: int, dampers: tuple[tuple[int, float], ...] = ((0, 5.0),)) -> forced.Network:
    """The benchmark's chain: ground – m1 – … – mn, k = 1000 + i % 89, m = 1 + (i % 5)/4."""
    import scipy.sparse as sp

    k = 1000.0 + np.arange(n) % 89
    main = k.copy()
    main[:-1] += k[1:]
    K = sp.diags([main, -k[1:], -k[1:]], [0, -1, 1], format="csr")
    C = sp.lil_matrix((n, n))
    for i, c in dampers:
        C[i, i] += c
    return forced.network(K, 1.0 + (np.arange(n) % 5) * 0.25, C.tocsr())


def test_a_long_chain_is_solved_as_a_tridiagonal_band() -> None:
    net = _chain(1000)
    assert forced.method(net) == "banded"
    band = forced._band(net)
    assert band is not None and (band.kl, band.ku) == (1, 1)
    F = np.zeros(1000, dtype=complex)
    F[0] = 1.0
    K, M, C = _matrices(net)
    for omega in (0.5, 20.0, 63.0, 100.0):
        Z = K - omega**2 * M + 1j * omega * C
        banded = forced.under_force(net, omega, F, "banded").displacement
        sparse = forced.under_force(net, omega, F, "sparse").displacement
        # Each solves Z x = F to the rounding (a backward error of 10⁻¹⁵), and they agree.
        for x in (banded, sparse):
            assert np.abs(Z @ x - F).max() <= 1e-13 * np.abs(Z).sum(axis=1).max() * np.abs(x).max()
        assert np.abs(banded - sparse).max() <= 1e-11 * np.abs(sparse).max()


def test_a_ladder_is_a_wider_band_and_a_star_is_no_band() -> None:
    import scipy.sparse as sp

    rungs = 110  # two rails of 110 masses, each rung a spring: a band of 2 once renumbered
    n = 2 * rungs
    K = sp.lil_matrix((n, n))

    def join(a: int | None, b: int, k: float) -> None:
        K[b, b] += k
        if a is not None:
            K[a, a] += k
            K[a, b] -= k
            K[b, a] -= k

    join(None, 0, 2000.0)
    join(None, rungs, 1500.0)
    for i in range(rungs):
        join(i, rungs + i, 300.0 + i)
        if i:
            join(i - 1, i, 1000.0 + i)
            join(rungs + i - 1, rungs + i, 900.0 + i)
    C = sp.diags(np.linspace(0.1, 2.0, n)).tocsr()
    net = forced.network(K.tocsr(), np.linspace(1.0, 3.0, n), C)
    band = forced._band(net)
    assert forced.method(net) == "banded" and band is not None and 1 < band.kl <= forced.BAND_MAX
    F = np.zeros(n, dtype=complex)
    F[-1] = 1.0
    for omega in (3.0, 30.0):
        got = forced.under_force(net, omega, F).displacement
        plain = forced.under_force(net, omega, F, "dense").displacement
        assert np.abs(got - plain).max() <= 1e-10 * np.abs(plain).max()
    star = sp.lil_matrix((201, 201))
    for i in range(1, 201):
        star[0, 0] += 100.0
        star[i, i] += 200.0
        star[0, i] = star[i, 0] = -100.0
    assert forced.method(forced.network(star.tocsr(), np.ones(201))) == "sparse"


def test_the_band_solve_says_resonance_and_overflow() -> None:
    undamped = forced.network(np.array([[4.0]]), [1.0])
    with pytest.raises(forced.Resonance, match="at resonance"):
        forced.under_force(undamped, 2.0, [1.0], "banded")
    with pytest.raises(UnsolvableError, match="beyond the range of floating-point numbers"):
        forced.under_force(single(1.0, 1.0, 0.1), 1e300, [1.0], "banded")


@settings(max_examples=40, deadline=None)
@given(networks(), st.lists(st.floats(0.1, 200.0), min_size=1, max_size=30), st.booleans())
def test_the_sweep_is_each_frequency_solved_alone(text: str, omegas: list[float], base: bool) -> None:
    (system,) = load(text, "f.yaml")
    assert isinstance(system, MultiMass)
    c = condense(system)
    net = forced.network(c.stiffness, c.masses, c.damping)
    F = np.zeros(len(c.nodes), dtype=complex)
    F[0] = 1.0
    X, transmitted, ok = forced.sweep(net, omegas, None if base else F)
    assert ok.all()
    for i, w in enumerate(omegas):
        alone = forced.under_base_motion(net, w) if base else forced.under_force(net, w, F)
        scale = np.abs(alone.displacement).max()
        assert np.abs(X[i] - alone.displacement).max() <= 1e-9 * scale
        assert transmitted[i] == pytest.approx(alone.transmitted, rel=1e-8, abs=1e-9 * abs(alone.transmitted) + 1e-300)


def test_the_sweep_leaves_out_a_resonance() -> None:
    X, transmitted, ok = forced.sweep(forced.network(np.array([[4.0]]), [1.0]), [1.0, 2.0, 3.0], [1.0])
    assert ok.tolist() == [True, False, True] and X[1, 0] == 0 and transmitted[1] == 0
    assert X[0, 0] == pytest.approx(1 / 3) and X[2, 0] == pytest.approx(-1 / 5)


@pytest.mark.parametrize("zeta", [0.0, 0.01, 0.3, 2.0])
def test_the_poles_of_one_mass(zeta: float) -> None:
    k, m = 400.0, 4.0
    wn = math.sqrt(k / m)
    poles = sorted(forced.poles(single(k, m, 2 * zeta * math.sqrt(k * m))), key=lambda p: (p.real, p.imag))
    if zeta < 1:
        d = wn * math.sqrt(1 - zeta * zeta)
        expected = [complex(-d, zeta * wn), complex(d, zeta * wn)]
    else:  # overdamped: on the imaginary axis, ω = i ωₙ(ζ ∓ √(ζ² − 1))
        s = math.sqrt(zeta * zeta - 1)
        expected = sorted([complex(0, wn * (zeta - s)), complex(0, wn * (zeta + s))], key=lambda p: (p.real, p.imag))
    assert len(poles) == 2
    for got, want in zip(poles, expected, strict=True):
        assert abs(got - want) <= 1e-9 * wn


def test_the_zeros_of_two_masses() -> None:
    """Pushed at m1, m1 stands still where m2 on its spring and damper (m1 held) resonates,
    m2·ω² − i c₂ ω − k₂ = 0; m2 follows m1 through k₂ + iωc₂, zero only at ω = i k₂/c₂."""
    k1, k2, c1, c2, m1, m2 = 3000.0, 1200.0, 4.0, 7.0, 2.0, 3.0
    net = forced.network(np.array([[k1 + k2, -k2], [-k2, k2]]), [m1, m2], np.array([[c1 + c2, -c2], [-c2, c2]]))
    root = math.sqrt(4 * m2 * k2 - c2 * c2)
    own = sorted(forced.zeros(net, [1.0, 0.0], [1.0, 0.0]), key=lambda z: z.real)
    assert len(own) == 2
    for got, want in zip(own, [complex(-root, c2) / (2 * m2), complex(root, c2) / (2 * m2)], strict=True):
        assert abs(got - want) <= 1e-9 * abs(want)
    (across,) = forced.zeros(net, [1.0, 0.0], [0.0, 1.0])
    assert abs(across - 1j * k2 / c2) <= 1e-9 * k2 / c2
    # The force on the supports, (k₁ + iωc₁)·X₁: zero where X₁ is, and at ω = i k₁/c₁.
    onto = sorted(forced.zeros(net, [1.0, 0.0], [k1, 0.0], output_rate=[c1, 0.0]), key=lambda z: (z.real, z.imag))
    want = sorted(
        [complex(-root, c2) / (2 * m2), complex(root, c2) / (2 * m2), 1j * k1 / c1], key=lambda z: (z.real, z.imag)
    )
    assert len(onto) == 3
    for got, w in zip(onto, want, strict=True):
        assert abs(got - w) <= 1e-9 * abs(w)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(st.floats(1e-2, 1e3), st.floats(1e-6, 2.0)), max_size=8),
    st.floats(1e-3, 10.0),
    st.floats(1.5, 1e4),
    st.sampled_from([0.1, 0.25, 0.5]),
)
@example(poles=[(523.078125, 1e-06)], low=8.0, span=66.0, r=0.1)
def test_the_search_steps_by_a_share_of_the_distance_to_the_nearest_pole(
    poles: list[tuple[float, float]], low: float, span: float, r: float
) -> None:
    high = low * span
    singular = np.array([complex(x, zeta * x) for x, zeta in poles], dtype=complex)
    grid = forced.resolved(low, high, singular, r)
    assert grid[0] == low and grid[-1] == high and np.all(np.diff(grid) > 0)
    a = grid[:-1]
    distance = np.min(np.abs(a[:, None] - np.concatenate([singular, [0.0]])[None, :]), axis=1)
    # The grid is floats: x ± y·u is rounded to x's ulp, which for a pole 10⁻⁶ from the
    # axis is 10⁻⁹ of the step (hypothesis found x = 523.078125, ζ = 1e-6, r = 0.1).
    assert np.all(np.diff(grid) <= r * distance * (1 + 1e-9) + 2 * np.spacing(grid[1:]))


@settings(max_examples=30, deadline=None)
@given(
    networks(),
    st.data(),
    st.sampled_from(["receptance", "mobility", "accelerance", "transmissibility"]),
    st.booleans(),
    st.integers(3, 60),
)
def test_every_peak_of_the_curve_is_found_and_no_other(
    text: str, data: st.DataObject, quantity: str, base: bool, points: int
) -> None:
    """On random damped networks, each local maximum of |H| that a dense sampling finds
    (tests/frf_oracle.py) is a peak that frf reports, and each peak it reports is one."""
    from frf_oracle import dense_maxima, least_damping, unmatched

    from springnet.pipeline import frequency_response, solve_text

    (system,) = load(text, "f.yaml")
    assert isinstance(system, MultiMass)
    c = condense(system)
    assume(c.damping is not None)  # damped: an undamped system's peaks are its resonances, unbounded
    K, C = c.stiffness.toarray(), c.damping.toarray()
    nodes = list(c.nodes)
    drive = data.draw(st.sampled_from(nodes))
    output = data.draw(st.sampled_from(nodes))
    text += (
        "excitation: {base: {displacement: 1}, frequency: 1}\n"
        if base
        else f"excitation: {{force: {{amplitude: 1, at: {drive}}}, frequency: 1}}\n"
    )
    natural = np.sqrt(np.linalg.eigvalsh(K / np.sqrt(np.outer(c.masses, c.masses)))) / (2 * math.pi)
    low = natural[0] * 10 ** data.draw(st.floats(-1.3, 0.0))
    high = natural[-1] * 10 ** data.draw(st.floats(0.0, 0.5))
    assume(least_damping(K, np.array(c.masses), C, low, high) > 1e-9)  # each mode in the band damped
    (result,) = solve_text(text, "f.yaml")
    supports = quantity == "transmissibility" and not base
    at = "supports" if supports else output
    response = frequency_response(result, low, high, points, quantity=quantity, at=at)
    found = [p.frequency for p in response.peaks[at]]
    maxima = dense_maxima(
        K,
        np.array(c.masses),
        C,
        low,
        high,
        None if supports else nodes.index(output),
        None if base else nodes.index(drive),
        quantity,
    )
    # One within 10⁻⁸ of an end of the band is the end's more than the curve's: not asked for.
    inside = [f for f in found if low * (1 + 1e-8) < f < high * (1 - 1e-8)]
    maxima = [m for m in maxima if low * (1 + 1e-8) < m.frequency < high * (1 - 1e-8)]
    missed, spurious = unmatched(inside, maxima)
    assert not missed and not spurious, (missed, spurious, found)
