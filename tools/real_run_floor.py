"""How far a predictor from the wheel speeds can get on a DRIVE run, and what decides the rest.

The figures behind docs/calibration.md's "Where the rest of the error is". For a DRIVE-format
run (../shared/data/drive_warthog/*.csv.gz: one row per sample, the ICP reference a window
mean), with the even steps for training and the odd ones held out as real_run_check.py splits
them, it prints:

- the held-out RMSE of vx and yaw rate of predictors fitted by least squares on the training
  steps' steady windows: the multiplier (the nominal radius, one yaw slope), one slope per
  side, per side and direction, and polynomials in the two wheel speeds;
- the held-out windows that turn against their wheels (rotation carried in from the step
  before), their share of the multiplier's squared yaw error, and the RMSEs without them;
- the held-out windows the checker's playback enters from another step's motion (a step
  whose first window is already steady), and the RMSEs without them;
- over the whole run, how much the two steady windows of one step differ at the same wheel
  speeds: the scatter of the reference that no function of the wheel speeds follows;
- with ``--kept DIR`` (real_run_check.py's ``--keep`` folder): the same for the simulator's
  windows from the node's odom in DIR/run_measured, and how often the simulator wins when the
  held-out windows are redrawn (the calibration report's resampling); and, with the fitted
  model of DIR/fitted.yaml, how fast its ground stops a turn that the reference carries on
  against the wheels;
- with ``--play PARAMS.yaml ...``: each params file's held-out RMSE played as the checker
  plays it (the odd steps back to back) and played through the whole run (the odd steps
  scored), beside the multiplier; tools/drive_run_bag.py writes the bags to calibrate on.
  And the run's transitory windows, which no bag of these tools gives the calibration a
  reference in: played through, beside the same ground with no memory (each sample's steady
  state at its wheel speeds) and the multiplier, to show what the model's dynamics are
  worth on the robot's own transients; and how much each of the two changes from a
  transitory window to the steady one after it, over the reference's change (the robot's, or
  its lidar reference's, memory against the model's).

Usage: ``.venv/bin/python tools/real_run_floor.py ../shared/data/drive_warthog/asphalt.csv.gz
[--kept DIR] [--play PARAMS.yaml ...]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from drive_run_bag import not_a_run, read_drive_run

from skidsteer_sim.bag.reader import read_run
from skidsteer_sim.calibration.fitting import ground_model, steady_twists
from skidsteer_sim.calibration.workflow import RESAMPLES, share_of_draws_won
from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import (
    CommandProfile,
    ModelParameters,
    Segment,
    State,
    fit_track_multiplier,
    model_parameters,
    simulate,
    twist_for_wheel_speeds,
)

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
SAMPLE_PERIOD = 0.05  # s: DRIVE's 20 Hz
WINDOW_SAMPLES = 40  # DRIVE's 2 s windows
CARRIED_DIFFERENCE = 1.5  # rad/s of wheel speed difference: a turn the wheels clearly ask for
FASTER_THAN_RIMS = 1.25  # |vx| over the mean rim speed no driven wheel gives on level ground
RIM_SPEED_FLOOR = 0.02  # m/s added to the rims' speed: slow windows are not judged on ratios
SAME_WHEELS = 0.02  # two windows' mean wheel speeds this share apart (plus the floor) are alike
SAME_WHEELS_FLOOR = 0.05  # rad/s
NODE_TICK = 0.01  # s: the node's update period as the checker runs it (100 Hz)


@dataclass(frozen=True)
class Windows:
    """DRIVE windows in recorded order: step, steadiness, mean wheel speeds (N, 2), ICP (N, 3).

    ``samples``: each window's measured wheel speeds, (samples, 2) each (none: not loaded).
    """

    step: npt.NDArray[np.int64]
    steady: BoolArray  # DRIVE's label; the others are transitory
    usable: BoolArray  # steady, wheels held still, ICP plausible (real_run_check.py's test)
    wheels: FloatArray
    reference: FloatArray
    samples: list[FloatArray] = dataclasses.field(default_factory=list)

    def part(self, mask: BoolArray) -> Windows:
        """The windows where ``mask`` holds."""
        kept = ([series for series, keep in zip(self.samples, mask, strict=True) if keep]
                if self.samples else [])  # fmt: skip
        return Windows(self.step[mask], self.steady[mask], self.usable[mask], self.wheels[mask],
                       self.reference[mask], kept)  # fmt: skip


def load_windows(path: Path, max_speed: float = 5.0) -> Windows:
    """The run's windows from its CSV (gzip or plain); ICP beyond ``max_speed`` m/s unusable."""
    step, steady, usable, wheels, reference, samples = [], [], [], [], [], []
    for window in read_drive_run(path):
        left, right = window.wheels[:, 0], window.wheels[:, 1]
        vx, _vy, yaw_rate = window.twist
        step.append(window.step)
        steady.append(window.steady)
        usable.append(window.steady and left.std() < 0.5 and right.std() < 0.5
                      and abs(vx) <= max_speed and abs(yaw_rate) <= 3.5)  # fmt: skip
        wheels.append((left.mean(), right.mean()))
        reference.append(window.twist)
        samples.append(window.wheels)
    return Windows(np.array(step), np.array(steady, dtype=bool), np.array(usable),
                   np.array(wheels, dtype=float), np.array(reference, dtype=float),
                   samples)  # fmt: skip


Features = Callable[[FloatArray], FloatArray]


def _per_side_and_direction(wheels: FloatArray) -> FloatArray:
    return np.column_stack([np.maximum(wheels, 0.0), np.minimum(wheels, 0.0)])


def _polynomial(degree: int) -> Features:
    def features(wheels: FloatArray) -> FloatArray:
        left, right = wheels[:, 0], wheels[:, 1]
        return np.column_stack([left**i * right**j for i in range(degree + 1)
                                for j in range(degree + 1 - i) if i + j])  # fmt: skip

    return features


# Predictors of (vx, yaw rate) from the window's mean wheel speeds, each fitted per axis.
FAMILIES: dict[str, tuple[Features, Features]] = {
    "one slope per side": (lambda w: w, lambda w: w),
    "per side and direction": (_per_side_and_direction, _per_side_and_direction),
    "quadratic": (_polynomial(2), _polynomial(2)),
    "cubic": (_polynomial(3), _polynomial(3)),
}


def multiplier_gaps(train: Windows, test: Windows, radius: float, track: float) -> FloatArray:
    """(N, 3) held-out gaps of diff-drive with the nominal radius and a fitted multiplier."""
    nominal = model_parameters(wheel_radius=radius, track_width=track)
    multiplier = fit_track_multiplier(train.wheels[:, 0], train.wheels[:, 1],
                                      train.reference[:, 2], nominal)  # fmt: skip
    left, right = test.wheels[:, 0], test.wheels[:, 1]
    linear, angular = twist_for_wheel_speeds(left, right, wheel_radius=radius,
                                             track=track * multiplier)  # fmt: skip
    predicted = np.column_stack([linear, np.zeros(len(test.step)), angular])
    return np.asarray(predicted - test.reference, dtype=float)


def family_rmse(train: Windows, test: Windows, features: tuple[Features, Features]) -> FloatArray:
    """Held-out RMSE of vx and yaw rate of one family fitted on the training windows."""
    result = []
    for axis, feature in zip((0, 2), features, strict=True):
        coefficients, *_ = np.linalg.lstsq(feature(train.wheels), train.reference[:, axis],
                                           rcond=None)  # fmt: skip
        gap = feature(test.wheels) @ coefficients - test.reference[:, axis]
        result.append(float(np.sqrt(np.mean(gap * gap))))
    return np.array(result)


def carried_rotation(windows: Windows) -> BoolArray:
    """Windows turning against a clear wheel speed difference: rotation from before."""
    difference = windows.wheels[:, 1] - windows.wheels[:, 0]
    opposite = np.sign(windows.reference[:, 2]) != np.sign(difference)
    return np.asarray(opposite & (np.abs(difference) > CARRIED_DIFFERENCE))


def carried_turns(windows: Windows) -> BoolArray:
    """Usable windows turning against their wheels the way the window before them turned.

    ``windows`` in recorded order, all of the run.
    """
    yaw = windows.reference[:, 2]
    same_way = np.r_[False, np.sign(yaw[1:]) == np.sign(yaw[:-1])]
    return np.asarray(carried_rotation(windows) & windows.usable & same_way)


def stopping_times(windows: Windows, params: ModelParameters) -> FloatArray:
    """For each of :func:`carried_turns`, the time the model takes to stop turning that way.

    Each is simulated from the window before's reference motion, at the window's mean wheel
    speeds held (the ideal powertrain: the wheels as measured, as the checker plays them);
    ``inf`` where the model still turns that way at the window's end. The reference's mean
    over the window turns that way: the robot kept turning for much of it.
    """
    model = ground_model(params)
    duration = WINDOW_SAMPLES * SAMPLE_PERIOD
    times = []
    for index in np.flatnonzero(carried_turns(windows)):
        vx, vy, yaw_rate = (float(value) for value in windows.reference[index - 1])
        left, right = (float(value) for value in windows.wheels[index])
        start = State(vx=vx, vy=vy, yaw_rate=yaw_rate, omega_left=left, omega_right=right)
        run = simulate(CommandProfile((Segment(duration, left, right),)), model,
                       tick=NODE_TICK, initial_state=start)  # fmt: skip
        turned = np.flatnonzero(np.sign(run.yaw_rate) != np.sign(yaw_rate))
        times.append(float(run.time[turned[0]]) if len(turned) else math.inf)
    return np.array(times)


def faster_than_rims(windows: Windows, radius: float) -> BoolArray:
    """Windows whose reference vx exceeds the mean rim speed by FASTER_THAN_RIMS or more.

    On level ground every wheel would have to be braking for that: a reference artefact (or
    a slope), which the held-out RMSE then mostly measures.
    """
    rims = np.abs(radius * windows.wheels.mean(axis=1))
    return np.asarray(np.abs(windows.reference[:, 0]) > FASTER_THAN_RIMS * rims + RIM_SPEED_FLOOR)


def steady_from_the_start(windows: Windows) -> BoolArray:
    """Usable windows that open their step: the step's transitory window is in the step before.

    DRIVE labels the window in which the command changes with the step before about half the
    time. A checker that plays one parity of steps back to back then reaches such a step's
    first, steady window straight from the last window it played, whose command was the
    skipped step's: the model is in a transient there that the robot had already finished.
    ``windows`` in recorded order, all of the run.
    """
    opens = np.r_[True, windows.step[1:] != windows.step[:-1]]
    return np.asarray(opens & windows.usable)


def same_step_pairs(windows: Windows) -> BoolArray:
    """Usable windows that follow a usable window of their step at about the same wheel speeds.

    ``windows`` in recorded order. Alike: each side's mean wheel speed differs from the window
    before's by at most SAME_WHEELS of the faster side's speed, plus SAME_WHEELS_FLOOR.
    """
    alike = np.abs(np.diff(windows.wheels, axis=0)).max(axis=1) <= (
        SAME_WHEELS * np.abs(windows.wheels[1:]).max(axis=1) + SAME_WHEELS_FLOOR)  # fmt: skip
    pairs = (windows.step[1:] == windows.step[:-1]) & windows.usable[1:] & windows.usable[:-1]
    return np.asarray(np.r_[False, pairs & alike])


def within_step_scatter(windows: Windows) -> tuple[int, FloatArray]:
    """The pairs of :func:`same_step_pairs`, and the RMS of their references' difference / sqrt 2.

    With each window's reference scattered independently about its step's motion, that is
    the scatter of one window: what no function of the wheel speeds can follow.
    """
    second = same_step_pairs(windows)
    first = np.r_[second[1:], False]
    difference = windows.reference[second] - windows.reference[first]
    scatter = rmse(difference) / np.sqrt(2.0) if second.any() else np.full(3, np.nan)
    return int(second.sum()), scatter


def simulated_windows(bag: Path, count: int) -> FloatArray:
    """(count, 3) mean odom twist of consecutive 2 s windows, from the bag's first odom."""
    series = read_run(bag).series
    elapsed = series["time"]
    values = np.column_stack([series["vx"], series["vy"], series["yaw_rate"]])
    width = WINDOW_SAMPLES * SAMPLE_PERIOD
    means = []
    for k in range(count):
        inside = (elapsed >= k * width) & (elapsed < (k + 1) * width)
        means.append(values[inside].mean(axis=0) if inside.sum() >= 10 else (np.nan,) * 3)
    return np.array(means)


def rmse(gap: FloatArray) -> FloatArray:
    """Per axis, the root mean square of (N, 3) gaps."""
    return np.asarray(np.sqrt(np.mean(gap * gap, axis=0)), dtype=float)


def without(mask: BoolArray, multiplier: FloatArray, simulator: FloatArray | None) -> str:
    """RMSE vx, vy, yaw rate of each predictor's gaps on the windows outside ``mask``."""
    text = "multiplier {:.4f} {:.4f} {:.4f}".format(*rmse(multiplier[~mask]))
    if simulator is not None:
        text += ", simulator {:.4f} {:.4f} {:.4f}".format(*rmse(simulator[~mask]))
    return text


def report(
    path: Path,
    kept: Path | None,
    radius: float,
    track: float,
    max_speed: float = 5.0,
    plays: Sequence[Path] = (),
) -> list[str]:
    """The lines this tool prints."""
    windows = load_windows(path, max_speed)
    train = windows.part((windows.step % 2 == 0) & windows.usable)
    held = windows.step % 2 == 1
    test = windows.part(held & windows.usable)
    multiplier = multiplier_gaps(train, test, radius, track)
    lines = [f"{path.name}: {len(train.step)} training and {len(test.step)} held-out steady "
             "windows; held-out RMSE vx m/s, yaw rate rad/s",
             f"  {'multiplier (nominal radius)':<28} {rmse(multiplier)[0]:.4f} "
             f"{rmse(multiplier)[2]:.4f}"]  # fmt: skip
    for name, features in FAMILIES.items():
        vx, yaw = family_rmse(train, test, features)
        lines.append(f"  {name:<28} {vx:.4f} {yaw:.4f}")
    simulator = None
    if kept is not None:
        every = simulated_windows(kept / "run_measured", int(held.sum()))
        simulator = every[windows.usable[held]] - test.reference
        won = 1.0 - share_of_draws_won(simulator, multiplier)
        vx, _vy, yaw = rmse(simulator)
        lines.append(f"  {'simulator (--kept)':<28} {vx:.4f} {yaw:.4f}; no worse than the "
                     f"multiplier in {won[0]:.0%} (vx) and {won[2]:.0%} (yaw) of {RESAMPLES} "
                     "redraws")  # fmt: skip
    opening = steady_from_the_start(windows)[held & windows.usable]
    lines.append(f"steady from their step's first window: {int(opening.sum())} of "
                 f"{len(opening)} held-out windows (the playback enters them from another "
                 f"step's motion); without them (vx, vy, yaw): "
                 f"{without(opening, multiplier, simulator)}")  # fmt: skip
    pairs, scatter = within_step_scatter(windows)
    lines.append(f"two steady windows of one step at the same wheel speeds: {pairs} pairs in the "
                 "run; one window's scatter about its step (vx, vy, yaw): "
                 "{:.4f} {:.4f} {:.4f}".format(*scatter))  # fmt: skip
    carried = carried_rotation(test)
    square = multiplier[:, 2] ** 2
    line = (f"turning against their wheels: {int(carried.sum())} of {len(carried)} held-out "
            f"windows, {square[carried].sum() / square.sum():.0%} of the multiplier's squared "
            "yaw error")  # fmt: skip
    if carried.any():
        line += f"; without them (vx, vy, yaw): {without(carried, multiplier, simulator)}"
    lines.append(line)
    fast = faster_than_rims(test, radius)
    lines.append(f"faster than their rims by {FASTER_THAN_RIMS - 1:.0%} or more: {int(fast.sum())} "
                 f"of {len(fast)} held-out windows; without them (vx, vy, yaw): "
                 f"{without(fast, multiplier, simulator)}")  # fmt: skip
    if kept is not None and (kept / "fitted.yaml").exists():
        lines.append(stopping_line(windows, kept / "fitted.yaml"))
    if plays:
        transitory = multiplier_gaps(train, windows.part(~windows.steady), radius, track)
        lines.extend(line for fitted in plays
                     for line in play_lines(windows, fitted, multiplier, transitory))  # fmt: skip
    return lines


def fitted_model(path: Path) -> ModelParameters:
    """The model of a params file; a value the table refuses is an error naming the file."""
    try:
        return model_from_params_file(path)
    except InputError as error:
        raise InputError(f"{path}: {error}") from error


def played(windows: Windows, params: ModelParameters, which: BoolArray) -> FloatArray:
    """(N, 3) mean simulated twist of each window of ``which``, its windows played back to back.

    As real_run_check.py plays them through the node: from rest, each sample's measured wheel
    speeds held for its 50 ms as the ideal powertrain's commands, at the node's 100 Hz
    (:func:`simulate` is the node's run, bit for bit), each window's mean over its 2 s.
    """
    chosen = [series for series, keep in zip(windows.samples, which, strict=True) if keep]
    profile = CommandProfile(tuple(Segment(SAMPLE_PERIOD, float(left), float(right))
                                   for series in chosen for left, right in series))  # fmt: skip
    run = simulate(profile, ground_model(params), tick=NODE_TICK)
    twist = np.column_stack([run.vx, run.vy, run.yaw_rate])  # one row per tick, from 0
    ticks_per_sample = round(SAMPLE_PERIOD / NODE_TICK)
    return _means_of_runs(twist, [len(series) * ticks_per_sample for series in chosen])


def memoryless(windows: Windows, params: ModelParameters) -> FloatArray:
    """(N, 3) each window's mean of the ground's steady twist at each sample's wheel speeds.

    The ground of :func:`played` with no memory: a body that follows its wheels at once.
    NaN in a window where a sample has no steady motion.
    """
    twist = steady_twists(params, np.concatenate(windows.samples))
    return _means_of_runs(twist, [len(series) for series in windows.samples])


def _means_of_runs(rows: FloatArray, lengths: Sequence[int]) -> FloatArray:
    """(len(lengths), 3) the means of ``rows`` cut, in order, into runs of these lengths."""
    bounds = np.cumsum([0, *lengths])
    return np.array([rows[first:last].mean(axis=0)
                     for first, last in itertools.pairwise(bounds)])  # fmt: skip


def play_lines(
    windows: Windows, fitted: Path, multiplier: FloatArray, transitory: FloatArray
) -> list[str]:
    """A params file's :func:`playback_line` and :func:`transitory_line`, played through once.

    ``multiplier``, ``transitory``: the multiplier's gaps on the held-out steady windows and on
    the run's transitory windows.
    """
    params = fitted_model(fitted)
    through = played(windows, params, np.ones(len(windows.step), dtype=bool))
    needed = ~windows.steady  # the transitory windows, and the steady ones they lead into
    needed[into_the_steady(windows) + 1] = True
    still = memoryless_of(windows, params, needed)
    return [playback_line(windows, fitted, params, through, multiplier),
            transitory_line(windows, fitted, through, still, transitory),
            change_line(windows, fitted, through, still)]  # fmt: skip


def memoryless_of(windows: Windows, params: ModelParameters, which: BoolArray) -> FloatArray:
    """(N, 3) :func:`memoryless` of the windows of ``which``, NaN in the others."""
    still = np.full((len(windows.step), 3), math.nan)
    if which.any():
        still[which] = memoryless(windows.part(which), params)
    return still


def into_the_steady(windows: Windows) -> npt.NDArray[np.int64]:
    """Each transitory window followed by a steady one: the transitory window's index."""
    steady = windows.steady
    return np.flatnonzero(~steady[:-1] & steady[1:])


def change_slopes(reference: FloatArray, predicted: FloatArray) -> FloatArray:
    """(3,) each axis's least-squares slope of the predicted changes over the reference's.

    1: the predictor changes as much as the reference does; NaN rows are left out.
    """
    finite = np.isfinite(reference).all(axis=1) & np.isfinite(predicted).all(axis=1)
    ours, theirs = predicted[finite], reference[finite]
    return np.asarray((ours * theirs).sum(axis=0) / (theirs * theirs).sum(axis=0), dtype=float)


def change_line(windows: Windows, fitted: Path, through: FloatArray, still: FloatArray) -> str:
    """How much the model changes from a transitory window to the steady one after it.

    Over the reference's change from the same window to the same next one, as a slope; and
    the same for the ground with no memory.  Below 1, the reference carries the change
    into (or out of) the transitory window further than the predictor does.  ``through``,
    ``still``: every window's mean played through the run and with no memory (NaN where not
    needed).
    """
    first = into_the_steady(windows)
    if not len(first):
        return f"{fitted}: the run has no transitory window followed by a steady one"
    reference = windows.reference[first] - windows.reference[first + 1]
    dynamic = change_slopes(reference, through[first] - through[first + 1])
    memoryless_slope = change_slopes(reference, still[first] - still[first + 1])
    return (f"{fitted}, from each transitory window to the steady one after it ({len(first)} "
            "in the run), the change over the reference's change (least-squares slope, 1 = as "
            "large; vx, yaw): played through {:.2f} {:.2f}; the same ground with no memory "
            "{:.2f} {:.2f}").format(dynamic[0], dynamic[2], memoryless_slope[0],
                                    memoryless_slope[2])  # fmt: skip


def transitory_line(
    windows: Windows, fitted: Path, through: FloatArray, still: FloatArray,
    multiplier: FloatArray,
) -> str:  # fmt: skip
    """The run's transitory windows played through, with no memory, and by the multiplier.

    ``through``, ``still``: every window's mean played through the run and with no memory
    (NaN where not needed); ``multiplier``: its gaps on the transitory windows.  No bag of
    these tools holds a reference in a transitory window, so no calibration from them has
    seen these.
    """
    transitory = ~windows.steady
    if not transitory.any():
        return f"{fitted}: the run has no transitory windows"
    dynamic = through[transitory] - windows.reference[transitory]
    resting = still[transitory] - windows.reference[transitory]
    return (f"{fitted}, the run's {int(transitory.sum())} transitory windows played through, "
            "RMSE (vx, vy, yaw): {:.4f} {:.4f} {:.4f}; the same ground with no memory (each "
            "sample's steady state) {:.4f} {:.4f} {:.4f}; the multiplier {:.4f} {:.4f} "
            "{:.4f}").format(*rmse(dynamic), *rmse(resting), *rmse(multiplier))


def playback_line(
    windows: Windows, fitted: Path, params: ModelParameters, through: FloatArray,
    multiplier: FloatArray,
) -> str:  # fmt: skip
    """The held-out RMSE of a params file played as the checker plays it, and played through.

    ``through``: every window's mean played through the run.
    """
    held = windows.step % 2 == 1
    scored = held & windows.usable
    spliced = played(windows, params, held)[windows.usable[held]] - windows.reference[scored]
    unspliced = through[scored] - windows.reference[scored]
    return (f"{fitted}, held-out RMSE (vx, vy, yaw): played as the checker plays it (the odd "
            "steps back to back) {:.4f} {:.4f} {:.4f}; played through the run (every step, the "
            "odd ones scored) {:.4f} {:.4f} {:.4f}; the multiplier {:.4f} {:.4f} "
            "{:.4f}").format(*rmse(spliced), *rmse(unspliced), *rmse(multiplier))


def stopping_line(windows: Windows, fitted: Path) -> str:
    """How fast the fitted ground stops the turns the reference carries on (all of the run)."""
    times = stopping_times(windows, fitted_model(fitted))
    line = (f"turning against their wheels the way the window before turned: {len(times)} "
            "usable windows in the run")  # fmt: skip
    if len(times):
        finite = times[np.isfinite(times)]
        line += (f"; from the window before's motion at the window's wheel speeds, the fitted "
                 f"ground ({fitted}) stops {len(finite)} of them within the window")  # fmt: skip
        if len(finite):
            line += (f" (in a median {np.median(finite):.2f} s, {finite.min():.2f}-"
                     f"{finite.max():.2f} s)")  # fmt: skip
        line += (f" and still turns that way at the window's end in {len(times) - len(finite)}; "
                 "the reference's mean over the window turns that way in all")  # fmt: skip
    return line


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a DRIVE-format CSV (.csv or .csv.gz)")
    parser.add_argument("--kept", type=Path, help="real_run_check.py's --keep folder")
    parser.add_argument("--play", type=Path, nargs="+", default=[], metavar="PARAMS.yaml",
                        help="params files to score on the held-out steps, played as the "
                             "checker plays them and played through the run")  # fmt: skip
    parser.add_argument("--radius", type=float, default=0.3, help="nominal wheel radius, m")
    parser.add_argument("--track", type=float, default=1.08, help="nominal track, m")
    parser.add_argument("--max-speed", type=float, default=5.0,
                        help="ICP speeds beyond this are unusable, m/s (the checker's: 5 for "
                             "the Warthog, 2.5 for the Husky)")  # fmt: skip
    arguments = parser.parse_args(argv)
    for given in (arguments.run, arguments.kept, *arguments.play):
        if given is not None and not given.exists():
            print(f"real_run_floor: {given} does not exist", file=sys.stderr)
            return 2
    try:
        lines = report(arguments.run, arguments.kept, arguments.radius, arguments.track,
                       arguments.max_speed, arguments.play)  # fmt: skip
    except InputError as error:  # a bag or a params file that cannot be used
        print(f"real_run_floor: {error}", file=sys.stderr)
        return 2
    except (KeyError, ValueError) as error:
        print(f"real_run_floor: {not_a_run(arguments.run, error)}", file=sys.stderr)
        return 2
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
