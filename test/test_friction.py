"""Friction law (eqs. 6-9, corrected) and slip (eq. 2) against hand-computed values."""

from __future__ import annotations

import pytest

from skidsteer_sim.model import FrictionCurve, ModelParameters, longitudinal_slip, sliding_slip

# Defaults: K = 6, lambda_m = 0.15, alpha = 0.8 -> mu_p = 0.9, mu_s = 0.72.
PARAMS = ModelParameters()
CURVE = FrictionCurve.from_parameters(PARAMS)
FLOOR = PARAMS.slip_speed_floor


@pytest.mark.parametrize(
    ("slip", "expected"),
    [
        (0.0, 0.0),
        (0.1, 0.6),  # K lambda
        (0.15, 0.9),  # mu_p = K lambda_m
        (0.5, 0.9 - (0.9 - 0.72) * (0.5 - 0.15) / 0.85),  # eq. 6, second branch
        (1.0, 0.72),  # mu_s
        (2.0, 0.72),  # clamped
        (-0.1, -0.6),
        (-0.5, -(0.9 - (0.9 - 0.72) * (0.5 - 0.15) / 0.85)),
        (-1.0, -0.72),
        (-7.0, -0.72),
    ],
)
def test_friction_coefficient_hand_values(slip: float, expected: float) -> None:
    assert CURVE.coefficient(slip) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_friction_continuous_at_peak_slip(side: float) -> None:
    peak = side * PARAMS.peak_slip
    below = CURVE.coefficient(peak * (1 - 1e-12))
    above = CURVE.coefficient(peak * (1 + 1e-12))
    assert below == pytest.approx(above, abs=1e-9)
    assert above == pytest.approx(side * PARAMS.peak_friction, abs=1e-9)


def test_full_slide_gives_sliding_friction() -> None:
    assert CURVE.coefficient(1.0) == pytest.approx(PARAMS.sliding_friction)
    assert CURVE.coefficient(-1.0) == pytest.approx(-PARAMS.sliding_friction)
    assert PARAMS.sliding_friction == pytest.approx(0.8 * 6.0 * 0.15)


def test_sigma_form_of_eq7_equals_eq6_on_a_grid() -> None:
    k, peak, mu_s = PARAMS.friction_stiffness, PARAMS.peak_slip, PARAMS.sliding_friction
    for index in range(101):
        slip = index / 100.0
        eq6 = (
            k * slip if slip <= peak else k * peak - (k * peak - mu_s) / (1 - peak) * (slip - peak)
        )
        eq7 = k * (CURVE.sigma_1(slip) + CURVE.sigma_2(slip) * slip)
        assert eq7 == pytest.approx(eq6, abs=1e-12)
        assert CURVE.coefficient(-slip) == pytest.approx(-eq6, abs=1e-12)


def test_secant_and_its_slope() -> None:
    assert CURVE.secant(0.0) == PARAMS.friction_stiffness
    assert CURVE.secant(0.1) == PARAMS.friction_stiffness
    assert CURVE.secant(2.0) == pytest.approx(0.72 / 2.0)
    assert CURVE.secant(-2.0) == pytest.approx(0.72 / 2.0)
    for kappa in (0.3, 0.8, 1.5, -0.4, -1.3):
        step = 1e-7
        numeric = (CURVE.secant(kappa + step) - CURVE.secant(kappa - step)) / (2 * step)
        assert CURVE.secant_slope(kappa) == pytest.approx(numeric, rel=1e-5)


@pytest.mark.parametrize(
    ("rim_speed", "contact_speed", "expected"),
    [
        (1.0, 0.9, 0.1),  # traction, forward
        (1.0, 1.2, -0.2),  # braking, forward
        (-1.0, -0.9, 0.1),  # traction, reversing
        (-1.0, -1.2, -0.2),  # braking, reversing
        (0.0, 0.5, -1.0),  # stopped wheel dragged forward: full braking
        (0.0, -0.5, -1.0),  # ... or backward
        (0.0, 0.0, 0.0),  # at rest
        (0.5, -0.5, 1.0),  # lambda = 2, clamped to 1
        (0.005, 0.0, 0.5),  # below the floor: (r omega - u) / 0.01
    ],
)
def test_longitudinal_slip(rim_speed: float, contact_speed: float, expected: float) -> None:
    assert longitudinal_slip(rim_speed, contact_speed, FLOOR) == pytest.approx(expected)


def test_sliding_slip_sign_is_force_direction() -> None:
    # Reversing wheel under traction pushes backwards: kappa < 0 while lambda > 0.
    assert sliding_slip(-1.0, -0.9, FLOOR) == pytest.approx(-0.1)
    assert longitudinal_slip(-1.0, -0.9, FLOOR) == pytest.approx(0.1)
