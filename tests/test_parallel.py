"""--jobs: the same output as one process, byte for byte, in input order."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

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
