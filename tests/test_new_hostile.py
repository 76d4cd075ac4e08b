"""A hostile pass over the newest inputs and commands: parts (coils, beams, tubes, angles),
the textbook inputs (static deflection, damping by ratio or decrement, the kinematics), design
and sweep over them, and the driven response at and near resonance.

Oracles: exact fractions of the floats given; mpmath at 80 digits (cos² of an angle written in
degrees, the driven motion from its steady state and free motion, where the cancellation that
floats suffer costs mpmath nothing); closed forms inverted by hand for the designs.
"""

from __future__ import annotations

import json
import math
import textwrap
from fractions import Fraction

import mpmath
import pytest
from typer.testing import CliRunner

from springnet import Failure, solve_text
from springnet.cli import app
from springnet.pipeline import response
from springnet.units import to_si

runner = CliRunner()


def one(text: str):  # noqa: ANN201
    (outcome,) = solve_text(textwrap.dedent(text), "h.yaml")
    assert not isinstance(outcome, Failure), outcome.error
    return outcome


def message(text: str) -> str:
    (outcome,) = solve_text(textwrap.dedent(text), "h.yaml")
    assert isinstance(outcome, Failure), outcome
    return str(outcome.error)


def solve_json(text: str, *args: str) -> dict:
    done = runner.invoke(app, ["solve", "-", "-f", "json", *args], input=textwrap.dedent(text))
    assert done.exit_code == 0, done.stderr
    (out,) = json.loads(done.stdout)
    return out


def beam(support: str, length: str, at: str) -> str:
    return (
        "mass: 1\nsprings:\n"
        f"  - {{between: [ground, mass], beam: {{E: 2e11, I: 1e-9, length: {length}, support: {support}, at: {at}}}}}\n"
    )


# A beam's load at its end, the length and `at` written in two units: 7 in is 177.8 mm, but
# the two round to floats an ulp apart. Between supports k = 3EIL/(a²b²) with b of one ulp
# was 4e36 N/m; a cantilever's tip was "off the beam".


@pytest.mark.parametrize("support", ["simply-supported", "fixed-fixed", "fixed-pinned"])
def test_a_load_at_the_right_support_in_another_unit_is_refused(support: str) -> None:
    assert message(beam(support, "177.8 mm", "7 in")) == (
        "h.yaml:3: springs[0].beam.at: at must be between the supports: 0 < at < length = 0.1778; "
        "at = 0.17779999999999999 is at the right support (within a relative 1e-09)"
    )


def test_a_cantilever_loaded_at_its_tip_in_another_unit_is_loaded_at_its_tip() -> None:
    r = one(beam("cantilever", "7 in", "177.8 mm"))
    L = 7 * 0.0254
    assert 0.1778 > L  # the at as written is beyond the length as written, by its rounding
    assert r.reduction.keq == pytest.approx(3 * 2e11 * 1e-9 / L**3, rel=1e-15)
    (part,) = r.system.parts
    assert dict(part.fields)["at"] == dict(part.fields)["length"]


# An angle near 90° in degrees: cos θ from θ in rad (rounded) kept none of its digits there
# (89.999999999999° gave k·cos²θ 1% off).


@pytest.mark.parametrize(
    ("angle", "number", "per_turn"),
    [
        ("89.99999999 deg", "89.99999999", 360),
        ("89.999999999999 deg", "89.999999999999", 360),
        ("-89.9999999999 deg", "-89.9999999999", 360),
        ("89.99999999°", "89.99999999", 360),
        ("0.2499999999 rev", "0.2499999999", 1),
        ("5399.99999 arcmin", "5399.99999", 21600),
        ("60 deg", "60", 360),
        ("30 deg", "30", 360),
    ],
)
def test_k_along_the_motion_near_90_degrees_keeps_its_digits(angle: str, number: str, per_turn: int) -> None:
    with mpmath.workdps(60):
        exact = float(1000 * mpmath.cos(2 * mpmath.pi * mpmath.mpf(number) / per_turn) ** 2)
    r = one(f"mass: 1\nsprings:\n  - {{between: [ground, mass], k: 1000, angle: {angle}}}\n")
    assert r.reduction.keq == pytest.approx(exact, rel=4e-16, abs=0)


# A tube (and a hollow shaft) with a thin wall: 1 − q⁴ cancelled its digits away.


def exact_annulus(d: float, inner: float) -> Fraction:
    return Fraction(d) ** 4 - Fraction(inner) ** 4


@pytest.mark.parametrize("inner", [0.009999999999, 0.00999999999999, 0.0099, 0.005, 1e-9])
def test_a_thin_tube_keeps_the_digits_of_its_second_moment(inner: float) -> None:
    r = one(
        "mass: 1\nsprings:\n  - {between: [ground, mass], beam: "
        f"{{E: 2e11, section: {{tube: {{d: 0.01, d_inner: {inner}}}}}, length: 1, support: cantilever}}}}\n"
    )
    (part,) = r.system.parts
    assert dict(part.fields)["I"] == pytest.approx(
        float(exact_annulus(0.01, inner) * Fraction(math.pi) / 64), rel=4e-16, abs=0
    )


@pytest.mark.parametrize("inner", [0.009999999999, 0.0099])
def test_a_thin_walled_shaft_keeps_its_digits(inner: float) -> None:
    r = one(
        "kind: torsional\ninertia: 1\nsprings:\n"
        f"  - {{between: [ground, mass], shaft: {{G: 8e10, d: 0.01, d_inner: {inner}, length: 0.5}}}}\n"
    )
    exact = exact_annulus(0.01, inner) * Fraction(math.pi) * Fraction(8e10) / (32 * Fraction(0.5))
    assert r.reduction.keq == pytest.approx(float(exact), rel=4e-16, abs=0)


# static_deflection: k = m·g/δ, m·g overflowing or underflowing on the way; and with a
# weight, k = W/δ (not (W/g)·g/δ, rounded twice).


def test_static_deflection_where_m_g_alone_is_beyond_the_floats() -> None:
    out = solve_json("mass: 1e300\ngravity: 1e10\nstatic_deflection: 1e10\n")
    assert (out["keq"], out["omega"], out["static_deflection"]) == (1e300, 1.0, 1e10)


def test_static_deflection_where_m_g_alone_is_below_the_normal_floats() -> None:
    out = solve_json("mass: 1e-300\ngravity: 1e-10\nstatic_deflection: 1e-10\n")
    assert out["keq"] == float(Fraction(1e-300) * Fraction(1e-10) / Fraction(1e-10))
    assert out["omega"] == pytest.approx(1.0, rel=2.3e-16)


def test_gravity_settles_a_mass_whose_weight_is_beyond_the_floats() -> None:
    out = solve_json("mass: 1e300\ngravity: 1e10\nsprings: [[ground, mass, 1e300]]\n")
    assert out["static_deflection"] == 1e10


@pytest.mark.parametrize("weight", [6.29, 12.58, 15.91, "10 lbf"])
def test_static_deflection_of_a_weight_is_w_over_delta(weight: float | str) -> None:
    out = solve_json(f"weight: {weight}\nstatic_deflection: 0.025\n")
    w = Fraction(weight) if isinstance(weight, float) else Fraction(to_si(weight, "force"))
    assert out["keq"] == float(w / Fraction(0.025))


# A figure derived from a part below the normal floats lost its digits silently (a coil's
# k of 1.25e-321 N/m is a float of three digits).


def test_a_part_whose_stiffness_is_below_the_normal_floats_is_refused() -> None:
    text = "mass: 1e-300\nsprings:\n  - {between: [ground, mass], coil: {G: 1, d: 1e-80, D: 1, n: 1}}\n"
    assert message(text) == (
        "h.yaml:3: springs[0].coil: the coil's stiffness is below the range of floating-point numbers "
        "that keep their precision (1.2e-321, under 2.2e-308)"
    )


def test_kinematics_below_the_normal_floats_are_left_out_and_said() -> None:
    out = solve_json("mass: 1\nsprings: [[ground, mass, 1e-20]]\ninitial: {x0: 1.2345678901234567e-300}\n")
    assert out["amplitude"] == 1.2345678901234567e-300
    assert not {"velocity_amplitude", "acceleration_amplitude", "total_energy"} & set(out)
    assert out["notes"] == [
        f"the {what} is below the range of floating-point numbers that keep their precision: left out"
        for what in ("velocity amplitude ω·A", "acceleration amplitude ω²·A", "total energy ½·k·A²")
    ]


@pytest.mark.parametrize("masses", ["mass: 1", "masses: {a: 1, b: 2}"])
def test_a_decrement_whose_ratio_has_no_digits_is_refused(masses: str) -> None:
    node = "mass" if masses == "mass: 1" else "a"
    text = f"{masses}\nsprings: [[ground, {node}, 1000], [{node}, b, 500]]\ndamping: {{log_decrement: 5e-324}}\n"
    assert message(text) == (
        "h.yaml:3: damping.log_decrement: a logarithmic decrement of 5e-324 is a damping ratio ζ = δ/√(4π² + δ²) "
        "below the range of floating-point numbers that keep their precision (0, under 2.2e-308)"
    )


# design and sweep.

ISOLATOR = "mass: 100\nstatic_deflection: 25 mm\ndamping: {ratio: 0.05}\n"


def design(text: str, *args: str) -> list[dict]:
    done = runner.invoke(app, ["design", "-", "-f", "json", *args], input=textwrap.dedent(text))
    assert done.exit_code == 0, done.stderr
    return json.loads(done.stdout)


def test_the_damping_ratio_is_a_parameter_as_its_path_says() -> None:
    """ζ for 95% isolation at 1500 rpm: T = √(1 + (2ζr)²)/√((1 − r²)² + (2ζr)²) = 0.05, solved for ζ."""
    (row,) = design(ISOLATOR, "--vary", "damping.ratio", "--target", "95% isolation at 1500 rpm")
    r = 25.0 / (math.sqrt(9.80665 / 0.025) / (2 * math.pi))
    T = 0.05
    zeta = math.sqrt((T * T * (1 - r * r) ** 2 - 1) / (4 * r * r * (1 - T * T)))
    assert row["value"] == pytest.approx(zeta, rel=1e-9)


def test_the_cycles_of_a_decay_are_a_parameter() -> None:
    """ζ = 0.1 from x_(n+N)/x_n = 0.5: δ = 2πζ/√(1 − ζ²), N = ln 2/δ."""
    text = "mass: 100\nstatic_deflection: 25 mm\ndamping: {amplitude_ratio: 0.5, cycles: 3}\n"
    (row,) = design(text, "--vary", "damping.cycles", "--target-ratio", "0.1")
    assert row["value"] == pytest.approx(math.log(2) / (2 * math.pi * 0.1 / math.sqrt(1 - 0.01)), rel=1e-12)


def test_an_isolation_out_of_reach_says_how_far_it_reaches() -> None:
    done = runner.invoke(
        app, ["design", "-", "--vary", "damping.ratio", "--target", "99% isolation at 1500 rpm"], input=ISOLATOR
    )
    assert done.exit_code == 1
    assert done.stderr == (
        "<stdin>:1: <stdin>#1: the target 99% isolation cannot be reached by varying damping.ratio: "
        "it gives at most 98.3845% isolation, as damping.ratio → 0\n"
    )


STAYED = textwrap.dedent(
    """\
    mass: 0.25
    springs:
      - {name: main, between: [ground, mass], k: 3000}
      - {name: stay, between: [mass, ground], k: 3000, angle: 30 deg}
    """
)


def test_design_finds_an_angle_between_the_last_octave_and_90_degrees() -> None:
    """f(60°) is above the target, f(120°) cannot be solved: the root lies in (60°, 90°)."""
    (row,) = design(STAYED, "--vary", "stay.angle", "--target", "18 Hz")
    cos2 = (0.25 * (2 * math.pi * 18) ** 2 - 3000) / 3000
    assert row["value"] == pytest.approx(math.acos(math.sqrt(cos2)), rel=1e-12)
    assert math.radians(60) < row["value"] < math.pi / 2


def test_an_angle_out_of_reach_is_said_at_its_edge() -> None:
    done = runner.invoke(app, ["design", "-", "--vary", "stay.angle", "--target", "15 Hz"], input=STAYED)
    assert done.exit_code == 1
    assert done.stderr == (
        "<stdin>:1: <stdin>#1: the target 15 Hz cannot be reached by varying stay.angle: f tends to 24.6562 Hz as "
        "stay.angle → 0 and is 17.4346 Hz at the largest stay.angle that can be solved (stay.angle = 90°)\n"
    )


def test_design_finds_both_places_of_a_load_near_both_supports() -> None:
    """A simply-supported beam, k = 3EIL/(a²b²) = m(2πf)²: a·b = √(3EIL/k), two roots a and L − a."""
    text = beam("simply-supported", "1", "0.5")
    rows = design(text, "--vary", "k1.beam.at", "--target", "200 Hz")
    product = math.sqrt(3 * 2e11 * 1e-9 / (2 * math.pi * 200) ** 2)
    low = (1 - math.sqrt(1 - 4 * product)) / 2
    assert [row["value"] for row in rows] == pytest.approx([low, 1 - low], rel=1e-9)


# The driven response: at or near a natural frequency, the steady state and the free motion are
# huge and nearly opposite; a mode was the difference of the two, and kept no digits there.


def exact_driven(m: float, k: float, c: float, F: float, w: float, t: float) -> float:
    """x(t) from rest of m x'' + c x' + k x = F cos ωt, as the steady state plus the free motion,
    at 80 digits."""
    with mpmath.workdps(80):
        m, k, c, F, w, t = (mpmath.mpf(v) for v in (m, k, c, F, w, t))
        if c == 0 and k == m * w * w:
            return float(F * t * mpmath.sin(w * t) / (2 * m * w))
        beta, wn = c / (2 * m), mpmath.sqrt(k / m)
        wd = mpmath.sqrt(wn * wn - beta * beta)
        P = F / ((k - m * w * w) + 1j * c * w)
        A, B = -P.real, -(1j * w * P).real
        free = mpmath.exp(-beta * t) * (A * mpmath.cos(wd * t) + (B + beta * A) / wd * mpmath.sin(wd * t))
        return float((P * mpmath.exp(1j * w * t)).real + free)


@pytest.mark.parametrize(
    ("frequency", "zeta"),
    [
        (5.032921210448704, 0.0),  # a natural frequency, to the float
        (5.032921210448703, 0.0),  # an ulp below it: the amplitude was ±0.0002 where it is 0.0098
        (5.0329212104487, 0.0),
        (5.03292121044, 0.0),
        (5.032921210448704, 1e-20),  # was x = 2.0 m, −4.0 m, −12.0 m
        (5.032921210448704, 1e-12),
        (5.032921210448704, 0.05),
        (3.0, 0.0),
        (3.0, 0.2),
    ],
)
def test_a_driven_mass_near_resonance_moves_as_the_exact_solution(frequency: float, zeta: float) -> None:
    damping = f"damping: {{ratio: {zeta}}}\n" if zeta else ""
    r = one(
        "mass: 2\nsprings: [[ground, mass, 2000]]\n"
        + damping
        + f"excitation: {{force: {{amplitude: 1 N}}, frequency: {frequency}}}\n"
    )
    trajectory = response(r, duration=10.0, points=9)
    c = 2 * zeta * math.sqrt(2000 * 2)
    w = 2 * math.pi * frequency
    exact = [exact_driven(2, 2000, c, 1, w, t) for t in trajectory.t]
    scale = max(abs(x) for x in exact)
    assert list(trajectory.x) == pytest.approx(exact, abs=1e-13 * scale)
    assert trajectory.a[0] == pytest.approx(0.5, rel=1e-15)  # F/m from rest


def test_a_free_pair_driven_at_its_elastic_mode() -> None:
    """Two masses of 1 kg on 1000 N/m, F cos ωt at a, ω = √2000 = the elastic mode's, b starting at
    0.1 m/s: the centre x_c = F(1 − cos ωt)/(2ω²) + 0.05·t and u = x_a − x_b = F t sin ωt/(2ω) − 0.1 sin ωt/ω."""
    w = math.sqrt(2000)
    r = one(
        "masses: {a: 1, b: 1}\nsprings: [[a, b, 1000]]\ninitial: {b: {v0: 0.1}}\n"
        f"excitation: {{force: {{amplitude: 1 N, at: a}}, frequency: {w / (2 * math.pi)!r}}}\n"
    )
    trajectory = response(r, duration=1.0, points=5)
    w = 2 * math.pi * (w / (2 * math.pi))
    for i, t in enumerate(trajectory.t):
        centre = (1 - math.cos(w * t)) / (2 * w * w) + 0.05 * t
        u = t * math.sin(w * t) / (2 * w) - 0.1 * math.sin(w * t) / w
        assert trajectory.x[i] == pytest.approx([centre + u / 2, centre - u / 2], abs=1e-15)


def test_a_heavily_damped_mode_of_several_masses_accelerates_as_one_mass() -> None:
    """ζ = 10^10: the slow creep x = C1 e^(s1 t) + C2 e^(s2 t), x'' = C1 s1² e^(s1 t) + …; as −2ζω·x' − ω²x
    the acceleration was the difference of two numbers 10^21 times larger (−1.95e-106 for 1.95e-21)."""
    r = one(
        "masses: {a: 1, b: 1}\nsprings: [[ground, a, 1], [a, b, 1e-30]]\n"
        "damping: {ratio: 1e10}\ninitial: {a: {x0: 1}}\n"
    )
    trajectory = response(r, duration=1e10, points=3)
    zeta = 1e10
    s1, s2 = -1 / (zeta + math.sqrt(zeta * zeta - 1)), -(zeta + math.sqrt(zeta * zeta - 1))
    c1, c2 = s2 / (s2 - s1), -s1 / (s2 - s1)
    for i, t in enumerate(trajectory.t):
        exact = c1 * s1 * s1 * math.exp(s1 * t) + c2 * s2 * s2 * math.exp(s2 * t)
        assert trajectory.a[i][0] == pytest.approx(exact, rel=1e-9, abs=0)


# The steady state's amplification X·k/F was 0.0 where F/k alone overflowed.


def test_the_amplification_needs_no_static_deflection_in_the_floats() -> None:
    out = solve_json(
        "mass: 1\nsprings: [[ground, mass, 1e-20]]\nexcitation: {force: {amplitude: 1e300}, frequency: 5}\n"
    )
    w = 2 * math.pi * 5
    assert out["steady_state"]["amplification"] == pytest.approx(1e-20 / (w * w - 1e-20), rel=1e-14, abs=0)


# A beam of a subnormal length: its mid-span rounds to 0, and the stiffness divided by it
# (an internal error that ended the whole batch).


def test_a_beam_whose_mid_span_rounds_to_zero_is_beyond_the_floats() -> None:
    text = "mass: 1\nsprings:\n  - {between: [ground, mass], beam: {E: 2e11, I: 1e-9, length: 5e-324, support: simply-supported}}\n"
    done = runner.invoke(app, ["solve", "-", "-f", "json"], input=text + "---\nmass: 1\nsprings: [[ground, mass, 4]]\n")
    assert done.exit_code == 1
    first, second = json.loads(done.stdout)
    assert first["error"] == (
        "<stdin>:3: springs[0].beam: the beam's stiffness is beyond the range of floating-point numbers (inf)"
    )
    assert second["omega"] == 2.0


# frf: a half-power ζ narrower than the floats about ωₙ resolve (a ζ of 1e-16 was measured as
# 4.8e-14) is no ζ.


def frf_peak(zeta: str) -> dict:
    text = f"mass: 2\nsprings: [[ground, mass, 2000]]\ndamping: {{ratio: {zeta}}}\n"
    done = runner.invoke(app, ["frf", "-", "--from", "1", "--to", "10", "--points", "5", "-f", "json"], input=text)
    assert done.exit_code == 0, done.stderr
    (peak,) = json.loads(done.stdout)[0]["peaks"]["mass"]
    return peak


@pytest.mark.parametrize("zeta", ["1e-13", "1e-16", "1e-300"])
def test_a_peak_too_narrow_for_the_floats_has_no_damping_ratio(zeta: str) -> None:
    """One peak (two samples an ulp apart made a second, spurious one), as high as 1/(2ζk), the
    sample at ωₙ (the search about it had found 7.5e9 m/N for 2.5e12 at ζ = 1e-16)."""
    peak = frf_peak(zeta)
    assert (peak["damping_ratio"], peak["quality_factor"]) == (None, None)
    # The top is at the float nearest ωₙ; one ulp of ω (a detuning of 1.1e-16) is already
    # a sizeable share of so narrow a peak: |H| there is 1/(2ζk)/√(1 + (δ/ζ)²), δ ≤ 1.1e-16.
    top, ulp = 1 / (2 * float(zeta) * 2000), 1.12e-16
    assert top / math.hypot(1, ulp / float(zeta)) * (1 - 1e-9) <= peak["magnitude"] <= top * (1 + 1e-9)


def test_a_narrow_peak_the_floats_resolve_keeps_its_damping_ratio() -> None:
    assert frf_peak("1e-8")["damping_ratio"] == pytest.approx(1e-8, rel=1e-5)
