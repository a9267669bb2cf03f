"""``skidsteer_sim_calibrate``: fit the model to a recorded run of a real robot (or the node).

Reads the measured wheel speeds (JointState), a reference odometry of the true motion and,
optionally, the commands from rosbag2 files; fits the ground's friction (and the drive, with
the commands) by least squares; prints the held-out RMSE of ideal diff-drive odometry, of
diff-drive with the fitted ``wheel_separation_multiplier``, of the model with the start
parameters and of the fitted model; writes a params file the node loads as it is, and a
figure.  docs/calibration.md has the workflow and a worked example.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from skidsteer_sim.bag.reader import BagReadError
from skidsteer_sim.bag.streams import Topics, read_streams
from skidsteer_sim.calibration import (
    FITTABLE,
    PREDICTORS,
    Calibration,
    Recording,
    Request,
    calibrate,
    recording_of,
)
from skidsteer_sim.calibration.fitting import SET_LABELS, FitOutcome, bound_of
from skidsteer_sim.calibration.workflow import (
    CLEAR,
    RESAMPLES,
    Check,
    Tried,
    kinematic_twist,
    untrusted,
)
from skidsteer_sim.cli.figures import require_matplotlib
from skidsteer_sim.cli.params_file import ros_parameters_of, tables_from_params_file
from skidsteer_sim.errors import InputError

PROGRAM = "skidsteer_sim_calibrate"


def parser() -> argparse.ArgumentParser:
    """The command line of the issue, exactly."""
    summary = __doc__.splitlines()[0].replace("``", "")
    command = argparse.ArgumentParser(prog=PROGRAM, description=summary)
    command.add_argument("bags", nargs="+", type=Path, metavar="BAG",
                         help="rosbag2 directories (MCAP or sqlite3)")  # fmt: skip
    command.add_argument("--params-file", type=Path, required=True, metavar="ROBOT.yaml",
                         help="ROS params file: start values, all else")  # fmt: skip
    command.add_argument("--wheels", default="joint_states",
                         help="sensor_msgs/JointState topic: measured wheel speeds")  # fmt: skip
    command.add_argument("--reference", default="odom",
                         help="nav_msgs/Odometry topic of the true motion")  # fmt: skip
    command.add_argument("--commands", metavar="PREFIX",
                         help="PREFIX/left and PREFIX/right (Float64), or a Twist topic; "
                         "fits the powertrain too")  # fmt: skip
    command.add_argument("--fit", metavar="NAMES",
                         help="comma-separated parameters to fit (default: the radius, the "
                         "sides' diameter ratio and the track, then the tyre law and its "
                         "lateral stiffness too, under the start's tyre law and under "
                         "sliding_speed, the one that predicts the held-out windows best; "
                         "with --commands the drive too); any of: "
                         f"{', '.join(FITTABLE)}")  # fmt: skip
    command.add_argument("--holdout", type=float, default=0.5,
                         help="share of whole segments held out (default 0.5)")  # fmt: skip
    command.add_argument("--jobs", type=int, default=0, metavar="N",
                         help="processes fitting the candidates side by side (default 0: one "
                         "per core; any N gives the same result)")  # fmt: skip
    command.add_argument("--output", type=Path, metavar="fitted.yaml",
                         help="write the fitted params file here")  # fmt: skip
    command.add_argument("--plot", type=Path, metavar="fit.png", help="write the figure here")
    return command


def _names(text: str | None) -> tuple[str, ...] | None:
    if text is None:
        return None
    names = tuple(name.strip() for name in text.split(",") if name.strip())
    if not names:
        raise InputError("--fit is empty: give comma-separated parameter names")
    return names


def check_before_the_fit(arguments: argparse.Namespace) -> None:
    """What would fail after the fit, refused before it: the outputs, a bag given twice."""
    if arguments.plot:
        require_matplotlib("--plot")
        from matplotlib.figure import Figure  # noqa: PLC0415  (after require_matplotlib)

        formats = Figure().canvas.get_supported_filetypes()
        suffix = arguments.plot.suffix.lstrip(".").lower()
        if suffix not in formats:
            raise InputError(f"--plot {arguments.plot}: '{suffix}' is not an image format "
                             f"matplotlib writes (allowed: {', '.join(sorted(formats))})")
    for option, path in (("--output", arguments.output), ("--plot", arguments.plot)):
        if path is None:
            continue
        if path.is_dir():
            raise InputError(f"{option} {path}: is a folder; give a file name in it")
        if not path.resolve().parent.is_dir():
            raise InputError(f"{option} {path}: the folder {path.parent} does not exist")
    seen: dict[Path, Path] = {}
    for bag in arguments.bags:
        same = seen.setdefault(bag.resolve(), bag)
        if same is not bag:
            raise InputError(f"BAG {bag} is given twice (also as {same}): it would count twice")


def main(argv: list[str] | None = None) -> int:
    """CLI entry point: 0 on success, 2 with one line on bad input."""
    arguments = parser().parse_args(argv)
    began = time.perf_counter()
    try:
        check_before_the_fit(arguments)
        start, node = tables_from_params_file(arguments.params_file)
        request = Request(start, _names(arguments.fit), arguments.holdout, arguments.jobs)
        topics = Topics(
            wheels=arguments.wheels, reference=arguments.reference,
            joint_names=node.wheel_joint_names, commands=arguments.commands,
            wheel_radius=start.wheel_radius,
            track=start.track_width * node.wheel_separation_multiplier,
        )  # fmt: skip
        recordings = [recording_of(read_streams(bag, topics)) for bag in arguments.bags]
        outcome = calibrate(recordings, request)
    except (InputError, BagReadError, OSError, yaml.YAMLError) as error:
        print(f"{PROGRAM}: {error}", file=sys.stderr)
        return 2
    elapsed = time.perf_counter() - began
    print(report(outcome, recordings, elapsed))
    try:
        if arguments.output:
            write_params_file(arguments.output, arguments.params_file, outcome, arguments.bags)
            print(f"wrote {arguments.output}")
        if arguments.plot:
            plot(outcome, arguments.plot)
            print(f"wrote {arguments.plot}")
    except OSError as error:
        print(f"{PROGRAM}: cannot write: {error}", file=sys.stderr)
        return 2
    return 0


def _sigma(fitted: FitOutcome, index: int, doubtful: dict[str, str]) -> str:
    """The one-sigma column: the number, or n/a where the Jacobian cannot give it.

    A note under the table says why.
    """
    name = fitted.names[index]
    return "n/a" if name in doubtful else f"{fitted.uncertainties[index]:.2g}"


def _unit(name: str) -> str:
    return bound_of(name).unit


def _selection_line(outcome: Calibration) -> str:
    """How much of the run the fit used, and why the rest was left out."""
    selection = outcome.selection
    windows = selection.windows
    moving = [window for window in windows if not window.at_rest]
    steady = sum(1 for window in moving if window.steady)
    held = int(sum(1 for window, h in zip(windows, selection.held, strict=True)
                   if h and not window.at_rest))  # fmt: skip
    without = selection.without_window()
    return (f"segments: {len(selection.segments)}; windows of reference motion: {len(moving)} "
            f"({steady} steady, "
            f"{len(moving) - steady} transient; {len(moving) - held} fitted, {held} held out, "
            f"then all refitted), {len(windows) - len(moving)} at rest; moving segments the "
            f"reference does not cover: {without}")  # fmt: skip


def report(outcome: Calibration, recordings: list[Recording], elapsed: float) -> str:
    """The text the tool prints: the data, the fitted values, the held-out table, the notes."""
    samples = sum(len(recording.time) for recording in recordings)
    seconds = sum(recording.duration for recording in recordings)
    held = "a held reference (window means)" if any(r.held_reference for r in recordings) else (
        "a reference per sample")  # fmt: skip
    lines = [
        f"data: {len(recordings)} bag(s), {samples} samples at {_rates(recordings)} "
        f"({seconds:.1f} s), {sum(r.skipped for r in recordings)} non-finite samples skipped; "
        f"{held}",
        _selection_line(outcome),
        "",
        f"{'parameter':<24} {'start':>10} {'fitted':>10} {'+/- 1 sigma':>12}  unit",
    ]
    for fitted in (outcome.ground, outcome.powertrain):
        if fitted is None:
            continue
        doubtful = untrusted(fitted)
        for index, name in enumerate(fitted.names):
            lines.append(
                f"{name:<24} {getattr(outcome.start, name):>10.4g} {fitted.values[index]:>10.4g} "
                f"{_sigma(fitted, index, doubtful):>12}  {_unit(name)}"
            )
    if outcome.fitted.tyre_force_law != outcome.start.tyre_force_law:
        lines.append(f"{'tyre_force_law':<24} {outcome.start.tyre_force_law:>10} "
                     f"{outcome.fitted.tyre_force_law:>10}  chosen: it predicts the held-out "
                     "windows better")  # fmt: skip
    for name, why in outcome.kept.items():
        lines.append(f"{name:<24} {getattr(outcome.start, name):>10.4g} {'(kept)':>10}  {why}")
    lines += candidate_lines(outcome.check, outcome.start.tyre_force_law,
                             outcome.fitted.tyre_force_law)  # fmt: skip
    evaluations = sum(fit.evaluations for fit in (outcome.ground, outcome.powertrain) if fit)
    lines += [
        f"({evaluations} model evaluations in the written fit, {elapsed:.1f} s in all)",
        "",
        f"wheel_separation_multiplier fitted on the {len(outcome.figure.training)} training "
        f"steady windows: {outcome.multiplier:.4f}",
        "",
        _score_table(outcome),
    ]
    if outcome.wheel_rmse is not None:
        lines.append(
            f"drive, held-out rim speed RMSE: start {outcome.wheel_rmse[0]:.4f} m/s, fitted "
            f"{outcome.wheel_rmse[1]:.4f} m/s"
        )
    lines += [f"note: {note}" for note in outcome.notes]
    return "\n".join(lines)


def _rates(recordings: list[Recording]) -> str:
    """The recordings' wheel rates, as the replay takes them: '100 Hz', or '20-100 Hz'."""
    rates = sorted({round(recording.sample_rate, 1) for recording in recordings})
    return f"{rates[0]:g} Hz" if len(rates) == 1 else f"{rates[0]:g}-{rates[-1]:g} Hz"


def candidate_lines(check: Check, start_law: str, written_law: str) -> list[str]:
    """The default fit's candidates, the start values first: each one's held-out cost.

    The one written is marked ``kept``: the best candidate, or the start values when no
    candidate predicts the held-out windows better than they do.
    """
    if len(check.tried) < 2:
        return []
    chosen = (check.names, written_law) if check.better else None
    lines = ["candidates (held-out cost, both halves in turn; lower is better):",
             f"  {start_law:<16} {'the start values':<28} {check.start_cost:.5g}"
             f"{'' if check.better else '  kept'}"]  # fmt: skip
    for entry in check.tried:
        mark = "  kept" if (entry.names, entry.tyre_force_law) == chosen else ""
        lines.append(f"  {entry.tyre_force_law:<16} {_set_label(entry):<28} {entry.cost:.5g}{mark}")
    if check.better and check.runner_up is not None and check.lead is not None:
        lines.append(f"  the kept one costs less than the next ({check.runner_up.tyre_force_law}, "
                     f"{_set_label(check.runner_up)}) in {check.lead:.0%} of {RESAMPLES} "
                     f"resamplings of the held-out windows: "
                     f"{'a clear' if check.lead >= CLEAR else 'not a clear'} choice")  # fmt: skip
    return lines


def _set_label(entry: Tried) -> str:
    """How the report names a candidate's set: its label, its names, or how many."""
    return SET_LABELS.get(entry.names) or (", ".join(entry.names) if len(entry.names) <= 2
                                           else f"{len(entry.names)} parameters")  # fmt: skip


def _score_table(outcome: Calibration) -> str:
    steady, windows = outcome.steady_scores, outcome.window_scores
    head = (f"held-out RMSE{'':<21} steady windows ({steady.count}){'':<8} "
            f"all windows ({windows.count})")  # fmt: skip
    columns = f"{'vx m/s':>8} {'vy m/s':>8} {'r rad/s':>8}"
    units = f"{'':<34} {columns}   {columns}"
    rows = [head, units]
    for letter, name in zip("abcd", PREDICTORS, strict=True):
        first, second = steady.rmse[name], windows.rmse[name]
        rows.append(f"({letter}) {name:<30} " + " ".join(f"{v:>8.4f}" for v in first) + "   "
                    + " ".join(f"{v:>8.4f}" for v in second))  # fmt: skip
    return "\n".join(rows)


def write_params_file(path: Path, source: Path, outcome: Calibration, bags: list[Path]) -> None:
    """The start params file with the fitted values: the node loads it as it is."""
    values = ros_parameters_of(source)  # the section the start values came from
    lines = [f"# Fitted by {PROGRAM} from {', '.join(str(bag) for bag in bags)},",
             f"# starting from {source}. One standard deviation:"]  # fmt: skip
    if outcome.ground is None and outcome.check.fitted_cost >= outcome.check.start_cost:
        lines.append("#   (the ground's fit was not better on the held-out windows: start values)")
    for fitted in (outcome.ground, outcome.powertrain):
        if fitted is None:
            continue
        doubtful = untrusted(fitted)
        for index, name in enumerate(fitted.names):
            values[name] = float(fitted.values[index])
            spread = (f"(no uncertainty: {doubtful[name]})" if name in doubtful
                      else f"+/- {fitted.uncertainties[index]:.2g}")  # fmt: skip
            lines.append(f"#   {name}: {fitted.values[index]:.6g} {_unit(name)} {spread}")
    if outcome.fitted.tyre_force_law != outcome.start.tyre_force_law:
        values["tyre_force_law"] = outcome.fitted.tyre_force_law
        lines.append(f"#   tyre_force_law: {outcome.fitted.tyre_force_law} (the start's was "
                     f"{outcome.start.tyre_force_law}; it predicts the held-out windows better)")
    if outcome.powertrain is not None:
        values["powertrain"] = "motor"
    lines.append("# Load with: skidsteer_sim_node --ros-args --params-file " + str(path))
    document = {"/**": {"ros__parameters": values}}
    text = yaml.safe_dump(document, sort_keys=False, default_flow_style=None)
    path.write_text("\n".join(lines) + "\n" + text)


def plot(outcome: Calibration, path: Path) -> None:
    """Measured vs predicted yaw rate and vx over the command space; residuals over time."""
    import matplotlib.pyplot as plt  # noqa: PLC0415  (after require_matplotlib)

    params, data = outcome.start, outcome.figure

    def turn_of(wheels: np.ndarray) -> np.ndarray:  # ideal diff-drive's yaw rate
        return kinematic_twist(wheels, params, 1.0)[:, 2]

    def speed_of(wheels: np.ndarray) -> np.ndarray:  # and its forward speed
        return kinematic_twist(wheels, params, 1.0)[:, 0]

    figure, (turns, speeds, residuals) = plt.subplots(1, 3, figsize=(15, 4.5))
    for windows, style, label in ((data.training, "o", "training windows, measured"),
                                  (data.held_out, "s", "held-out windows, measured")):  # fmt: skip
        turns.plot(turn_of(windows.wheels), windows.twist[:, 2], style, mfc="none", label=label)
        speeds.plot(speed_of(windows.wheels), windows.twist[:, 0], style, mfc="none", label=label)
    held = data.held_out.wheels
    turns.plot(turn_of(held), data.held_out_fitted[:, 2], "x", color="C3", label="fitted model")
    speeds.plot(speed_of(held), data.held_out_fitted[:, 0], "x", color="C3", label="fitted model")
    if math.isfinite(outcome.multiplier):
        low, high = turns.get_xlim()
        line = np.linspace(low, high, 2)
        turns.plot(line, line / outcome.multiplier, "--", color="grey",
                   label=f"diff-drive, multiplier {outcome.multiplier:.3f}")  # fmt: skip
    turns.set(xlabel="r (ω_r − ω_l) / W, rad/s", ylabel="yaw rate, rad/s",
              title="steady yaw rate over the command space")  # fmt: skip
    speeds.set(xlabel="r (ω_l + ω_r) / 2, m/s", ylabel="vx, m/s", title="steady forward speed")
    measured = data.held_out.twist[:, 2]
    order = np.arange(len(measured))
    for predicted, label in ((data.held_out_multiplier, "diff-drive, fitted multiplier"),
                             (data.held_out_fitted, "fitted model")):  # fmt: skip
        residuals.plot(order, measured - predicted[:, 2], ".-", lw=0.7, label=label)
    residuals.set(xlabel="held-out window (in time order)",
                  ylabel="yaw rate residual, rad/s", title="held-out residuals")  # fmt: skip
    for axis in (turns, speeds, residuals):
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


if __name__ == "__main__":
    raise SystemExit(main())
