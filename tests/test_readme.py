"""The README stays true: every command it shows runs, and its examples say what happens."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from springnet import solve_text

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def console_commands() -> list[str]:
    return [line[2:] for block in blocks("console") for line in block.splitlines() if line.startswith("$ ")]


def test_the_two_first_commands_are_what_ci_runs() -> None:
    install, test = (block.strip() for block in blocks("sh")[:2])
    assert install == "pip install . && springnet solve examples/fig-2-8.yaml"
    assert test == "pip install -e '.[test]' && pytest"
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert install in ci and test in ci


@pytest.mark.slow
@pytest.mark.parametrize("command", console_commands())
def test_console_command_runs(command: str, tmp_path: Path) -> None:
    if "jq" in command.split() and shutil.which("jq") is None:
        pytest.skip("jq is not installed here")
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    # In a folder of its own beside a copy of the examples: pictures must not land in the checkout.
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    shutil.copytree(ROOT / "springnet", tmp_path / "springnet", ignore=shutil.ignore_patterns("__pycache__"))
    done = subprocess.run(
        ["bash", "-o", "pipefail", "-c", command], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    pictures = [w for w in command.split() if w.endswith((".svg", ".png", ".pdf"))]
    assert done.stdout.strip() or pictures, "the command printed nothing"
    # Nothing on stderr but the warnings an example shows on purpose (springs that carry no
    # load), notes (a design with two roots) and what a picture command wrote.
    said = done.stderr.splitlines()
    assert all(": warning: " in line or ": note: " in line or line.startswith("wrote ") for line in said), done.stderr
    for picture in pictures:
        assert any(line.startswith(f"wrote {picture} (") for line in said), done.stderr


def test_python_example_runs(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    (code,) = blocks("python")
    monkeypatch.chdir(ROOT)
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.startswith("fig-2-8 1600.0 4.50158")


def test_the_error_examples_are_what_springnet_says() -> None:
    (units_block,) = [b for b in blocks("text") if "expected a" in b]
    (warning_block,) = [b for b in blocks("text") if ": warning: " in b]
    (block,) = [b for b in blocks("text") if b not in (units_block, warning_block)]
    shown = block.strip().splitlines()
    wrong_unit = "mass: 1\nsprings:\n  - [mass, ground, '5 kg']\n  - [mass, ground, '25 lb/in']\n"
    assert [
        str(e.error) for e in solve_text(wrong_unit.replace("  - [mass, ground, '25 lb/in']\n", ""), "fig.yaml")
    ] + [
        str(e.error) for e in solve_text(wrong_unit.replace("'5 kg'", "1"), "fig.yaml")
    ] == units_block.strip().splitlines()
    typo = "name: fig\nmass: 2\nsprings:\n  - [ground, mass, 1000]\n  - [mass, grond, 500]\n  - [floor, mass, 300]\n"
    (solved,) = solve_text(typo, "fig.yaml")
    assert [f"fig.yaml:1: warning: fig: {w}" for w in solved.warnings] == warning_block.strip().splitlines()
    fig = (ROOT / "examples" / "fig-2-8.yaml").read_text().splitlines()
    # The schema line and one comment fewer, so that springs[3] sits on line 9 as in the README.
    negative = "\n".join(fig[2:10] + ["  - {name: k4, between: [mass, floor], k: -5}"]) + "\n"
    typo = "\n".join(fig[2:10] + ["  - {name: k4, betwen: [mass, floor], k: 300}"]) + "\n"
    duplicate = "mass: 1\nmass: 2\nsprings: [[mass, ground, 1]]\n"
    said = [str(next(iter(solve_text(text, "fig.yaml"))).error) for text in (negative, typo, duplicate)]
    assert said == shown
