"""The IMU and encoder models against hand-derived values and noise statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skidsteer_sim.model import ModelParameters, State, model_parameters
from skidsteer_sim.model.sensors import (
    Imu,
    NoiseDensities,
    NoisyTriad,
    TwistNoise,
    WheelEncoders,
    body_acceleration,
    sensor_generators,
)
from skidsteer_sim.runtime import NodeParameters, Simulator

DT = 0.01


def _imu(gyro: NoiseDensities, accel: NoiseDensities, seed: int = 0) -> Imu:
    stream = sensor_generators(seed)[0]
    return Imu(NoisyTriad(gyro, stream), NoisyTriad(accel, stream), gravity=9.81)


def test_steady_circle_gives_the_centripetal_acceleration_and_straight_cruise_none() -> None:
    turning = State(vx=1.0, vy=-0.1, yaw_rate=0.5)
    ax, ay, az = body_acceleration(turning, turning, DT)
    assert (ax, ay, az) == pytest.approx((0.05, 0.5, 0.0))  # (-r vy, r vx): towards the centre
    assert math.hypot(ax, ay) == pytest.approx(0.5 * math.hypot(1.0, -0.1))  # |v| r = v^2/R
    cruise = State(vx=2.0)
    assert body_acceleration(cruise, cruise, DT) == (0.0, 0.0, 0.0)
    speeding_up = State(vx=1.01)
    assert body_acceleration(State(vx=1.0), speeding_up, DT)[0] == pytest.approx(1.0)


def test_silent_imu_reports_the_truth_with_gravity_on_z() -> None:
    imu = _imu(NoiseDensities(), NoiseDensities())
    previous, current = State(yaw=0.3, vx=1.0, yaw_rate=0.5), State(yaw=0.305, vx=1.0, yaw_rate=0.5)
    reading = imu.measure(previous, current, DT)
    assert reading.angular_velocity == (0.0, 0.0, 0.5)
    assert reading.linear_acceleration == pytest.approx((0.0, 0.5, 9.81))
    assert reading.yaw == 0.305
    assert imu.at_rest(State(yaw=1.0)).linear_acceleration == (0.0, 0.0, 9.81)


def test_white_noise_has_the_density_over_root_dt_and_the_bias_walks_as_sigma_root_t() -> None:
    density, walk = 0.01, 0.002
    gyro = NoiseDensities(white=(density, density, density))
    imu = _imu(gyro, NoiseDensities(), seed=7)
    still = State()
    rates = np.array([imu.measure(still, still, DT).angular_velocity for _ in range(20000)])
    assert rates.std(axis=0) == pytest.approx([density / math.sqrt(DT)] * 3, rel=0.03)
    assert abs(rates.mean()) < 4 * density / math.sqrt(DT) / math.sqrt(60000)
    # Bias random walk alone: after T seconds the bias has variance walk^2 T (over 400 runs).
    finals = []
    for seed in range(400):
        drifting = _imu(NoiseDensities(bias_walk=(walk, walk, walk)), NoiseDensities(), seed)
        for _ in range(100):
            reading = drifting.measure(still, still, DT)
        finals.append(reading.angular_velocity[2])
    assert float(np.std(finals)) == pytest.approx(walk * math.sqrt(100 * DT), rel=0.1)


def test_noise_is_deterministic_per_seed_and_streams_are_independent() -> None:
    def run(seed: int) -> list[tuple[float, float, float]]:
        imu = _imu(NoiseDensities(white=(0.1, 0.1, 0.1)), NoiseDensities(white=(1, 1, 1)), seed)
        return [imu.measure(State(), State(), DT).linear_acceleration for _ in range(50)]

    assert run(3) == run(3)
    assert run(3) != run(4)
    imu_stream, encoder_stream, _twist = sensor_generators(3)
    assert imu_stream.standard_normal() != encoder_stream.standard_normal()


def test_encoders_count_whole_ticks_and_speeds_are_count_differences() -> None:
    stream = sensor_generators(0)[1]
    encoders = WheelEncoders(ticks_per_revolution=100, speed_noise=0.0, generator=stream)
    step = 2 * math.pi / 100
    reading = encoders.measure((0.5 * step, 2.7 * step), (10.0, 10.0), DT)
    assert reading.angles == pytest.approx((0.0, 2 * step))
    assert reading.speeds == pytest.approx((0.0, 2 * step / DT))
    reading = encoders.measure((3.2 * step, 2.9 * step), (10.0, 10.0), DT)
    assert reading.angles == pytest.approx((3 * step, 2 * step))
    assert reading.speeds == pytest.approx((3 * step / DT, 0.0))
    ideal = WheelEncoders(0, 0.0, stream)
    assert ideal.ideal
    assert ideal.measure((0.123, -4.5), (1.5, -2.0), DT) == ((0.123, -4.5), (1.5, -2.0))


def test_encoder_speed_noise_has_its_standard_deviation() -> None:
    encoders = WheelEncoders(0, 0.2, sensor_generators(11)[1])
    speeds = np.array([encoders.measure((0.0, 0.0), (3.0, -3.0), DT).speeds for _ in range(20000)])
    assert speeds.mean(axis=0) == pytest.approx([3.0, -3.0], abs=0.01)
    assert speeds.std(axis=0) == pytest.approx([0.2, 0.2], rel=0.03)


def _run(node_params: NodeParameters, ticks: int = 300) -> Simulator:
    simulator = Simulator.from_parameters(model_parameters(powertrain="ideal"), node_params)
    for _ in range(ticks):
        simulator.tick((20.0, 30.0), DT)
    return simulator


def test_quantised_encoder_odometry_drifts_from_the_ideal_by_at_most_a_count() -> None:
    ideal = _run(NodeParameters())
    counted = _run(NodeParameters(encoder_ticks_per_revolution=1024))
    step = 2 * math.pi / 1024
    angles = counted.measured_wheels().angles
    assert all(abs(angle / step - round(angle / step)) < 1e-6 for angle in angles)
    for exact, measured in zip(ideal.wheel_angles, angles, strict=True):
        assert 0.0 <= exact - measured < step + 1e-12
    # The dead-reckoned distance is the counted angle: within one count of the ideal.
    radius = 0.08
    distance = math.hypot(counted.wheel_odometry.x, counted.wheel_odometry.y)
    assert distance == pytest.approx(math.hypot(ideal.wheel_odometry.x, ideal.wheel_odometry.y),
                                     abs=2 * step * radius)  # fmt: skip


def test_simulator_sensors_are_reproducible_and_ideal_by_default() -> None:
    noisy = NodeParameters(imu_gyro_noise_density=(0.01, 0.01, 0.01), encoder_speed_noise=0.1,
                           noise_seed=5)  # fmt: skip
    first, second = _run(noisy), _run(noisy)
    assert first.imu_reading == second.imu_reading
    assert first.measured_wheels() == second.measured_wheels()
    assert first.state == _run(NodeParameters()).state  # noise never touches the physics
    quiet = _run(NodeParameters())
    assert quiet.imu_reading.angular_velocity == (0.0, 0.0, quiet.state.yaw_rate)
    assert quiet.measured_wheels().speeds == quiet.wheel_speeds()


def test_twist_noise_has_its_deviations_and_is_exact_when_off() -> None:
    noise = TwistNoise((0.02, 0.01, 0.05), sensor_generators(5)[2])
    samples = np.array([noise.measure((1.0, 0.0, -0.5)) for _ in range(20000)])
    assert samples.mean(axis=0) == pytest.approx([1.0, 0.0, -0.5], abs=2e-3)
    assert samples.std(axis=0) == pytest.approx([0.02, 0.01, 0.05], rel=0.03)
    exact = TwistNoise((0.0, 0.0, 0.0), sensor_generators(5)[2])
    assert exact.measure((1.0, 0.2, 0.3)) == (1.0, 0.2, 0.3)


def test_a_third_stream_leaves_the_first_two_as_they_were() -> None:
    imu, encoders = (np.random.default_rng(child) for child in np.random.SeedSequence(9).spawn(2))
    new_imu, new_encoders, _twist = sensor_generators(9)
    assert new_imu.standard_normal(4).tolist() == imu.standard_normal(4).tolist()
    assert new_encoders.standard_normal(4).tolist() == encoders.standard_normal(4).tolist()


def test_odom_twist_noise_is_on_the_reported_twist_only_and_seeded() -> None:
    def run(seed: int) -> tuple[Simulator, list[tuple[float, float, float]]]:
        node_params = NodeParameters(odom_twist_noise=(0.01, 0.01, 0.02), noise_seed=seed)
        simulator = Simulator.from_parameters(ModelParameters(), node_params)
        reported = []
        for _ in range(200):
            simulator.tick((5.0, 6.0), DT)
            reported.append(simulator.reported_twist)
        return simulator, reported

    simulator, first = run(1)
    assert first == run(1)[1]
    assert first != run(2)[1]
    exact = Simulator.from_parameters(ModelParameters(), NodeParameters())
    for _ in range(200):
        exact.tick((5.0, 6.0), DT)
    assert simulator.state == exact.state  # the dynamics never see the noise
    assert exact.reported_twist == (exact.state.vx, exact.state.vy, exact.state.yaw_rate)
    gap = np.array(first[-100:]) - (exact.state.vx, exact.state.vy, exact.state.yaw_rate)
    assert gap.std(axis=0) == pytest.approx([0.01, 0.01, 0.02], rel=0.3)
