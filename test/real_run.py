"""A real robot run as a rosbag2: the DRIVE Warthog windows of test/resources/drive_warthog.

One CSV row per sample (20 Hz): wheel speeds, commands, and the window's mean ICP twist.  The
bag holds /joint_states (both wheels of a side at the side's speed), /odom (the ICP window
mean, written in the steady windows only: a transitory window's mean says nothing about the
motion inside it) and /wheel_speed_cmd/left|right, as real_run_check.py writes it.
"""

from __future__ import annotations

import csv
import gzip
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from calibration_helpers import TYPESTORE, _joint_state, _odometry, _serialize
from rosbags.rosbag2 import StoragePlugin, Writer

RESOURCES = Path(__file__).resolve().parent / "resources" / "drive_warthog"
GRASS = RESOURCES / "grass.csv.gz"
PERIOD_NS = 50_000_000  # 20 Hz
SAMPLES = 40  # a window


@dataclass(frozen=True)
class DriveWindow:
    """One DRIVE window: its step, steadiness, samples and mean reference."""

    step: int
    steady: bool
    wheels: np.ndarray  # (40, 2)
    commands: np.ndarray  # (40, 2)
    twist: tuple[float, float, float]


def drive_windows(path: Path = GRASS) -> list[DriveWindow]:
    """The windows of a DRIVE CSV, in the order recorded."""
    rows: dict[int, list[dict[str, str]]] = {}
    with gzip.open(path, "rt") as stream:
        for row in csv.DictReader(stream):
            rows.setdefault(int(row["window"]), []).append(row)
    windows = []
    for key in sorted(rows):
        samples = sorted(rows[key], key=lambda row: int(row["sample"]))

        def column(name: str, samples: list[dict[str, str]] = samples) -> np.ndarray:
            return np.array([float(row[name]) for row in samples])

        first = samples[0]
        windows.append(DriveWindow(
            int(first["step"]), first["steady"] == "1",
            np.column_stack([column("wheel_left"), column("wheel_right")]),
            np.column_stack([column("cmd_left"), column("cmd_right")]),
            (float(first["icp_vx"]), float(first["icp_vy"]), float(first["icp_yaw_rate"])),
        ))  # fmt: skip
    return windows


def write_drive_bag(path: Path, windows: list[DriveWindow]) -> Path:
    """The windows one after the other as a bag (MCAP) at 20 Hz."""
    types = TYPESTORE.types
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        joint = writer.add_connection("/joint_states", "sensor_msgs/msg/JointState",
                                      typestore=TYPESTORE)  # fmt: skip
        odom = writer.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=TYPESTORE)
        sides = [writer.add_connection(f"/wheel_speed_cmd/{side}", "std_msgs/msg/Float64",
                                       typestore=TYPESTORE)
                 for side in ("left", "right")]  # fmt: skip
        for number, window in enumerate(windows):
            for sample in range(SAMPLES):
                stamp = 10**9 + (number * SAMPLES + sample) * PERIOD_NS
                left, right = window.wheels[sample]
                writer.write(joint, stamp, _serialize(_joint_state(stamp, left, right)))
                if window.steady:
                    writer.write(odom, stamp, _serialize(_odometry(stamp, window.twist)))
                for connection, value in zip(sides, window.commands[sample], strict=True):
                    message = types["std_msgs/msg/Float64"](data=float(value))
                    writer.write(connection, stamp, _serialize(message))
    return path
