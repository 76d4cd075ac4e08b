"""The sparse nodal solve's two factorisations: CHOLMOD's Cholesky (cvxopt's, where it is
installed) and SuperLU's LU (the fallback). Either only starts the iterative refinement, so
both must give the same keq and stretches; each against independent oracles: a dense NumPy
solve written in the tests (conftest's ``nodal_keq``) and exact rational arithmetic
(test_extremes' ``Exact``), never springnet's own output.
"""

from __future__ import annotations

import importlib.util
import random
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from conftest import nodal_keq
from hypothesis import given, settings
from hypothesis import strategies as st
from test_extremes import Exact, close, grid

from springnet import nodal

Springs = list[tuple[str, str, float]]


@contextmanager
def counted() -> Iterator[dict[str, int]]:
    """How often each factorisation ran, and the Cholesky's successes ("cholmod")."""
    calls = {"cholesky": 0, "cholmod": 0, "superlu": 0}
    cholesky, superlu = nodal._cholesky, nodal._superlu

    def count_cholesky(*args: Any) -> Any:
        calls["cholesky"] += 1
        solve = cholesky(*args)
        calls["cholmod"] += solve is not None
        return solve

    def count_superlu(*args: Any) -> Any:
        calls["superlu"] += 1
        return superlu(*args)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(nodal, "_cholesky", count_cholesky)
        patch.setattr(nodal, "_superlu", count_superlu)
        yield calls


def by(cholesky: bool, run: Callable[[], Any]) -> Any:
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(nodal, "CHOLESKY", cholesky)
        return run()


def exact_keq(springs: Springs) -> Fraction:
    """keq exactly (Fractions): the grounded Laplacian's nodes eliminated, the mass last; for
    a connected network whose fixed node is "ground". Much quicker than ``Exact``'s inverse."""
    index = {"mass": 0}
    for a, b, _ in springs:
        for node in (a, b):
            if node != "ground":
                index.setdefault(node, len(index))
    K = [[Fraction(0)] * len(index) for _ in index]
    for a, b, k in springs:
        for p, q in ((a, b), (b, a)):
            if p in index and p != q:
                K[index[p]][index[p]] += Fraction(k)
                if q in index:
                    K[index[p]][index[q]] -= Fraction(k)
    for i in range(len(index) - 1, 0, -1):  # symmetric positive definite: no pivoting
        for j in range(i):
            if K[j][i]:
                f = K[j][i] / K[i][i]
                for c in range(i):
                    K[j][c] -= f * K[i][c]
    return K[0][0]


def random_grid(side: int, seed: int, lo: float = 1.0, hi: float = 100.0) -> Springs:
    rng = random.Random(seed)
    return grid(side, (rng.uniform(lo, hi) for _ in range(2 * side * (side - 1))))


needs_cvxopt = pytest.mark.skipif(
    importlib.util.find_spec("cvxopt") is None, reason="cvxopt (CHOLMOD) is not installed"
)


@needs_cvxopt
@pytest.mark.parametrize(("side", "seed"), [(11, 1), (30, 2), (45, 3)])
def test_a_grid_is_factored_by_cholmod_and_agrees_with_superlu_and_a_dense_solve(side: int, seed: int) -> None:
    springs = random_grid(side, seed)
    with counted() as calls:
        ours = by(True, lambda: nodal.keq(springs, "mass", "ground"))
    assert calls == {"cholesky": 1, "cholmod": 1, "superlu": 0}
    with counted() as calls:
        theirs = by(False, lambda: nodal.keq(springs, "mass", "ground"))
    assert calls == {"cholesky": 0, "cholmod": 0, "superlu": 1}
    assert ours == pytest.approx(theirs, rel=1e-14, abs=0)
    assert ours == pytest.approx(nodal_keq(springs, "mass", ["ground"]), rel=1e-11, abs=0)


@needs_cvxopt
def test_the_array_engines_solve_is_cholmods_and_agrees_with_superlu_and_a_dense_solve() -> None:
    # keq_indexed, as engine._core_keq calls it: a core of 3599 free nodes, given as arrays.
    springs = random_grid(60, 8, 1.0, 1e3)
    net = nodal._Net.build(springs, "mass", "ground", "N/m")
    arrays = (len(net.nodes), np.array(net.iu), np.array(net.iv), np.array(net.ks))
    with counted() as calls:
        ours = by(True, lambda: nodal.keq_indexed(*arrays))
        theirs = by(False, lambda: nodal.keq_indexed(*arrays))
    assert calls == {"cholesky": 1, "cholmod": 1, "superlu": 1}
    assert ours == pytest.approx(theirs, rel=1e-14, abs=0)
    assert ours == pytest.approx(nodal_keq(springs, "mass", ["ground"]), rel=1e-11, abs=0)


@needs_cvxopt
@pytest.mark.parametrize("side", [3, 4, 6])
def test_a_small_grid_by_cholmod_is_exact(side: int, monkeypatch: pytest.MonkeyPatch) -> None:
    # Every network to the sparse solve; stiffnesses over 6 orders of magnitude.
    monkeypatch.setattr(nodal, "ELIMINATION_NODES", 0)
    monkeypatch.setattr(nodal, "FALLBACK_NODES", 0)
    monkeypatch.setattr(nodal, "FALLBACK_LOADS_NODES", 0)
    springs = random_grid(side, side)
    springs = [(a, b, k ** (3 if i % 3 else 1) / 1e2) for i, (a, b, k) in enumerate(springs)]
    exact = Exact(springs)
    with counted() as calls:
        keq = nodal.keq(springs, "mass", "ground")
        solution = nodal.solve(springs, "mass", "ground")
    assert calls["cholmod"] == 2 and calls["superlu"] == 0
    assert close(keq, 1 / exact.x["mass"], rel=1e-15)
    assert solution.keq == keq
    # Each node's displacement to 1e-15 of the mass's (a backward-stable solve's stretches).
    for node, x in exact.x.items():
        assert abs(Fraction(solution.displacement(node)) - x) <= Fraction(1e-15) * exact.x["mass"], node


@needs_cvxopt
def test_the_stretches_of_a_grid_by_cholmod_are_superlus() -> None:
    springs = random_grid(25, 7, 1.0, 1e4)
    ours = by(True, lambda: nodal.solve(springs, "mass", "ground"))
    theirs = by(False, lambda: nodal.solve(springs, "mass", "ground"))
    assert ours.nodes == theirs.nodes
    scale = ours.mass_displacement
    assert np.max(np.abs(ours.x - theirs.x)) <= 1e-15 * scale
    rise = lambda s: np.ldexp(s.stretch, s.stretch_exp.astype(np.int32))  # noqa: E731
    assert np.max(np.abs(rise(ours) - rise(theirs))) <= 1e-15 * np.max(np.abs(rise(theirs)))


def test_without_cvxopt_superlu_solves_alone(monkeypatch: pytest.MonkeyPatch) -> None:
    springs = random_grid(20, 4)
    monkeypatch.setitem(sys.modules, "cvxopt", None)  # import cvxopt raises ImportError
    with counted() as calls:
        keq = nodal.keq(springs, "mass", "ground")
    assert calls == {"cholesky": 1, "cholmod": 0, "superlu": 1}
    assert keq == pytest.approx(nodal_keq(springs, "mass", ["ground"]), rel=1e-11, abs=0)


def test_a_cholesky_whose_refinement_does_not_converge_hands_over_to_superlu(monkeypatch: pytest.MonkeyPatch) -> None:
    # A solve that is only a guess (Jacobi's: b / diag K) does not reach full precision in
    # MAX_REFINEMENTS rounds on a 20 × 20 grid: SuperLU's factors start the refinement again.
    springs = random_grid(20, 5)
    superlu = nodal._superlu

    def jacobi(n: int, iu: Any, iv: Any, w: Any) -> Callable[[Any], Any]:
        d = np.bincount(iu[iu >= 0], w[iu >= 0], n) + np.bincount(iv[iv >= 0], w[iv >= 0], n)
        return lambda b: b / d

    used: list[str] = []
    monkeypatch.setattr(nodal, "_cholesky", lambda *a: used.append("jacobi") or jacobi(*a))
    monkeypatch.setattr(nodal, "_superlu", lambda *a: used.append("superlu") or superlu(*a))
    keq = nodal.keq(springs, "mass", "ground")
    assert used == ["jacobi", "superlu"]
    assert keq == pytest.approx(nodal_keq(springs, "mass", ["ground"]), rel=1e-11, abs=0)


@needs_cvxopt
def test_a_stiffness_matrix_singular_in_floats_is_not_cholmods() -> None:
    # Two nodes joined to each other and not to the fixed node: K = [[1, -1], [-1, 1]].
    iu, iv, w = np.array([0]), np.array([1]), np.array([1.0])
    assert nodal._cholesky(2, iu, iv, w) is None
    with pytest.raises(nodal._Inexact):
        nodal._superlu(2, iu, iv, w)


@needs_cvxopt
def test_a_spring_from_a_node_to_itself_adds_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    springs = random_grid(12, 6)
    looped = [*springs, ("n3_4", "n3_4", 1e6), ("n5_5", "n5_5", 7.0)]
    with counted() as calls:
        assert nodal.keq(looped, "mass", "ground") == pytest.approx(nodal.keq(springs, "mass", "ground"), rel=1e-15)
    assert calls["cholmod"] == 2


wide = st.floats(min_value=-12.0, max_value=12.0).map(lambda e: 10.0**e)


@st.composite
def wide_grids(draw: st.DrawFn) -> Springs:
    """A 3 × 3 to 5 × 5 grid of springs from 1e-12 to 1e12 N/m."""
    side = draw(st.integers(3, 5))
    return grid(side, draw(st.lists(wide, min_size=2 * side * (side - 1), max_size=2 * side * (side - 1))))


# Found by hypothesis: refinement that takes off 3e-4 (SuperLU's factors), or 0.13, of the
# error a round; three rounds and a balance left keq 1.2e-14 and 3e-4 off.
SLOW = {
    "1e-9 to 1e5": grid(5, [1.0] * 30 + [1e5, 0.01, 1.0, 1.0, 1.0, 1e-7, 1.0, 1.0, 1.0, 1e-9]),
    "1e-8 to 1e8": grid(5, [1.0] * 34 + [0.1, 1e-7, 100.0, 1e8, 1.0, 1e-8]),
}


def every_network_sparse(patch: pytest.MonkeyPatch) -> None:
    for name in ("ELIMINATION_NODES", "FALLBACK_NODES", "FALLBACK_LOADS_NODES"):
        patch.setattr(nodal, name, 0)


@pytest.mark.parametrize("springs", SLOW.values(), ids=SLOW.keys())
@pytest.mark.parametrize("cholesky", [True, False], ids=["cholmod", "superlu"])
def test_refinement_goes_on_until_the_displacements_settle(
    springs: Springs, cholesky: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    every_network_sparse(monkeypatch)
    exact = Exact(springs)
    assert exact_keq(springs) == 1 / exact.x["mass"]  # the two oracles agree
    keq = by(cholesky, lambda: nodal.keq(springs, "mass", "ground"))
    assert close(keq, 1 / exact.x["mass"], rel=1e-15), (keq, float(1 / exact.x["mass"]))
    solution = by(cholesky, lambda: nodal.solve(springs, "mass", "ground"))
    for node, x in exact.x.items():
        assert abs(Fraction(solution.displacement(node)) - x) <= Fraction(1e-15) * exact.x["mass"], node


# Found by hypothesis: a stiff cluster (1e93 to 1e108 N/m) held to the ground by springs of
# 1, which K cannot hold in floats. Each round's correction was the same, a drift too small
# beside the mass's displacement to count; given rounds enough, the drift grew the forces
# through the cluster until its unbalanced forces were small beside them, and keq came out
# 2.0 (the cluster as if grounded). Corrections that do not shrink end the refinement.
CLUSTER = [
    ("mass", "n0_1", 1.0),
    ("mass", "n1_0", 1.0),
    ("n0_1", "n0_2", 1.0),
    ("n0_1", "n1_1", 10.0**98.5),
    ("n0_2", "n1_2", 1.0),
    ("n1_0", "n1_1", 1e93),
    ("n1_0", "n2_0", 1.0),
    ("n1_1", "n1_2", 1.0),
    ("n1_1", "n2_1", 1e101),
    ("n1_2", "ground", 1.0),
    ("n2_0", "n2_1", 1e108),
    ("n2_1", "ground", 1.0),
]


@pytest.mark.parametrize("cholesky", [True, False], ids=["cholmod", "superlu"])
def test_a_stiff_cluster_the_factors_cannot_hold_is_refused_or_eliminated(
    cholesky: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(nodal, "ELIMINATION_NODES", 0)
    monkeypatch.setattr(nodal, "CHOLESKY", cholesky)
    assert close(nodal.keq(CLUSTER, "mass", "ground"), exact_keq(CLUSTER), rel=1e-15)  # eliminated
    monkeypatch.setattr(nodal, "FALLBACK_NODES", 0)
    with pytest.raises(nodal.UnsolvableError, match="the nodal solve cannot reach full precision"):
        nodal.keq(CLUSTER, "mass", "ground")


@needs_cvxopt
@settings(max_examples=100, deadline=None)
@given(wide_grids())
def test_random_grids_by_either_factorisation_are_exact(springs: Springs) -> None:
    exact = exact_keq(springs)
    found = []
    with pytest.MonkeyPatch.context() as patch:
        every_network_sparse(patch)
        for cholesky in (True, False):
            try:
                found.append(by(cholesky, lambda: nodal.keq(springs, "mass", "ground")))
            except nodal.UnsolvableError as exc:
                assert "the nodal solve cannot reach full precision" in str(exc)
                found.append(None)
    for keq in found:
        assert keq is None or close(keq, exact, rel=1e-15), (keq, float(exact))
    # The Cholesky hands what it cannot do to SuperLU: it refuses no more than SuperLU does.
    assert found[0] is not None or found[1] is None
