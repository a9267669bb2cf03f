"""Forces and equations of motion (eqs. 1, 10-17, 19-21): the paper's forms and invariants."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from skidsteer_sim.model import (
    FrictionCurve,
    ModelParameters,
    motion_outputs,
    observe,
    vehicle_model,
)
from skidsteer_sim.model.vehicle import global_acceleration, state_derivative

PARAMS = ModelParameters(tyre_force_law="paper")  # these tests are about the paper's equations
MODEL = vehicle_model(PARAMS)
CURVE = FrictionCurve.from_parameters(PARAMS)
WHEEL_X = (0.14, -0.14, 0.14, -0.14)  # +/- L/2
WHEEL_Y = (0.215, 0.215, -0.215, -0.215)  # +/- W/2


Sample = tuple[float, float, float, float, float]  # vx, vy, yaw_rate, omega_left, omega_right


def random_states(count: int, seed: int = 7) -> list[Sample]:
    rng = random.Random(seed)
    return [
        (
            rng.uniform(-1.5, 1.5),
            rng.uniform(-0.3, 0.3),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-15.0, 15.0),
            rng.uniform(-15.0, 15.0),
        )
        for _ in range(count)
    ]


def test_forces_oppose_sliding_velocity_for_any_wheel_direction() -> None:
    for vx, vy, yaw_rate, omega_left, omega_right in random_states(300):
        forces = MODEL.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)
        rims = (omega_left, omega_left, omega_right, omega_right)
        for wheel in range(4):
            sliding_x = vx - yaw_rate * WHEEL_Y[wheel] - PARAMS.wheel_radius * rims[wheel]
            sliding_y = vy + yaw_rate * WHEEL_X[wheel]
            fx, fy = forces.longitudinal[wheel], forces.lateral[wheel]
            force, speed = math.hypot(fx, fy), math.hypot(sliding_x, sliding_y)
            assert fx * sliding_y - fy * sliding_x == pytest.approx(0.0, abs=1e-9 * (1 + force))
            if speed > 1e-9:
                assert fx * sliding_x + fy * sliding_y == pytest.approx(-force * speed, rel=1e-9)


def test_longitudinal_force_is_eq15_for_forward_wheels() -> None:
    load = PARAMS.normal_load
    k = PARAMS.friction_stiffness
    for vx, vy, yaw_rate, raw_left, raw_right in random_states(200, seed=3):
        omega_left, omega_right = abs(raw_left) + 1.0, abs(raw_right) + 1.0
        forces = MODEL.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)
        for wheel, omega, u in (
            (0, omega_left, vx - 0.5 * PARAMS.track_width * yaw_rate),
            (2, omega_right, vx + 0.5 * PARAMS.track_width * yaw_rate),
        ):
            v_input = 1.0 / (PARAMS.wheel_radius * omega)  # the paper's v1, v2 (correction 6)
            slip = max(-1.0, min(1.0, 1.0 - u * v_input))
            sign = 1.0 if slip >= 0 else -1.0
            bracket = -slip  # (u v1 - 1) of eq. 15, with the paper's clamp on lambda
            magnitude = (
                load * k * CURVE.sigma_1(abs(slip))
                - load * k * sign * CURVE.sigma_2(abs(slip)) * bracket
            )
            assert forces.longitudinal[wheel] == pytest.approx(sign * magnitude, abs=1e-9)
            assert forces.longitudinal[wheel] == pytest.approx(load * CURVE.coefficient(slip))


def test_lateral_forces_are_eqs12_13() -> None:
    for vx, vy, yaw_rate, raw_left, raw_right in random_states(200, seed=5):
        if abs(yaw_rate) < 0.1:
            continue
        omega_left, omega_right = abs(raw_left) + 1.0, abs(raw_right) + 1.0
        forces = MODEL.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)
        seen = observe(vx, vy, yaw_rate, omega_left, omega_right, PARAMS)
        half_l, half_w = 0.5 * PARAMS.wheelbase, 0.5 * PARAMS.track_width
        if abs(seen.icr_left_y - half_w) < 1e-3 or abs(seen.icr_right_y + half_w) < 1e-3:
            continue
        f1, _f2, f3, _f4 = forces.longitudinal  # signed: F_i sgn(lambda_i) of the paper
        skid = seen.skid
        expected = (
            f1 * (half_l - skid) / (seen.icr_left_y - half_w),
            -f1 * (half_l + skid) / (seen.icr_left_y - half_w),
            f3 * (half_l - skid) / (seen.icr_right_y + half_w),
            -f3 * (half_l + skid) / (seen.icr_right_y + half_w),
        )
        assert forces.lateral == pytest.approx(expected, rel=1e-9, abs=1e-9)


def test_motion_outputs_are_the_observables_and_the_wheel_torques() -> None:
    """What the slip, skid, ICR and joint-effort topics show: eqs. 2-5 and F_i r."""
    for vx, vy, yaw_rate, omega_left, omega_right in random_states(50, seed=13):
        outputs = motion_outputs(MODEL, vx, vy, yaw_rate, omega_left, omega_right)
        seen = observe(vx, vy, yaw_rate, omega_left, omega_right, PARAMS)
        forces = MODEL.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)
        assert outputs.slips == (seen.slip_left, seen.slip_right)
        assert outputs.skid == seen.skid
        assert outputs.icr_y == (seen.icr_left_y, seen.icr_right_y, seen.icr_body_y)
        radius = PARAMS.wheel_radius
        assert outputs.efforts == tuple(force * radius for force in forces.longitudinal)


def test_motion_outputs_mirror_with_the_motion() -> None:
    """Left and right swapped, vy and r negated: slips swap, S stays, ICR y's mirror."""
    for vx, vy, yaw_rate, omega_left, omega_right in random_states(50, seed=17):
        outputs = motion_outputs(MODEL, vx, vy, yaw_rate, omega_left, omega_right)
        mirrored = motion_outputs(MODEL, vx, -vy, -yaw_rate, omega_right, omega_left)
        assert mirrored.slips == pytest.approx(outputs.slips[::-1], abs=1e-12)
        if abs(yaw_rate) > PARAMS.icr_yaw_rate_floor:
            assert mirrored.skid == pytest.approx(outputs.skid, abs=1e-12)
            left, right, body = outputs.icr_y
            assert mirrored.icr_y == pytest.approx((-right, -left, -body), abs=1e-9)
        left_efforts, right_efforts = sorted(outputs.efforts[:2]), sorted(outputs.efforts[2:])
        assert sorted(mirrored.efforts[2:]) == pytest.approx(left_efforts, abs=1e-9)
        assert sorted(mirrored.efforts[:2]) == pytest.approx(right_efforts, abs=1e-9)


def test_generalized_force_is_eq14() -> None:
    for vx, vy, yaw_rate, omega_left, omega_right in random_states(50, seed=11):
        forces = MODEL.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)
        f1, _f2, f3, _f4 = forces.longitudinal
        p1, p2, p3, p4 = forces.lateral
        fx, fy, moment = MODEL.contacts.generalized_force(forces)
        assert fx == pytest.approx(2 * (f1 + f3))  # eq. 14a
        assert fy == pytest.approx(p1 + p2 + p3 + p4)  # eq. 14b
        eq14c = (
            2 * (-f1 + f3) * PARAMS.track_width / 2 - (-p1 + p2 - p3 + p4) * PARAMS.wheelbase / 2
        )
        assert moment == pytest.approx(eq14c)


def test_gyroscopic_terms_do_no_work() -> None:
    with_terms = vehicle_model(ModelParameters())
    without = vehicle_model(ModelParameters(rotating_frame_terms=False))
    for state in random_states(50, seed=13):
        a = np.array(with_terms.velocity_derivative(*state))
        b = np.array(without.velocity_derivative(*state))
        vx, vy = state[0], state[1]
        assert (a - b)[0] * vx + (a - b)[1] * vy == pytest.approx(0.0, abs=1e-12)


def test_global_form_eq17_agrees_with_body_form() -> None:
    rng = random.Random(17)
    for state in random_states(50, seed=19):
        yaw = rng.uniform(-math.pi, math.pi)
        full = (0.3, -0.2, yaw, *state[:3])
        rates = state_derivative(0.0, full, state[3:], MODEL)
        dvx, dvy, dr = rates[3:]
        vx, vy, yaw_rate = state[:3]
        # Inertial acceleration = R(phi) (dv/dt + r x v) in the body frame.
        ax, ay = dvx - vy * yaw_rate, dvy + vx * yaw_rate
        body_in_global = (
            math.cos(yaw) * ax - math.sin(yaw) * ay,
            math.sin(yaw) * ax + math.cos(yaw) * ay,
            dr,
        )
        assert global_acceleration(full, state[3:], MODEL) == pytest.approx(body_in_global)


def test_paper_eq17_is_the_image_of_body_equations_without_rotating_terms() -> None:
    dropped = ModelParameters(rotating_frame_terms=False)
    for state in random_states(30, seed=23):
        full = (0.0, 0.0, 0.7, *state[:3])
        dvx, dvy, dr = vehicle_model(dropped).velocity_derivative(*state)
        vx, vy, yaw_rate = state[:3]
        ax, ay = dvx - vy * yaw_rate, dvy + vx * yaw_rate
        image = (
            math.cos(0.7) * ax - math.sin(0.7) * ay,
            math.sin(0.7) * ax + math.cos(0.7) * ay,
            dr,
        )
        paper = global_acceleration(
            full, state[3:], vehicle_model(dropped), paper_coriolis_term=True
        )
        assert paper == pytest.approx(image)


@pytest.mark.parametrize("model", ["full", "reduced"])
@pytest.mark.parametrize("state", random_states(12, seed=29))
def test_jacobian_matches_finite_differences(model: str, state: Sample) -> None:
    # alpha = 1: no falling branch, so the floored slope is the exact one everywhere.
    vehicle = vehicle_model(ModelParameters(model=model, sliding_ratio=1.0))
    jacobian = np.array(vehicle.velocity_jacobian(*state))
    base = np.array(vehicle.velocity_derivative(*state))
    numeric = np.zeros((3, 3))
    for column in range(3):
        velocity = [*state[:3]]
        velocity[column] += 1e-7
        vx, vy, yaw_rate = velocity
        shifted = vehicle.velocity_derivative(vx, vy, yaw_rate, state[3], state[4])
        numeric[:, column] = (np.array(shifted) - base) / 1e-7
    if model == "reduced":
        numeric[:, 1] = 0.0  # vy is slaved to -S r there
    assert jacobian == pytest.approx(numeric, abs=2e-5 * (1 + np.abs(numeric).max()))


def test_reduced_model_keeps_its_constraint_rate() -> None:
    params = ModelParameters(model="reduced", reduced_model_skid=0.05)
    vehicle = vehicle_model(params)
    for state in random_states(30, seed=31):
        _dvx, dvy, dr = vehicle.velocity_derivative(*state)
        assert dvy + params.reduced_model_skid * dr == pytest.approx(0.0, abs=1e-12)


def test_reduced_model_eq21_mass_matrix() -> None:
    # vy dynamics of eq. 21: (m + Ig/S^2) dvy/dt = Fy - Mz/S - m vx r, with vy = -S r.
    skid = 0.05
    params = ModelParameters(model="reduced", reduced_model_skid=skid)
    vehicle = vehicle_model(params)
    for vx, _vy, yaw_rate, omega_left, omega_right in random_states(20, seed=37):
        vy = -skid * yaw_rate
        forces = vehicle.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)
        fx, fy, moment = vehicle.contacts.generalized_force(forces)
        dvx, dvy, _dr = vehicle.velocity_derivative(vx, vy, yaw_rate, omega_left, omega_right)
        m, inertia = params.mass, params.yaw_inertia
        assert dvy == pytest.approx(
            (fy - moment / skid - m * vx * yaw_rate) / (m + inertia / skid**2)
        )
        assert dvx == pytest.approx(fx / m + vy * yaw_rate)
