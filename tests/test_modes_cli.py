"""Several-mass systems on the command line: `modes`, and `solve`/`response` on several masses.

Frequencies are checked against our own K and M assembled from the YAML; xfail(strict) marks bugs.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sl
from typer.testing import CliRunner

from springnet.cli import app

ROOT = Path(__file__).resolve().parent.parent
TWO = str(ROOT / "examples" / "two-storey.yaml")
runner = CliRunner()

MODE_COLUMNS = [
    "name",
    "source",
    "mode",
    "omega",
    "frequency",
    "period",
    "damping_ratio",
    "participation",
    "effective_mass",
    "effective_mass_share",
]

# two-storey.yaml, assembled by hand
K2 = np.array([[6.0e6, -2.0e6], [-2.0e6, 2.0e6]])
M2 = np.diag([2000.0, 1500.0])
C2 = np.array([[8000.0, 0.0], [0.0, 0.0]])

MIX = """\
systems:
  - name: one
    mass: 2
    springs: [[mass, ground, 800]]
  - name: two
    masses: {a: 1, b: 1}
    springs: [[ground, a, 100], [a, b, 100]]
    damping: {rayleigh: {ratio: 0.05, between: [1 Hz, 3 Hz]}}
  - name: three
    masses: {a: 1, b: 1, c: 2}
    springs: [[ground, a, 100], [a, b, 100], [b, c, 50]]
    damping: {rayleigh: {alpha: 0.1, beta: 0.001}}
"""

FREE = """\
name: free3
masses: {a: 1, b: 2, c: 3}
springs: [[a, b, 100], [b, c, 200]]
"""

SYMMETRIC = """\
masses: {a: 1, b: 1}
springs: [[ground, a, 100], [a, b, 50], [b, ground, 100]]
"""


def run(*args: str, stdin: str | None = None):  # noqa: ANN201
    return runner.invoke(app, list(args), input=stdin)


def chain(n: int, seed: int = 0, stiff: bool = False) -> tuple[str, np.ndarray, np.ndarray]:
    """A grounded chain of n masses as YAML (JSON), with its K and M."""
    rng = np.random.default_rng(seed)
    m = np.round(rng.uniform(0.5, 5.0, n), 3)
    k = np.round(rng.uniform(100.0, 1000.0, n), 2)
    if stiff:
        k[::3] *= 1e9
    springs = [["ground", "m0", float(k[0])]] + [[f"m{i - 1}", f"m{i}", float(k[i])] for i in range(1, n)]
    doc = {"name": f"chain{n}", "masses": {f"m{i}": float(m[i]) for i in range(n)}, "springs": springs}
    K = np.zeros((n, n))
    K[0, 0] += k[0]
    for i in range(1, n):
        K[i - 1, i - 1] += k[i]
        K[i, i] += k[i]
        K[i - 1, i] -= k[i]
        K[i, i - 1] -= k[i]
    return json.dumps(doc), K, np.diag(m)


def modes_json(*args: str, stdin: str | None = None) -> list[dict]:
    result = run("modes", *args, "-f", "json", stdin=stdin)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def shape(mode: dict, nodes: list[str]) -> np.ndarray:
    return np.array([mode["shape"][n] for n in nodes])


def test_two_storey_frequencies_and_damping_match_numpy() -> None:
    (obj,) = modes_json(TWO)
    w = np.sqrt(sl.eigh(K2, M2, eigvals_only=True))
    got = [m["omega"] for m in obj["modes"]]
    assert np.allclose(got, w, rtol=1e-12)
    assert obj["omega"] == got[0] and obj["frequency"] == pytest.approx(w[0] / (2 * math.pi), rel=1e-12)
    assert obj["period"] == pytest.approx(2 * math.pi / w[0], rel=1e-12)
    assert obj["keq"] is None and obj["mass"] == 3500.0
    # non-proportional: ζ from the state space's eigenvalues
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M2, K2), -np.linalg.solve(M2, C2)]])
    ev = np.linalg.eigvals(A)
    ev = np.sort_complex(ev[ev.imag > 0])
    ev = ev[np.argsort(np.abs(ev))]
    assert [m["damping_ratio"] for m in obj["modes"]] == pytest.approx(list(-ev.real / np.abs(ev)), rel=1e-9)
    assert [m["damped_omega"] for m in obj["modes"]] == pytest.approx(list(ev.imag), rel=1e-9)


def test_csv_columns_exact_and_rows_match_header() -> None:
    result = run("modes", TWO, "-", "-f", "csv", stdin=MIX)
    assert result.exit_code == 0, result.output
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0] == MODE_COLUMNS
    assert all(len(r) == len(MODE_COLUMNS) for r in rows)
    assert [r[0] for r in rows[1:]] == ["two-storey", "two-storey", "one", "two", "two", "three", "three", "three"]
    assert result.stderr == ""


def test_normalize_mass_and_invariants() -> None:
    (mx,) = modes_json(TWO)
    (ms,) = modes_json(TWO, "--normalize", "mass")
    nodes = ["floor1", "floor2"]
    for a, b in zip(mx["modes"], ms["modes"], strict=True):
        pa, pb = shape(a, nodes), shape(b, nodes)
        assert np.max(np.abs(pa)) == 1.0
        assert pb @ M2 @ pb == pytest.approx(1.0, rel=1e-12)
        assert np.allclose(a["participation"] * pa, b["participation"] * pb, rtol=1e-12)
        assert a["effective_mass"] == pytest.approx(b["effective_mass"], rel=1e-12)
        assert a["participation"] ** 2 * (pa @ M2 @ pa) == pytest.approx(a["effective_mass"], rel=1e-12)


def test_effective_masses_sum_to_total_and_match_numpy() -> None:
    text, K, M = chain(40, seed=3)
    (obj,) = modes_json("-", stdin=text)
    w, V = sl.eigh(K, M)
    assert [m["omega"] for m in obj["modes"]] == pytest.approx(list(np.sqrt(w)), rel=1e-10)
    eff = [m["effective_mass"] for m in obj["modes"]]
    assert math.fsum(eff) == pytest.approx(M.trace(), rel=1e-12)
    assert eff == pytest.approx(list((V.T @ M @ np.ones(40)) ** 2), rel=1e-8, abs=1e-12 * M.trace())
    assert obj["mass"] == pytest.approx(M.trace(), rel=1e-15)


def test_stiff_and_soft_springs_keep_the_low_modes() -> None:
    mp = pytest.importorskip("mpmath")
    text, _, M = chain(18, seed=1, stiff=True)
    mp.mp.dps = 40
    # K assembled exactly: in floats the stiff springs' sums swallow the soft ones
    k = [mp.mpf(spring[2]) for spring in json.loads(text)["springs"]]
    K = mp.zeros(18, 18)
    K[0, 0] += k[0]
    for i in range(1, 18):
        K[i - 1, i - 1] += k[i]
        K[i, i] += k[i]
        K[i - 1, i] -= k[i]
        K[i, i - 1] -= k[i]
    s = [1 / mp.sqrt(mp.mpf(float(x))) for x in np.diag(M)]
    A = mp.matrix([[K[i, j] * s[i] * s[j] for j in range(18)] for i in range(18)])
    ref = sorted(float(mp.sqrt(e)) for e in mp.eigsy(A, eigvals_only=True))
    (obj,) = modes_json("-", stdin=text)
    assert [m["omega"] for m in obj["modes"]] == pytest.approx(ref, rel=1e-12)


def test_units_rpm_and_lb() -> None:
    (si,) = modes_json(TWO)
    (us,) = modes_json(TWO, "--frequency-unit", "rpm", "--mass-unit", "lb")
    for a, b in zip(si["modes"], us["modes"], strict=True):
        assert b["frequency"] == pytest.approx(a["frequency"] * 60, rel=1e-14)
        assert b["effective_mass"] == pytest.approx(a["effective_mass"] / 0.45359237, rel=1e-14)
        assert b["omega"] == a["omega"] and b["shape"] == a["shape"]
    assert us["mass"] == pytest.approx(3500 / 0.45359237, rel=1e-14)
    assert us["units"]["modes.frequency"] == "rpm" and us["units"]["modes.effective_mass"] == "lb"


def test_matrices_are_k_m_c() -> None:
    (obj,) = modes_json(TWO, "--matrices")
    mat = obj["matrices"]
    assert mat["nodes"] == ["floor1", "floor2"]
    assert np.array_equal(mat["stiffness"], K2)
    assert mat["mass"] == [2000.0, 1500.0]
    assert np.array_equal(mat["damping"], C2)


def test_rigid_body_mode_has_null_period_and_no_infinity() -> None:
    result = run("modes", "-", "-f", "json", stdin=FREE)
    assert result.exit_code == 0
    assert "Infinity" not in result.stdout and "NaN" not in result.stdout
    (obj,) = json.loads(result.stdout)
    first = obj["modes"][0]
    assert first["rigid_body"] is True and first["omega"] == 0.0 and first["period"] is None
    assert math.fsum(m["effective_mass"] for m in obj["modes"]) == pytest.approx(6.0, rel=1e-12)


def test_solve_j1_j2_agree_and_honour_count_normalize_matrices() -> None:
    args = ["-", TWO, "--count", "1", "--normalize", "mass", "--matrices", "--mass-unit", "lb", "-f", "json"]
    one = run("solve", *args, "-j", "1", stdin=MIX)
    two = run("solve", *args, "-j", "2", stdin=MIX)
    assert one.exit_code == two.exit_code == 0
    assert one.stdout == two.stdout
    objs = json.loads(two.stdout)
    several = [o for o in objs if "modes" in o]
    assert [o["name"] for o in several] == ["two", "three", "two-storey"]
    assert all(len(o["modes"]) == 1 and "matrices" in o for o in several)


def test_solve_and_modes_json_agree() -> None:
    s = json.loads(run("solve", TWO, "-f", "json").stdout)
    m = json.loads(run("modes", TWO, "-f", "json").stdout)
    assert s == m


def test_response_several_masses_csv_matches_expm_and_units() -> None:
    result = run("response", TWO, "-f", "csv", "--duration", "0.1", "--points", "3")
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert list(rows[0]) == ["name", "node", "t", "x", "v", "a"]
    assert [r["node"] for r in rows] == ["floor1"] * 3 + ["floor2"] * 3
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M2, K2), -np.linalg.solve(M2, C2)]])
    z = sl.expm(A * 0.1) @ [0.0, 0.01, 0.0, 0.0]
    end = {r["node"]: r for r in rows if float(r["t"]) == pytest.approx(0.1)}
    assert float(end["floor1"]["x"]) == pytest.approx(z[0], rel=1e-9)
    assert float(end["floor2"]["v"]) == pytest.approx(z[3], rel=1e-9)
    mm = run("response", TWO, "-f", "csv", "--duration", "0.1", "--points", "3", "--length-unit", "mm")
    rows_mm = list(csv.reader(io.StringIO(mm.stdout)))
    assert rows_mm[0][3].startswith("x[mm")
    assert float(rows_mm[3][3]) == pytest.approx(1000 * z[0], rel=1e-9)


def test_bad_inputs_fail_cleanly() -> None:
    bad = "masses: {a: 0, b: 1}\nsprings: [[ground, a, 1], [a, b, 1]]\n"
    result = run("modes", "-", "-f", "json", stdin=bad)
    assert result.exit_code == 1
    assert "Traceback" not in result.output and "internal error" not in result.output
    (obj,) = json.loads(result.stdout)
    assert "error" in obj
    assert run("modes", TWO, "--count", "0").exit_code == 2
    assert run("modes", TWO, "--normalize", "sum").exit_code == 2


def test_2000_mass_chain_gives_its_lowest_10_by_default() -> None:
    """(Its speed is measured in benchmarks/bench_modes.py, not here.)"""
    text, _, _ = chain(2000, seed=0)
    result = run("modes", "-", "-f", "csv", stdin=text)
    assert result.exit_code == 0
    assert len(result.stdout.splitlines()) == 11  # the lowest 10 by default beyond 1000 masses


# Bugs


def test_csv_effective_mass_header_names_its_unit() -> None:
    result = run("modes", TWO, "--units", "us", "-f", "csv")
    header = next(csv.reader(io.StringIO(result.stdout)))
    assert header[8] == "effective_mass[lb; torsional lb*in**2]"  # as keq[lbf/in; torsional …]


def test_no_negative_zero_participation() -> None:
    result = run("modes", "-", "-f", "csv", stdin=SYMMETRIC)
    assert result.exit_code == 0
    assert "-0.0" not in result.stdout


def test_damped_several_mass_response_is_refused_before_any_state_space_work(monkeypatch) -> None:
    """Beyond the state space's limit (a dense eig of the 2n state matrix: 55 s at 2000
    masses), the free motion with non-proportional dampers is refused, clearly, and before
    any state-space eigenproblem is started (the dense eig is made to fail if called)."""
    import scipy.linalg

    def no_eig(*args: object, **kwargs: object) -> None:
        raise AssertionError("the state space was built before the refusal")

    monkeypatch.setattr(scipy.linalg, "eig", no_eig)
    n = 600
    doc = {
        "name": "damped-chain",
        "masses": {f"m{i}": 2.0 for i in range(n)},
        "springs": [["ground", "m0", 500.0]] + [[f"m{i - 1}", f"m{i}", 500.0] for i in range(1, n)],
        "dampers": [["ground", "m0", 5.0]],
        "initial": {f"m{n - 1}": {"x0": 0.01}},
    }
    result = run("response", "-", "-f", "csv", "--points", "20", stdin=json.dumps(doc))
    assert result.exit_code == 1 and "solved in the state space, for at most 400 masses" in result.stderr
