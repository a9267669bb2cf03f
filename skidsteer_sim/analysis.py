"""``skidsteer_sim_analyze BAG``: summary table, figures and CSV of a recorded run.

Reads the bag with rosbags (Jazzy typestore), joins every series on the odom ticks, and
prints duration, distance, the steady-state slips, S, yaw rate and turn radius over the final
constant-command window, the effective-track multiplier that diff-drive odometry would need
for that run, and the dynamics core's steady state for the same wheel speeds.  Writes
``run.csv`` (every series) and ``run.png`` (figures like the paper's Figs. 6-9) to
``--output`` (default: ``BAG_analysis`` beside the bag).  No ROS needed.
"""

from __future__ import annotations

import argparse
import bisect
import csv
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.typesys import Stores, get_typestore

from skidsteer_sim.parameters import ModelParameters, ParameterError, declared_parameters
from skidsteer_sim.recording import PARAMETERS_KEY
from skidsteer_sim.steady_state import SteadyState, SteadyStateError, solve_steady_state

FloatArray = npt.NDArray[np.float64]
SETTLE_TIME = 2.0  # s after the last command change before the "steady" window starts
SERIES = (
    "time", "x", "y", "yaw", "vx", "vy", "yaw_rate", "slip_left", "slip_right", "skid",
    "icr_left_y", "icr_right_y", "icr_body_y", "omega_left", "omega_right",
    "wheel_x", "wheel_y", "wheel_yaw",
)  # fmt: skip
_SCALAR_TOPICS = {"slip/left": "slip_left", "slip/right": "slip_right", "skid": "skid"}
_ICR_TOPICS = {"icr/left": "icr_left_y", "icr/right": "icr_right_y", "icr/body": "icr_body_y"}
_COMMAND_TOPICS = {"wheel_speed_cmd/left": 0, "wheel_speed_cmd/right": 1}


class AnalysisError(RuntimeError):
    """The bag cannot be analysed; the message says why."""


@dataclass
class Run:
    """A recorded run: one value of every series per odom tick, and the run's parameters."""

    series: dict[str, FloatArray]
    parameters: dict[str, Any]
    namespace: str
    message_count: int

    @property
    def model(self) -> ModelParameters:
        """The model parameters recorded with the run (defaults for any not recorded)."""
        names = {item.name for item in declared_parameters(ModelParameters)}
        try:
            return ModelParameters(**{k: v for k, v in self.parameters.items() if k in names})
        except ParameterError as error:
            raise AnalysisError(f"the bag's recorded parameters are invalid: {error}") from error


@dataclass
class _Collector:
    """Raw samples by log time, per series, as read from the bag."""

    odom: list[tuple[int, float, float, float, float, float, float]] = field(default_factory=list)
    wheel_odom: dict[int, tuple[float, float, float]] = field(default_factory=dict)
    scalars: dict[str, dict[int, float]] = field(
        default_factory=lambda: {
            name: {} for name in (*_SCALAR_TOPICS.values(), *_ICR_TOPICS.values())
        }
    )
    commands: tuple[list[tuple[int, float]], list[tuple[int, float]]] = field(
        default_factory=lambda: ([], [])
    )


def _odom_namespace(topics: dict[str, str], namespace: str | None) -> str:
    candidates = sorted(
        topic[: -len("odom")].rstrip("/")
        for topic, msgtype in topics.items()
        if topic.endswith("/odom") and msgtype == "nav_msgs/msg/Odometry"
    )
    if namespace is not None:
        wanted = namespace.rstrip("/")
        if wanted not in candidates:
            raise AnalysisError(
                f"no odom topic in namespace '{namespace}'; the bag has: {candidates}"
            )
        return wanted
    if not candidates:
        raise AnalysisError(
            "not a skidsteer_sim bag: it has no nav_msgs/msg/Odometry topic named .../odom "
            f"(topics: {sorted(topics) or 'none'})"
        )
    if len(candidates) > 1:
        raise AnalysisError(
            f"the bag holds several robots {candidates}; choose one with --namespace"
        )
    return candidates[0]


def read_run(
    path: str | Path,
    *,
    namespace: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Run:
    """Read a skidsteer_sim bag into per-tick series; AnalysisError if missing/empty/foreign."""
    bag = Path(path)
    if not bag.exists():
        raise AnalysisError(f"BAG '{bag}' does not exist")
    try:
        reader = AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except (AnyReaderError, OSError, ValueError, KeyError) as error:
        raise AnalysisError(f"BAG '{bag}' is not a readable rosbag2: {error}") from error
    try:
        topics = {connection.topic: connection.msgtype for connection in reader.connections}
        prefix = _odom_namespace(topics, namespace)
        collector = _collect(reader, prefix, progress)
        parameters = _recorded_parameters(bag)
        message_count = reader.message_count
    finally:
        reader.close()
    if not collector.odom:
        raise AnalysisError(f"BAG '{bag}' has no odom messages (an empty run)")
    return Run(_join(collector), parameters, prefix, message_count)


def _recorded_parameters(bag: Path) -> dict[str, Any]:
    """The node's parameters, stored as YAML in metadata.yaml's custom_data."""
    try:
        metadata = yaml.safe_load((bag / "metadata.yaml").read_text())
        text = metadata["rosbag2_bagfile_information"]["custom_data"][PARAMETERS_KEY]
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return {}
    loaded = yaml.safe_load(text)
    return loaded if isinstance(loaded, dict) else {}


def _collect(
    reader: AnyReader, prefix: str, progress: Callable[[int, int], None] | None
) -> _Collector:
    collector = _Collector()
    wanted = {f"{prefix}/odom", f"{prefix}/odom/wheel"} | {
        f"{prefix}/{name}" for name in (*_SCALAR_TOPICS, *_ICR_TOPICS, *_COMMAND_TOPICS)
    }
    connections = [connection for connection in reader.connections if connection.topic in wanted]
    total = sum(connection.msgcount for connection in connections)
    for index, (connection, timestamp, raw) in enumerate(reader.messages(connections=connections)):
        if progress is not None and index % 20000 == 0:
            progress(index, total)
        name = connection.topic[len(prefix) + 1 :]
        message: Any = reader.deserialize(raw, connection.msgtype)
        if name == "odom":
            pose, twist = message.pose.pose, message.twist.twist
            yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
            collector.odom.append((timestamp, pose.position.x, pose.position.y, yaw,
                                   twist.linear.x, twist.linear.y, twist.angular.z))  # fmt: skip
        elif name == "odom/wheel":
            pose = message.pose.pose
            yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
            collector.wheel_odom[timestamp] = (pose.position.x, pose.position.y, yaw)
        elif name in _SCALAR_TOPICS:
            collector.scalars[_SCALAR_TOPICS[name]][timestamp] = message.data
        elif name in _ICR_TOPICS:
            collector.scalars[_ICR_TOPICS[name]][timestamp] = message.point.y
        else:
            collector.commands[_COMMAND_TOPICS[name]].append((timestamp, message.data))
    if progress is not None:
        progress(total, total)
    return collector


def _held(commands: list[tuple[int, float]], stamps: list[int]) -> FloatArray:
    """The command in force at each stamp (0 before the first), zero-order hold."""
    times = [time for time, _value in commands]
    values = [value for _time, value in commands]
    held = [
        values[index - 1] if (index := bisect.bisect_right(times, stamp)) else 0.0
        for stamp in stamps
    ]
    return np.array(held, dtype=float)


def _join(collector: _Collector) -> dict[str, FloatArray]:
    odom = sorted(collector.odom)
    stamps = [row[0] for row in odom]
    table = np.array([row[1:] for row in odom], dtype=float)
    series: dict[str, FloatArray] = {"time": (np.array(stamps, dtype=float) - stamps[0]) * 1e-9}
    for column, name in enumerate(("x", "y", "yaw", "vx", "vy", "yaw_rate")):
        series[name] = table[:, column]
    series["yaw"] = np.unwrap(series["yaw"])
    for name, values in collector.scalars.items():
        series[name] = np.array([values.get(stamp, math.nan) for stamp in stamps], dtype=float)
    for side, name in enumerate(("omega_left", "omega_right")):
        series[name] = _held(sorted(collector.commands[side]), stamps)
    missing = (math.nan, math.nan, math.nan)
    wheel = np.array([collector.wheel_odom.get(stamp, missing) for stamp in stamps], dtype=float)
    series["wheel_x"], series["wheel_y"] = wheel[:, 0], wheel[:, 1]
    series["wheel_yaw"] = np.unwrap(wheel[:, 2]) if np.isfinite(wheel).all() else wheel[:, 2]
    return series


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


def steady_window(series: dict[str, FloatArray]) -> int:
    """Index where the final window starts: SETTLE_TIME after the last command change."""
    time = series["time"]
    commands = np.stack([series["omega_left"], series["omega_right"]])
    changes = np.nonzero(np.any(np.diff(commands, axis=1) != 0.0, axis=0))[0]
    last_change = time[changes[-1] + 1] if changes.size else 0.0
    start = int(np.searchsorted(time, last_change + SETTLE_TIME))
    minimum_length = max(2, len(time) // 10)
    return min(start, len(time) - minimum_length)


def summarize(run: Run) -> Summary:
    """Summary over the final constant-command window (see :func:`steady_window`)."""
    series, model = run.series, run.model
    start = steady_window(series)
    window = slice(start, None)
    steps = np.hypot(np.diff(series["x"]), np.diff(series["y"]))
    yaw_rate = float(np.mean(series["yaw_rate"][window]))
    speed = float(np.mean(np.hypot(series["vx"][window], series["vy"][window])))
    omega_left = float(series["omega_left"][-1])
    omega_right = float(series["omega_right"][-1])
    kinematic = model.wheel_radius * (omega_right - omega_left) / model.track_width
    turning = abs(yaw_rate) > 1e-6
    try:
        predicted: SteadyState | None = solve_steady_state(omega_left, omega_right, model)
    except SteadyStateError:
        predicted = None
    return Summary(
        duration=float(series["time"][-1]),
        distance=float(steps.sum()),
        window_start=float(series["time"][start]),
        slip_left=float(np.nanmean(series["slip_left"][window])),
        slip_right=float(np.nanmean(series["slip_right"][window])),
        skid=float(np.nanmean(series["skid"][window])),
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
        lines.append(f"{name:<22} {unit:<6} {value:>12.5g} {model_text}")
    lines.append(
        "track multiplier: the wheel_separation_multiplier diff-drive odometry needs for this "
        "turn, r (omega_r - omega_l) / W over the actual yaw rate"
    )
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
    import matplotlib

    matplotlib.use("Agg")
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
    """CLI entry point; exit code 1 with a one-line reason for an unusable bag."""
    parser = argparse.ArgumentParser(
        prog="skidsteer_sim_analyze", description=__doc__.splitlines()[0]
    )
    parser.add_argument("bag", type=Path, help="rosbag2 directory recorded by skidsteer_sim_node")
    parser.add_argument("--output", type=Path, help="where to write run.csv and run.png")
    parser.add_argument("--namespace", help="robot namespace, if the bag holds several")
    parser.add_argument(
        "--no-figures", action="store_true", help="skip the PNG (no matplotlib needed)"
    )
    arguments = parser.parse_args(argv)
    try:
        run = read_run(arguments.bag, namespace=arguments.namespace, progress=_progress)
    except AnalysisError as error:
        print(f"skidsteer_sim_analyze: {error}", file=sys.stderr)
        return 1
    summary = summarize(run)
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
