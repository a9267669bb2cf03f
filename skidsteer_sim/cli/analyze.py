"""``skidsteer_sim_analyze BAG``: summary table, figures and CSV of a recorded run.

Reads the bag with rosbags (Jazzy typestore), joins every series on the odom ticks, and
prints duration, distance, the steady-state slips, S, yaw rate and turn radius over the final
constant-command window, the effective-track multiplier that diff-drive odometry would need
for that run, and the dynamics core's steady state for the same wheel speeds.  Writes
``run.csv`` (every series) and ``run.png`` (figures like the paper's Figs. 6-9) to
``--output`` (default: ``BAG_analysis`` beside the bag).  No ROS needed.  The model's
steady state uses the parameters recorded in the bag, or ``--params-file`` (a bag converted
by another tool, or not recorded by the node, has none: the table then says that it assumed
the defaults).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skidsteer_sim.bag.reader import SERIES, BagReadError, FloatArray, Run, read_run
from skidsteer_sim.cli.figures import require_matplotlib
from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import (
    ModelParameters,
    SteadyState,
    SteadyStateError,
    VehicleModel,
    solve_steady_state,
    vehicle_model,
)

STEADY_WINDOW_DELAY = 2.0  # s after the last command change before the "steady" window starts


@dataclass(frozen=True)
class Summary:
    """The numbers of the summary table (SI units; NaN where undefined)."""

    duration: float
    distance: float
    window_start: float
    slip_left: float
    slip_right: float
    skid: float
    yaw_rate: float
    turn_radius: float
    effective_track_multiplier: float
    omega_left: float
    omega_right: float
    predicted: SteadyState | None
    encoder_drift: float  # m, final position of odom/wheel from the truth (NaN if absent)
    encoder_heading_error: float  # rad
    parameters_source: str  # where the model's parameters came from, for the table
    notes: tuple[str, ...] = ()  # why a value is what it is (saturated commands, no turn)


# Series of the node's own topics that a bag from another recorder may lack.
_OWN_TOPICS = {"slip_left": "slip/left", "slip_right": "slip/right", "skid": "skid",
               "wheel_x": "odom/wheel"}  # fmt: skip


def _mean(values: FloatArray) -> float:
    """The mean of the finite values; NaN, quietly, when there are none (a topic not recorded)."""
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if finite.size else math.nan


def _missing(series: dict[str, FloatArray]) -> list[str]:
    """A note naming the node's topics the bag lacks (their rows read n/a)."""
    absent = [topic for name, topic in _OWN_TOPICS.items() if not np.isfinite(series[name]).any()]
    if not absent:
        return []
    return [f"the bag has no {', '.join(absent)} (not recorded by skidsteer_sim_node?): "
            "their rows read n/a"]


def _notes(
    vehicle: VehicleModel, omega_left: float, omega_right: float, turning: bool
) -> list[str]:
    """What explains the table: commands beyond the drive's top speed, a run without a turn."""
    notes = []
    top, parameter = vehicle.powertrain.top_speed()
    saturated = [side for side, omega in (("left", omega_left), ("right", omega_right))
                 if abs(omega) > top]  # fmt: skip
    if saturated:
        notes.append(
            f"the final commands {omega_left:.4g}/{omega_right:.4g} rad/s exceed the drive's top "
            f"speed ({parameter} = {top:g} rad/s): the {' and '.join(saturated)} wheels turn at "
            "that speed, not as commanded"
        )
    if not turning:
        reason = "the robot does not turn in the steady window"
        same = len(saturated) == 2 and omega_left * omega_right > 0.0
        if same:
            reason += " (both sides saturate at the same speed, so it drives straight)"
        notes.append(f"track multiplier n/a: {reason}; the multiplier is defined for turns only")
    return notes


def steady_window(series: dict[str, FloatArray]) -> int:
    """Index where the final window starts: STEADY_WINDOW_DELAY after the last command change."""
    time = series["time"]
    commands = np.stack([series["omega_left"], series["omega_right"]])
    changes = np.nonzero(np.any(np.diff(commands, axis=1) != 0.0, axis=0))[0]
    last_change = time[changes[-1] + 1] if changes.size else 0.0
    start = int(np.searchsorted(time, last_change + STEADY_WINDOW_DELAY))
    minimum_length = max(2, len(time) // 10)
    return min(start, len(time) - minimum_length)


def parameters_source(run: Run) -> str:
    """Where :attr:`Run.model_parameters` come from, and which defaults it assumed."""
    if not run.parameters:
        return "not recorded in the bag: assumed the defaults (give --params-file)"
    if missing := run.assumed_defaults:
        return f"recorded in the bag; not recorded, assumed the defaults: {', '.join(missing)}"
    return "recorded in the bag"


def summarize(run: Run, model: ModelParameters | None = None, source: str = "") -> Summary:
    """Summary over the final constant-command window (see :func:`steady_window`).

    ``model`` replaces the run's recorded parameters (``source`` says where it came from).
    """
    series = run.series
    if model is None:
        model, source = run.model_parameters, parameters_source(run)
    start = steady_window(series)
    window = slice(start, None)
    steps = np.hypot(np.diff(series["x"]), np.diff(series["y"]))
    yaw_rate = float(np.mean(series["yaw_rate"][window]))
    speed = float(np.mean(np.hypot(series["vx"][window], series["vy"][window])))
    omega_left = float(series["omega_left"][-1])
    omega_right = float(series["omega_right"][-1])
    kinematic = model.wheel_radius * (omega_right - omega_left) / model.track_width
    turning = abs(yaw_rate) > 1e-6
    vehicle = vehicle_model(model)
    try:
        predicted: SteadyState | None = solve_steady_state(omega_left, omega_right, vehicle)
    except SteadyStateError:
        predicted = None
    return Summary(
        duration=float(series["time"][-1]),
        distance=float(steps.sum()),
        window_start=float(series["time"][start]),
        slip_left=_mean(series["slip_left"][window]),
        slip_right=_mean(series["slip_right"][window]),
        skid=_mean(series["skid"][window]),
        yaw_rate=yaw_rate,
        turn_radius=speed / yaw_rate if turning else math.inf,
        effective_track_multiplier=kinematic / yaw_rate if turning and kinematic else math.nan,
        omega_left=omega_left,
        omega_right=omega_right,
        predicted=predicted,
        encoder_drift=float(
            np.hypot(
                series["wheel_x"][-1] - series["x"][-1], series["wheel_y"][-1] - series["y"][-1]
            )
        ),
        encoder_heading_error=float(series["wheel_yaw"][-1] - series["yaw"][-1]),
        parameters_source=source,
        notes=tuple(_missing(series) + _notes(vehicle, omega_left, omega_right, turning)),
    )


def format_summary(summary: Summary, bag: str) -> str:
    """The summary table as text."""
    predicted = summary.predicted
    rows = [
        ("duration", "s", summary.duration, None),
        ("distance", "m", summary.distance, None),
        ("final command left", "rad/s", summary.omega_left, None),
        ("final command right", "rad/s", summary.omega_right, None),
        ("steady window from", "s", summary.window_start, None),
        ("slip left", "", summary.slip_left, predicted.slip_left if predicted else None),
        ("slip right", "", summary.slip_right, predicted.slip_right if predicted else None),
        ("S (skid)", "m", summary.skid, predicted.skid if predicted else None),
        ("yaw rate", "rad/s", summary.yaw_rate, predicted.yaw_rate if predicted else None),
        ("turn radius", "m", summary.turn_radius, predicted.turn_radius if predicted else None),
        ("track multiplier", "", summary.effective_track_multiplier,
         predicted.effective_track_multiplier if predicted else None),
        ("encoder odom drift", "m", summary.encoder_drift, None),
        ("encoder heading error", "rad", summary.encoder_heading_error, None),
    ]  # fmt: skip
    lines = [
        f"skidsteer_sim run {bag}",
        f"{'quantity':<22} {'unit':<6} {'run':>12} {'model steady':>13}",
    ]
    for name, unit, value, model_value in rows:
        model_text = "" if model_value is None else f"{model_value:>13.5g}"
        shown = f"{value:>12.5g}" if not math.isnan(value) else f"{'n/a':>12}"
        lines.append(f"{name:<22} {unit:<6} {shown} {model_text}")
    lines.append(
        "track multiplier: the wheel_separation_multiplier diff-drive odometry needs for this "
        "turn, r (omega_r - omega_l) / W over the actual yaw rate"
    )
    lines.append(f"model parameters: {summary.parameters_source}")
    lines += [f"note: {note}" for note in summary.notes]
    return "\n".join(lines)


def write_csv(run: Run, path: Path) -> Path:
    """Every series, one row per odom tick."""
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(SERIES)
        writer.writerows(zip(*(run.series[name] for name in SERIES), strict=True))
    return path


def write_figures(run: Run, path: Path) -> Path:
    """Trajectory, X/Y/phi(t), slips(t), S(t): the paper's Figs. 6-9."""
    require_matplotlib("run.png")
    import matplotlib.pyplot as plt

    series = run.series
    figure, axes = plt.subplots(2, 2, figsize=(11, 8))
    trajectory, position, slips, skid = axes.flat
    trajectory.plot(series["x"], series["y"], label="odom (truth)")
    if np.isfinite(series["wheel_x"]).any():
        trajectory.plot(series["wheel_x"], series["wheel_y"], "--", label="odom/wheel (encoders)")
    trajectory.set(title="Trajectory", xlabel="X [m]", ylabel="Y [m]")
    trajectory.legend(fontsize=8)
    trajectory.set_aspect("equal", adjustable="datalim")
    for name in ("x", "y", "yaw"):
        position.plot(
            series["time"],
            series[name],
            label={"x": "X [m]", "y": "Y [m]", "yaw": "phi [rad]"}[name],
        )
    position.set(title="Position responses", xlabel="t [s]")
    slips.plot(series["time"], series["slip_left"], label="left")
    slips.plot(series["time"], series["slip_right"], label="right")
    slips.set(title="Longitudinal slip", xlabel="t [s]", ylabel="lambda")
    skid.plot(series["time"], series["skid"])
    skid.set(title="Lateral skid S", xlabel="t [s]", ylabel="S [m]")
    for axis in axes.flat:
        axis.grid(True, alpha=0.3)
    position.legend()
    slips.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return path


def _progress(done: int, total: int) -> None:
    if total >= 100000:
        print(
            f"\rreading: {100 * done // max(total, 1):3d}% of {total} messages",
            end="",
            file=sys.stderr,
        )
        if done >= total:
            print(file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """CLI entry point; one line and exit code 1 for an unusable bag, 2 for bad input."""
    parser = argparse.ArgumentParser(
        prog="skidsteer_sim_analyze", description=__doc__.splitlines()[0]
    )
    parser.add_argument("bag", type=Path, help="rosbag2 directory recorded by skidsteer_sim_node")
    parser.add_argument("--output", type=Path, help="where to write run.csv and run.png")
    parser.add_argument("--namespace", help="robot namespace, if the bag holds several")
    parser.add_argument(
        "--no-figures", action="store_true", help="skip the PNG (no matplotlib needed)"
    )
    parser.add_argument(
        "--params-file", type=Path, help="ROS params file of the run (instead of the bag's)"
    )
    arguments = parser.parse_args(argv)
    try:
        if not arguments.no_figures:  # before the work, not after the table
            require_matplotlib("run.png (or --no-figures)")
        model = model_from_params_file(arguments.params_file) if arguments.params_file else None
    except InputError as error:
        print(f"skidsteer_sim_analyze: {error}", file=sys.stderr)
        return 2
    try:
        run = read_run(arguments.bag, namespace=arguments.namespace, progress=_progress)
    except BagReadError as error:
        print(f"skidsteer_sim_analyze: {error}", file=sys.stderr)
        return 2
    if model is None:
        summary = summarize(run)
    else:
        summary = summarize(run, model, f"from {arguments.params_file}")
    print(format_summary(summary, str(arguments.bag)))
    output = arguments.output or arguments.bag.with_name(arguments.bag.name + "_analysis")
    output.mkdir(parents=True, exist_ok=True)
    written = [write_csv(run, output / "run.csv")]
    if not arguments.no_figures:
        written.append(write_figures(run, output / "run.png"))
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
