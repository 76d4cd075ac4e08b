"""springnet.modes against oracles of its own: closed forms, numpy/mpmath eigenvalues, solve_ivp."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import springnet.modes as modes_module
from springnet.errors import UnsolvableError
from springnet.modes import STATE_SPACE_MAX, free_response, natural_modes, rayleigh_coefficients


def names(n: int) -> list[str]:
    return [f"m{i}" for i in range(n)]


def count_calls(monkeypatch: pytest.MonkeyPatch, name: str) -> list[int]:
    """Counts the calls of one of the module's solvers: which path was taken."""
    calls: list[int] = []
    inner = getattr(modes_module, name)

    def spy(*args: object, **kwargs: object) -> object:
        calls.append(1)
        return inner(*args, **kwargs)

    monkeypatch.setattr(modes_module, name, spy)
    return calls


def chain(n: int, k: float = 1.0) -> sp.csr_matrix:
    """Ground–1–2–…–n, n equal springs k."""
    main = np.full(n, 2.0 * k)
    main[-1] = k
    off = np.full(n - 1, -k)
    return sp.csr_matrix(sp.diags([main, off, off], [0, 1, -1]))


def chain_omegas(n: int, k: float, m: float, count: int) -> np.ndarray:
    r = np.arange(1, count + 1)
    return 2.0 * math.sqrt(k / m) * np.sin((2 * r - 1) * np.pi / (2 * (2 * n + 1)))


def assemble(n: int, springs: list[tuple[int, int, float]], ground: list[tuple[int, float]]) -> np.ndarray:
    K = np.zeros((n, n))
    for a, b, k in springs:
        K[a, a] += k
        K[b, b] += k
        K[a, b] -= k
        K[b, a] -= k
    for a, k in ground:
        K[a, a] += k
    return K


def free_parts(n: int, springs: list[tuple[int, int, float]], ground: list[tuple[int, float]]) -> int:
    """The parts with no spring path to a support, by union-find."""
    parent = list(range(n))

    def find(x: int) -> int:
        while parent[x] != x:
            x = parent[x]
        return x

    for a, b, _ in springs:
        parent[find(a)] = find(b)
    grounded = {find(a) for a, _ in ground}
    return len({find(i) for i in range(n)} - grounded)


def oracle_omega2(K: np.ndarray, m: np.ndarray) -> np.ndarray:
    d = 1.0 / np.sqrt(m)
    return np.linalg.eigvalsh(d[:, None] * K * d[None, :])


def mp_omegas(
    n: int, springs: list[tuple[int, int, float]], ground: list[tuple[int, float]], m: np.ndarray
) -> np.ndarray:
    """ω from the springs themselves, in 50-digit arithmetic."""
    with mpmath.workdps(50):
        K = mpmath.matrix(n, n)
        for a, b, k in springs:
            k = mpmath.mpf(k)
            K[a, a] += k
            K[b, b] += k
            K[a, b] -= k
            K[b, a] -= k
        for a, k in ground:
            K[a, a] += mpmath.mpf(k)
        A = mpmath.matrix(n, n)
        for i in range(n):
            for j in range(n):
                A[i, j] = K[i, j] / mpmath.sqrt(mpmath.mpf(m[i]) * mpmath.mpf(m[j]))
        lam = mpmath.eigsy(A, eigvals_only=True)
        return np.array(sorted(float(mpmath.sqrt(max(x, 0))) for x in lam))


# ------------------------------------------------------------------------------------------------
# Frequencies


@pytest.mark.parametrize("n", [1, 2, 3, 7, 60, 300])
def test_fixed_free_chain_dense(n: int) -> None:
    k, m = 350.0, 2.5
    found = natural_modes(chain(n, k), np.full(n, m), nodes=names(n), method="dense")
    assert found.complete and len(found.modes) == n
    np.testing.assert_allclose(found.omegas, chain_omegas(n, k, m, n), rtol=1e-9, atol=0)
    assert [md.index for md in found.modes] == list(range(1, n + 1))


@pytest.mark.parametrize("method", ["sparse", "auto", "dense"])  # dense: λ_min/λ_max ≈ 1.5e-7, refined
def test_fixed_free_chain_2000(method: str, monkeypatch: pytest.MonkeyPatch) -> None:
    n, k, m = 2000, 1e4, 0.1
    dense = count_calls(monkeypatch, "_dense_modes")
    found = natural_modes(chain(n, k), np.full(n, m), nodes=names(n), count=10, method=method)
    assert bool(dense) == (method == "dense")
    assert not found.complete and len(found.modes) == 10
    np.testing.assert_allclose(found.omegas, chain_omegas(n, k, m, 10), rtol=1e-9, atol=0)


def test_large_system_default_count() -> None:
    n = 1500
    found = natural_modes(chain(n), np.ones(n), nodes=names(n))
    assert len(found.modes) == 10 and not found.complete


@st.composite
def networks(draw: st.DrawFn, low: float = 1e-2, high: float = 1e3) -> tuple[int, list, list, np.ndarray]:
    n = draw(st.integers(2, 8))
    node = st.integers(0, n - 1)
    value = st.floats(low, high)
    pairs = draw(st.lists(st.tuples(node, node, value).filter(lambda s: s[0] != s[1]), min_size=1, max_size=14))
    ground = draw(st.lists(st.tuples(node, value), min_size=0, max_size=3))
    masses = np.array(draw(st.lists(st.floats(1e-2, 1e2), min_size=n, max_size=n)))
    return n, pairs, ground, masses


@settings(max_examples=60, deadline=None)
@given(net=networks())
def test_random_networks_match_eigvalsh(net: tuple[int, list, list, np.ndarray]) -> None:
    n, springs, ground, m = net
    K = assemble(n, springs, ground)
    expected = oracle_omega2(K, m)
    rigid = free_parts(n, springs, ground)
    found = natural_modes(K, m, nodes=names(n), rigid=rigid, method="dense")
    omega2 = np.array(found.omegas) ** 2
    scale = float(np.max(np.abs(expected)))
    np.testing.assert_allclose(omega2, expected, rtol=1e-9, atol=1e-11 * scale)
    assert [md.rigid for md in found.modes] == [i < rigid for i in range(n)]
    assert all(md.omega == 0.0 for md in found.modes[:rigid])
    if n >= 5:  # the sparse path, as far as Lanczos goes (one more mode than asked, fewer than n − 1)
        count = n - 3
        sparse = natural_modes(sp.csr_matrix(K), m, nodes=names(n), rigid=rigid, count=count, method="sparse")
        np.testing.assert_allclose(np.array(sparse.omegas) ** 2, expected[:count], rtol=1e-9, atol=1e-11 * scale)
        assert [md.rigid for md in sparse.modes] == [i < rigid for i in range(count)]


@settings(max_examples=60, deadline=None)
@given(networks())
def test_effective_masses_sum_to_the_total_mass(net: tuple[int, list, list, np.ndarray]) -> None:
    n, springs, ground, m = net
    K = assemble(n, springs, ground)
    rigid = free_parts(n, springs, ground)
    by_max = natural_modes(K, m, nodes=names(n), rigid=rigid)
    by_mass = natural_modes(K, m, nodes=names(n), rigid=rigid, normalize="mass")
    assert math.fsum(md.effective_mass for md in by_max.modes) == pytest.approx(m.sum(), rel=1e-10)
    assert math.fsum(md.effective_mass_share for md in by_max.modes) == pytest.approx(1.0, rel=1e-10)
    for a, b in zip(by_max.modes, by_mass.modes, strict=True):
        phi = np.array(b.shape)
        assert phi @ (m * phi) == pytest.approx(1.0, rel=1e-12)  # φᵀMφ = 1
        assert max(abs(x) for x in a.shape) == pytest.approx(1.0, rel=1e-15)
        assert a.effective_mass == pytest.approx(b.effective_mass, rel=1e-9, abs=1e-12 * m.sum())
        # Γφ, the mode's share of the rigid motion r = ones, does not depend on the normalisation.
        np.testing.assert_allclose(a.participation * np.array(a.shape), b.participation * phi, rtol=1e-8, atol=1e-10)
        assert a.participation == pytest.approx(float(np.array(a.shape) @ m) / float(np.array(a.shape) ** 2 @ m))


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("given_ground", [True, False])
def test_extreme_stiffnesses_and_masses(seed: int, given_ground: bool) -> None:
    # Springs 1e-3..1e12 and masses 1e-6..1e6 in one system: λ_max/λ_min up to ~1e20.
    rng = np.random.default_rng(seed)
    n = 7
    springs = [(i, int(rng.integers(0, i)), float(10 ** rng.uniform(-3, 12))) for i in range(1, n)]
    springs.append((0, n - 1, float(10 ** rng.uniform(-3, 12))))
    ground = [(int(rng.integers(0, n)), float(10 ** rng.uniform(-3, 12)))]
    m = 10 ** rng.uniform(-6, 6, n)
    K = assemble(n, springs, ground)
    exact = mp_omegas(n, springs, ground, m)
    g = np.zeros(n)
    for a, k in ground:
        g[a] += k
    found = natural_modes(K, m, nodes=names(n), ground=g if given_ground else None)
    # K's diagonal is a rounded sum: without the springs to the supports given apart, the soft ones
    # are known to about eps·(stiffest spring at that node) only; every mode is still right to 1e-3.
    np.testing.assert_allclose(found.omegas, exact, rtol=1e-10 if given_ground else 1e-3, atol=0)
    sparse = natural_modes(
        sp.csr_matrix(K), m, nodes=names(n), count=4, method="sparse", ground=g if given_ground else None
    )
    np.testing.assert_allclose(sparse.omegas, exact[:4], rtol=1e-10 if given_ground else 1e-3, atol=0)


def test_stiff_beside_soft_exactly_representable() -> None:
    # Springs alternate 1e12 and 1 (sums exact in binary): the soft modes come out to full accuracy.
    n = 6
    springs = [(i, i + 1, 1e12 if i % 2 else 1.0) for i in range(n - 1)]
    ground = [(0, 1e12)]
    m = np.array([1e-6, 1e6, 1.0, 1e3, 1e-3, 10.0])
    K = assemble(n, springs, ground)
    exact = mp_omegas(n, springs, ground, m)
    for method in ("dense", "sparse"):
        count = n if method == "dense" else 3
        found = natural_modes(K, m, nodes=names(n), count=count, method=method)
        np.testing.assert_allclose(found.omegas, exact[:count], rtol=1e-10, atol=0)


def test_free_free_two_masses() -> None:
    K = np.array([[5.0, -5.0], [-5.0, 5.0]])
    m = np.array([1.0, 4.0])
    for rigid in (1, 0):  # the free part is found from K's graph even when not told
        found = natural_modes(K, m, nodes=["a", "b"], rigid=rigid)
        first, second = found.modes
        assert first.rigid and first.omega == 0.0 and not second.rigid
        assert first.shape == (1.0, 1.0)
        assert first.effective_mass_share == pytest.approx(1.0, rel=1e-12)
        assert second.effective_mass == pytest.approx(0.0, abs=1e-12)
        assert second.omega == pytest.approx(math.sqrt(5.0 * (1 / 1.0 + 1 / 4.0)), rel=1e-13)
        assert all(math.isfinite(x) for md in found.modes for x in (md.omega, md.participation, *md.shape))


def test_two_free_parts_and_a_sparse_rigid_solve() -> None:
    # Two free chains of 600 masses: two rigid-body modes (repeated, ω = 0), then the free–free chain's.
    n = 600
    one = sp.diags([np.r_[1.0, np.full(n - 2, 2.0), 1.0], -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1])
    K = sp.block_diag([one, one], format="csr")
    found = natural_modes(K, np.ones(2 * n), nodes=names(2 * n), count=6, rigid=2)
    assert [md.rigid for md in found.modes] == [True, True, False, False, False, False]
    assert found.omegas[:2] == (0.0, 0.0) and found.modes[0].repeated and found.modes[1].repeated
    free_free = 2 * np.sin(np.arange(1, 3) * np.pi / (2 * n))  # each twice
    np.testing.assert_allclose(found.omegas[2:], np.repeat(free_free, 2), rtol=1e-9)
    assert all(md.repeated for md in found.modes[2:])


def test_condensed_stiffness_with_roundoff_is_still_a_spring_network() -> None:
    # a –3– c –7– b, c massless and condensed in floating point (Schur complement), nothing grounded;
    # plus a roundoff-sized positive coupling where there is no spring.
    kaa, kcc = np.array([[3.0, 0.0], [0.0, 7.0]]), 10.0
    kac = np.array([[-3.0], [-7.0]])
    K = kaa - kac @ kac.T / kcc
    K = np.pad(K, ((0, 1), (0, 1)))
    K[2, 2], K[1, 2], K[2, 1], K[1, 1] = 5.0, -5.0, -5.0, K[1, 1] + 5.0
    K[0, 2] = K[2, 0] = 1e-17
    m = np.array([1.0, 2.0, 3.0])
    found = natural_modes(K, m, nodes=["a", "b", "d"])
    assert found.modes[0].rigid and found.modes[0].omega == 0.0
    assert found.modes[0].shape == (1.0, 1.0, 1.0)
    exact = np.sqrt(np.maximum(oracle_omega2(K, m), 0.0))
    np.testing.assert_allclose(found.omegas[1:], exact[1:], rtol=1e-12)


def test_general_psd_stiffness_is_solved_too() -> None:
    # Positive off-diagonals (not a spring network): plain eigh, and the sparse shift-invert.
    rng = np.random.default_rng(3)
    n = 12
    X = rng.standard_normal((n, n - 1))
    K = X @ X.T  # rank n − 1: one zero eigenvalue
    m = rng.uniform(0.5, 2.0, n)
    expected = np.sqrt(np.maximum(oracle_omega2(K, m), 0.0))
    found = natural_modes(K, m, nodes=names(n), rigid=1)
    assert found.modes[0].omega == 0.0 and found.modes[0].rigid
    np.testing.assert_allclose(found.omegas[1:], expected[1:], rtol=1e-9)
    sparse = natural_modes(sp.csr_matrix(K), m, nodes=names(n), rigid=1, count=5, method="sparse")
    np.testing.assert_allclose(sparse.omegas[1:], expected[1:5], rtol=1e-8)


def test_repeated_frequencies() -> None:
    K = np.diag([4.0, 4.0, 9.0])  # two identical uncoupled mass–springs, and another
    m = np.array([1.0, 1.0, 1.0])
    found = natural_modes(K, m, nodes=["a", "b", "c"], normalize="mass")
    assert [md.repeated for md in found.modes] == [True, True, False]
    assert found.omegas == pytest.approx((2.0, 2.0, 3.0), rel=1e-15)
    Phi = np.array([md.shape for md in found.modes]).T
    np.testing.assert_allclose(Phi.T @ np.diag(m) @ Phi, np.eye(3), atol=1e-14)


def test_tiny_negative_roundoff_never_gives_nan() -> None:
    # A free chain of two masses 1e-6 and 1e6 on a 1e12 spring: the rigid eigenvalue is ±roundoff.
    K = np.array([[1e12, -1e12], [-1e12, 1e12]])
    found = natural_modes(K, [1e-6, 1e6], nodes=["a", "b"], rigid=1)
    assert found.modes[0].omega == 0.0
    assert found.modes[1].omega == pytest.approx(math.sqrt(1e12 * (1e6 + 1e-6)), rel=1e-14)
    assert not any(math.isnan(x) for md in found.modes for x in (md.omega, md.participation, *md.shape))


# ------------------------------------------------------------------------------------------------
# Damping


def test_non_proportional_damping() -> None:
    K = np.array([[2.0, -1.0], [-1.0, 6.0]])
    C = np.array([[0.3, -0.02], [-0.02, 0.1]])
    found = natural_modes(K, [1.0, 1.0], nodes=["a", "b"], C=C)
    assert found.damping == "non-proportional"
    assert [md.natural_omega for md in found.modes] == [
        pytest.approx(1.328707, abs=5e-7),
        pytest.approx(2.49613, abs=5e-6),
    ]
    assert [md.damping_ratio for md in found.modes] == [
        pytest.approx(0.105665, abs=5e-7),
        pytest.approx(0.023878, abs=5e-7),
    ]
    for md in found.modes:
        assert md.damped_omega == pytest.approx(md.natural_omega * math.sqrt(1 - md.damping_ratio**2), rel=1e-12)


def state_eigenvalues(K: np.ndarray, m: np.ndarray, C: np.ndarray) -> np.ndarray:
    n = len(m)
    Minv = np.diag(1.0 / m)
    S = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    return np.linalg.eigvals(S)


@pytest.mark.parametrize("strength", [0.05, 1.0, 20.0])  # light, mixed, overdamped
def test_damped_modes_reproduce_the_state_eigenvalues(strength: float) -> None:
    rng = np.random.default_rng(11)
    n = 4
    springs = [(i, i + 1, float(rng.uniform(50, 200))) for i in range(n - 1)]
    K = assemble(n, springs, [(0, 300.0)])
    m = rng.uniform(0.5, 2.0, n)
    C = strength * assemble(n, [(0, 2, 3.0), (1, 3, 1.0)], [(1, 5.0)])
    found = natural_modes(K, m, nodes=names(n), C=C)
    assert found.damping == "non-proportional"
    eig = state_eigenvalues(K, m, C)
    for md in found.modes:
        wn, z = md.natural_omega, md.damping_ratio
        assert wn is not None and z is not None and md.damped_omega is not None
        root = complex(z * z - 1.0) ** 0.5
        for lam in (-z * wn + wn * root, -z * wn - wn * root):
            assert np.min(np.abs(eig - lam)) <= 1e-8 * wn
        assert (md.damped_omega == 0.0) == (z >= 1.0)
    lowest = natural_modes(K, m, nodes=names(n), C=C, count=1)
    assert lowest.damping == "non-proportional" and len(lowest.modes) == 1
    assert lowest.modes[0].damping_ratio == pytest.approx(found.modes[0].damping_ratio, rel=1e-10)
    assert lowest.modes[0].natural_omega == pytest.approx(found.modes[0].natural_omega, rel=1e-12)


def test_rigid_mode_with_a_damper_in_the_state_space() -> None:
    # Mass b hangs on a by a damper only: a rigid-body mode (no ζ) beside a's damped one.
    K = np.array([[100.0, 0.0], [0.0, 0.0]])
    C = np.array([[0.5, -0.5], [-0.5, 0.5]])
    m = np.array([1.0, 2.0])
    found = natural_modes(K, m, nodes=["a", "b"], C=C, rigid=1)
    rigid, elastic = found.modes
    assert rigid.rigid and rigid.damping_ratio is None and rigid.omega == 0.0
    eig = state_eigenvalues(K, m, C)
    lam = -elastic.damping_ratio * elastic.natural_omega + 1j * elastic.damped_omega
    assert np.min(np.abs(eig - lam)) <= 1e-10 * elastic.natural_omega


def test_proportional_damping() -> None:
    rng = np.random.default_rng(5)
    n = 5
    K = assemble(n, [(i, i + 1, float(rng.uniform(10, 100))) for i in range(n - 1)], [(0, 50.0)])
    m = rng.uniform(1.0, 3.0, n)
    alpha, beta = 0.3, 0.002
    found = natural_modes(K, m, nodes=names(n), C=alpha * np.diag(m) + beta * K)
    assert found.damping == "proportional"
    omega = np.sqrt(oracle_omega2(K, m))
    for md, w in zip(found.modes, omega, strict=True):
        assert md.damping_ratio == pytest.approx(alpha / (2 * w) + beta * w / 2, rel=1e-9)
        assert md.natural_omega == md.omega
    both = natural_modes(K, m, nodes=names(n), C=alpha * np.diag(m) + beta * K, modal_ratio=0.01)
    assert both.damping == "proportional+modal"
    for md, w in zip(both.modes, omega, strict=True):
        assert md.damping_ratio == pytest.approx(alpha / (2 * w) + beta * w / 2 + 0.01, rel=1e-9)


def test_modal_damping() -> None:
    found = natural_modes(chain(6), np.ones(6), nodes=names(6), modal_ratio=0.03)
    assert found.damping == "modal"
    for md in found.modes:
        assert md.damping_ratio == pytest.approx(0.03, rel=1e-14)
        assert md.damped_omega == pytest.approx(md.omega * math.sqrt(1 - 0.03**2), rel=1e-14)


def test_rayleigh_from_two_frequencies() -> None:
    K = np.array([[3.0, -1.0], [-1.0, 1.0]]) * 1e4
    m = np.array([2.0, 0.5])
    w1, w2 = np.sqrt(oracle_omega2(K, m))
    alpha, beta = rayleigh_coefficients(0.05, w1, w2)
    assert alpha / (2 * w1) + beta * w1 / 2 == pytest.approx(0.05, rel=1e-15)
    assert alpha / (2 * w2) + beta * w2 / 2 == pytest.approx(0.05, rel=1e-15)
    found = natural_modes(K, m, nodes=["a", "b"], rayleigh=(alpha, beta))
    assert found.damping == "rayleigh"
    assert [md.damping_ratio for md in found.modes] == [pytest.approx(0.05, rel=1e-12)] * 2


def test_projected_damping_beyond_the_state_space() -> None:
    n = STATE_SPACE_MAX + 100
    C = sp.csr_matrix(([0.5], ([0], [0])), shape=(n, n))  # one damper, at the grounded end
    found = natural_modes(chain(n), np.ones(n), nodes=names(n), C=C, count=4)
    assert found.damping == "projected" and all(md.damping_ratio > 0 for md in found.modes)


# ------------------------------------------------------------------------------------------------
# Free response


def damped_system(proportional: bool, strength: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(21)
    K = assemble(3, [(0, 1, 40.0), (1, 2, 25.0), (0, 2, 10.0)], [(0, 60.0), (2, 5.0)])
    m = rng.uniform(0.5, 2.0, 3)
    if proportional:
        C = strength * (0.4 * np.diag(m) + 0.01 * K)
    else:
        C = strength * assemble(3, [(0, 1, 0.8)], [(2, 0.3)])
    return K, m, C


def integrate(
    K: np.ndarray, m: np.ndarray, C: np.ndarray | None, x0: np.ndarray, v0: np.ndarray, t: np.ndarray
) -> np.ndarray:
    n = len(m)
    Cm = np.zeros((n, n)) if C is None else C

    def rhs(_: float, z: np.ndarray) -> np.ndarray:
        x, v = z[:n], z[n:]
        return np.concatenate([v, -(K @ x + Cm @ v) / m])

    sol = solve_ivp(rhs, (t[0], t[-1]), np.concatenate([x0, v0]), t_eval=t, method="DOP853", rtol=1e-10, atol=1e-13)
    assert sol.success
    return sol.y.T


@pytest.mark.parametrize("proportional", [True, False])
@pytest.mark.parametrize("strength", [1.0, 30.0])
def test_free_response_matches_solve_ivp(proportional: bool, strength: float) -> None:
    K, m, C = damped_system(proportional, strength)
    x0, v0 = np.array([0.01, -0.02, 0.015]), np.array([0.3, 0.0, -0.1])
    t = np.linspace(0.0, 6.0, 241)
    x, v, a = free_response(K, m, C, x0, v0, t)
    assert x.shape == v.shape == a.shape == (t.size, 3)
    reference = integrate(K, m, C, x0, v0, t)
    np.testing.assert_allclose(x, reference[:, :3], rtol=0, atol=1e-8 * np.max(np.abs(reference[:, :3])))
    np.testing.assert_allclose(v, reference[:, 3:], rtol=0, atol=1e-8 * np.max(np.abs(reference[:, 3:])))
    np.testing.assert_allclose(x[0], x0, atol=1e-15)
    np.testing.assert_allclose(v[0], v0, atol=1e-14)
    # M ẍ + C ẋ + K x = 0, with the returned a and with a finite difference of x.
    residual = a * m + v @ C.T + x @ K.T
    assert np.max(np.abs(residual)) <= 1e-10 * np.max(np.abs(x @ K.T))
    h = 1e-4
    ts = np.array([0.7, 2.3, 4.1])
    xs = [free_response(K, m, C, x0, v0, ts + d)[0] for d in (-h, 0.0, h)]
    fd = (xs[0] - 2 * xs[1] + xs[2]) / h**2
    np.testing.assert_allclose(fd, free_response(K, m, C, x0, v0, ts)[2], rtol=0, atol=1e-5 * np.max(np.abs(a)))


def test_free_response_modal_and_rayleigh_damping() -> None:
    K, m, _ = damped_system(True)
    x0, v0 = np.array([0.01, 0.0, -0.02]), np.array([0.0, 0.4, 0.1])
    t = np.linspace(0.0, 4.0, 81)
    M = np.diag(m)
    x, v, _ = free_response(K, m, None, x0, v0, t, rayleigh=(0.5, 0.003))
    reference = integrate(K, m, 0.5 * M + 0.003 * K, x0, v0, t)
    np.testing.assert_allclose(x, reference[:, :3], atol=1e-8 * np.max(np.abs(x)))
    # Modal damping ζ = 0.04: C = M Φ diag(2ζω) Φᵀ M with Φ mass-normalised (built here with eigh).
    d = 1.0 / np.sqrt(m)
    lam, Y = np.linalg.eigh(d[:, None] * K * d[None, :])
    Phi = d[:, None] * Y
    C = M @ Phi @ np.diag(2 * 0.04 * np.sqrt(lam)) @ Phi.T @ M
    x, v, _ = free_response(K, m, None, x0, v0, t, modal_ratio=0.04)
    reference = integrate(K, m, C, x0, v0, t)
    np.testing.assert_allclose(x, reference[:, :3], atol=1e-8 * np.max(np.abs(x)))


def test_free_response_undamped_conserves_energy() -> None:
    K, m, _ = damped_system(True)
    x0, v0 = np.array([0.02, 0.0, -0.01]), np.array([0.0, 0.5, 0.2])
    t = np.linspace(0.0, 50.0, 1001)
    x, v, a = free_response(K, m, None, x0, v0, t)
    energy = 0.5 * np.sum(v * v * m, axis=1) + 0.5 * np.einsum("ti,ij,tj->t", x, K, x)
    np.testing.assert_allclose(energy, energy[0], rtol=1e-12)
    np.testing.assert_allclose(x, integrate(K, m, None, x0, v0, t)[:, :3], atol=1e-8 * np.max(np.abs(x)))


def test_free_response_rigid_body() -> None:
    # Free–free, with and without a damper between the masses: the centre of mass moves uniformly.
    K = np.array([[8.0, -8.0], [-8.0, 8.0]])
    m = np.array([1.0, 3.0])
    x0, v0 = np.array([0.1, 0.0]), np.array([1.0, 2.0])
    t = np.linspace(0.0, 5.0, 101)
    for C in (None, np.array([[0.6, -0.6], [-0.6, 0.6]]), np.diag([0.4, 0.0])):
        x, v, a = free_response(K, m, C, x0, v0, t, rigid=1)
        reference = integrate(K, m, C, x0, v0, t)
        np.testing.assert_allclose(x, reference[:, :2], atol=1e-8 * np.max(np.abs(x)))
        np.testing.assert_allclose(v, reference[:, 2:], atol=1e-8 * np.max(np.abs(v)))
        if C is None or C[1, 1] > 0:  # no damper to a support: the momentum is conserved
            np.testing.assert_allclose(v @ m, v0 @ m, rtol=1e-12)


def test_free_response_critical_and_overdamped_sdof() -> None:
    k, m, t = 4.0, 1.0, np.linspace(0.0, 10.0, 51)
    w = 2.0
    x, v, _ = free_response([[k]], [m], [[2 * w * m]], [1.0], [0.0], t)  # ζ = 1
    np.testing.assert_allclose(x[:, 0], (1 + w * t) * np.exp(-w * t), rtol=1e-13, atol=1e-300)
    x, v, _ = free_response([[k]], [m], [[5 * 2 * w * m]], [0.0], [1.0], t)  # ζ = 5
    s1, s2 = -w * (5 - math.sqrt(24)), -w * (5 + math.sqrt(24))
    np.testing.assert_allclose(x[:, 0], (np.exp(s1 * t) - np.exp(s2 * t)) / (s1 - s2), rtol=1e-11)


# ------------------------------------------------------------------------------------------------
# Errors


def test_errors() -> None:
    K = np.array([[2.0, -1.0], [-1.0, 1.0]])
    with pytest.raises(UnsolvableError, match="finite"):
        natural_modes(np.array([[np.inf, 0.0], [0.0, 1.0]]), [1.0, 1.0], nodes=["a", "b"])
    with pytest.raises(UnsolvableError, match="positive"):
        natural_modes(K, [1.0, 0.0], nodes=["a", "b"])
    with pytest.raises(UnsolvableError, match="positive semi-definite"):
        natural_modes(np.array([[1.0, 3.0], [3.0, 1.0]]), [1.0, 1.0], nodes=["a", "b"])
    with pytest.raises(ValueError, match="2×2"):
        natural_modes(np.eye(3), [1.0, 1.0], nodes=["a", "b"])
    with pytest.raises(ValueError, match="symmetric"):
        natural_modes(np.array([[2.0, -1.0], [0.0, 1.0]]), [1.0, 1.0], nodes=["a", "b"])
    with pytest.raises(ValueError, match="normalize"):
        natural_modes(K, [1.0, 1.0], nodes=["a", "b"], normalize="unit")
    with pytest.raises(ValueError, match="nodes"):
        natural_modes(K, [1.0, 1.0], nodes=["a"])
    with pytest.raises(ValueError, match="ground"):
        natural_modes(K, [1.0, 1.0], nodes=["a", "b"], ground=[5.0, 0.0])
    with pytest.raises(ValueError):
        rayleigh_coefficients(0.05, 0.0, 3.0)
    with pytest.raises(UnsolvableError, match="floating-point"):
        free_response([[1.0]], [1.0], [[100.0]], [1.0], [0.0], [-1e4])
