"""--jobs: the same output as one process, byte for byte, in input order."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from springnet import solve_text
from springnet.parallel import CHUNK, solve_parallel

SCRIPT = Path(sys.executable).parent / "springnet"


def batch(n: int, bad_every: int = 97) -> str:
    docs = []
    for i in range(n):
        k = -1 if i % bad_every == 5 else 100 + i
        name = f"name: s{i}\n" if i % 3 else ""  # some take their default name: file#n
        docs.append(f"{name}mass: 1\nground: [a, b]\nsprings: [[a, mass, {k}], [mass, n, 50], [n, b, 50]]\n")
    return "---\n# a comment between\n---\n".join(docs[:3]) + "---\n" + "---\n".join(docs[3:]) + "---\n"


def test_outcomes_match_one_process() -> None:
    text = batch(3 * CHUNK + 17)
    one = [o.to_dict() for o in solve_text(text, "b.yaml")]
    many = [o.to_dict() for o in solve_parallel(text, "b.yaml", jobs=2)]
    assert many == one
    assert sum("error" in o for o in one) >= 8


def test_a_systems_list_is_solved_in_one_process() -> None:
    text = "systems:\n  - {mass: 1, springs: [[mass, ground, 1]]}\n  - {mass: 1, springs: [[mass, ground, 4]]}\n"
    assert [o.to_dict() for o in solve_parallel(text, jobs=2)] == [o.to_dict() for o in solve_text(text)]


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["ndjson", "json", "csv", "table"])
def test_cli_output_is_identical(tmp_path: Path, fmt: str) -> None:
    path = tmp_path / "b.yaml"
    path.write_text(batch(2 * CHUNK + 3))
    outs = [
        subprocess.run(
            [str(SCRIPT), "solve", str(path), "-f", fmt, "-j", j], capture_output=True, text=True, timeout=120
        )
        for j in ("1", "2")
    ]
    assert outs[0].returncode == outs[1].returncode == 1
    assert outs[0].stdout == outs[1].stdout and outs[0].stderr == outs[1].stderr
    assert outs[0].stdout


@pytest.mark.slow
def test_ndjson_input_on_two_processes(tmp_path: Path) -> None:
    import json

    path = tmp_path / "b.ndjson"
    path.write_text("".join(json.dumps({"mass": 1, "springs": [["mass", "ground", i + 1]]}) + "\n" for i in range(600)))
    done = subprocess.run(
        [str(SCRIPT), "solve", str(path), "-f", "ndjson", "-j", "2"], capture_output=True, text=True, timeout=120
    )
    assert [json.loads(line)["keq"] for line in done.stdout.splitlines()] == [float(i + 1) for i in range(600)]


ODD = [
    "mass: 1\nsprings: [[mass, ground, 1]]\n",
    "~\n",
    "null\n",
    "{}\n",
    "# only a comment\n",
    "? systems\n: - {mass: 3, springs: [[mass, ground, 1]]}\n  - {mass: 4, springs: [[mass, ground, 2]]}\n",
    "systems: []\n",
    "systems: [{mass: 2, springs: [[mass, ground, 3]]}, 7]\n",
    "mass: [\n",
    "mass: -1\nsprings: [[mass, ground, 1]]\n",
    "kind: pendulum\nlength: 2\n",
]


@pytest.fixture
def small_chunks(monkeypatch: pytest.MonkeyPatch) -> None:
    import springnet.parallel

    monkeypatch.setattr(springnet.parallel, "CHUNK", 2)  # so that batches end anywhere


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.sampled_from(ODD), min_size=1, max_size=9), st.sampled_from(["ndjson", "csv", "json"]))
def test_jobs_give_the_same_bytes_for_odd_batches(small_chunks: None, docs: list[str], fmt: str) -> None:
    """Documents with no system, or a list of them, or errors: -j 2 says what -j 1 says."""
    from springnet.render import rendered

    text = "---\n".join(docs)
    alone = [rendered(o, fmt)[:2] for o in solve_text(text, "odd.yaml")]
    shared = [r[:2] for r in solve_parallel(text, "odd.yaml", jobs=2, fmt=fmt)]
    assert shared == alone
