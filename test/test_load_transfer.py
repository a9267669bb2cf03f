"""Lateral load transfer (``com_height``): hand-derived loads, limits, symmetry, Jacobians."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pytest

from skidsteer_sim.model import ModelParameters, solve_steady_state, vehicle_model
from skidsteer_sim.model.vectorised import VelocityField
from skidsteer_sim.parameter_spec import ParameterError

RAISED = ModelParameters(com_height=0.12, com_offset_x=0.02, rolling_resistance=0.02,
                         sliding_ratio=1.0)  # fmt: skip  # alpha = 1: exact Jacobians
State = tuple[float, float, float, float, float]
STATES: list[State] = [  # (vx, vy, yaw_rate, omega_left, omega_right): both turns, both ways
    (0.6, 0.02, 0.9, 4.0, 8.0),
    (0.6, -0.02, -0.9, 8.0, 4.0),
    (-0.5, 0.03, 0.7, -6.0, -2.5),
    (0.2, -0.05, 1.5, -3.0, 5.0),
]


def central_differences(function: Callable[..., Any], point: Sequence[float]) -> np.ndarray:
    """Central differences of ``function`` by its first three arguments (vx, vy, yaw_rate)."""
    step, columns = 1e-6, []
    for column in range(3):
        plus, minus = list(point), list(point)
        plus[column] += step
        minus[column] -= step
        columns.append(np.subtract(function(*plus), function(*minus)) / (2 * step))
    return np.column_stack(columns)


def test_a_turn_moves_load_to_the_outer_wheels_by_the_moment_balance() -> None:
    contacts = vehicle_model(RAISED).contacts
    vx, yaw_rate = 0.8, 0.5  # a left turn: the right side is outside
    front, rear = RAISED.axle_loads
    # m a_y h = W * sum over the axles of (N_outer - N_inner) / 2 each way, shared equally.
    moved = RAISED.mass * vx * yaw_rate * 0.12 / (2 * RAISED.track_width)
    assert moved == pytest.approx(RAISED.load_transfer_gain * vx * yaw_rate)
    loads = contacts.wheel_loads(vx, yaw_rate)
    assert loads == pytest.approx((front - moved, rear - moved, front + moved, rear + moved))
    assert sum(loads) == pytest.approx(RAISED.mass * RAISED.gravity)
    mirrored = contacts.wheel_loads(vx, -yaw_rate)
    assert mirrored == pytest.approx((*loads[2:], *loads[:2]))
    assert contacts.wheel_loads(1.3, 0.0) == pytest.approx(RAISED.wheel_loads)


def test_a_wheel_lifts_off_and_carries_nothing_it_never_pulls() -> None:
    contacts = vehicle_model(RAISED).contacts
    front, rear = RAISED.axle_loads
    loads = contacts.wheel_loads(5.0, 20.0)  # far beyond tipping
    assert loads == pytest.approx((0.0, 0.0, 2 * front, 2 * rear))


def test_no_height_keeps_the_papers_fixed_loads_and_its_code() -> None:
    flat = dataclasses.replace(RAISED, com_height=0.0)
    contacts = vehicle_model(flat).contacts
    assert contacts.wheel_loads(0.8, 0.5) == flat.wheel_loads
    assert contacts.kernel.transfer_gain == 0.0  # the static loads, whatever the state


def test_the_resultant_is_each_tyre_under_its_moved_load() -> None:
    model = vehicle_model(RAISED)
    contacts, law = model.contacts, model.contacts.tyre_law
    vx, vy, yaw_rate, left, right = STATES[0]
    loads = contacts.wheel_loads(vx, yaw_rate)
    half_track, radius = RAISED.track_width / 2, RAISED.wheel_radius
    fx = fy = moment = 0.0
    for (x_wheel, y_wheel), side, load in zip(RAISED.wheel_positions, RAISED.wheel_sides, loads,
                                              strict=True):  # fmt: skip
        rim = radius * (right if side else left)
        rolling_speed = vx - yaw_rate * y_wheel
        force, lateral = law.force(rim, rolling_speed - rim, vy + x_wheel * yaw_rate, load)
        force -= RAISED.rolling_resistance * load * np.sign(rolling_speed)
        fx, fy = fx + force, fy + lateral
        moment += x_wheel * lateral - y_wheel * force
    assert abs(RAISED.wheel_positions[2][1]) == pytest.approx(half_track)
    assert contacts.resultant(*STATES[0]) == pytest.approx((fx, fy, moment), rel=1e-12)


@pytest.mark.parametrize("state", STATES)
def test_the_jacobian_has_the_loads_derivative(state: State) -> None:
    model = vehicle_model(RAISED)
    contacts = model.contacts
    exact = np.array(contacts.resultant_jacobian(*state))
    numeric = central_differences(contacts.resultant, state)
    assert exact == pytest.approx(numeric, rel=1e-5, abs=1e-6 * np.abs(numeric).max())
    field = VelocityField(model)
    velocity, omegas = np.array([state[:3]]), np.array([state[3:]])
    _, matrix = field.evaluate(velocity, omegas, jacobian=True, floor_falling=False)
    assert matrix is not None
    assert matrix[0] == pytest.approx(np.array(model.velocity_jacobian(*state)), rel=1e-10)


@pytest.mark.parametrize("state", STATES)
def test_the_drives_traction_has_the_loads_derivative(state: State) -> None:
    contacts = vehicle_model(RAISED).contacts
    vx, vy, yaw_rate, left, right = state

    def traction(vx: float, vy: float, yaw_rate: float) -> np.ndarray:
        tyre = contacts.tyre_forces(vx, vy, yaw_rate, left, right)
        return np.array(contacts.side_sums(tyre.longitudinal))

    side_left, side_right = traction(vx, vy, yaw_rate)
    _, drive = contacts.drive_linearisation((vx, vy, yaw_rate), (left, right),
                                            (float(side_left), float(side_right)))  # fmt: skip
    differences = central_differences(traction, state[:3])
    for column in range(3):
        numeric = differences[:, column]
        exact = [drive.side_by_velocity[side][column] for side in (0, 1)]
        assert exact == pytest.approx(numeric, rel=1e-5, abs=1e-6 * (1 + np.abs(numeric).max()))


def test_straight_driving_is_unchanged_and_a_turn_is_not() -> None:
    flat = dataclasses.replace(RAISED, com_height=0.0)
    straight = solve_steady_state(6.0, 6.0, vehicle_model(RAISED))
    assert straight.vx == pytest.approx(solve_steady_state(6.0, 6.0, vehicle_model(flat)).vx,
                                        rel=1e-9)  # fmt: skip
    turn = solve_steady_state(4.0, 9.0, vehicle_model(RAISED)).yaw_rate
    assert turn != pytest.approx(solve_steady_state(4.0, 9.0, vehicle_model(flat)).yaw_rate,
                                 rel=1e-6)  # fmt: skip


def test_a_negative_height_is_refused_by_name() -> None:
    with pytest.raises(ParameterError, match="'com_height'"):
        ModelParameters(com_height=-0.1)
