"""The array forms of the dynamics against the scalar ones, and the vectorised steady states."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.model import (
    CommandProfile,
    FrictionCircleTyreLaw,
    Integrator,
    ModelParameters,
    PaperTyreLaw,
    SlidingSpeedTyreLaw,
    State,
    SteadyStateError,
    SteadyStates,
    TyreForceLaw,
    fit_track_multiplier,
    rpm,
    simulate,
    solve_steady_state,
    solve_steady_states,
    vehicle_model,
)
from skidsteer_sim.model.integrator import inverse3
from skidsteer_sim.model.vectorised import VelocityField, advance

ROBOTS = Path(__file__).resolve().parents[1] / "config" / "robots"
RNG_SEED = 20261212
ROUGH = ModelParameters(rolling_resistance=0.03, com_offset_x=0.04, lateral_stiffness_ratio=1.4,
                        wheel_diameter_ratio=1.06, com_height=0.05)


def _laws() -> list[TyreForceLaw]:
    return [
        PaperTyreLaw.from_parameters(ModelParameters()),
        FrictionCircleTyreLaw.from_parameters(ModelParameters(lateral_stiffness_ratio=1.3)),
        SlidingSpeedTyreLaw.from_parameters(ModelParameters(lateral_stiffness_ratio=1.3,
                                                            sliding_reference_speed=0.7)),
    ]


def _contacts(count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rim speeds and sliding velocities from standstill to full slide, both signs."""
    rng = np.random.default_rng(RNG_SEED)
    rim = rng.normal(0.0, 1.0, count)
    rim[:20] = 0.0
    return rim, rng.normal(0.0, 0.4, count), rng.normal(0.0, 0.4, count)


@pytest.mark.parametrize("law", _laws(), ids=lambda law: law.name)
def test_exact_gradient_is_the_derivative_of_the_force(law: TyreForceLaw) -> None:
    rim, sliding_x, sliding_y = _contacts(500)
    rim = rim + np.sign(rim) * 0.2  # away from the floor's kink
    step = 1e-7
    def forces(dx: float, dy: float) -> np.ndarray:
        return np.array([law.force(a, b + dx, c + dy, 80.0)
                         for a, b, c in zip(rim, sliding_x, sliding_y, strict=True)]).T

    exact = np.array([law.gradient(a, b, c, 80.0, floor_falling=False)
                      for a, b, c in zip(rim, sliding_x, sliding_y, strict=True)]).T
    plus_x, minus_x = forces(step, 0.0), forces(-step, 0.0)
    plus_y, minus_y = forces(0.0, step), forces(0.0, -step)
    numeric = (
        (plus_x[0] - minus_x[0]) / (2 * step),
        (plus_y[0] - minus_y[0]) / (2 * step),
        (plus_x[1] - minus_x[1]) / (2 * step),
        (plus_y[1] - minus_y[1]) / (2 * step),
    )
    kappa = np.abs(sliding_x) / np.maximum(np.abs(rim), 0.01)
    smooth = np.abs(kappa - 0.15) > 1e-3  # not on the peak's kink
    for got, want in zip(exact, numeric, strict=True):
        assert got[smooth] == pytest.approx(want[smooth], rel=1e-5, abs=1e-3)


def _states(count: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(RNG_SEED + 1)
    velocity = rng.normal(0.0, [0.5, 0.1, 0.8], (count, 3))
    return velocity, rng.uniform(-12.0, 12.0, (count, 2))


@pytest.mark.parametrize("params", [ModelParameters(), ROUGH, ModelParameters(model="reduced"),
                                    ModelParameters(tyre_force_law="paper")],
                         ids=["default", "rough", "reduced", "paper"])  # fmt: skip
def test_velocity_field_is_the_models_derivative_and_jacobian(params: ModelParameters) -> None:
    model = vehicle_model(params)
    velocity, omegas = _states(300)
    rates, matrix = VelocityField(model).evaluate(velocity, omegas, jacobian=True)
    assert matrix is not None
    for i in range(len(velocity)):
        args = (*velocity[i], *omegas[i])
        assert rates[i] == pytest.approx(model.velocity_derivative(*args), rel=1e-12, abs=1e-9)
        scalar = np.array(model.velocity_jacobian(*args))
        assert matrix[i] == pytest.approx(scalar, rel=1e-12, abs=1e-8)


def test_exact_jacobian_is_the_derivative_of_the_field() -> None:
    field = VelocityField(vehicle_model(ROUGH))
    velocity, omegas = _states(200)
    omegas = omegas + np.sign(omegas) * 2.0  # rims beyond the rolling and slip floors
    _, exact = field.evaluate(velocity, omegas, jacobian=True, floor_falling=False)
    assert exact is not None
    step = 1e-7
    for column in range(3):
        offset = np.zeros(3)
        offset[column] = step
        plus, _ = field.evaluate(velocity + offset, omegas)
        minus, _ = field.evaluate(velocity - offset, omegas)
        numeric = (plus - minus) / (2 * step)
        close = np.isclose(exact[:, :, column], numeric, rtol=1e-4, atol=1e-3).all(axis=1)
        assert close.mean() > 0.97  # the rest sit within a step of the peak's kink


def test_vectorised_interval_is_the_integrators_tick() -> None:
    model = vehicle_model(ROUGH)
    field = VelocityField(model)
    velocity, omegas = _states(40)
    advanced = advance(field, velocity, omegas, 0.05).velocity
    for i in range(len(velocity)):
        state = State(vx=velocity[i, 0], vy=velocity[i, 1], yaw_rate=velocity[i, 2])
        wheels = (float(omegas[i, 0]), float(omegas[i, 1]))
        tick, _ = Integrator().step(state, wheels, 0.05, model)
        assert np.array_equal(advanced[i], (tick.vx, tick.vy, tick.yaw_rate))  # one function


def _gaps_to_scalar(
    model_params: ModelParameters, left: np.ndarray, right: np.ndarray
) -> tuple[SteadyStates, np.ndarray]:
    """The vectorised steady states, and each point's largest gap to the scalar solver.

    The gap is over vx, vy, the yaw rate and the left slip (infinite where none converged).
    """
    model = vehicle_model(model_params)
    solved = solve_steady_states(left, right, model)
    gaps = np.full(len(left), np.inf)
    for i in np.flatnonzero(solved.converged).tolist():
        scalar = solve_steady_state(float(left[i]), float(right[i]), model)
        point = solved.point(i)
        gaps[i] = max(abs(point.vx - scalar.vx), abs(point.vy - scalar.vy),
                      abs(point.yaw_rate - scalar.yaw_rate),
                      abs(point.slip_left - scalar.slip_left))  # fmt: skip
    return solved, gaps


def test_vectorised_steady_states_are_the_solvers_where_history_decides() -> None:
    # Under the paper's law these all have several stable equilibria; the one from rest wins.
    left = np.array([1.775, rpm(60), -4.0, 7.5, 2.0, -9.0])
    right = np.array([8.225, rpm(-30), 9.0, -3.0, 9.5, 1.0])
    solved, gaps = _gaps_to_scalar(ModelParameters(tyre_force_law="paper"), left, right)
    assert solved.converged.all()
    assert gaps.max() < 1e-9, gaps


@pytest.mark.parametrize("preset", ["husky", "jackal", "warthog"])
def test_vectorised_steady_states_of_the_presets(preset: str) -> None:
    params = dataclasses.replace(model_from_params_file(ROBOTS / f"{preset}.yaml"),
                                 powertrain="ideal")  # fmt: skip
    top = params.motor_max_speed
    rng = np.random.default_rng(RNG_SEED + 2)
    left = np.concatenate([[0.0, top, -top, 0.3 * top], rng.uniform(-top, top, 8)])
    right = np.concatenate([[top, 0.0, top, 0.3 * top], rng.uniform(-top, top, 8)])
    solved, gaps = _gaps_to_scalar(params, left, right)
    assert solved.converged.all()
    assert gaps.max() < 1e-9, gaps


def test_reduced_model_steady_states_keep_the_constraint() -> None:
    params = ModelParameters(model="reduced")
    left, right = np.array([rpm(60), 3.0]), np.array([rpm(120), -2.0])
    solved, gaps = _gaps_to_scalar(params, left, right)
    assert gaps.max() < 1e-9, gaps
    assert solved.vy == pytest.approx(-params.reduced_model_skid * solved.yaw_rate, abs=1e-15)


def test_a_warm_start_keeps_its_branch_and_bad_input_is_reported() -> None:
    model = vehicle_model(ModelParameters(tyre_force_law="paper"))
    from_rest = solve_steady_states([1.775], [8.225], model)
    again = solve_steady_states([1.775], [8.225], model,
                                start=np.array([[from_rest.vx[0], from_rest.vy[0],
                                                 from_rest.yaw_rate[0]]]))  # fmt: skip
    assert again.yaw_rate[0] == pytest.approx(from_rest.yaw_rate[0], abs=1e-12)
    broken = solve_steady_states([np.nan, 2.0], [1.0, 2.0], model)
    assert broken.converged.tolist() == [False, True]
    assert np.isnan(broken.vx[0])
    with pytest.raises(SteadyStateError, match="omega_left = nan"):
        broken.point(0)


def test_side_traction_is_the_drives_load() -> None:
    model = vehicle_model(ROUGH)
    velocity, omegas = _states(50)
    traction = VelocityField(model).side_traction(velocity, omegas)
    for i in range(len(velocity)):
        wheels = (float(omegas[i, 0]), float(omegas[i, 1]))
        _rates, _wheel_rates, sides = model.driven_rates(tuple(velocity[i]), wheels, wheels)
        assert traction[i] == pytest.approx(sides, rel=1e-12, abs=1e-9)


def test_segments_are_integrated_as_the_integrator_ticks() -> None:
    model = vehicle_model(ModelParameters())
    velocity, omegas = _states(6)
    wheels = np.repeat(omegas[:, None, :], 5, axis=1)
    wheels[:, 3:] *= -0.5  # a command change mid-way
    field, states = VelocityField(model), [velocity]
    proposal = None
    for k in range(5):  # the substep length carried from one interval to the next, as ticks do
        step = advance(field, states[-1], wheels[:, k], 0.01, proposal)
        states.append(step.velocity)
        proposal = step.proposal
    run = np.stack(states, axis=1)
    for i in range(len(velocity)):
        integrator = Integrator()
        state = State(vx=velocity[i, 0], vy=velocity[i, 1], yaw_rate=velocity[i, 2])
        for k in range(5):
            commands = (float(wheels[i, k, 0]), float(wheels[i, k, 1]))
            state, _ = integrator.step(state, commands, 0.01, model)
            assert run[i, k + 1] == pytest.approx((state.vx, state.vy, state.yaw_rate), abs=1e-10)


def test_one_multiplier_fits_turns_by_least_squares() -> None:
    params = ModelParameters()
    left, right = np.array([1.0, -2.0, 0.0, 3.0]), np.array([2.0, 2.0, 5.0, 3.0])
    kinematic = params.wheel_radius * (right - left) / params.track_width
    assert fit_track_multiplier(left, right, kinematic / 1.5, params) == pytest.approx(1.5)
    noisy = kinematic / 1.5 + np.array([0.01, -0.01, 0.005, 0.0])
    by_hand = float(np.sum(kinematic**2) / np.sum(kinematic * noisy))
    assert fit_track_multiplier(left, right, noisy, params) == pytest.approx(by_hand)
    assert math.isnan(fit_track_multiplier([1.0], [1.0], [0.0], params))


def test_a_slow_passage_is_followed_to_the_equilibrium_the_robot_reaches() -> None:
    # The spin lingers near r = 1.8 rad/s (a vanished equilibrium) for seconds, then settles
    # at 2.12: Newton at 5 s has no root nearby; the solver integrates on.
    model = vehicle_model(ModelParameters(friction_stiffness=4.0, peak_slip=0.2,
                                          sliding_ratio=0.6))  # fmt: skip
    run = simulate(CommandProfile.constant(20.0, -5.931, 7.361), model)
    assert abs(run.yaw_rate[500] - run.yaw_rate[-1]) > 0.1  # still on its way at 5 s
    solved = solve_steady_states([-5.931], [7.361], model)
    assert solved.converged[0]
    assert solved.yaw_rate[0] == pytest.approx(run.yaw_rate[-1], abs=1e-6)


def test_the_adjugate_inverse_is_the_inverse() -> None:
    rng = np.random.default_rng(RNG_SEED + 3)
    for matrix in np.eye(3) + 0.3 * rng.normal(size=(50, 3, 3)):
        rows = tuple(tuple(float(value) for value in row) for row in matrix)
        inverse: np.ndarray = np.array(inverse3(rows))  # type: ignore[arg-type]
        assert inverse == pytest.approx(np.linalg.inv(matrix), rel=1e-10, abs=1e-12)
