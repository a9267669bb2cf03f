"""What the robot's own sensors measure: an IMU and the wheel encoders, with seeded noise.

Both take the simulated motion tick by tick and return what a real sensor would report;
noise comes from a numpy ``Generator`` the caller seeds, so a run is reproducible.  No ROS.

IMU noise follows the usual continuous-time model (as Kalibr and Gazebo's IMU describe it):
white noise of density ``sigma_w`` (per axis; sampled at period dt its standard deviation is
``sigma_w / sqrt(dt)``) on top of a bias that random-walks with density ``sigma_b``
(``b_k+1 = b_k + sigma_b sqrt(dt) n_k``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from skidsteer_sim.model.state import State

Vector3 = tuple[float, float, float]


class ImuReading(NamedTuple):
    """One IMU sample in the body frame (x forward, y left, z up; REP-103)."""

    yaw: float  # rad: heading from the integrated gyro (roll and pitch are 0 on flat ground)
    angular_velocity: Vector3  # rad/s
    linear_acceleration: Vector3  # m/s^2: specific force, +g on z at rest


def body_acceleration(previous: State, current: State, duration: float) -> Vector3:
    """Acceleration of the body over a tick, in the body frame, with the rotating-frame terms.

    a = dv/dt + omega x v: (dvx/dt - r vy, dvy/dt + r vx), mean over the tick (mid-tick r
    and v); a steady circle gives the centripetal v^2/R towards the centre, a straight run
    at constant speed gives 0.
    """
    if duration <= 0.0:
        return 0.0, 0.0, 0.0
    rate = 0.5 * (previous.yaw_rate + current.yaw_rate)
    vx = 0.5 * (previous.vx + current.vx)
    vy = 0.5 * (previous.vy + current.vy)
    ax = (current.vx - previous.vx) / duration - rate * vy
    ay = (current.vy - previous.vy) / duration + rate * vx
    return ax, ay, 0.0


@dataclass
class NoiseDensities:
    """White-noise and bias-random-walk densities of one triad (gyro or accelerometer)."""

    white: Vector3 = (0.0, 0.0, 0.0)  # per sqrt(Hz)
    bias_walk: Vector3 = (0.0, 0.0, 0.0)  # per sqrt(Hz), of the bias

    @property
    def silent(self) -> bool:
        """No noise at all (then no random numbers are drawn)."""
        return not any(self.white) and not any(self.bias_walk)

    def variances(self, duration: float) -> Vector3:
        """Variance of one sample's white noise at period ``duration`` (for covariances)."""
        if duration <= 0.0:
            return 0.0, 0.0, 0.0
        x, y, z = (density * density / duration for density in self.white)
        return x, y, z


@dataclass
class NoisyTriad:
    """Three axes of one sensor: truth + bias (random walk) + white noise."""

    densities: NoiseDensities
    generator: np.random.Generator
    bias: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def measure(self, truth: Vector3, duration: float) -> Vector3:
        """``truth`` as this triad reports it over a sample of ``duration`` s."""
        if self.densities.silent or duration <= 0.0:
            return truth
        draws = self.generator.standard_normal(6)
        root = math.sqrt(duration)
        self.bias = self.bias + np.asarray(self.densities.bias_walk) * root * draws[3:]
        white = np.asarray(self.densities.white) / root * draws[:3]
        x, y, z = (np.asarray(truth) + self.bias + white).tolist()
        return x, y, z

    def reset(self) -> None:
        """Bias back to 0 (a new run); the generator goes on."""
        self.bias = np.zeros(3)


@dataclass
class Imu:
    """A 6-axis IMU at the mass centre: gyro, accelerometer, yaw integrated from the gyro."""

    gyro: NoisyTriad
    accelerometer: NoisyTriad
    gravity: float
    yaw: float = 0.0

    def measure(self, previous: State, current: State, duration: float) -> ImuReading:
        """The sample at the end of a tick from ``previous`` to ``current``."""
        ax, ay, _ = body_acceleration(previous, current, duration)
        rates = self.gyro.measure((0.0, 0.0, current.yaw_rate), duration)
        forces = self.accelerometer.measure((ax, ay, self.gravity), duration)
        # With a silent gyro this is the true yaw; with noise it drifts as a real one does.
        if self.gyro.densities.silent:
            self.yaw = current.yaw
        else:
            self.yaw += 0.5 * (previous.yaw_rate + current.yaw_rate) * duration
            self.yaw += (rates[2] - current.yaw_rate) * duration
        return ImuReading(self.yaw, rates, forces)

    def at_rest(self, state: State) -> ImuReading:
        """The noise-free sample of a robot at rest at ``state`` (after a reset)."""
        self.gyro.reset()
        self.accelerometer.reset()
        self.yaw = state.yaw
        return ImuReading(state.yaw, (0.0, 0.0, 0.0), (0.0, 0.0, self.gravity))


class EncoderReading(NamedTuple):
    """What the two sides' wheel encoders report (both wheels of a side alike)."""

    angles: tuple[float, float]  # rad: the counts times the resolution
    speeds: tuple[float, float]  # rad/s: count difference over the period, plus noise


@dataclass
class WheelEncoders:
    """Incremental encoders: ``ticks_per_revolution`` counts (0 = ideal), white speed noise.

    The reported angle is the count (floor of the true angle over the resolution) times the
    resolution; the speed is the count difference over the sample period, as a motor
    driver computes it, plus Gaussian noise of ``speed_noise`` rad/s.
    """

    ticks_per_revolution: int
    speed_noise: float
    generator: np.random.Generator
    counted: tuple[float, float] = (0.0, 0.0)

    @property
    def ideal(self) -> bool:
        """Unquantised and noise-free: the reading is the truth."""
        return self.ticks_per_revolution <= 0 and self.speed_noise <= 0.0

    @property
    def resolution(self) -> float:
        """The angle of one count, rad (0 = ideal)."""
        if self.ticks_per_revolution <= 0:
            return 0.0
        return 2.0 * math.pi / self.ticks_per_revolution

    def quantise(self, angle: float) -> float:
        """The angle a count reports."""
        step = self.resolution
        return angle if step == 0.0 else math.floor(angle / step) * step

    def measure(
        self, angles: tuple[float, float], speeds: tuple[float, float], duration: float
    ) -> EncoderReading:
        """The reading at the end of a tick: true ``angles`` now, true mean ``speeds`` over it."""
        left, right = self.quantise(angles[0]), self.quantise(angles[1])
        if self.resolution > 0.0 and duration > 0.0:
            measured = (
                (left - self.counted[0]) / duration,
                (right - self.counted[1]) / duration,
            )
        else:
            measured = speeds
        self.counted = (left, right)
        if self.speed_noise > 0.0:
            noise = self.generator.standard_normal(2) * self.speed_noise
            measured = (measured[0] + float(noise[0]), measured[1] + float(noise[1]))
        return EncoderReading((left, right), measured)

    def reset(self, angles: tuple[float, float] = (0.0, 0.0)) -> None:
        """Counting starts again at ``angles``."""
        self.counted = (self.quantise(angles[0]), self.quantise(angles[1]))


@dataclass
class TwistNoise:
    """White noise on a reported body twist, as a motion-capture or lidar reference has.

    ``deviation``: standard deviations of (vx, vy, yaw rate), m/s, m/s, rad/s (0 = exact).
    """

    deviation: Vector3
    generator: np.random.Generator

    def measure(self, twist: Vector3) -> Vector3:
        """``twist`` with this tick's noise (no random numbers drawn when exact)."""
        if not any(self.deviation):
            return twist
        noise = self.generator.standard_normal(3) * np.asarray(self.deviation)
        return twist[0] + float(noise[0]), twist[1] + float(noise[1]), twist[2] + float(noise[2])


def sensor_generators(
    seed: int,
) -> tuple[np.random.Generator, np.random.Generator, np.random.Generator]:
    """Independent streams for the IMU, the encoders and the odom twist from one seed.

    Switching one sensor's noise on or off does not change the others' numbers (a spawned
    child depends on its index only, so adding a stream kept the first two).
    """
    imu, encoders, twist = np.random.SeedSequence(seed).spawn(3)
    return np.random.default_rng(imu), np.random.default_rng(encoders), np.random.default_rng(twist)
