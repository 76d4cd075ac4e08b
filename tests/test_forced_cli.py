"""Forced vibration from the input: `excitation:`, the steady state in `solve`, and `frf`,
against the closed forms and a complex solve written here."""

from __future__ import annotations

import csv
import io
import json
import math
import textwrap

import numpy as np
import pytest
from typer.testing import CliRunner

from springnet import Failure, solve_text
from springnet.cli import app

runner = CliRunner()

G = 9.80665


def isolator(zeta: float = 0.05, excitation: str = "{force: {amplitude: 250 N}, frequency: 1500 rpm}") -> str:
    """A 100 kg machine on mounts that sag 25 mm under it."""
    k = 100 * G / 0.025
    c = 2 * zeta * math.sqrt(k * 100)
    return f"name: machine\nmass: 100\nsprings: [[mass, ground, {k!r}]]\ndampers: [[mass, ground, {c!r}]]\nexcitation: {excitation}\n"


def closed(r: float, zeta: float) -> tuple[float, float]:
    d = math.sqrt((1 - r * r) ** 2 + (2 * zeta * r) ** 2)
    return 1 / d, math.sqrt(1 + (2 * zeta * r) ** 2) / d


def test_the_issue_s_isolator_passes_2_percent_of_the_force() -> None:
    done = runner.invoke(app, ["solve", "-", "-f", "json"], input=isolator())
    assert done.exit_code == 0, done.stderr
    (obj,) = json.loads(done.stdout)
    state = obj["steady_state"]
    assert obj["frequency"] == pytest.approx(3.15, abs=0.005)
    assert state["transmissibility"] == pytest.approx(0.0206, abs=5e-5)
    assert state["isolation"] == pytest.approx(0.979, abs=5e-4)
    r = 25.0 / obj["frequency"]
    amplification, T = closed(r, 0.05)
    k = 100 * G / 0.025
    assert state["amplitude"]["mass"] == pytest.approx(250 / k * amplification, rel=1e-9)
    assert state["amplification"] == pytest.approx(amplification, rel=1e-9)
    assert state["transmitted_force"] == pytest.approx(250 * T, rel=1e-9)
    assert state["phase"]["mass"] == pytest.approx(math.atan2(2 * 0.05 * r, 1 - r * r), rel=1e-9)


@pytest.mark.parametrize(
    ("base", "to_displacement"),
    [
        ("{displacement: 1 mm}", lambda w: 1e-3),
        ("{velocity: 5 mm/s}", lambda w: 5e-3 / w),
        ("{acceleration: 0.5 g}", lambda w: 0.5 * G / w**2),
    ],
)
def test_moving_supports_give_the_transmissibility_of_motion(base: str, to_displacement: object) -> None:
    (result,) = solve_text(isolator(0.1, f"{{base: {base}, frequency: 10 Hz}}"), "b.yaml")
    assert not isinstance(result, Failure), result
    state = result.to_dict()["steady_state"]
    w = 2 * math.pi * 10
    _, T = closed(10 / result.oscillation.frequency, 0.1)
    Y = to_displacement(w)  # type: ignore[operator]
    assert state["transmissibility"]["mass"] == pytest.approx(T, rel=1e-9)
    assert state["amplitude"]["mass"] == pytest.approx(T * Y, rel=1e-9)


def test_several_masses_steady_state_is_the_complex_solve() -> None:
    text = textwrap.dedent(
        """\
        masses: {floor1: 2000, floor2: 1500}
        springs: [[ground, floor1, 4.0e6], [floor1, floor2, 2.0e6], [floor2, x, 1e6], [x, ground, 1e6]]
        dampers: [[ground, floor1, 8000], [floor1, floor2, 500]]
        excitation: {force: {amplitude: 250 N, at: floor2}, frequency: 6 Hz}
        """
    )
    (result,) = solve_text(text, "t.yaml")
    state = result.to_dict()["steady_state"]
    w = 2 * math.pi * 6
    K = np.array([[6e6, -2e6], [-2e6, 2e6 + 5e5]])
    C = np.array([[8500.0, -500.0], [-500.0, 500.0]])
    X = np.linalg.solve(K - w * w * np.diag([2000.0, 1500.0]) + 1j * w * C, np.array([0, 250.0]))
    assert [state["amplitude"][n] for n in ("floor1", "floor2")] == pytest.approx(np.abs(X), rel=1e-9)
    # The supports take the springs' and dampers' forces to them: 4e6 + iω·8000 at floor1, 5e5 at floor2.
    passed = (4e6 + 1j * w * 8000) * X[0] + 5e5 * X[1]
    assert state["transmitted_force"] == pytest.approx(abs(passed), rel=1e-9)
    assert state["transmissibility"] == pytest.approx(abs(passed) / 250, rel=1e-9)


def test_undamped_at_resonance_is_said_clearly() -> None:
    text = "mass: 1\nsprings: [[mass, ground, 400]]\nexcitation: {force: {amplitude: 1}, frequency: '20 rad/s'}\n"
    done = runner.invoke(app, ["solve", "-", "-f", "json"], input=text)
    assert done.exit_code == 0, done.stderr
    (obj,) = json.loads(done.stdout)
    assert obj["steady_state"] == {
        "frequency": pytest.approx(20 / (2 * math.pi)),
        "excitation": "force",
        "resonance": True,
    }
    assert any("no steady state" in note for note in obj["notes"])


@pytest.mark.parametrize(
    ("excitation", "message"),
    [
        (
            "{force: {amplitude: 1, at: x}}",
            "f.yaml:5: excitation.force.at: node 'x' holds no mass: the force acts at a mass node (mass)",
        ),
        (
            "{force: {amplitude: 1}, base: {displacement: 1 mm}}",
            "f.yaml:5: excitation: give a force ('force: {amplitude, at}') or motion of the supports ('base: ...'): one",
        ),
        (
            "{base: {displacement: 1 mm, velocity: 2 mm/s}}",
            "f.yaml:5: excitation.base: give one of displacement, velocity, acceleration, e.g. {displacement: 1 mm}; "
            "got a mapping",
        ),
        (
            "{force: {amplitude: 1}, frequency: 5 kg}",
            "f.yaml:5: excitation.frequency: expected a frequency (cycles/time), got mass ('5 kg')",
        ),
        (
            "{force: {amplitude: -3 N}}",
            "f.yaml:5: excitation.force.amplitude: the force must be a positive finite number, got '-3 N'",
        ),
    ],
)
def test_bad_excitations_are_located(excitation: str, message: str) -> None:
    text = isolator(excitation=excitation)
    text = "# a machine\n" * 0 + text
    lines = text.splitlines()
    assert lines[4].startswith("excitation")
    assert [str(o.error) for o in solve_text(text, "f.yaml") if isinstance(o, Failure)] == [message]


def test_frf_csv_is_the_closed_form_at_every_frequency() -> None:
    done = runner.invoke(app, ["frf", "-", "--from", "0.5", "--to", "60", "--points", "50"], input=isolator(0.02))
    assert done.exit_code == 0, done.stderr
    rows = list(csv.reader(io.StringIO(done.stdout)))
    assert rows[0] == ["name", "source", "frequency", "node", "magnitude", "phase", "real", "imag"]
    k = 100 * G / 0.025
    fn = math.sqrt(k / 100) / (2 * math.pi)
    assert len(rows) > 51  # 50, and more about the resonance
    for name, _, f, node, magnitude, phase, real, imag in rows[1:]:
        assert (name, node) == ("machine", "mass")
        amplification, _ = closed(float(f) / fn, 0.02)
        assert float(magnitude) * k == pytest.approx(amplification, rel=1e-9)
        assert complex(float(real), float(imag)) == pytest.approx(
            float(magnitude) * np.exp(1j * float(phase)), rel=1e-9
        )


def test_frf_json_has_peaks_with_their_half_power_damping() -> None:
    done = runner.invoke(app, ["frf", "-", "--from", "1", "--to", "10", "-f", "json"], input=isolator(0.02))
    (obj,) = json.loads(done.stdout)
    (peak,) = obj["peaks"]["mass"]
    assert peak["damping_ratio"] == pytest.approx(0.02, rel=0.01)
    assert peak["quality_factor"] == pytest.approx(1 / (2 * peak["damping_ratio"]))
    assert len(obj["frequency"]) == len(obj["response"]["mass"]["magnitude"])


def test_frf_transmissibility_of_the_isolator() -> None:
    done = runner.invoke(
        app,
        [
            "frf",
            "-",
            "--from",
            "25",
            "--to",
            "26",
            "--points",
            "3",
            "--spacing",
            "linear",
            "--quantity",
            "transmissibility",
        ],
        input=isolator(),
    )
    rows = list(csv.reader(io.StringIO(done.stdout)))
    assert rows[1][2:4] == ["25.0", "supports"] and float(rows[1][4]) == pytest.approx(0.0206, abs=5e-5)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--from", "0"], "Invalid value for '--from': must be a positive finite frequency, got '0'"),
        (["--from", "10", "--to", "5"], "Invalid value for '--to': must be above --from (10)"),
        (["--from", "3 kg"], "Invalid value for '--from': expected a frequency (cycles/time), got mass ('3 kg')"),
    ],
)
def test_frf_band_errors_are_usage_errors(args: list[str], message: str) -> None:
    done = runner.invoke(app, ["frf", "-", *args], input=isolator(), env={"COLUMNS": "200"})
    assert done.exit_code == 2
    lines = done.stderr.splitlines()
    assert " ".join(line.strip("│ ") for line in lines[3:-1]) == message


def test_frf_csv_is_the_same_whether_names_need_quoting_or_not() -> None:
    """The quick path (lines made directly) writes what the csv module writes."""
    plain = runner.invoke(app, ["frf", "-", "--points", "20"], input=isolator(0.1)).stdout
    quoted = runner.invoke(app, ["frf", "-", "--points", "20"], input=isolator(0.1).replace("machine", '"a,b"'))
    rows = list(csv.reader(io.StringIO(quoted.stdout)))
    assert rows[1][0] == "a,b"
    assert [r[2:] for r in rows] == [r[2:] for r in csv.reader(io.StringIO(plain))]


def test_frf_draws_a_bode_plot(tmp_path: object) -> None:
    from pathlib import Path

    path = Path(str(tmp_path)) / "bode.svg"
    done = runner.invoke(app, ["frf", "examples/two-storey.yaml", "--from", "1", "--to", "30", "-o", str(path)])
    assert done.exit_code == 0, done.stderr
    assert done.stderr.startswith(f"wrote {path} (") and path.read_text().lstrip().startswith("<?xml")


def integrated(M: np.ndarray, C: np.ndarray, K: np.ndarray, F: np.ndarray, w: float, x0: np.ndarray, t: np.ndarray):
    """M ẍ + C ẋ + K x = F cos ωt, integrated here (an oracle of its own)."""
    from scipy.integrate import solve_ivp

    n = len(x0)
    inverse = np.linalg.inv(M)

    def rate(time: float, z: np.ndarray) -> np.ndarray:
        x, v = z[:n], z[n:]
        return np.concatenate([v, inverse @ (F * math.cos(w * time) - C @ v - K @ x)])

    done = solve_ivp(rate, (t[0], t[-1]), np.concatenate([x0, np.zeros(n)]), t_eval=t, rtol=1e-11, atol=1e-14)
    return done.y[:n].T


def test_a_driven_mass_moves_as_an_integration_says_transient_and_all() -> None:
    from springnet.pipeline import response

    text = "mass: 2\nsprings: [[mass, ground, 800]]\ndampers: [[mass, ground, 4]]\n"
    text += "initial: {x0: 0.01}\nexcitation: {force: {amplitude: 5}, frequency: 3 Hz}\n"
    (result,) = solve_text(text, "d.yaml")
    motion = response(result, duration=2.0, points=400)
    assert motion.motion.startswith("linear, steady state at 3 Hz")
    expected = integrated(
        np.eye(1) * 2, np.eye(1) * 4, np.eye(1) * 800, np.array([5.0]), 6 * math.pi, np.array([0.01]), motion.t
    )
    assert np.allclose(motion.x, expected[:, 0], rtol=1e-7, atol=1e-9)
    assert np.allclose(2 * motion.a + 4 * motion.v + 800 * motion.x, 5 * np.cos(6 * math.pi * motion.t), atol=1e-8)


def test_two_driven_masses_move_as_an_integration_says() -> None:
    from springnet.pipeline import response

    text = textwrap.dedent(
        """\
        masses: {a: 1, b: 2}
        springs: [[ground, a, 100], [a, b, 50]]
        dampers: [[ground, a, 0.4], [a, b, 0.1]]
        initial: {b: {x0: 0.02}}
        excitation: {force: {amplitude: 3, at: b}, frequency: 1.1 Hz}
        """
    )
    (result,) = solve_text(text, "d.yaml")
    motion = response(result, duration=3.0, points=300)
    K = np.array([[150.0, -50.0], [-50.0, 50.0]])
    C = np.array([[0.5, -0.1], [-0.1, 0.1]])
    expected = integrated(
        np.diag([1.0, 2.0]), C, K, np.array([0.0, 3.0]), 2.2 * math.pi, np.array([0.0, 0.02]), motion.t
    )
    assert np.allclose(motion.x, expected, rtol=1e-7, atol=1e-9)


def test_the_table_shows_the_steady_state() -> None:
    table = runner.invoke(app, ["solve", "examples/machine-on-mounts.yaml"]).stdout
    assert "machine-on-mounts: steady state under a force at 25 Hz (the supports take 5.1543 N: T = 0.0206172" in table
    assert "isolation 97.94%" in table
    text = "mass: 1\nsprings: [[mass, ground, 400]]\nexcitation: {force: {amplitude: 1}, frequency: '20 rad/s'}\n"
    assert "a natural frequency, undamped: no steady state" in runner.invoke(app, ["solve", "-"], input=text).stdout


def test_design_finds_the_mount_for_an_isolation_target() -> None:
    """The stiffness that passes 10% of the force at 25 Hz: T(k) = 0.1 in the closed form."""
    text = "name: m\nmass: 100\nsprings: [{name: mount, between: [mass, ground], k: 40000}]\ndampers: [[mass, ground, 200]]\n"
    done = runner.invoke(
        app, ["design", "-", "--vary", "mount", "--target", "90% isolation at 1500 rpm", "-f", "json"], input=text
    )
    assert done.exit_code == 0, done.stderr
    rows = json.loads(done.stdout)
    assert rows and all(row["quantity"] == "isolation" for row in rows)
    for row in rows:
        k, w = row["value"], 50 * math.pi
        T = abs(k + 1j * w * 200) / abs(k - 100 * w * w + 1j * w * 200)
        assert T == pytest.approx(0.1, rel=1e-9)
        assert row["achieved"] == pytest.approx(0.9, rel=1e-12)


@pytest.mark.parametrize(
    ("target", "message"),
    [
        ("100% isolation at 25 Hz", "Invalid value for '--target': an isolation is above 0% and below 100%, got 100%"),
        (
            "90% isolation at 5 kg",
            "Invalid value for '--target': expected a frequency (cycles/time), got mass ('5 kg')",
        ),
    ],
)
def test_bad_isolation_targets_are_usage_errors(target: str, message: str) -> None:
    done = runner.invoke(
        app, ["design", "-", "--vary", "k1", "--target", target], input=isolator(), env={"COLUMNS": "200"}
    )
    assert done.exit_code == 2
    assert " ".join(line.strip("│ ") for line in done.stderr.splitlines()[3:-1]) == message


def test_the_steady_state_in_json_takes_the_output_units() -> None:
    """Every dimensioned figure of the steady state follows --units (mm, rpm, lbf…), the
    ratios stay plain, and the `units` map names each converted field."""
    si = json.loads(runner.invoke(app, ["solve", "-", "-f", "json"], input=isolator()).stdout)[0]["steady_state"]
    args = ["solve", "-", "-f", "json", "--length-unit", "mm", "--frequency-unit", "rpm", "--angle-unit", "deg"]
    done = runner.invoke(app, [*args, "--force-unit", "lbf"], input=isolator())
    assert done.exit_code == 0, done.stderr
    (obj,) = json.loads(done.stdout)
    state = obj["steady_state"]
    assert state["frequency"] == pytest.approx(1500, rel=1e-12)
    assert state["amplitude"]["mass"] == pytest.approx(si["amplitude"]["mass"] * 1000, rel=1e-12)
    assert state["phase"]["mass"] == pytest.approx(math.degrees(si["phase"]["mass"]), rel=1e-12)
    assert state["transmitted_force"] == pytest.approx(si["transmitted_force"] / 4.4482216152605, rel=1e-12)
    assert state["transmissibility"] == si["transmissibility"] and state["isolation"] == si["isolation"]
    units = obj["units"]
    assert (units["steady_state.amplitude"], units["steady_state.frequency"]) == ("mm", "rpm")
    assert (units["steady_state.phase"], units["steady_state.transmitted_force"]) == ("deg", "lbf")


def test_a_rotor_passes_a_torque_to_its_supports() -> None:
    """A torsional system's supports take a torque: the key says so, and its unit is a torque's."""
    text = textwrap.dedent(
        """\
        kind: torsional
        inertia: 0.5
        springs: [[mass, ground, 2000]]
        dampers: [[mass, ground, 1.0]]
        excitation: {force: {amplitude: "10 N*m"}, frequency: 5}
        """
    )
    done = runner.invoke(app, ["solve", "-", "-f", "json", "--torque-unit", "N*mm"], input=text)
    assert done.exit_code == 0, done.stderr
    (obj,) = json.loads(done.stdout)
    state = obj["steady_state"]
    assert "transmitted_force" not in state
    w = 2 * math.pi * 5
    X = 10 / complex(2000 - 0.5 * w * w, w * 1.0)
    assert state["transmitted_torque"] == pytest.approx(abs(complex(2000, w) * X) * 1000, rel=1e-9)
    assert obj["units"]["steady_state.transmitted_torque"] == "N*mm"
    table = runner.invoke(app, ["solve", "-"], input=text, env={"COLUMNS": "200"})
    assert "the supports take" in table.stdout and "N·m" in table.stdout


def test_an_undamped_mass_driven_at_resonance_grows_as_t_sin_wt() -> None:
    """x = x0·cos ωt + v0/ω·sin ωt + F·t·sin ωt / (2mω): the closed form, never a refusal or NaN."""
    from springnet.pipeline import response

    m, k, F, x0, v0 = 4.0, 400.0, 2.0, 0.01, -0.3
    text = f"mass: {m}\nsprings: [[mass, ground, {k}]]\ninitial: {{x0: {x0}, v0: {v0}}}\n"
    text += "excitation: {force: {amplitude: 2}, frequency: '10 rad/s'}\n"
    (result,) = solve_text(text, "r.yaml")
    motion = response(result, duration=5.0, points=301)
    assert "grows as t" in motion.motion
    w, t = 10.0, motion.t
    x = x0 * np.cos(w * t) + v0 / w * np.sin(w * t) + F * t * np.sin(w * t) / (2 * m * w)
    assert np.allclose(motion.x, x, rtol=1e-9, atol=1e-12)
    assert np.allclose(m * motion.a + k * motion.x, F * np.cos(w * t), atol=1e-9)
    v = -x0 * w * np.sin(w * t) + v0 * np.cos(w * t) + F * (np.sin(w * t) + w * t * np.cos(w * t)) / (2 * m * w)
    assert np.allclose(motion.v, v, rtol=1e-9, atol=1e-12)


def test_two_undamped_masses_driven_at_a_mode_grow_as_an_integration_says() -> None:
    """Two equal masses on mounts k, coupled by kc: the in-phase mode is at √(k/m) = 10 rad/s;
    driven there, under a force and under base motion, against a direct integration."""
    from springnet.pipeline import response

    for drive, F in (("force: {amplitude: 3, at: b}", np.array([0.0, 3.0])), ("base: {displacement: 1 mm}", None)):
        text = textwrap.dedent(
            f"""\
            masses: {{a: 10, b: 10}}
            springs: [[ground, a, 1000], [ground, b, 1000], [a, b, 250]]
            initial: {{a: {{x0: 0.002}}}}
            excitation: {{{drive}, frequency: '10 rad/s'}}
            """
        )
        (result,) = solve_text(text, "r.yaml")
        motion = response(result, duration=4.0, points=200)
        assert "grows as t" in motion.motion
        K = np.array([[1250.0, -250.0], [-250.0, 1250.0]])
        force = F if F is not None else np.array([1000.0, 1000.0]) * 1e-3  # K_g·y
        expected = integrated(np.eye(2) * 10, np.zeros((2, 2)), K, force, 10.0, np.array([0.002, 0.0]), motion.t)
        assert np.allclose(motion.x, expected, rtol=1e-7, atol=1e-9)
        assert np.abs(motion.x[-1]).max() > 5 * np.abs(motion.x[:20]).max()  # it grows


def test_a_dampers_blind_spot_at_resonance_is_refused_clearly() -> None:
    """A damper between two equal masses cannot touch their in-phase mode: driven there, the
    motion grows, and springnet says why rather than sampling a wrong steady state."""
    text = textwrap.dedent(
        """\
        masses: {a: 10, b: 10}
        springs: [[ground, a, 1000], [ground, b, 1000], [a, b, 250]]
        dampers: [[a, b, 5]]
        excitation: {base: {displacement: 1 mm}, frequency: '10 rad/s'}
        """
    )
    done = runner.invoke(app, ["response", "-", "--duration", "1"], input=text)
    assert done.exit_code != 0
    assert "<stdin>:1: driven at the frequency of a mode that its dampers do not reach" in done.stderr


def _response(count: int, nodes: int, seed: int) -> object:
    """A made-up response: numbers of every size (and many of 10⁻⁵ to 10⁻⁹, which orjson
    writes otherwise than repr), some zero."""
    from springnet.pipeline import FrequencyResponse

    rng = np.random.default_rng(seed)
    size = 10.0 ** rng.uniform(-12, 4, (count, nodes))
    values = (rng.standard_normal((count, nodes)) + 1j * rng.standard_normal((count, nodes))) * size
    values[rng.random((count, nodes)) < 0.05] = 0
    values.real[rng.random((count, nodes)) < 0.05] = -0.0
    hz = np.sort(10 ** rng.uniform(-7, 7, count))
    names = tuple(f"n{i}é" for i in range(nodes))
    return FrequencyResponse("chain", "f.yaml#1", "receptance", "force", names, hz, values, {})


def _csv_module(item: object) -> str:
    """What the csv module writes of a response, a row a frequency of each node."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["name", "source", "frequency", "node", "magnitude", "phase", "real", "imag"])
    for j, node in enumerate(item.nodes):
        h = item.values[:, j]
        for f, m, p, x, y in zip(item.frequency, np.abs(h), np.angle(h), h.real, h.imag, strict=True):
            writer.writerow([item.name, item.source, float(f), node, float(m), float(p), float(x), float(y)])
    return out.getvalue()


@pytest.mark.parametrize(("count", "nodes"), [(1, 1), (7, 3000), (5000, 3), (20000, 4), (300, 500)])
def test_the_quick_csv_is_what_the_csv_module_writes(count: int, nodes: int) -> None:
    """orjson's numbers, edited where its form is not repr's (10⁻⁵ to 10⁻⁹), a node or many
    at a time: the same bytes."""
    from springnet import render

    assert render._quick_floats()  # this orjson writes as the rule says: the quick path is the one tested
    item = _response(count, nodes, count + nodes)
    out = io.StringIO()
    assert list(render.write_frf([item], out, "csv")) == [item]
    assert out.getvalue() == _csv_module(item)


def test_without_the_quick_numbers_the_csv_is_the_same(monkeypatch: pytest.MonkeyPatch) -> None:
    from springnet import render

    item = _response(300, 4, 1)
    quick = io.StringIO()
    list(render.write_frf([item], quick, "csv"))
    monkeypatch.setattr(render, "_QUICK", [False])
    plain = io.StringIO()
    list(render.write_frf([item], plain, "csv"))
    assert quick.getvalue() == plain.getvalue() == _csv_module(item)


def test_a_frequency_response_pickles_with_its_peaks() -> None:
    import pickle

    from springnet.pipeline import frequency_response

    (result,) = solve_text(isolator(0.02), "f.yaml")
    response = frequency_response(result, 1.0, 10.0, 50)
    again = pickle.loads(pickle.dumps(response))
    assert dict(again.peaks) == dict(response.peaks) and len(again.peaks["mass"]) == 1


def test_frf_takes_the_frequency_and_angle_units() -> None:
    """--frequency-unit and --angle-unit convert the curve's frequencies, the phase and the
    peaks' frequencies (rpm = 60·Hz, deg = 180/π·rad); the magnitudes stay SI."""
    base = ["frf", "examples/two-storey.yaml", "--from", "1", "--to", "30", "--points", "40"]
    si = runner.invoke(app, [*base, "-f", "json"])
    done = runner.invoke(app, [*base, "-f", "json", "--frequency-unit", "rpm", "--angle-unit", "deg"])
    assert si.exit_code == 0 and done.exit_code == 0, done.stderr
    (plain,), (turned,) = json.loads(si.stdout), json.loads(done.stdout)
    assert turned["frequency"] == pytest.approx([60 * f for f in plain["frequency"]], rel=1e-15)
    for node in plain["nodes"]:
        a, b = plain["response"][node], turned["response"][node]
        assert b["magnitude"] == a["magnitude"] and b["real"] == a["real"]
        assert b["phase"] == pytest.approx([math.degrees(p) for p in a["phase"]], rel=1e-15)
        assert [p["frequency"] for p in turned["peaks"][node]] == pytest.approx(
            [60 * p["frequency"] for p in plain["peaks"][node]], rel=1e-15
        )
    assert turned["units"] == {"frequency": "rpm", "phase": "deg", "peaks.frequency": "rpm"}
    rows = list(
        csv.reader(io.StringIO(runner.invoke(app, [*base, "--frequency-unit", "rpm", "--angle-unit", "deg"]).stdout))
    )
    assert rows[0] == ["name", "source", "frequency[rpm]", "node", "magnitude", "phase[deg]", "real", "imag"]
    assert float(rows[1][2]) == pytest.approx(60 * plain["frequency"][0], rel=1e-15)
    table = runner.invoke(app, [*base, "-f", "table", "--frequency-unit", "rpm"], env={"COLUMNS": "200"}).stdout
    assert "f (rpm)" in table
