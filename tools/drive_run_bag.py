"""A DRIVE-format run as a rosbag2 for skidsteer_sim_calibrate, its steps laid out as asked.

A DRIVE run (../shared/data/drive_warthog/*.csv.gz, test/resources/drive_warthog): one row per
sample at 20 Hz, windows of 2 s, a step of 6 s per command, the ICP reference a window mean.
real_run_check.py calibrates on the even steps and scores the odd ones. How the even steps are
laid out in the bag decides what the calibration can see (``--layout``):

- ``checker``: the even steps back to back, as real_run_check.py writes them. Where two steps
  meet, the wheel speeds jump from one step's motion to the next one's with no time between
  them, and the calibration simulates through a change the robot never made.
- ``breaks``: the same steps, each after a pause of BREAK s without samples, which the
  calibration takes for a gap in the recording: it starts each step again from a steady state.
- ``whole``: every step's wheel speeds in the order recorded, the references of the even steps
  only: the run as the robot recorded it, the odd steps' motion held out (their wheel speeds
  are the model's input there, as they are when the checker scores them).

The bag holds /joint_states (each side's speed on both of its wheels, named by the params
file's ``wheel_joint_names``, read as the node reads it: the table's default where the file
gives none), /odom (the ICP mean of the steady windows, as DRIVE gives it;
none in transitory windows) and /wheel_speed_cmd/left and /right (DRIVE's commands).

Usage: ``.venv/bin/python tools/drive_run_bag.py RUN.csv.gz OUT [--layout whole]
[--params-file config/robots/warthog.yaml]``, then ``skidsteer_sim_calibrate OUT
--params-file config/robots/warthog.yaml``.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from skidsteer_sim.bag.writer import BagRecorder, bag_spec
from skidsteer_sim.cli.params_file import tables_from_params_file
from skidsteer_sim.errors import InputError
from skidsteer_sim.messages.cdr import JointStateEncoder, OdometryEncoder, float64

FloatArray = npt.NDArray[np.float64]
PERIOD_NS = 50_000_000  # DRIVE's 20 Hz
FIRST_STAMP_NS = 1_000_000_000
BREAK = 1.0  # s without samples between two steps in the ``breaks`` layout
LAYOUTS = ("checker", "breaks", "whole")
TOPICS = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/odom": "nav_msgs/msg/Odometry",
    "/wheel_speed_cmd/left": "std_msgs/msg/Float64",
    "/wheel_speed_cmd/right": "std_msgs/msg/Float64",
}
AT_REST_POSE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)  # only the twist is the reference


@dataclass(frozen=True)
class DriveWindow:
    """One DRIVE window: its step, steadiness, samples and mean reference."""

    step: int
    steady: bool
    wheels: FloatArray  # (samples, 2): measured, rad/s
    commands: FloatArray  # (samples, 2): DRIVE's, rad/s
    twist: tuple[float, float, float]  # the window's ICP mean: vx, vy, yaw rate


@dataclass(frozen=True)
class Placed:
    """A window in the bag: its first sample's index and whether its reference is written."""

    first: int
    window: DriveWindow
    referenced: bool


def read_drive_run(path: Path) -> list[DriveWindow]:
    """The windows of a DRIVE CSV (gzip or plain), in the order recorded."""
    opener = gzip.open if path.suffix == ".gz" else open
    with opener(path, "rt") as stream:
        rows = list(csv.DictReader(stream))
    if not rows:
        raise ValueError(f"{path}: no rows")
    grouped: dict[int, list[dict[str, str]]] = {}
    for row in rows:
        grouped.setdefault(int(float(row["window"])), []).append(row)
    windows = []
    for key in sorted(grouped):
        samples = sorted(grouped[key], key=lambda row: int(float(row["sample"])))

        def column(name: str, samples: list[dict[str, str]] = samples) -> FloatArray:
            return np.array([float(row[name]) for row in samples])

        first = samples[0]
        windows.append(DriveWindow(
            int(float(first["step"])), bool(int(float(first["steady"]))),
            np.column_stack([column("wheel_left"), column("wheel_right")]),
            np.column_stack([column("cmd_left"), column("cmd_right")]),
            (float(first["icp_vx"]), float(first["icp_vy"]), float(first["icp_yaw_rate"])),
        ))  # fmt: skip
    return windows


def not_a_run(path: Path, error: Exception) -> str:
    """The one line for a file that is not a DRIVE-format run (a column missing or invalid)."""
    return (f"{path} is not a DRIVE-format run ({error!s} missing or invalid: see "
            "../shared/data/drive_warthog/README.md)")  # fmt: skip


def laid_out(windows: Sequence[DriveWindow], layout: str) -> list[Placed]:
    """The windows a bag of ``layout`` holds (see the module docstring), in time order."""
    if layout not in LAYOUTS:
        raise InputError(f"layout '{layout}' is invalid: allowed is one of {list(LAYOUTS)}")
    chosen = windows if layout == "whole" else [w for w in windows if w.step % 2 == 0]
    pause = round(BREAK * 1e9 / PERIOD_NS) if layout == "breaks" else 0
    placed, first = [], 0
    for index, window in enumerate(chosen):
        if index and window.step != chosen[index - 1].step:
            first += pause
        placed.append(Placed(first, window, window.steady and window.step % 2 == 0))
        first += len(window.wheels)
    return placed


def write_drive_bag(path: Path, placed: Sequence[Placed], joint_names: Sequence[str]) -> Path:
    """The placed windows as a bag (MCAP) at 20 Hz; an existing ``path`` is refused."""
    if len(joint_names) != 4:
        raise InputError(f"wheel_joint_names {list(joint_names)} is invalid: allowed is four "
                         "names, the left wheels first")  # fmt: skip
    joints = JointStateEncoder("", joint_names)
    odometry = OdometryEncoder("odom", "base_link")
    recorder = BagRecorder(bag_spec(path, topics=TOPICS))
    try:
        for item in placed:
            for sample, (left, right) in enumerate(item.window.wheels):
                stamp = FIRST_STAMP_NS + (item.first + sample) * PERIOD_NS
                sec, nanosec = divmod(stamp, 1_000_000_000)
                recorder.write("/joint_states", stamp, joints.encode(
                    sec, nanosec, (0.0,) * 4, (left, left, right, right), (0.0,) * 4))  # fmt: skip
                if item.referenced:
                    vx, vy, yaw_rate = item.window.twist
                    values = (*AT_REST_POSE, *(0.0,) * 36, vx, vy, 0.0, 0.0, 0.0, yaw_rate,
                              *(0.0,) * 36)  # fmt: skip
                    recorder.write("/odom", stamp, odometry.encode(sec, nanosec, values))
                for side, command in zip(("left", "right"), item.window.commands[sample],
                                         strict=True):  # fmt: skip
                    recorder.write(f"/wheel_speed_cmd/{side}", stamp, float64(float(command)))
    finally:
        recorder.close()
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a DRIVE-format CSV (.csv or .csv.gz)")
    parser.add_argument("output", type=Path, help="the bag to write (must not exist)")
    parser.add_argument("--layout", default="checker", choices=LAYOUTS,
                        help="which steps, and how (default: checker)")  # fmt: skip
    parser.add_argument("--params-file", type=Path, default=Path("config/robots/warthog.yaml"),
                        help="its wheel_joint_names name the joints")  # fmt: skip
    arguments = parser.parse_args(argv)
    if not arguments.run.exists():
        print(f"drive_run_bag: {arguments.run} does not exist", file=sys.stderr)
        return 2
    if arguments.output.exists():
        print(f"drive_run_bag: {arguments.output} exists already; refusing to overwrite it",
              file=sys.stderr)  # fmt: skip
        return 2
    try:
        _model, node = tables_from_params_file(arguments.params_file)
        placed = laid_out(read_drive_run(arguments.run), arguments.layout)
        write_drive_bag(arguments.output, placed, node.wheel_joint_names)
    except (InputError, OSError) as error:
        print(f"drive_run_bag: {error}", file=sys.stderr)
        return 2
    except (KeyError, ValueError) as error:
        print(f"drive_run_bag: {not_a_run(arguments.run, error)}", file=sys.stderr)
        return 2
    referenced = sum(item.referenced for item in placed)
    print(f"wrote {arguments.output}: {len(placed)} windows ({arguments.layout}), "
          f"{referenced} with their reference")
    return 0


if __name__ == "__main__":
    sys.exit(main())
