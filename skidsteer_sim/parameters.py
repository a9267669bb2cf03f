"""Declared parameters: one table per concern, each entry with unit, description and range.

A parameter is declared exactly once, as a dataclass field whose metadata is a
:class:`ParameterSpec`.  That declaration drives the validation here, the ROS 2
ParameterDescriptors of the node, the YAML params file and the README table.
Nothing in this module imports ROS.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

ParameterValue = float | int | bool | str | tuple[float, ...] | tuple[str, ...]


class ParameterError(ValueError):
    """A parameter value outside its declared range (the message names all three)."""


@dataclass(frozen=True, slots=True)
class ParameterSpec:
    """What a parameter is: unit, meaning, allowed values.

    Bounds are inclusive unless ``*_exclusive`` is set; ``choices`` restricts a string;
    ``length`` fixes the size of a float array (every element is then range-checked).
    """

    unit: str
    description: str
    minimum: float | None = None
    maximum: float | None = None
    minimum_exclusive: bool = False
    maximum_exclusive: bool = False
    choices: tuple[str, ...] = ()
    length: int | None = None
    kind: str = "number"
    read_only: bool = False  # set at start only (ROS refuses run-time changes)

    def allowed(self) -> str:
        """The allowed values in words, e.g. ``0 < value <= 50``."""
        if self.choices:
            return "one of " + ", ".join(repr(choice) for choice in self.choices)
        if self.kind != "number":
            return self.kind
        parts = []
        if self.minimum is not None:
            parts.append(f"{self.minimum:g} {'<' if self.minimum_exclusive else '<='} ")
        parts.append("value")
        if self.maximum is not None:
            parts.append(f" {'<' if self.maximum_exclusive else '<='} {self.maximum:g}")
        text = "".join(parts)
        if self.length is not None:
            return f"{self.length} numbers, each {text}"
        return text if text != "value" else "any value"

    def in_range(self, number: float) -> bool:
        """Whether one number lies inside the declared bounds (NaN never does)."""
        if math.isnan(number):
            return False
        below = self.minimum is not None and (
            number < self.minimum or (self.minimum_exclusive and number == self.minimum)
        )
        above = self.maximum is not None and (
            number > self.maximum or (self.maximum_exclusive and number == self.maximum)
        )
        return not (below or above)


def declare(default: ParameterValue, spec: ParameterSpec) -> Any:
    """A dataclass field carrying its :class:`ParameterSpec` (the one declaration)."""
    return field(default=default, metadata={"spec": spec})


@dataclass(frozen=True, slots=True)
class DeclaredParameter:
    """A field of a parameter table joined with its spec, for generators and the node."""

    name: str
    default: ParameterValue
    spec: ParameterSpec

    @property
    def kind(self) -> type:
        """Python type of the value: float, int, bool, str or tuple (float array)."""
        return type(self.default)

    def coerce(self, value: object) -> ParameterValue:
        """Check ``value`` against type and range; return it in the declared type."""
        kind = self.kind
        if kind is bool:
            if not isinstance(value, bool):
                raise self._error(value, "a boolean")
            return value
        if kind is str:
            if not isinstance(value, str):
                raise self._error(value, "a string")
            if self.spec.choices and value not in self.spec.choices:
                raise self._error(value, self.spec.allowed())
            if not value and self.spec.kind == "a non-empty string":
                raise self._error(value, self.spec.allowed())
            return value
        if kind is tuple:
            return self._coerce_array(value)
        number = self._coerce_number(value)
        if not self.spec.in_range(float(number)):
            raise self._error(value, self.spec.allowed())
        return number

    def _coerce_number(self, value: object) -> float | int:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self._error(value, f"a number, {self.spec.allowed()}")
        if self.kind is int:
            if isinstance(value, float) and not value.is_integer():
                raise self._error(value, f"an integer, {self.spec.allowed()}")
            return int(value)
        return float(value)

    @property
    def is_string_array(self) -> bool:
        """A tuple default of strings (ROS STRING_ARRAY) rather than of numbers."""
        return (
            isinstance(self.default, tuple)
            and bool(self.default)
            and isinstance(self.default[0], str)
        )

    def _coerce_array(self, value: object) -> tuple[float, ...] | tuple[str, ...]:
        if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
            raise self._error(value, self.spec.allowed())
        items = list(value)
        if self.is_string_array:
            valid = all(isinstance(item, str) and item for item in items) and len(
                set(items)
            ) == len(items)
            if not valid or (self.spec.length is not None and len(items) != self.spec.length):
                raise self._error(value, self.spec.allowed())
            return tuple(items)
        numbers_only = all(
            isinstance(item, int | float) and not isinstance(item, bool) for item in items
        )
        if not numbers_only or (self.spec.length is not None and len(items) != self.spec.length):
            raise self._error(value, self.spec.allowed())
        numbers = tuple(float(item) for item in items)
        if not all(self.spec.in_range(number) for number in numbers):
            raise self._error(value, self.spec.allowed())
        return numbers

    def _error(self, value: object, allowed: str) -> ParameterError:
        has_unit = self.spec.unit not in ("", "1") and not isinstance(value, str)
        unit = f" {self.spec.unit}" if has_unit else ""
        message = f"parameter '{self.name}' = {value!r}{unit} is invalid: allowed is {allowed}"
        return ParameterError(message)


Table = TypeVar("Table")


def declared_parameters(table: type[Any]) -> tuple[DeclaredParameter, ...]:
    """Every declared parameter of a parameter-table dataclass, in declaration order."""
    return tuple(
        DeclaredParameter(name=item.name, default=_default(item), spec=item.metadata["spec"])
        for item in dataclasses.fields(table)
    )


def _default(item: dataclasses.Field[Any]) -> ParameterValue:
    if item.default is dataclasses.MISSING:
        raise TypeError(f"parameter '{item.name}' is declared without a default")
    return item.default  # type: ignore[no-any-return]


def validate_fields(instance: object) -> None:
    """Check every field of a parameter table against its spec (called from __post_init__)."""
    for declared in declared_parameters(type(instance)):
        value = getattr(instance, declared.name)
        coerced = declared.coerce(value)
        if coerced != value or type(coerced) is not type(value):
            object.__setattr__(instance, declared.name, coerced)


def from_mapping(
    table: type[Table], values: Mapping[str, object], *, base: Table | None = None
) -> Table:
    """Build a table from ``values`` (unknown names are an error), on top of ``base``."""
    known = {declared.name for declared in declared_parameters(table)}
    unknown = sorted(set(values) - known)
    if unknown:
        message = (
            f"unknown parameter(s) {', '.join(unknown)}; known are: {', '.join(sorted(known))}"
        )
        raise ParameterError(message)
    start = base if base is not None else table()
    return dataclasses.replace(start, **values)  # type: ignore[type-var]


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
    mass: float = declare(
        5.0,
        ParameterSpec(
            "kg",
            "Robot mass m; the normal load per wheel is m*g/4 (paper assumption 6).",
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
        "paper",
        ParameterSpec(
            "",
            "Magnitude of each contact force: 'paper' = mu(longitudinal slip) with the lateral "
            "force P = F tan(theta) (eqs. 10-13; unbounded laterally, so a stopped side can pin "
            "the robot); 'friction_circle' = mu(|sliding velocity| / D) along the sliding "
            "direction, never above mu_p*N. Identical below the peak slip.",
            choices=("paper", "friction_circle"),
        ),
    )
    model: str = declare(
        "full",
        ParameterSpec(
            "",
            "Dynamics: 'full' = 3-DOF Newton-Euler (eqs. 14-17, corrected); 'reduced' = the "
            "paper's reduced model under the operative constraint vy + S*yaw_rate = 0 "
            "(eqs. 19-21).",
            choices=("full", "reduced"),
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
            kind="true or false",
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
            "Upper bound on substeps per tick, which bounds the cost of a tick. If reached, "
            "the last substep is taken regardless of the error (the method stays stable) and "
            "the tick is counted as truncated.",
            minimum=1,
            maximum=100000,
        ),
    )

    def __post_init__(self) -> None:
        validate_fields(self)
        limit = self.wheelbase / 2.0
        if self.model == "reduced" and not self.reduced_model_skid < limit:
            message = (
                f"parameter 'reduced_model_skid' = {self.reduced_model_skid!r} m is invalid: "
                f"the operative constraint needs 0 < S < wheelbase/2 = {limit:g} m"
            )
            raise ParameterError(message)

    @property
    def normal_load(self) -> float:
        """Normal force per wheel N = m*g/4 (assumption 6), N."""
        return self.mass * self.gravity / 4.0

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


@dataclass(frozen=True, slots=True)
class NodeParameters:
    """Parameters of the ROS 2 node beyond the model: rates, frames, covariances, commands."""

    update_rate: float = declare(
        100.0,
        ParameterSpec(
            "Hz",
            "Fixed tick rate of the simulation on the node's clock; every tick integrates "
            "1/update_rate s and publishes every topic. Higher = finer command sampling, more CPU.",
            minimum=0.0,
            maximum=10000.0,
            minimum_exclusive=True,
        ),
    )
    odom_frame_id: str = declare(
        "odom",
        ParameterSpec(
            "",
            "header.frame_id of odom: the fixed frame the pose is given in (REP-105).",
            kind="a non-empty string",
        ),
    )
    base_frame_id: str = declare(
        "base_link",
        ParameterSpec(
            "",
            "child_frame_id of odom and frame of the ICR points: the body frame at the mass "
            "centre, x forward, y left (REP-103).",
            kind="a non-empty string",
        ),
    )
    pose_covariance_diagonal: tuple[float, ...] = declare(
        (0.001, 0.001, 0.001, 0.001, 0.001, 0.01),
        ParameterSpec(
            "",
            "Diagonal of odom's pose covariance (x, y, z, roll, pitch, yaw), m^2 and rad^2, "
            "as diff_drive_controller publishes it. The pose is ground truth; set what a "
            "consumer such as robot_localization should assume.",
            minimum=0.0,
            maximum=1e6,
            length=6,
        ),
    )
    twist_covariance_diagonal: tuple[float, ...] = declare(
        (0.001, 0.001, 0.001, 0.001, 0.001, 0.01),
        ParameterSpec(
            "",
            "Diagonal of odom's twist covariance (vx, vy, vz, wx, wy, wz), (m/s)^2 and (rad/s)^2.",
            minimum=0.0,
            maximum=1e6,
            length=6,
        ),
    )
    cmd_timeout: float = declare(
        0.5,
        ParameterSpec(
            "s",
            "Command watchdog, as diff_drive_controller's cmd_vel_timeout: a side whose last "
            "command is older than this is set to 0 rad/s. 0 disables it (the last command is "
            "held forever).",
            minimum=0.0,
            maximum=3600.0,
        ),
    )
    max_wheel_speed: float = declare(
        50.0,
        ParameterSpec(
            "rad/s",
            "Largest wheel speed command accepted; larger magnitudes are clamped to it and "
            "reported on /diagnostics. Also sets the numerical guard's physical speed bound "
            "(2 r max_wheel_speed + 1 m/s).",
            minimum=0.0,
            maximum=10000.0,
            minimum_exclusive=True,
        ),
    )
    initial_x: float = declare(
        0.0,
        ParameterSpec("m", "Initial X of the robot in the odom frame.", minimum=-1e6, maximum=1e6),
    )
    initial_y: float = declare(
        0.0,
        ParameterSpec("m", "Initial Y of the robot in the odom frame.", minimum=-1e6, maximum=1e6),
    )
    initial_yaw: float = declare(
        0.0,
        ParameterSpec(
            "rad",
            "Initial heading of the robot in the odom frame.",
            minimum=-math.pi,
            maximum=math.pi,
        ),
    )

    bag_path: str = declare(
        "",
        ParameterSpec(
            "",
            "Record a rosbag2 of every published topic and every received command to this "
            "new directory (an existing one is refused). Empty: no recording.",
            kind="a path; empty = no recording",
            read_only=True,
        ),
    )
    bag_storage: str = declare(
        "mcap",
        ParameterSpec(
            "",
            "Storage of the bag: 'mcap' (Jazzy's default) or 'sqlite3'.",
            choices=("mcap", "sqlite3"),
            read_only=True,
        ),
    )
    bag_flush_period: float = declare(
        1.0,
        ParameterSpec(
            "s",
            "Simulated time between durable flushes of the bag: the most a hard crash "
            "(SIGKILL, power loss) can lose. Shorter = safer, more I/O.",
            minimum=0.01,
            maximum=3600.0,
            read_only=True,
        ),
    )
    scenario_file: str = declare(
        "",
        ParameterSpec(
            "",
            "Play this scenario file (YAML command profile, see config/scenarios/) instead of "
            "listening to the command topics. Empty: listen to the topics.",
            kind="a path; empty = listen to the topics",
            read_only=True,
        ),
    )
    shutdown_after_scenario: bool = declare(
        False,
        ParameterSpec(
            "",
            "Exit cleanly (bag closed) when the scenario's last segment ends.",
            kind="true or false",
            read_only=True,
        ),
    )
    fast_mode: bool = declare(
        False,
        ParameterSpec(
            "",
            "Run as fast as the machine allows on simulated time starting at 0, publishing "
            "/clock; false = real-time pacing on the node's clock.",
            kind="true or false",
            read_only=True,
        ),
    )

    cmd_vel_stamped: bool = declare(
        False,
        ParameterSpec(
            "",
            "cmd_vel type: false = geometry_msgs/Twist (teleop tools), true = TwistStamped "
            "(Jazzy's diff_drive_controller).",
            kind="true or false",
            read_only=True,
        ),
    )
    wheel_separation_multiplier: float = declare(
        1.0,
        ParameterSpec(
            "1",
            "Multiplier on track_width used by the no-slip kinematics of cmd_vel and of the "
            "encoder odometry odom/wheel, as diff_drive_controller's. 1 = kinematic; the slip "
            "of a skid-steer calls for about 1 + L^2/W^2 (skidsteer_sim_track_table).",
            minimum=0.0,
            maximum=10.0,
            minimum_exclusive=True,
        ),
    )
    wheel_joint_names: tuple[str, ...] = declare(
        ("front_left_wheel_joint", "rear_left_wheel_joint", "front_right_wheel_joint",
         "rear_right_wheel_joint"),
        ParameterSpec("", "Names of the wheel joints 1-4 (left-front, left-rear, right-front, "
                      "right-rear) in joint_states, as the robot's URDF names them.",
                      length=4, kind="4 distinct non-empty names", read_only=True))  # fmt: skip

    def __post_init__(self) -> None:
        validate_fields(self)

    @property
    def tick_period(self) -> float:
        """1 / update_rate, s."""
        return 1.0 / self.update_rate
