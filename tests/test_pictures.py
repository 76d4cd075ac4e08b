"""Pictures, sweeps and design: files of the right format, sweeps equal to single solves,
designs that meet their targets when substituted back."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from springnet import load, solve_system
from springnet.cli import app
from springnet.design import Range, design, vary

ROOT = Path(__file__).resolve().parent.parent
FIG = str(ROOT / "examples" / "fig-2-8.yaml")
DAMPED = str(ROOT / "examples" / "damped.yaml")
SIGNATURES = {".png": b"\x89PNG\r\n\x1a\n", ".pdf": b"%PDF", ".svg": b"<?xml"}
runner = CliRunner()


@pytest.mark.parametrize("suffix", [".svg", ".png", ".pdf"])
def test_draw_writes_the_requested_format(tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"net{suffix}"
    result = runner.invoke(app, ["draw", FIG, str(ROOT / "examples" / "bridge.yaml"), "-o", str(out)])
    assert result.exit_code == 0, result.stderr
    data = out.read_bytes()
    assert data.startswith(SIGNATURES[suffix]) and len(data) > 5000
    if suffix == ".svg":
        assert b"<svg" in data


def test_draw_steps_and_refusals(tmp_path: Path) -> None:
    out = tmp_path / "steps.png"
    assert runner.invoke(app, ["draw", FIG, "--steps", "-o", str(out)]).exit_code == 0
    assert out.read_bytes().startswith(SIGNATURES[".png"])
    bad = runner.invoke(app, ["draw", FIG, "-o", str(tmp_path / "net.txt")])
    assert bad.exit_code == 2 and "a picture is .svg, .png or .pdf" in bad.stderr
    big = tmp_path / "big.yaml"
    nodes = ["mass", *(f"n{i}" for i in range(500)), "ground"]
    big.write_text(
        "mass: 1\nsprings:\n" + "".join(f"  - [{a}, {b}, 1]\n" for a, b in zip(nodes, nodes[1:], strict=False))
    )
    refused = runner.invoke(app, ["draw", str(big), "-o", str(tmp_path / "big.svg")])
    assert refused.exit_code == 1 and "too many to draw" in refused.stderr


def test_plot_one_figure_or_one_per_system(tmp_path: Path) -> None:
    out = tmp_path / "motion.png"
    assert runner.invoke(app, ["plot", DAMPED, "-o", str(out)]).exit_code == 0
    assert out.read_bytes().startswith(SIGNATURES[".png"])
    assert runner.invoke(app, ["plot", DAMPED, "-o", str(tmp_path / "each.svg"), "--each"]).exit_code == 0
    assert sorted(p.name for p in tmp_path.glob("each-*.svg")) == [
        "each-critically-damped.svg",
        "each-overdamped.svg",
        "each-underdamped.svg",
    ]
    assert runner.invoke(app, ["plot", FIG, "-o", str(tmp_path / "none.png")]).exit_code == 1  # no initial conditions


def test_range_includes_its_stop() -> None:
    assert Range.parse("100:2000:50").values()[-1] == 2000.0
    assert len(Range.parse("100:2000:50").values()) == 39
    assert Range.parse("0.1:0.3:0.1").values() == [0.1, 0.2, 0.3]  # decimal steps: no 0.30000000000000004
    assert Range.parse("0:1:0.1").values()[3] == 0.3


def test_sweep_values_equal_single_solves(tmp_path: Path) -> None:
    picture = tmp_path / "sweep.png"
    result = runner.invoke(app, ["sweep", FIG, "--vary", "k3=100:2000:50", "-f", "csv", "-o", str(picture)])
    assert result.exit_code == 0, result.stderr
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert list(rows[0]) == ["name", "k3", "keq", "frequency", "damping_ratio", "error"]
    assert len(rows) == 39 and float(rows[-1]["k3"]) == 2000.0
    (system,) = load(Path(FIG).read_text())
    for row in rows[::7]:
        single = solve_system(vary(system, "k3", float(row["k3"])))
        assert float(row["keq"]) == single.reduction.keq
        assert float(row["frequency"]) == single.oscillation.frequency
    assert picture.read_bytes().startswith(SIGNATURES[".png"])


def test_sweep_damping_and_unknown_parameters() -> None:
    result = runner.invoke(app, ["sweep", DAMPED, "--vary", "c1=10:30:10", "-f", "json"])
    rows = json.loads(result.stdout)
    first = [r for r in rows if r["name"] == "underdamped"]
    assert [r["damping_ratio"] for r in first] == pytest.approx([10 / 40, 20 / 40, 30 / 40])
    assert result.exit_code == 1  # the other systems have no damper c1
    assert "no parameter 'c1' to vary; it has: mass, gravity, k1, dashpot" in result.stderr
    assert runner.invoke(app, ["sweep", FIG, "--vary", "k3=5:1"]).exit_code == 2


@pytest.mark.parametrize(("parameter", "target"), [("k3", 5.0), ("mass", 3.0), ("k1", 4.7), ("k5", 6.0)])
def test_design_meets_a_target_frequency(parameter: str, target: float) -> None:
    (system,) = load(Path(FIG).read_text())
    (found,) = design(system, parameter, target)
    check = solve_system(vary(system, parameter, found.value))
    assert check.oscillation.frequency == pytest.approx(target, rel=1e-9)
    assert found.achieved == pytest.approx(target, rel=1e-9)


def test_design_by_hand_and_damping_ratio() -> None:
    (system,) = load(Path(FIG).read_text())
    k3 = design(system, "k3", 5.0)[0].value
    assert k3 == pytest.approx(2.0 * (2 * math.pi * 5.0) ** 2 - 1100.0, rel=1e-12)  # keq = m ω² = 500 + k3 + 600
    (underdamped, *_) = load(Path(DAMPED).read_text())
    c = design(underdamped, "c1", 0.7, "damping_ratio")[0].value
    assert c == pytest.approx(0.7 * 2 * math.sqrt(400 * 1.0), rel=1e-12)


def test_design_out_of_reach_and_json() -> None:
    out = runner.invoke(app, ["design", FIG, "--target", "1 Hz", "--vary", "k3"])
    assert out.exit_code == 1
    assert out.stderr.endswith(
        "fig-2-8: the target 1 Hz cannot be reached by varying k3: f tends to 3.73251 Hz as k3 → 0 "
        "and grows without bound as k3 → ∞\n"
    )
    (row,) = json.loads(runner.invoke(app, ["design", FIG, "--target", "300 rpm", "--vary", "k3", "-f", "json"]).stdout)
    assert set(row) == {"name", "parameter", "value", "target", "achieved", "quantity"}
    assert row["target"] == pytest.approx(5.0) and row["achieved"] == pytest.approx(5.0, rel=1e-9)
    assert runner.invoke(app, ["design", FIG, "--vary", "k3"]).exit_code == 2
    table = runner.invoke(app, ["design", FIG, "--target", "5 Hz", "--vary", "k3"]).stdout
    assert "value (N/m)" in table and "achieved (Hz)" in table
    typo = runner.invoke(app, ["sweep", FIG, "--vary", "k33=1:2:1"])
    assert "did you mean 'k3'?" in typo.stderr
    assert "k3 (N/m)" in runner.invoke(app, ["sweep", FIG, "--vary", "k3=100:200:50"]).stdout


def test_a_picture_that_cannot_be_written_is_a_message_and_never_over_an_input(tmp_path: Path) -> None:
    for command in (["plot", DAMPED], ["draw", FIG], ["sweep", FIG, "--vary", "k3=1:2:1"]):
        done = runner.invoke(app, [*command, "-o", str(tmp_path / "no" / "such" / "x.png")])
        assert done.exit_code == 1
        assert (
            done.stderr == f"springnet: cannot write {tmp_path / 'no' / 'such' / 'x.png'}: No such file or directory\n"
        )
    picture = tmp_path / "d.svg"
    picture.write_text(Path(DAMPED).read_text())
    done = runner.invoke(app, ["plot", str(picture), "-o", str(picture)])
    assert done.exit_code == 2 and "is one of the inputs: refusing to write over it" in done.stderr
    assert picture.read_text() == Path(DAMPED).read_text()
    # Written whole, in place: an existing picture keeps its mode; no temporary file is left.
    target = tmp_path / "r.png"
    target.write_bytes(b"old")
    target.chmod(0o640)
    assert runner.invoke(app, ["plot", DAMPED, "-o", str(target)]).exit_code == 0
    assert target.read_bytes().startswith(SIGNATURES[".png"]) and (target.stat().st_mode & 0o777) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.svg", "r.png"]


def test_long_names_are_clipped_in_pictures_and_messages(tmp_path: Path) -> None:
    from springnet.draw import LABEL, _clip

    assert _clip("n" * 300) == "n" * (LABEL - 1) + "…" and _clip("a$b$") == r"a\$b\$"  # drawn as written
    path = tmp_path / "long.yaml"
    path.write_text(
        f'name: "{"n" * 300}"\nmass: 1\nsprings: [{{name: "{"s" * 400}", between: [mass, far]}}, [mass, ground, 2]]\n'.replace(
            "far]}", "far], k: 1}"
        )
    )
    done = runner.invoke(app, ["draw", str(path), "-o", str(tmp_path / "long.svg")])
    assert done.exit_code == 0 and (tmp_path / "long.svg").stat().st_size > 0
    (warning,) = [line for line in done.stderr.splitlines() if ": warning: " in line]
    assert len(warning) < 400 and "…" in warning


# Several masses, rigid links and mode shapes: drawn by the functions themselves, onto a stream.

TWO_STOREY = """\
name: two-storey
masses: {floor1: 2000, floor2: "1.5 t"}
springs: [[ground, floor1, 4e6], [floor1, floor2, 2e6]]
"""
CHAIN = (
    "name: chain\nmasses: {"
    + ", ".join(f"m{i}: 1" for i in range(100))
    + "}\nsprings: [[ground, m0, 1000], "
    + ", ".join(f"[m{i}, m{i + 1}, 1000]" for i in range(99))
    + "]\n"
)
FREE_PAIR = "name: free pair\nmasses: {a: 1, b: 2}\nsprings: [[a, b, 100]]\n"
SHAFT = """\
name: shaft
kind: torsional
inertias: {rotor: "0.5 kg*m^2", flywheel: 2}
springs: [[ground, rotor, 1000], [rotor, flywheel, 500]]
"""
# Massless nodes, a rigid link among them, a dead end, parallel springs and a core the rules
# cannot reduce (condensed: a nodal step).
CORE = """\
name: core
masses: {a: 1, b: 2}
dampers: [[a, ground, 3]]
springs:
  - [ground, x, 100]
  - [x, a, 100]
  - [a, y, 5]
  - [y, b, 7]
  - [b, z, 3]
  - [a, z, 3]
  - [x, z, 1]
  - [z, ground, 8]
  - [a, b, 1]
  - [a, b, 2]
  - [b, w, 1]
  - {name: r, between: [y, q], k: rigid}
  - [q, ground, 4]
"""


def _modal(text: str) -> Any:
    from springnet import solve_text
    from springnet.model import ModalResult

    (result,) = solve_text(text, "f.yaml")
    assert isinstance(result, ModalResult), result
    return result


def _figures(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The figures the drawing functions save, kept to be looked at (and saved all the same)."""
    import springnet.draw as draw_module

    kept: list[Any] = []
    save = draw_module._save

    def keep(fig: Any, out: Any, fmt: str) -> None:
        kept.append(fig)
        save(fig, out, fmt)

    monkeypatch.setattr(draw_module, "_save", keep)
    return kept


def test_draw_steps_of_a_network_with_a_rigid_link(tmp_path: Path) -> None:
    out = tmp_path / "x.svg"
    done = runner.invoke(app, ["draw", str(ROOT / "examples" / "rigid-frame.yaml"), "--steps", "-o", str(out)])
    assert done.exit_code == 0, done.stderr
    assert out.read_bytes().startswith(SIGNATURES[".svg"])


def test_a_rigid_link_joins_its_nodes_and_their_springs_keep_their_names() -> None:
    from springnet.draw import _stages, draw

    (result,) = [solve_system(s) for s in load((ROOT / "examples" / "rigid-frame.yaml").read_text())]
    stages = _stages(result.system, result.reduction.steps)
    title, joined = stages[1]
    assert title == "1. rigid frame"
    assert {(frozenset((a, b)), key) for a, b, key in joined.edges(keys=True)} == {
        (frozenset(("motor", "frame-left")), "shaft-mount"),
        (frozenset(("frame-left", "ground")), "iso-left"),
        (frozenset(("frame-left", "ground")), "iso-right"),  # moved from frame-right, its name kept
        (frozenset(("motor", "ground")), "stay"),
    }
    assert "frame-right" not in joined and "frame-left" in joined
    assert [k for *_, k in stages[-1][1].edges(keys=True)] == ["P2"]
    for fmt, signature in (("svg", SIGNATURES[".svg"]), ("png", SIGNATURES[".png"])):
        stream = io.BytesIO()
        draw([result], stream, fmt, steps=True)
        assert stream.getvalue().startswith(signature)


@pytest.mark.parametrize(
    "text", [TWO_STOREY, CHAIN, FREE_PAIR, SHAFT, CORE], ids=["two", "chain", "free", "shaft", "core"]
)
@pytest.mark.parametrize("fmt", ["svg", "png"])
def test_several_masses_draw_as_networks_stages_and_mode_shapes(text: str, fmt: str) -> None:
    from springnet.draw import draw, draw_modes

    result = _modal(text)
    signature = SIGNATURES[f".{fmt}"]
    for picture in (
        lambda out: draw([result], out, fmt),
        lambda out: draw([result], out, fmt, steps=True),
        lambda out: draw_modes(result, out, fmt),
    ):
        stream = io.BytesIO()
        picture(stream)
        assert stream.getvalue().startswith(signature) and len(stream.getvalue()) > 5000


def test_several_masses_have_a_block_each_labelled_with_its_mass() -> None:
    from springnet.draw import _blocks, _graph

    two = _modal(TWO_STOREY).system
    assert _blocks(two) == {"floor1": "floor1\n2000 kg", "floor2": "floor2\n1500 kg"}
    assert _blocks(_modal(SHAFT).system) == {"rotor": "rotor\n0.5 kg·m²", "flywheel": "flywheel\n2 kg·m²"}
    graph = _graph(_modal(CORE).system)
    assert {"a", "b", "x", "y", "z", "w", "q", "ground"} <= set(graph)
    assert graph.edges["a", "ground", "c1"]["kind"] == "damper"


def test_the_stages_of_a_condensation_end_in_the_network_k_stands_for() -> None:
    from springnet.draw import _stages

    result = _modal(CORE)
    c = result.condensation
    assert [s.rule for s in c.steps] == ["rigid", "parallel", "dead-end", "nodal"]
    stages = _stages(result.system, c.steps, c)
    assert [t.split(" ")[1] for t, _ in stages[1:]] == ["rigid", "parallel", "dead-end", "nodal"]
    assert "q" not in stages[1][1] and "y" in stages[1][1]  # the rigid link joined q into y
    assert stages[2][1].has_edge("a", "b", key="S1") and not stages[2][1].has_edge("a", "b", key="k9")
    assert "w" in stages[2][1] and "w" not in stages[3][1]  # the dead end is gone
    last = stages[-1][1]
    assert set(last) == {"a", "b", "ground"}
    K = c.stiffness.toarray()
    assert last.edges["a", "b", "K"]["k"] == pytest.approx(-K[0, 1])
    assert last.edges["a", "ground", "K"]["k"] == pytest.approx(K[0].sum())
    assert last.edges["b", "ground", "K"]["k"] == pytest.approx(K[1].sum())


def test_mode_shapes_are_a_panel_a_mode(monkeypatch: pytest.MonkeyPatch) -> None:
    from springnet.draw import draw_modes

    figures = _figures(monkeypatch)
    draw_modes(_modal(FREE_PAIR), io.BytesIO(), "svg")
    (fig,) = figures
    assert [ax.get_title() for ax in fig.axes] == ["mode 1: f = 0 Hz (rigid-body)", "mode 2: f = 1.949 Hz"]
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["a", "b"]
    (shape,) = [line for line in fig.axes[1].get_lines() if line.get_marker() == "o"]
    assert list(shape.get_ydata()) == pytest.approx([1.0, -0.5])
    assert any(line.get_ydata()[0] == 0 == line.get_ydata()[-1] for line in fig.axes[1].get_lines())  # the zero line

    two = _modal(TWO_STOREY)
    draw_modes(two, io.BytesIO(), "png", count=1)
    assert [ax.get_title() for ax in figures[-1].axes] == [f"mode 1: f = {two.fundamental.frequency:.4g} Hz"]
    draw_modes(two, io.BytesIO(), "png", count=10)  # more than there are: all of them
    assert len(figures[-1].axes) == 2
    with pytest.raises(ValueError, match="at least one mode"):
        draw_modes(two, io.BytesIO(), "png", count=0)


def test_mode_shapes_of_many_masses_are_lines_without_node_names(monkeypatch: pytest.MonkeyPatch) -> None:
    from springnet.draw import draw_modes

    figures = _figures(monkeypatch)
    chain = _modal(CHAIN)
    draw_modes(chain, io.BytesIO(), "png")
    (fig,) = figures
    assert len(fig.axes) == 6 and fig.axes[0].get_title().startswith("mode 1: f = ")
    assert fig.get_suptitle() == "chain: mode shapes, 6 of 100"
    for ax in fig.axes:
        assert all(line.get_marker() in ("None", None, "") for line in ax.get_lines())
        assert not any(t.get_text().startswith("m") for t in ax.get_xticklabels())
    draw_modes(chain, io.BytesIO(), "png", count=100)
    assert len(figures[-1].axes) == 24  # at most 24 panels


def test_mode_shapes_of_a_score_of_masses_share_one_axis_of_node_names(monkeypatch: pytest.MonkeyPatch) -> None:
    from springnet.draw import draw_modes

    figures = _figures(monkeypatch)
    twenty = (
        "name: twenty\nmasses: {"
        + ", ".join(f"m{i}: 1" for i in range(20))
        + "}\nsprings: [[ground, m0, 1000], "
        + ", ".join(f"[m{i}, m{i + 1}, 1000]" for i in range(19))
        + "]\n"
    )
    draw_modes(_modal(twenty), io.BytesIO(), "svg", count=3)
    (fig,) = figures
    assert len(fig.axes) == 3
    assert all(line.get_marker() == "o" for ax in fig.axes for line in ax.get_lines() if len(line.get_xdata()) == 20)
    bottom = fig.axes[-1]
    assert [t.get_text() for t in bottom.get_xticklabels()] == [f"m{i}" for i in range(20)]
    assert bottom.get_xlabel() == "node" and fig.axes[0].get_xlabel() == ""
