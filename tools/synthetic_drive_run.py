"""A DRIVE-format run of the simulated robot: the real-run checks tried where the truth is known.

Writes a CSV in the columns of ../shared/data/drive_warthog (one row per 20 Hz sample; see
its README) from the model itself: random wheel-speed command steps of 6 s through the
robot's powertrain, the wheel speeds it reaches (plus encoder noise) as the measured ones,
and each 2 s window's mean body twist (plus lidar noise) as the ICP reference. Each step's
first window is transitory, the other two steady; as in DRIVE's files, about half of the
steps (``--shifted``) have their transitory window labelled with the step before.

Run real_run_check.py on the file, with or without its calibration, and
tools/real_run_floor.py, to see what a method does to a model that is exactly right: the
parameters the file was made with are the preset's plus ``--set``'s.

Usage: ``.venv/bin/python tools/synthetic_drive_run.py config/robots/husky.yaml OUT.csv.gz
[--set track_width=0.62 ...] [--steps 60] [--seed 1] [--shifted 0.5]``.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import yaml

from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import (
    CommandProfile,
    ModelParameters,
    Segment,
    Trajectory,
    simulate,
    vehicle_model,
)
from skidsteer_sim.parameter_spec import ParameterError, declared_parameters, from_mapping

FloatArray = npt.NDArray[np.float64]
STEP_DURATION = 6.0  # s: DRIVE's command steps
WINDOWS_PER_STEP = 3  # of 2 s: the first transitory
WINDOW_SAMPLES = 40  # at 20 Hz
TICK = 0.01  # s: the node's default update period
TICKS_PER_SAMPLE = 5  # 100 Hz ticks per 20 Hz sample
COLUMNS = ("window", "step", "steady", "sample", "cmd_left", "cmd_right", "wheel_left",
           "wheel_right", "icp_vx", "icp_vy", "icp_yaw_rate")  # fmt: skip


@dataclass(frozen=True)
class Noise:
    """Standard deviations: encoder wheel speeds (rad/s) and the ICP window means."""

    wheel: float = 0.05
    vx: float = 0.02  # m/s
    vy: float = 0.01  # m/s
    yaw_rate: float = 0.02  # rad/s


@dataclass(frozen=True)
class Window:
    """One DRIVE window: its label, its first sample's index, its reference."""

    step: int
    steady: bool
    first: int
    reference: tuple[float, float, float]


def random_commands(rng: np.random.Generator, steps: int, top_speed: float) -> FloatArray:
    """(steps, 2) wheel speed commands, each side uniform in +-top_speed, as DRIVE's steps."""
    return rng.uniform(-top_speed, top_speed, size=(steps, 2))


def drive(params: ModelParameters, commands: FloatArray) -> Trajectory:
    """The robot under the command steps, from rest, at the node's tick."""
    profile = CommandProfile(tuple(Segment(STEP_DURATION, float(left), float(right))
                                   for left, right in commands))  # fmt: skip
    return simulate(profile, vehicle_model(params), tick=TICK)


def labels(rng: np.random.Generator, steps: int, shifted: float) -> list[tuple[int, bool]]:
    """(step, steady) of each window in order.

    ``shifted``: the share of steps (after the first) whose transitory window carries the
    step before's label, as in DRIVE's files.
    """
    result = []
    for step in range(steps):
        moved = step > 0 and rng.random() < shifted
        result.append((step - 1 if moved else step, False))
        result += [(step, True)] * (WINDOWS_PER_STEP - 1)
    return result


def windows_of(run: Trajectory, steps: int, rng: np.random.Generator, noise: Noise,
               shifted: float) -> list[Window]:  # fmt: skip
    """The run cut into windows, each with its label and its noisy mean twist."""
    samples = np.arange(0, steps * WINDOWS_PER_STEP * WINDOW_SAMPLES) * TICKS_PER_SAMPLE
    twist = np.column_stack([run.vx[samples], run.vy[samples], run.yaw_rate[samples]])
    spread = np.array([noise.vx, noise.vy, noise.yaw_rate])
    result = []
    for index, (step, steady) in enumerate(labels(rng, steps, shifted)):
        first = index * WINDOW_SAMPLES
        mean = twist[first : first + WINDOW_SAMPLES].mean(axis=0) + rng.normal(size=3) * spread
        result.append(Window(step, steady, first, (float(mean[0]), float(mean[1]),
                                                    float(mean[2]))))  # fmt: skip
    return result


def write_run(path: Path, run: Trajectory, windows: list[Window], rng: np.random.Generator,
              noise: Noise) -> None:  # fmt: skip
    """The DRIVE-format CSV (gzip when ``path`` ends in .gz)."""
    opener = gzip.open if path.suffix == ".gz" else open
    with opener(path, "wt", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(COLUMNS)
        for number, window in enumerate(windows):
            for sample in range(WINDOW_SAMPLES):
                row = (window.first + sample) * TICKS_PER_SAMPLE
                wheels = np.array([run.omega_left[row], run.omega_right[row]])
                left, right = wheels + rng.normal(size=2) * noise.wheel
                writer.writerow([number, window.step, int(window.steady), sample,
                                 f"{run.command_left[row]:.5f}", f"{run.command_right[row]:.5f}",
                                 f"{left:.5f}", f"{right:.5f}",
                                 *(f"{value:.6f}" for value in window.reference)])  # fmt: skip


def parameters(preset: Path, settings: list[str]) -> ModelParameters:
    """The preset's model parameters with ``name=value`` settings, validated by the table."""
    known = {declared.name for declared in declared_parameters(ModelParameters)}
    values: dict[str, object] = {}
    for setting in settings:
        name, equals, text = setting.partition("=")
        if not equals or name not in known:
            raise ParameterError(f"--set {setting!r}: expected name=value with a model "
                                 "parameter's name (the README's parameter table)")  # fmt: skip
        values[name] = yaml.safe_load(text)
    return from_mapping(ModelParameters, values, base=model_from_params_file(preset))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("preset", type=Path, help="ROS params file of the robot")
    parser.add_argument("output", type=Path, help="the CSV to write (.csv or .csv.gz)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a model parameter of the truth other than the preset's")
    parser.add_argument("--steps", type=int, default=60, help="command steps of 6 s")
    parser.add_argument("--seed", type=int, default=1, help="of the commands and the noise")
    parser.add_argument("--shifted", type=float, default=0.5,
                        help="share of steps whose transitory window has the step before's label")
    parser.add_argument("--top-speed", type=float,
                        help="largest wheel speed command, rad/s (default: motor_max_speed)")
    arguments = parser.parse_args(argv)
    top_speed = arguments.top_speed
    if (arguments.steps < 2 or not 0.0 <= arguments.shifted <= 1.0
            or (top_speed is not None and not (math.isfinite(top_speed) and top_speed > 0.0))):
        print(f"synthetic_drive_run: --steps {arguments.steps}, --shifted {arguments.shifted}, "
              f"--top-speed {top_speed}: allowed are >= 2, 0..1 and > 0 rad/s",
              file=sys.stderr)  # fmt: skip
        return 2
    try:
        truth = parameters(arguments.preset, arguments.set)
    except InputError as error:
        print(f"synthetic_drive_run: {error}", file=sys.stderr)
        return 2
    rng = np.random.default_rng(arguments.seed)
    run = drive(truth, random_commands(rng, arguments.steps, top_speed or truth.motor_max_speed))
    noise = Noise()
    windows = windows_of(run, arguments.steps, rng, noise, arguments.shifted)
    try:
        write_run(arguments.output, run, windows, rng, noise)
    except OSError as error:
        print(f"synthetic_drive_run: cannot write {arguments.output}: {error.strerror or error}",
              file=sys.stderr)  # fmt: skip
        return 2
    print(f"{arguments.output}: {arguments.steps} steps, {len(windows)} windows of "
          f"{arguments.preset} with {', '.join(arguments.set) or 'nothing else'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
