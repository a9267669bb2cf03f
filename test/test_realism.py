"""The realism laws: bounded and anisotropic friction, rolling resistance, axle loads, motors.

Every law against a hand-derived value or an invariant (docs/model.md derives each).
"""

from __future__ import annotations

import math
import random

import numpy as np
import numpy.typing as npt
import pytest
from scipy.optimize import fsolve

from skidsteer_sim.model import (
    CommandProfile,
    FrictionCurve,
    Integrator,
    ModelParameters,
    Segment,
    State,
    Trajectory,
    model_parameters,
    rpm,
    simulate,
    solve_steady_state,
    stable_equilibria,
    vehicle_model,
)

PAPER_LAW = ModelParameters(tyre_force_law="paper")
BOUNDED = ModelParameters()  # the default: friction_circle


def independent_pivot_rate(params: ModelParameters, rim_speed: float) -> float:
    """Steady pivot about the stopped left side, derived here from first principles.

    Friction-circle contacts: F = -N mu(kappa)/kappa * s / D, kappa = |s| / D,
    D = max(|r omega|, floor); Newton-Euler with the rotating-frame terms.
    """
    curve = FrictionCurve.from_parameters(params)
    load = params.mass * params.gravity / 4.0
    half_w, half_l = params.track_width / 2.0, params.wheelbase / 2.0
    floor = params.slip_speed_floor

    def balance(unknowns: np.ndarray) -> list[float]:
        vx, vy, rate = unknowns
        fx = fy = moment = 0.0
        for x, y, rim in (
            (half_l, half_w, 0.0),
            (-half_l, half_w, 0.0),
            (half_l, -half_w, rim_speed),
            (-half_l, -half_w, rim_speed),
        ):
            sx, sy = vx - rate * y - rim, vy + rate * x
            denominator = max(abs(rim), floor)
            kappa = math.hypot(sx, sy) / denominator
            mu = curve.coefficient(kappa)  # mu(kappa), clamped at 1
            scale = load * mu / kappa / denominator if kappa > 0 else 0.0
            px, py = -scale * sx, -scale * sy
            fx, fy, moment = fx + px, fy + py, moment + x * py - y * px
        mass = params.mass
        return [fx / mass + vy * rate, fy / mass - vx * rate, moment / params.yaw_inertia]

    solution = fsolve(balance, [rim_speed / 2, 0.0, rim_speed / params.track_width], xtol=1e-13)
    return float(solution[2])


def test_pivot_rate_with_the_bounded_law_matches_an_independent_calculation() -> None:
    rim = 0.08 * rpm(120)
    expected = independent_pivot_rate(BOUNDED, rim)
    run = simulate(CommandProfile.constant(10.0, 0.0, rpm(120)), vehicle_model(BOUNDED))
    steady = solve_steady_state(0.0, rpm(120), vehicle_model(BOUNDED))
    assert steady.yaw_rate == pytest.approx(expected, rel=1e-7)
    assert run.yaw_rate[-1] == pytest.approx(expected, rel=1e-4)
    assert expected > 1.5  # real skid-steers pivot; the paper's law pins the robot instead
    pinned = solve_steady_state(0.0, rpm(120), vehicle_model(PAPER_LAW))
    assert pinned.yaw_rate < 0.1


@pytest.mark.parametrize("floor", [0.001, 0.01, 0.05])
def test_the_bounded_pivot_does_not_depend_on_the_regulariser(floor: float) -> None:
    params = ModelParameters(slip_speed_floor=floor)
    rate = solve_steady_state(0.0, rpm(120), vehicle_model(params)).yaw_rate
    assert rate == pytest.approx(independent_pivot_rate(BOUNDED, 0.08 * rpm(120)), rel=2e-3)


@pytest.mark.parametrize("ratio", [0.3, 1.0, 2.5])
def test_the_resultant_never_exceeds_the_peak_friction_with_any_stiffness_ratio(
    ratio: float,
) -> None:
    params = ModelParameters(lateral_stiffness_ratio=ratio, com_offset_x=0.05)
    model = vehicle_model(params)
    front, rear = params.axle_loads
    rng = random.Random(11)
    for _ in range(3000):
        state = [rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(-8, 8)]
        wheels = [rng.uniform(-40, 40), rng.uniform(-40, 40)]
        forces = model.wheel_forces(*state, *wheels)
        for index, load in enumerate((front, rear, front, rear)):
            resultant = math.hypot(forces.longitudinal[index], forces.lateral[index])
            assert resultant <= params.peak_friction * load * (1 + 1e-12)


def test_lateral_stiffness_ratio_scales_the_lateral_force_below_the_peak() -> None:
    soft, stiff = ModelParameters(), ModelParameters(lateral_stiffness_ratio=2.0)
    sliding = (0.001, 0.002)  # far below the peak at a 1 m/s rim
    plain = vehicle_model(soft).contacts.tyre_law.force(1.0, *sliding, 10.0)
    doubled = vehicle_model(stiff).contacts.tyre_law.force(1.0, *sliding, 10.0)
    assert doubled[0] == pytest.approx(plain[0])
    assert doubled[1] == pytest.approx(2.0 * plain[1])
    assert plain[1] == pytest.approx(-10.0 * 6.0 * 0.002)  # N K s_y / D, D = 1


@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0])
def test_gentle_turn_multiplier_is_one_plus_ratio_l2_over_w2(ratio: float) -> None:
    params = ModelParameters(lateral_stiffness_ratio=ratio, friction_stiffness=50.0)
    steady = solve_steady_state(rpm(100), rpm(101), vehicle_model(params))
    expected = 1 + ratio * params.wheelbase**2 / params.track_width**2
    assert steady.effective_track_multiplier == pytest.approx(expected, rel=5e-3)


def test_rolling_resistance_costs_slip_and_power_on_a_straight_run() -> None:
    c_rr = 0.03
    params = ModelParameters(rolling_resistance=c_rr)
    omega = rpm(90)
    steady = solve_steady_state(omega, omega, vehicle_model(params))
    # Linear range: each wheel needs traction c_rr N, i.e. K lambda = c_rr.
    assert steady.slip_left == pytest.approx(c_rr / params.friction_stiffness, rel=1e-6)
    rim = params.wheel_radius * omega
    assert steady.vx == pytest.approx(rim * (1 - c_rr / params.friction_stiffness), rel=1e-6)
    forces = vehicle_model(params).contacts.tyre_forces(steady.vx, 0.0, 0.0, omega, omega)
    traction_power = sum(forces.longitudinal) * rim
    assert traction_power == pytest.approx(c_rr * params.mass * params.gravity * rim, rel=1e-6)
    without = solve_steady_state(omega, omega, vehicle_model(ModelParameters()))
    assert without.slip_left == 0.0 and without.vx == pytest.approx(rim)


def test_rolling_resistance_makes_mass_matter_in_steady_state() -> None:
    # The heavy robot's rolling resistance needs more torque than its drive has: it slows.
    light = ModelParameters(rolling_resistance=0.03, powertrain="motor", motor_max_torque=0.1)
    heavy = ModelParameters(rolling_resistance=0.03, powertrain="motor", motor_max_torque=0.1,
                            mass=20.0)  # fmt: skip
    fast = solve_steady_state(rpm(90), rpm(90), vehicle_model(light)).vx
    slow = solve_steady_state(rpm(90), rpm(90), vehicle_model(heavy)).vx
    assert slow < fast


def test_axle_loads_follow_the_mass_centre() -> None:
    params = ModelParameters(com_offset_x=0.035)
    front, rear = params.axle_loads
    weight = params.mass * params.gravity
    assert front == pytest.approx(weight / 4 * (1 + 2 * 0.035 / 0.28))
    assert 2 * (front + rear) == pytest.approx(weight)
    # Static moment balance about the mass centre, wheels at +/-L/2 - offset.
    assert front * (0.14 - 0.035) == pytest.approx(rear * (0.14 + 0.035))
    assert ModelParameters().axle_loads == (ModelParameters().normal_load,) * 2


def test_a_mass_centre_beyond_an_axle_is_refused() -> None:
    with pytest.raises(ValueError, match="'com_offset_x' = 0.2 m .* wheelbase/2 = 0.14 m"):
        ModelParameters(com_offset_x=0.2)


MOTOR: dict[str, object] = {
    "powertrain": "motor", "motor_time_constant": 0.1, "motor_max_torque": 50.0,
    "drive_inertia": 0.02,
}  # fmt: skip


def test_the_speed_loop_has_its_time_constant_while_the_torque_suffices() -> None:
    params = model_parameters(**MOTOR)
    run = simulate(CommandProfile.constant(0.5, 0.0, 10.0), vehicle_model(params), tick=0.001)
    at_tau = run.omega_right[round(0.1 / 0.001)]
    assert at_tau == pytest.approx(10.0 * (1 - math.exp(-1.0)), rel=2e-3)
    assert run.omega_left.max() == pytest.approx(0.0, abs=1e-9)


def test_a_torque_limited_side_accelerates_at_t_max_minus_f_r_over_j() -> None:
    # A tight tolerance: the traction is sensitive to the sliding speed (N K / D per m/s).
    params = model_parameters(**{**MOTOR, "motor_max_torque": 0.3, "substep_tolerance": 1e-8})
    run = simulate(CommandProfile.constant(0.3, 10.0, 10.0), vehicle_model(params), tick=0.001)
    radius, inertia = params.wheel_radius, params.drive_inertia
    for index in (50, 100, 200):
        rate = (run.omega_left[index + 1] - run.omega_left[index - 1]) / 0.002
        traction = run.longitudinal_force[index, 0] + run.longitudinal_force[index, 1]
        assert rate == pytest.approx((0.3 - traction * radius) / inertia, rel=1e-4)
    assert run.omega_left[-1] < 10.0 * (1 - math.exp(-3.0))  # slower than the free response


def test_the_wheels_stop_at_the_top_speed() -> None:
    params = model_parameters(**{**MOTOR, "motor_max_speed": 6.0})
    steady = solve_steady_state(20.0, 20.0, vehicle_model(params))
    assert steady.omega_left == pytest.approx(6.0) and steady.omega_right == pytest.approx(6.0)
    assert steady.vx == pytest.approx(0.08 * 6.0)


def test_a_step_no_longer_slips_like_an_ideal_speed_source() -> None:
    ideal = simulate(CommandProfile.constant(1.0, rpm(90), rpm(90)), vehicle_model(BOUNDED))
    motor = simulate(CommandProfile.constant(1.0, rpm(90), rpm(90)),
                     vehicle_model(model_parameters(**MOTOR)))  # fmt: skip
    assert ideal.slip_left[1] > 0.9  # the ideal wheel spins up in one tick: ~93 % slip
    assert motor.slip_left[1:].max() < 0.2


def test_a_fast_stiff_motor_tends_to_the_ideal_powertrain() -> None:
    fast = ModelParameters(powertrain="motor", motor_time_constant=0.001, drive_inertia=0.001,
                           motor_max_torque=1e5)  # fmt: skip
    ideal = solve_steady_state(rpm(60), rpm(120), vehicle_model(BOUNDED))
    motor = solve_steady_state(rpm(60), rpm(120), vehicle_model(fast))
    assert motor.yaw_rate == pytest.approx(ideal.yaw_rate, rel=1e-9)
    assert motor.slip_left == pytest.approx(ideal.slip_left, abs=1e-9)


def kinetic_energy(params: ModelParameters, run: Trajectory) -> npt.NDArray[np.float64]:
    energy = (
        0.5 * params.mass * (run.vx**2 + run.vy**2) + 0.5 * params.yaw_inertia * run.yaw_rate**2
    )
    return np.asarray(energy, dtype=float)


@pytest.mark.parametrize("powertrain", ["ideal", "motor"])
def test_the_tyres_never_create_energy(powertrain: str) -> None:
    # The body gains at most what the traction delivers at the rims (the tyres dissipate).
    params = model_parameters(**{**MOTOR, "powertrain": powertrain, "rolling_resistance": 0.02})
    profile = CommandProfile((Segment(1.0, 10.0, 4.0), Segment(1.0, -6.0, 8.0),
                              Segment(1.0, 0.0, 0.0)))  # fmt: skip
    run = simulate(profile, vehicle_model(params), tick=0.001)
    energy = kinetic_energy(params, run)
    forces = run.longitudinal_force
    radius = params.wheel_radius
    # Traction only (the rolling resistance is a loss, never an input):
    model = vehicle_model(params)
    delivered = [
        sum(f * radius * w for f, w in zip(
            model.contacts.tyre_forces(run.vx[i], run.vy[i], run.yaw_rate[i],
                                       run.omega_left[i], run.omega_right[i]).longitudinal,
            (run.omega_left[i],) * 2 + (run.omega_right[i],) * 2, strict=True))
        for i in range(len(run.time))
    ]  # fmt: skip
    work = np.concatenate([[0.0], np.cumsum(0.5 * (np.array(delivered[1:]) + delivered[:-1])
                                             * np.diff(run.time))])  # fmt: skip
    assert np.all(energy - energy[0] <= work + 1e-4 * (1 + np.abs(work)))
    assert forces.shape == (len(run.time), 4)


@pytest.mark.parametrize(
    "extra",
    [
        {},
        {"powertrain": "motor"},
        {"lateral_stiffness_ratio": 0.6, "rolling_resistance": 0.02},
        {"tyre_force_law": "paper"},
    ],
    ids=["bounded", "motor", "anisotropic", "paper"],
)
def test_mirror_symmetry_and_reversal(extra: dict[str, object]) -> None:
    model = vehicle_model(model_parameters(**extra))
    left = simulate(CommandProfile.constant(3.0, rpm(40), rpm(110)), model)
    mirrored = simulate(CommandProfile.constant(3.0, rpm(110), rpm(40)), model)
    backwards = simulate(CommandProfile.constant(3.0, rpm(-40), rpm(-110)), model)
    # Swapping the sides mirrors y; reversing every wheel mirrors x (front <-> rear).
    assert mirrored.x == pytest.approx(left.x, abs=1e-12)
    assert mirrored.y == pytest.approx(-left.y, abs=1e-12)
    assert mirrored.yaw == pytest.approx(-left.yaw, abs=1e-12)
    assert backwards.x == pytest.approx(-left.x, abs=1e-12)
    assert backwards.y == pytest.approx(left.y, abs=1e-12)
    assert backwards.yaw == pytest.approx(-left.yaw, abs=1e-12)


def test_several_equilibria_beyond_the_peak_are_reported() -> None:
    paper = stable_equilibria(rpm(60), rpm(-30), vehicle_model(PAPER_LAW))
    assert paper.several  # history decides, for ideal wheels and the paper's law
    reached = simulate(CommandProfile.constant(15.0, rpm(60), rpm(-30)),
                       vehicle_model(PAPER_LAW)).yaw_rate[-1]  # fmt: skip
    assert paper.reached.yaw_rate == pytest.approx(reached, abs=1e-6)
    assert all(abs(other.yaw_rate - reached) > 1e-3 for other in paper.others)
    assert not stable_equilibria(rpm(60), rpm(120), vehicle_model(BOUNDED)).several


@pytest.mark.parametrize(
    ("corner", "speeds"),
    [
        ({"mass": 10000.0, "yaw_inertia": 0.45, "friction_stiffness": 50.0}, (30.0, 50.0)),
        ({"wheel_radius": 2.0, "friction_stiffness": 50.0}, (6.0, 10.0)),
    ],
    ids=["heavy_low_inertia_stiff", "large_wheels"],
)
def test_no_truncation_at_the_corners_of_the_ranges(
    corner: dict[str, float], speeds: tuple[float, float]
) -> None:
    slow, fast = speeds
    profile = CommandProfile((Segment(0.5, slow, fast), Segment(0.5, -fast, fast)))
    run = simulate(profile, vehicle_model(model_parameters(**corner)))
    reference = simulate(profile, vehicle_model(model_parameters(**corner, substep_tolerance=1e-6)))
    error = math.hypot(run.x[-1] - reference.x[-1], run.y[-1] - reference.y[-1])
    path = math.hypot(reference.x[-1], reference.y[-1])
    # Truncating the heavy case at 200 substeps cost 4.8 mm in 10 s; now the tolerance holds.
    assert error < 1e-4 * (1 + path)


def test_a_tick_over_the_budget_is_reported_not_cut() -> None:
    params = ModelParameters(mass=10000.0, yaw_inertia=0.45, friction_stiffness=50.0)
    integrator = Integrator()
    state, stats = integrator.step(State(), (30.0, 50.0), 0.01, vehicle_model(params))
    assert stats.over_budget and stats.substeps > params.max_substeps
    assert state.is_finite()
