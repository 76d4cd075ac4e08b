"""x'' + (k/m)·x = 0: the natural frequency against its closed form, over the float range."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from springnet import UnsolvableError, natural, solve_text

positive = st.floats(min_value=5e-324, max_value=1.7976931348623157e308, allow_nan=False, allow_infinity=False)


@pytest.mark.parametrize(
    ("k", "m", "omega"),
    [
        (1600.0, 2.0, math.sqrt(800.0)),
        (200.0, 0.5, 20.0),
        (1.0, 1.0, 1.0),
        (4.0 * math.pi**2, 1.0, 2.0 * math.pi),  # f = 1 Hz, T = 1 s
    ],
)
def test_closed_form(k: float, m: float, omega: float) -> None:
    o = natural(k, m)
    assert o.omega == pytest.approx(omega, rel=1e-15)
    assert o.frequency == pytest.approx(omega / (2 * math.pi), rel=1e-15)
    assert o.period == pytest.approx(2 * math.pi / omega, rel=1e-15)


@given(positive, positive)
def test_any_stiffness_and_mass_give_a_consistent_oscillation_or_a_clear_error(k: float, m: float) -> None:
    try:
        o = natural(k, m)
    except UnsolvableError as exc:
        assert "beyond the range of floating-point numbers" in str(exc)
        return
    assert all(math.isfinite(x) and x > 0 for x in (o.omega, o.frequency, o.period))
    # ω² = k/m, checked in logarithms so that neither side can overflow.
    assert 2 * math.log(o.omega) == pytest.approx(math.log(k) - math.log(m), abs=1e-12)
    assert o.frequency * o.period == pytest.approx(1.0, rel=1e-15)


def test_extreme_ratio_is_computed_without_overflow() -> None:
    o = natural(1.8e8, 1e-300)  # k/m overflows; √k/√m does not
    assert o.omega == pytest.approx(math.sqrt(1.8e8) * 1e150, rel=1e-15)


def test_out_of_range_system_fails_with_its_location() -> None:
    (failure,) = solve_text("mass: 1e308\nsprings: [[mass, ground, 5e-324]]\n", "x.yaml")
    assert str(failure.error).startswith("x.yaml:1: mass: ω = √(k/m) is beyond the range of floating-point numbers")
