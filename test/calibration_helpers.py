"""Bags for the calibration tests: written with rosbags from a simulated run, as a robot's.

A real robot's bag holds JointState, an Odometry reference and the commands; these are written
from :func:`skidsteer_sim.model.simulate` of a command profile, with seeded noise and, where
asked, non-finite samples, so the tests know the truth and run without the node.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from skidsteer_sim.model import CommandProfile, ModelParameters, simulate, vehicle_model

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
JOINTS = ("front_left_wheel", "rear_left_wheel", "front_right_wheel", "rear_right_wheel")
NS = 1_000_000_000


def _header(stamp_ns: int, frame: str) -> Any:
    types = TYPESTORE.types
    sec, nanosec = divmod(stamp_ns, NS)
    return types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id=frame
    )


def _joint_state(stamp_ns: int, left: float, right: float, *, positions: bool = False) -> Any:
    """Velocities (left, left, right, right), or with ``positions`` angles and no velocity."""
    message = TYPESTORE.types["sensor_msgs/msg/JointState"]
    values = np.array([left, left, right, right])
    return message(
        header=_header(stamp_ns, ""),
        name=list(JOINTS),
        position=values if positions else np.zeros(4),
        velocity=np.zeros(0) if positions else values,
        effort=np.zeros(0),
    )


def _odometry(stamp_ns: int, twist: tuple[float, float, float]) -> Any:
    types = TYPESTORE.types
    vector = types["geometry_msgs/msg/Vector3"]
    pose = types["geometry_msgs/msg/PoseWithCovariance"](
        pose=types["geometry_msgs/msg/Pose"](
            position=types["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
            orientation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        ),
        covariance=np.zeros(36),
    )
    moving = types["geometry_msgs/msg/TwistWithCovariance"](
        twist=types["geometry_msgs/msg/Twist"](
            linear=vector(x=twist[0], y=twist[1], z=0.0), angular=vector(x=0.0, y=0.0, z=twist[2])
        ),
        covariance=np.zeros(36),
    )
    return types["nav_msgs/msg/Odometry"](
        header=_header(stamp_ns, "odom"), child_frame_id="base_link", pose=pose, twist=moving
    )


def write_robot_bag(
    path: Path,
    profile: CommandProfile,
    params: ModelParameters,
    *,
    noise: float = 0.0,
    seed: int = 0,
    commands: str | None = "wheel_speed_cmd",
    twist_commands: bool = False,
    track: float | None = None,
    non_finite: int = 0,
    storage: str = "mcap",
    log_offset: float = 0.0,
    zero_stamps: bool = False,
    angles_only: bool = False,
) -> Path:
    """A bag of ``profile`` run on ``params`` at 50 Hz: joint_states, odom and the commands.

    ``noise``: standard deviation on the reference twist and on the wheel speeds (rad/s times
    5); ``twist_commands`` writes the commands as a Twist on ``commands`` (converted with
    ``track``); ``non_finite`` JointState messages get a NaN velocity.  ``log_offset`` s is
    added to the log times only (the header stamps keep the run's clock); ``zero_stamps``
    writes every header stamp as zero, as some drivers do; ``angles_only`` JointStates with
    positions and no velocities.
    """
    run = simulate(profile, vehicle_model(params), tick=0.02)
    rng = np.random.default_rng(seed)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    writer = Writer(path, version=9, storage_plugin=plugin)
    writer.open()
    try:
        joint = writer.add_connection(
            "/joint_states", "sensor_msgs/msg/JointState", typestore=TYPESTORE
        )
        odom = writer.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=TYPESTORE)
        sides = _command_connections(writer, commands, twist_commands)
        broken = set(rng.choice(len(run.time), size=non_finite, replace=False).tolist())
        last_command: tuple[float, float] | None = None
        left_angle = right_angle = 0.0
        for index, time in enumerate(run.time):
            stamp = round(time * NS)
            logged = stamp + round(log_offset * NS)
            header = 0 if zero_stamps else stamp
            command = (float(run.command_left[index]), float(run.command_right[index]))
            if sides and command != last_command:
                _write_command(writer, sides, logged, command, params, track)
                last_command = command
            left = run.omega_left[index] + 5 * noise * rng.standard_normal()
            right = run.omega_right[index] + 5 * noise * rng.standard_normal()
            if index in broken:
                left = float("nan")
            twist = (
                run.vx[index] + noise * rng.standard_normal(),
                run.vy[index] + noise * rng.standard_normal(),
                run.yaw_rate[index] + 2 * noise * rng.standard_normal(),
            )
            if angles_only:
                left_angle += 0.02 * left
                right_angle += 0.02 * right
                message = _joint_state(header, left_angle, right_angle, positions=True)
            else:
                message = _joint_state(header, left, right)
            writer.write(joint, logged, _serialize(message))
            writer.write(odom, logged, _serialize(_odometry(header, twist)))
    finally:
        writer.close()
    return path


def _serialize(message: Any) -> bytes:
    return bytes(TYPESTORE.serialize_cdr(message, message.__msgtype__))


def _command_connections(writer: Writer, prefix: str | None, twist: bool) -> list[Any]:
    if prefix is None:
        return []
    if twist:
        return [writer.add_connection(f"/{prefix}", "geometry_msgs/msg/Twist", typestore=TYPESTORE)]
    return [
        writer.add_connection(f"/{prefix}/{side}", "std_msgs/msg/Float64", typestore=TYPESTORE)
        for side in ("left", "right")
    ]


def _write_command(
    writer: Writer,
    sides: list[Any],
    stamp: int,
    command: tuple[float, float],
    params: ModelParameters,
    track: float | None,
) -> None:
    types = TYPESTORE.types
    if len(sides) == 1:
        radius, width = params.wheel_radius, track if track is not None else params.track_width
        linear = 0.5 * radius * (command[0] + command[1])
        angular = radius * (command[1] - command[0]) / width
        vector = types["geometry_msgs/msg/Vector3"]
        message = types["geometry_msgs/msg/Twist"](
            linear=vector(x=linear, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=angular)
        )
        writer.write(sides[0], stamp, _serialize(message))
        return
    for connection, value in zip(sides, command, strict=True):
        writer.write(connection, stamp, _serialize(types["std_msgs/msg/Float64"](data=value)))


def node_streams(run: Any, *, ideal: bool, name: str = "node") -> Any:
    """The streams the node records of ``run`` (a simulate() trajectory), noise-free.

    As the node publishes each tick at its end: a sample's wheel velocity is the speed the
    ideal drive held over the tick before it (0 at the first sample), or the motor's speed
    at the sample; the angles are the run's (the node's encoders'); the reference is the
    state at the sample; each command is stamped where its tick starts.
    """
    from skidsteer_sim.calibration import Streams  # noqa: PLC0415

    time = np.asarray(run.time, dtype=float)
    omegas = np.column_stack([run.omega_left, run.omega_right])
    commands = np.column_stack([run.command_left, run.command_right])
    # The ideal drive: the tick from sample k holds the command sampled at k.
    velocity = np.vstack([np.zeros((1, 2)), omegas[:-1]]) if ideal else omegas
    angles = np.column_stack([run.angle_left, run.angle_right])
    twist = np.column_stack([run.vx, run.vy, run.yaw_rate])
    return Streams(name, time, velocity, time, twist, time, commands, 0, angles)
