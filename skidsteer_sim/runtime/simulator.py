"""The simulator the node drives, without ROS: state, numerical guard, reset, encoders.

The node feeds it wheel speeds and publishes what it reports; everything here is testable
without DDS, on simulated time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from skidsteer_sim.model import (
    CommandDelay,
    Integrator,
    ModelParameters,
    Observables,
    State,
    TickStats,
    VehicleModel,
    WheelOdometry,
    observe,
    vehicle_model,
)
from skidsteer_sim.model.sensors import (
    EncoderReading,
    Imu,
    ImuReading,
    NoiseDensities,
    NoisyTriad,
    TwistNoise,
    WheelEncoders,
    sensor_generators,
)
from skidsteer_sim.runtime.parameters import NodeParameters

POSITION_LIMIT = 1e9  # m: beyond this a pose is no longer meaningful in a double


def initial_state(node_params: NodeParameters) -> State:
    """At rest at the configured initial pose."""
    return State(x=node_params.initial_x, y=node_params.initial_y, yaw=node_params.initial_yaw)


def imu_densities(node_params: NodeParameters) -> tuple[NoiseDensities, NoiseDensities]:
    """(gyro, accelerometer) noise densities from the node's parameters."""
    p = node_params
    return (
        NoiseDensities(_triple(p.imu_gyro_noise_density), _triple(p.imu_gyro_bias_random_walk)),
        NoiseDensities(_triple(p.imu_accel_noise_density), _triple(p.imu_accel_bias_random_walk)),
    )


def build_imu(node_params: NodeParameters, gravity: float) -> Imu:
    """The IMU of the node's parameters, on its own seeded stream."""
    gyro, accelerometer = imu_densities(node_params)
    stream = sensor_generators(node_params.noise_seed)[0]
    return Imu(NoisyTriad(gyro, stream), NoisyTriad(accelerometer, stream), gravity)


def build_encoders(node_params: NodeParameters) -> WheelEncoders:
    """The wheel encoders of the node's parameters, on their own seeded stream."""
    stream = sensor_generators(node_params.noise_seed)[1]
    return WheelEncoders(
        node_params.encoder_ticks_per_revolution, node_params.encoder_speed_noise, stream
    )


def build_twist_noise(node_params: NodeParameters) -> TwistNoise:
    """The odom twist noise of the node's parameters, on its own seeded stream."""
    stream = sensor_generators(node_params.noise_seed)[2]
    return TwistNoise(_triple(node_params.odom_twist_noise), stream)


def _triple(values: tuple[float, ...]) -> tuple[float, float, float]:
    x, y, z = values
    return x, y, z


def guard_bound(speed: float) -> float:
    """The guard's bound over a speed the robot may have, m/s: twice it, plus 1 m/s.

    Friction only pulls the contacts towards their rim speeds, so a contact beyond twice the
    fastest of them (and the margin) can only come from a numerical failure.
    """
    return 2.0 * speed + 1.0


def speed_limit(model_params: ModelParameters, max_wheel_speed: float) -> float:
    """Physical bound on any contact-point speed, m/s: :func:`guard_bound` of the top rim speed."""
    return guard_bound(max(model_params.side_radii) * max_wheel_speed)


def contact_speed(state: State, model_params: ModelParameters) -> float:
    """The fastest a contact point moves in ``state``: |vx|, |vy| or the yaw rate's lever."""
    return max(abs(state.vx), abs(state.vy), abs(state.yaw_rate) * model_params.contact_lever)


def bound_after_change(
    state: State, model_params: ModelParameters, max_wheel_speed: float
) -> float:
    """The guard's bound once parameters change with the robot in ``state``.

    A robot faster than a new limit decelerates, which is physics, not a numerical fault:
    the bound covers the state's own contact and rim speeds (with the new geometry) as well
    as what the new limits allow, with the same factor 2 and 1 m/s of margin.
    """
    return max(
        speed_limit(model_params, max_wheel_speed), guard_bound(state_speed(state, model_params))
    )


def state_speed(state: State, model_params: ModelParameters) -> float:
    """The fastest contact point or wheel rim of ``state``, m/s."""
    rim = max(model_params.side_radii) * max(abs(state.omega_left), abs(state.omega_right))
    return max(contact_speed(state, model_params), rim)


def violation(state: State, model_params: ModelParameters, limit: float) -> str | None:
    """Why ``state`` is not physical (non-finite, too fast, too far), or None."""
    if not state.is_finite():
        return f"non-finite state {tuple(state)}"
    speed = contact_speed(state, model_params)
    if speed > limit:
        return f"contact speed {speed:.3g} m/s beyond the physical bound {limit:.3g} m/s"
    if max(abs(state.x), abs(state.y)) > POSITION_LIMIT:
        return f"position beyond {POSITION_LIMIT:g} m"
    return None


@dataclass
class Simulator:
    """Integrates a vehicle model tick by tick, with a numerical guard, and the wheel encoders.

    The commands reach the powertrain after the model's ``command_dead_time``.  A tick whose
    result is non-finite or beyond :func:`speed_limit` is discarded: the last good state is
    kept (and published), ``fault`` says why, and the simulation stays halted until
    :meth:`reset`.  The encoders (wheel angles and the dead-reckoned ``wheel_odometry`` on the
    track ``odometry_track``) follow the wheel speeds the powertrain reaches, tick by tick.
    """

    model: VehicleModel
    state: State
    speed_limit: float = math.inf
    nominal_limit: float = math.inf  # speed_limit() of the parameters in force
    odometry_track: float = 1.0
    integrator: Integrator = field(default_factory=Integrator)
    ticks: int = 0
    over_budget_ticks: int = 0
    fault: str | None = None
    last_stats: TickStats = field(default_factory=lambda: TickStats(0, 0, False))
    wheel_angles: tuple[float, float] = (0.0, 0.0)  # left, right, rad
    wheel_odometry: WheelOdometry = field(default_factory=WheelOdometry)
    commands: tuple[float, float] = (0.0, 0.0)  # in force at the powertrain, after the delay
    delay: CommandDelay = field(default_factory=lambda: CommandDelay(0.0))
    # Noise-free by default; the gravity of the model is set in __post_init__.
    imu: Imu = field(default_factory=lambda: build_imu(NodeParameters(), 0.0))
    encoders: WheelEncoders = field(default_factory=lambda: build_encoders(NodeParameters()))
    twist_noise: TwistNoise = field(default_factory=lambda: build_twist_noise(NodeParameters()))
    reported_twist: tuple[float, float, float] = (0.0, 0.0, 0.0)  # odom's: the twist + noise
    imu_reading: ImuReading = field(init=False)
    encoder_reading: EncoderReading = field(init=False)

    def __post_init__(self) -> None:
        self.wheel_odometry.reset(self.state.x, self.state.y, self.state.yaw)
        self.delay = CommandDelay(self.parameters.command_dead_time)
        self.imu.gravity = self.parameters.gravity
        self.imu_reading = self.imu.at_rest(self.state)
        self.encoder_reading = EncoderReading((0.0, 0.0), self.wheel_speeds())
        self.reported_twist = (self.state.vx, self.state.vy, self.state.yaw_rate)

    @classmethod
    def from_parameters(
        cls, model_params: ModelParameters, node_params: NodeParameters
    ) -> Simulator:
        """At rest at the initial pose, configured from both tables."""
        simulator = cls(
            vehicle_model(model_params),
            initial_state(node_params),
            imu=build_imu(node_params, model_params.gravity),
            encoders=build_encoders(node_params),
            twist_noise=build_twist_noise(node_params),
        )
        simulator.derive_limits(model_params, node_params)
        Integrator.prepare(simulator.model)
        return simulator

    @property
    def parameters(self) -> ModelParameters:
        """The model parameters in force."""
        return self.model.parameters

    def configure(self, model_params: ModelParameters, node_params: NodeParameters) -> None:
        """New parameters at run time: the model, the command delay, the derived limits.

        The state is projected onto the new model's constraints (a switch to 'reduced'
        while turning: vy becomes -S r, as if the run had started in it); vx, the yaw
        rate and the pose are kept.
        """
        self.model = vehicle_model(model_params)
        Integrator.prepare(self.model)
        state = self.state
        vx, vy, yaw_rate = self.model.constrained(state.vx, state.vy, state.yaw_rate)
        self.state = state._replace(vx=vx, vy=vy, yaw_rate=yaw_rate)
        if self.delay.dead_time != model_params.command_dead_time:
            self.delay = CommandDelay(model_params.command_dead_time)
        self.derive_limits(model_params, node_params)
        imu, encoders = self.imu, self.encoders
        imu.gyro.densities, imu.accelerometer.densities = imu_densities(node_params)
        imu.gravity = model_params.gravity
        encoders.ticks_per_revolution = node_params.encoder_ticks_per_revolution
        encoders.speed_noise = node_params.encoder_speed_noise
        self.twist_noise.deviation = _triple(node_params.odom_twist_noise)

    def derive_limits(self, model_params: ModelParameters, node_params: NodeParameters) -> None:
        """What derives from both tables: the guard's speed bound and the odometry's track."""
        self.nominal_limit = speed_limit(model_params, node_params.max_wheel_speed)
        self.speed_limit = bound_after_change(self.state, model_params, node_params.max_wheel_speed)
        self.odometry_track = model_params.track_width * node_params.wheel_separation_multiplier

    def tick(self, commands: tuple[float, float], duration: float) -> TickStats:
        """Advance by ``duration`` seconds under constant wheel ``commands`` (unless halted)."""
        self.ticks += 1
        self.commands = self.delay(commands, duration)
        if self.fault is not None:
            self.last_stats = TickStats(0, 0, False)
            return self.last_stats
        powertrain = self.model.powertrain
        start = powertrain.wheel_speeds(self.state, self.commands)
        candidate, self.last_stats = self.integrator.step(
            self.state, self.commands, duration, self.model
        )
        self.over_budget_ticks += int(self.last_stats.over_budget)
        problem = violation(candidate, self.parameters, self.speed_limit)
        if problem is not None:
            self.fault = f"numerical guard at tick {self.ticks}: {problem}; halted until reset"
            return self.last_stats
        previous, self.state = self.state, candidate
        if self.speed_limit > self.nominal_limit:  # decelerating after a change of limits
            following = guard_bound(state_speed(candidate, self.parameters))
            self.speed_limit = max(self.nominal_limit, min(self.speed_limit, following))
        end = powertrain.wheel_speeds(candidate, self.commands)
        if powertrain.state_size:  # the wheels' turns over the tick, integrated with its substeps
            left, right = (turn / duration for turn in self.last_stats.wheel_turns)
        else:  # held at the commands
            left, right = 0.5 * (start[0] + end[0]), 0.5 * (start[1] + end[1])
        self.wheel_angles = (
            self.wheel_angles[0] + left * duration,
            self.wheel_angles[1] + right * duration,
        )
        imu, encoders = self.imu, self.encoders
        self.imu_reading = imu.measure(previous, candidate, duration)
        self.encoder_reading = encoders.measure(self.wheel_angles, end, duration)
        twist = (candidate.vx, candidate.vy, candidate.yaw_rate)
        self.reported_twist = self.twist_noise.measure(twist)
        # Ideal encoders: the mean speeds, exact along each arc.
        measured = (left, right) if encoders.ideal else self.encoder_reading.speeds
        self.wheel_odometry.update(
            *measured, duration, wheel_radius=self.parameters.wheel_radius,
            track=self.odometry_track,
        )  # fmt: skip
        return self.last_stats

    def wheel_speeds(self) -> tuple[float, float]:
        """The wheel speeds now: what the encoders measure (the commands, if ideal), rad/s."""
        return self.model.powertrain.wheel_speeds(self.state, self.commands)

    def measured_wheels(self) -> EncoderReading:
        """What the encoders report now: angles and speeds of the left and right wheels."""
        if self.encoders.ideal:
            return EncoderReading(self.wheel_angles, self.wheel_speeds())
        return self.encoder_reading

    def reset(self, state: State) -> None:
        """Back to ``state`` (the initial pose at rest), integrator memory and fault cleared."""
        self.state = state
        self.integrator.reset()
        self.delay.reset()
        self.commands = (0.0, 0.0)
        self.fault = None
        self.speed_limit = max(
            self.nominal_limit, guard_bound(contact_speed(state, self.parameters))
        )
        self.wheel_angles = (0.0, 0.0)
        self.wheel_odometry.reset(state.x, state.y, state.yaw)
        imu, encoders = self.imu, self.encoders
        self.imu_reading = imu.at_rest(state)
        encoders.reset()
        self.encoder_reading = EncoderReading((0.0, 0.0), (0.0, 0.0))
        self.reported_twist = (state.vx, state.vy, state.yaw_rate)

    def observe(self) -> Observables:
        """Slips, S and ICRs of the current state at the current wheel speeds."""
        state = self.state
        return observe(state.vx, state.vy, state.yaw_rate, *self.wheel_speeds(), self.parameters)
