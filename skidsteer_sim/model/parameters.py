"""The model's parameter table: robot, friction and integration (SI units, no ROS)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from skidsteer_sim.model.registry import Variants
from skidsteer_sim.parameter_spec import (
    ParameterError,
    ParameterSpec,
    declare,
    from_mapping,
    validate_fields,
)


def _choice(lead_in: str, kind: str) -> ParameterSpec:
    """A string parameter naming a registered variant of ``kind``.

    Its choices are every registered name, its description a line per variant (each class's
    ``summary``).
    """
    return ParameterSpec("", lead_in, variants=Variants(kind))


def _length(minimum: float = 0.0, maximum: float = 10.0) -> dict[str, Any]:
    return {"minimum": minimum, "maximum": maximum, "minimum_exclusive": True}


@dataclass(frozen=True, slots=True)
class ModelParameters:
    """Robot, friction and integration parameters of the dynamics core (SI units).

    Defaults are the robot of Rousseau & Ha (2013), section 4; the friction defaults
    (not given by the paper) are for rubber on hard ground, see docs/model.md.
    """

    wheel_radius: float = declare(
        0.08,
        ParameterSpec(
            "m",
            "Wheel radius r. Scales every wheel speed command into a rim speed r*omega; "
            "a wrong value scales all speeds and slips.",
            **_length(0.0, 2.0),
        ),
    )
    wheel_diameter_ratio: float = declare(
        1.0,
        ParameterSpec(
            "1",
            "Right over left effective wheel diameter, E_d of Borenstein & Feng's UMBmark "
            "(their type A odometry error): the right side rolls r*2E/(1+E) per radian and the "
            "left r*2/(1+E), so wheel_radius stays their mean. 1 = equal sides; above 1 the "
            "robot drifts left under equal wheel speeds. The wheel speeds the robot reports "
            "(joint_states, wheel odometry) stay those of the motors.",
            minimum=0.8,
            maximum=1.25,
        ),
    )
    track_width: float = declare(
        0.43,
        ParameterSpec(
            "m",
            "Track W: lateral distance between left and right wheel contact points. "
            "Sets the yaw moment of the traction forces.",
            **_length(),
        ),
    )
    wheelbase: float = declare(
        0.28,
        ParameterSpec(
            "m",
            "Wheelbase L: distance between front and rear axles. The lateral skid forces "
            "act at +/-L/2; a longer wheelbase resists turning more.",
            **_length(),
        ),
    )
    axle_count: int = declare(
        2,
        ParameterSpec(
            "1",
            "Axles n: wheels per side, evenly spaced over the wheelbase (2: four wheels, the "
            "paper's; 3: a six-wheeler such as Roburoc6 or a 6x6; 4: an 8x8; many: a track "
            "as a row of contacts). Wheels are numbered front to back, the left side first.",
            minimum=2,
            maximum=32,
            read_only=True,
        ),
    )
    mass: float = declare(
        5.0,
        ParameterSpec(
            "kg",
            "Robot mass m; the normal load per wheel is m*g/(2n) (paper assumption 6).",
            minimum=0.0,
            maximum=10000.0,
            minimum_exclusive=True,
        ),
    )
    yaw_inertia: float = declare(
        0.45,
        ParameterSpec(
            "kg*m^2",
            "Moment of inertia I_g about the vertical axis through the mass centre.",
            minimum=0.0,
            maximum=100000.0,
            minimum_exclusive=True,
        ),
    )
    wheel_mass: float = declare(
        0.0,
        ParameterSpec(
            "kg",
            "Mass of one wheel, part of mass (the dynamics lump it there): it splits mass "
            "and yaw_inertia between the base and wheel links of robot_description. 0 = "
            "automatic: 1 % of mass each, less where the wheel positions would then take "
            "over half of yaw_inertia. The presets take their URDF's.",
            minimum=0.0,
            maximum=2500.0,
        ),
    )
    gravity: float = declare(
        9.81,
        ParameterSpec(
            "m/s^2",
            "Gravitational acceleration g (the paper gives none).",
            minimum=0.0,
            maximum=30.0,
            minimum_exclusive=True,
        ),
    )
    friction_stiffness: float = declare(
        6.0,
        ParameterSpec(
            "1",
            "Friction stiffness K: slope of mu(lambda) below the peak slip (eq. 6). "
            "Peak friction mu_p = K*peak_slip. Larger K = stiffer tyre forces (shorter time "
            "constant r*omega/(g*K)).",
            minimum=0.0,
            maximum=50.0,
            minimum_exclusive=True,
        ),
    )
    peak_slip: float = declare(
        0.15,
        ParameterSpec(
            "1",
            "Peak slip lambda_m: slip of the maximum friction coefficient (eq. 6). Below it "
            "friction grows linearly; beyond it the wheel slides and friction falls towards mu_s.",
            minimum=0.0,
            maximum=1.0,
            minimum_exclusive=True,
            maximum_exclusive=True,
        ),
    )
    sliding_ratio: float = declare(
        0.8,
        ParameterSpec(
            "1",
            "Sliding ratio alpha = mu_s / mu_p: full-slide friction as a fraction of the peak "
            "(alpha = 1: no drop after the peak).",
            minimum=0.0,
            maximum=1.0,
        ),
    )
    slip_speed_floor: float = declare(
        0.01,
        ParameterSpec(
            "m/s",
            "Regularisation of eq. 2: slip is (r*omega - u) / max(|r*omega|, floor), so it "
            "stays finite at zero wheel speed. Too large blurs slip at low speed; too small makes "
            "standstill very stiff (the integrator copes, but slower).",
            minimum=1e-5,
            maximum=1.0,
        ),
    )
    icr_yaw_rate_floor: float = declare(
        1e-3,
        ParameterSpec(
            "rad/s",
            "Regularisation of eqs. 3 and 5: ICR coordinates divide by "
            "sign(yaw_rate)*max(|yaw_rate|, floor), so a straight run reports a far but finite "
            "ICR. Only the outputs use it, not the dynamics.",
            minimum=1e-9,
            maximum=1.0,
        ),
    )
    tyre_force_law: str = declare(
        "friction_circle", _choice("Magnitude of each contact force:", "tyre force law")
    )
    model: str = declare("full", _choice("Dynamics:", "vehicle model"))
    powertrain: str = declare(
        "ideal", _choice("How the wheels follow the commands:", "powertrain")
    )
    lateral_stiffness_ratio: float = declare(
        1.0,
        ParameterSpec(
            "1",
            "Lateral over longitudinal friction stiffness of the 'friction_circle' and "
            "'sliding_speed' laws: below "
            "the peak the lateral force is ratio*K*N*u_y/D, and the resultant never exceeds "
            "mu_p*N. 1 = isotropic, as the paper. Sets the turning resistance: the gentle-turn "
            "track multiplier is 1 + ratio*L^2/W^2. The 'paper' law ignores it.",
            minimum=0.0,
            maximum=20.0,
            minimum_exclusive=True,
        ),
    )
    sliding_reference_speed: float = declare(
        1.0,
        ParameterSpec(
            "m/s",
            "The 'sliding_speed' law's D: the sliding speed that counts as a slip of 1, so "
            "peak_slip is read in its units (the peak at peak_slip*D m/s) and K per D. "
            "Only their products with it matter (the calibration keeps it). The other laws "
            "ignore it.",
            minimum=0.01,
            maximum=100.0,
        ),
    )
    rolling_resistance: float = declare(
        0.0,
        ParameterSpec(
            "1",
            "Rolling resistance coefficient c_rr: each contact is held back by c_rr*N along "
            "its rolling direction (regularised below slip_speed_floor), so driving straight "
            "costs traction slip and power. 0 = none, as the paper.",
            minimum=0.0,
            maximum=0.5,
        ),
    )
    com_offset_x: float = declare(
        0.0,
        ParameterSpec(
            "m",
            "Mass centre ahead (+) or behind (-) the centre of the wheel rectangle. Sets the "
            "per-axle normal loads (four wheels: front m*g/4*(1 + 2x/L); more axles share them "
            "linearly along the wheelbase) and the wheel positions about the mass centre, where "
            "base_link is. 0 = the paper's uniform loads. |value| < wheelbase/2, and no end "
            "axle left without load.",
            minimum=-5.0,
            maximum=5.0,
        ),
    )
    com_height: float = declare(
        0.0,
        ParameterSpec(
            "m",
            "Height h of the mass centre above the ground. In a turn the centripetal "
            "acceleration vx*r moves normal load to the outer side: m*h*vx*r/(n*W) onto each "
            "outer wheel, off each inner one (quasi-static, no roll dynamics), at most a "
            "wheel's static load (lift-off). 0 = the paper's loads, fixed in a turn. The "
            "presets take their URDF's.",
            minimum=0.0,
            maximum=10.0,
        ),
    )
    motor_time_constant: float = declare(
        0.05,
        ParameterSpec(
            "s",
            "'motor': time constant of the speed loop's first-order response while the "
            "torque is within its limit.",
            minimum=0.0,
            maximum=10.0,
            minimum_exclusive=True,
        ),
    )
    motor_max_torque: float = declare(
        1000.0,
        ParameterSpec(
            "N*m",
            "'motor': largest torque the drive of one side delivers at its wheels (both "
            "wheels together). Beyond it the side accelerates at (T_max - r*F)/J.",
            minimum=0.0,
            maximum=1e6,
            minimum_exclusive=True,
        ),
    )
    motor_max_speed: float = declare(
        1000.0,
        ParameterSpec(
            "rad/s",
            "'motor': top wheel speed of the drive: commands beyond it are followed at this speed.",
            minimum=0.0,
            maximum=1e4,
            minimum_exclusive=True,
        ),
    )
    drive_inertia: float = declare(
        0.01,
        ParameterSpec(
            "kg*m^2",
            "'motor': rotational inertia of one side's drive at the wheels: both wheels and "
            "the motor's rotor and gears reflected through the reduction.",
            minimum=0.0,
            maximum=1e4,
            minimum_exclusive=True,
        ),
    )
    command_dead_time: float = declare(
        0.0,
        ParameterSpec(
            "s",
            "Delay between a wheel speed command and the powertrain acting on it "
            "(communication and controller latency), rounded to whole ticks. 0 = none.",
            minimum=0.0,
            maximum=1.0,
        ),
    )
    reduced_model_skid: float = declare(
        0.01,
        ParameterSpec(
            "m",
            "S imposed by the operative constraint in the 'reduced' model (eq. 18), "
            "0 < S < wheelbase/2. Unused by the 'full' model, which computes S.",
            minimum=0.0,
            maximum=5.0,
            minimum_exclusive=True,
        ),
    )
    rotating_frame_terms: bool = declare(
        True,
        ParameterSpec(
            "",
            "Keep the rigid-body terms of the rotating body frame (m*(dvx/dt - vy*yaw_rate), "
            "m*(dvy/dt + vx*yaw_rate)). false reproduces the paper's eqs. 14/16 literally, "
            "which is "
            "wrong physics; for comparison only.",
            allowed_text="true or false",
        ),
    )
    substep_tolerance: float = declare(
        1e-4,
        ParameterSpec(
            "m/s",
            "Error allowed per integrator substep, as a contact-point speed (the adaptive "
            "substep rule). Smaller = more accurate and more substeps.",
            minimum=1e-9,
            maximum=1.0,
        ),
    )
    max_substeps: int = declare(
        200,
        ParameterSpec(
            "1",
            "Substep budget of a tick: a tick that needs more is still integrated to "
            "substep_tolerance (never truncated) but counted and reported on /diagnostics, "
            "since in real time it costs more than its period.",
            minimum=1,
            maximum=100000,
        ),
    )

    def __post_init__(self) -> None:
        validate_fields(self)
        limit = self.wheelbase / 2.0
        if not abs(self.com_offset_x) < limit:
            message = (
                f"parameter 'com_offset_x' = {self.com_offset_x!r} m is invalid: the mass centre "
                f"must lie between the axles, |value| < wheelbase/2 = {limit:g} m"
            )
            raise ParameterError(message)
        self._check_wheels_fit_in_the_totals()
        if min(self.axle_loads) <= 0.0:
            message = (
                f"parameter 'com_offset_x' = {self.com_offset_x!r} m is invalid with "
                f"axle_count = {self.axle_count}: an end axle would carry no load (the loads "
                f"share m*g linearly along the wheelbase); move the mass centre nearer the middle"
            )
            raise ParameterError(message)
        if self.model == "reduced" and not self.reduced_model_skid < limit:
            message = (
                f"parameter 'reduced_model_skid' = {self.reduced_model_skid!r} m is invalid: "
                f"the operative constraint needs 0 < S < wheelbase/2 = {limit:g} m"
            )
            raise ParameterError(message)

    def _check_wheels_fit_in_the_totals(self) -> None:
        """A wheel_mass given leaves the base a positive share of mass and yaw_inertia."""
        if not self.wheel_mass:
            return  # automatic: fits by construction
        if not self.wheel_count * self.wheel_mass < self.mass:
            message = (
                f"parameter 'wheel_mass' = {self.wheel_mass!r} kg is invalid: the "
                f"{self.wheel_count} wheels must weigh less than mass = {self.mass:g} kg, "
                f"value < {self.mass / self.wheel_count:g} kg"
            )
            raise ParameterError(message)
        if not self.wheels_yaw_inertia < self.yaw_inertia:
            message = (
                f"parameter 'wheel_mass' = {self.wheel_mass!r} kg is invalid: "
                f"{self.wheel_count} such wheels at the wheel positions have a yaw inertia of "
                f"{self.wheels_yaw_inertia:.6g} kg*m^2, at least yaw_inertia = "
                f"{self.yaw_inertia:g} kg*m^2 (the whole robot's)"
            )
            raise ParameterError(message)

    @property
    def wheel_width(self) -> float:
        """A wheel's width (drawn, and in its inertia): 0.4 r, at most a fifth of W."""
        return min(0.4 * self.wheel_radius, 0.2 * self.track_width)

    @property
    def wheel_link_mass(self) -> float:
        """wheel_mass, or the automatic one (1 % of mass, at most half of yaw_inertia in all)."""
        if self.wheel_mass:
            return self.wheel_mass
        fitting = 0.5 * self.yaw_inertia / self._wheels_yaw_inertia_per_kg()
        return min(0.01 * self.mass, fitting)

    @property
    def side_radii(self) -> tuple[float, float]:
        """(left, right) effective rolling radii: their mean is wheel_radius, their ratio E_d."""
        left = 2.0 * self.wheel_radius / (1.0 + self.wheel_diameter_ratio)
        return left, left * self.wheel_diameter_ratio

    @property
    def wheel_count(self) -> int:
        """2n wheels."""
        return 2 * self.axle_count

    @property
    def axle_stations(self) -> tuple[float, ...]:
        """Each axle's place t_k along the wheelbase, front to back: x = t_k L/2, t in [1, -1]."""
        last = self.axle_count - 1
        return tuple(1.0 - 2.0 * k / last for k in range(self.axle_count))

    @property
    def wheel_sides(self) -> tuple[int, ...]:
        """Each wheel's side: 0 left (wheels 1..n), 1 right (n+1..2n)."""
        return (0,) * self.axle_count + (1,) * self.axle_count

    @property
    def wheel_positions(self) -> tuple[tuple[float, float], ...]:
        """Contact points (x_i, y_i) of the wheels about the mass centre (docs/model.md, frames).

        The axles sit at x = t_k L/2 about the centre of the wheel rectangle (front +L/2, rear
        -L/2), the sides at y = +/-W/2; the mass centre is ``com_offset_x`` ahead of it.
        """
        half_base, half_track = 0.5 * self.wheelbase, 0.5 * self.track_width
        along = [half_base * station - self.com_offset_x for station in self.axle_stations]
        return (*((x, half_track) for x in along), *((x, -half_track) for x in along))

    @property
    def wheel_inertia(self) -> tuple[float, float]:
        """Principal moments (across, spin) of one wheel, a uniform disc, kg*m^2."""
        mass = self.wheel_link_mass
        return mass * self._disc_across_per_kg(), 0.5 * mass * self.wheel_radius**2

    @property
    def wheels_yaw_inertia(self) -> float:
        """The wheels' share of yaw_inertia, about the mass centre (parallel axes), kg*m^2."""
        return self.wheel_link_mass * self._wheels_yaw_inertia_per_kg()

    def _disc_across_per_kg(self) -> float:
        """A uniform disc's moment about a diameter, per kg: (3 r^2 + width^2) / 12."""
        return (3.0 * self.wheel_radius**2 + self.wheel_width**2) / 12.0

    def _wheels_yaw_inertia_per_kg(self) -> float:
        """The wheels' yaw inertia per kg of one wheel: own discs plus positions."""
        levers = sum(x * x + y * y for x, y in self.wheel_positions)
        return self.wheel_count * self._disc_across_per_kg() + levers

    @property
    def normal_load(self) -> float:
        """Mean normal force per wheel N = m*g/(2n) (the paper's assumption 6, m*g/4), N."""
        return self.mass * self.gravity / self.wheel_count

    @property
    def axle_loads(self) -> tuple[float, ...]:
        """Normal force on a wheel of each axle, front to back, N.

        The statics: the loads balance m*g and its moment about the wheel rectangle's centre
        (the mass centre ``d`` ahead of it); beyond two axles that leaves them undetermined,
        and equal springs under a rigid body share them linearly in x:
        N_k = N (1 + (2 d / L) t_k n / sum_j t_j^2), which for two axles is N (1 +/- 2 d / L).
        """
        stations = self.axle_stations
        if not self.com_offset_x:
            return (self.normal_load,) * len(stations)
        shift = 2.0 * self.com_offset_x / self.wheelbase
        spread = len(stations) / sum(station * station for station in stations)
        return tuple(self.normal_load * (1.0 + shift * station * spread) for station in stations)

    @property
    def load_transfer_gain(self) -> float:
        """Normal load moved onto each outer wheel per m/s^2 of centripetal acceleration, kg.

        Moments about the ground's line midway between the sides: m a_y h = (W/2) sum over the
        n axles of (N_outer - N_inner), shared equally among them (docs/model.md).
        """
        return self.mass * self.com_height / (self.axle_count * self.track_width)

    @property
    def wheel_loads(self) -> tuple[float, ...]:
        """Normal force on each wheel, in the wheels' order, N."""
        loads = self.axle_loads
        return (*loads, *loads)

    @property
    def contact_lever(self) -> float:
        """Half the diagonal of the wheel rectangle, m: a yaw rate times it is a contact speed.

        What the error norms, the guard and the calibration's residuals weigh yaw rates by.
        """
        return 0.5 * math.hypot(self.track_width, self.wheelbase)

    @property
    def sliding_friction(self) -> float:
        """mu_s = alpha * K * lambda_m (section 3)."""
        return self.sliding_ratio * self.friction_stiffness * self.peak_slip

    @property
    def peak_friction(self) -> float:
        """mu_p = K * lambda_m."""
        return self.friction_stiffness * self.peak_slip


def model_parameters(**values: object) -> ModelParameters:
    """ModelParameters from keyword values, defaults for the rest, validated."""
    return from_mapping(ModelParameters, values)
