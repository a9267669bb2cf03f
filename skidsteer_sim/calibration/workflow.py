"""The whole calibration: segments and windows, the split, both fits, and the held-out scores."""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skidsteer_sim.calibration.fitting import (
    DEFAULT_GROUND,
    EXCITATION_HINTS,
    GROUND_PARAMETERS,
    POORLY_IDENTIFIED,
    POWERTRAIN_PARAMETERS,
    CalibrationError,
    FitOutcome,
    GroundProblem,
    PowertrainProblem,
    SegmentBatch,
    SteadyData,
    fit,
    sensitivities,
    simulate_batch_segments,
    steady_prediction,
    unexcited,
)
from skidsteer_sim.calibration.recording import (
    FINE,
    SAMPLE_PERIOD,
    Recording,
    Segment,
    SteadyWindow,
    held_out,
    segments_of,
    steady_windows,
)
from skidsteer_sim.model import ModelParameters, fit_track_multiplier, twist_for_wheel_speeds

FloatArray = npt.NDArray[np.float64]
FITTABLE = (*GROUND_PARAMETERS, *POWERTRAIN_PARAMETERS)
PREDICTORS = ("ideal diff-drive", "diff-drive, fitted multiplier", "model, start parameters",
              "model, fitted parameters")  # fmt: skip


@dataclass(frozen=True)
class Request:
    """What to fit: ``names`` (None: the default set), the held-out fraction."""

    start: ModelParameters
    names: tuple[str, ...] | None = None
    holdout: float = 0.5

    def __post_init__(self) -> None:
        if not 0.0 <= self.holdout < 1.0:
            raise CalibrationError(
                f"--holdout {self.holdout!r} is invalid: allowed is 0 <= value < 1"
            )
        for name in self.names or ():
            if name not in FITTABLE:
                raise CalibrationError(
                    f"--fit: '{name}' cannot be fitted; allowed: {', '.join(FITTABLE)}"
                )


@dataclass(frozen=True)
class Scores:
    """RMSE of (vx, vy, yaw rate) per predictor, over ``count`` held-out windows or samples."""

    count: int
    rmse: dict[str, tuple[float, float, float]]


@dataclass(frozen=True)
class FigureData:
    """What the figure draws: the windows, and the held-out samples end to end (N, 3)."""

    training: SteadyData
    held_out: SteadyData
    held_out_fitted: FloatArray
    samples_measured: FloatArray
    samples_fitted: FloatArray
    samples_multiplier: FloatArray


@dataclass
class Calibration:
    """The outcome: fitted parameters, what was kept and why, the scores, the figure's data."""

    start: ModelParameters
    fitted: ModelParameters
    ground: FitOutcome | None
    powertrain: FitOutcome | None
    kept: dict[str, str]
    multiplier: float
    windows: int
    held_out_windows: int
    segments: int
    held_out_segments: int
    rejected: Counter[str]
    skipped: int
    steady_scores: Scores
    sample_scores: Scores
    wheel_rmse: tuple[float, float] | None  # start, fitted: rim speed, m/s
    figure: FigureData


def _steady_data(windows: list[SteadyWindow]) -> SteadyData:
    return SteadyData(
        np.array([window.wheel_speeds for window in windows]).reshape(-1, 2),
        np.array([window.twist for window in windows]).reshape(-1, 3),
        np.array([window.samples for window in windows], dtype=float),
    )


def segment_batch(recordings: list[Recording], segments: list[Segment]) -> SegmentBatch:
    """The segments padded to the longest (the padding repeats the last sample, masked out)."""
    longest = max((segment.samples for segment in segments), default=0)
    count = len(segments)
    wheels, twist = np.zeros((count, longest, 2)), np.zeros((count, longest, 3))
    fine = np.zeros((count, max(longest - 1, 0) * FINE + 1, 2))
    mask = np.zeros((count, longest), dtype=bool)
    have_commands = all(recordings[s.recording].commands is not None for s in segments)
    commands = np.zeros((count, longest, 2)) if have_commands and count else None
    for row, segment in enumerate(segments):
        recording, span = recordings[segment.recording], slice(segment.start, segment.stop)
        size = segment.samples
        wheels[row, :size], twist[row, :size] = recording.wheel_speeds[span], recording.twist[span]
        wheels[row, size:], twist[row, size:] = wheels[row, size - 1], twist[row, size - 1]
        mask[row, :size] = True
        first, last = segment.start * FINE, (segment.stop - 1) * FINE + 1
        fine[row, : last - first] = recording.fine_wheels[first:last]
        fine[row, last - first :] = fine[row, last - first - 1]
        if commands is not None:
            assert recording.commands is not None
            commands[row, :size] = recording.commands[span]
            commands[row, size:] = commands[row, size - 1]
    return SegmentBatch(wheels, twist, commands, mask, SAMPLE_PERIOD, fine)


def kinematic_twist(wheels: FloatArray, params: ModelParameters, multiplier: float) -> FloatArray:
    """Diff-drive odometry's twist for wheel speeds (..., 2) with track W * multiplier."""
    out = np.zeros((*wheels.shape[:-1], 3))
    out[..., 0], out[..., 2] = twist_for_wheel_speeds(
        wheels[..., 0], wheels[..., 1], wheel_radius=params.wheel_radius,
        track=params.track_width * multiplier,
    )  # fmt: skip
    return out


def _rmse(predicted: FloatArray, measured: FloatArray) -> tuple[float, float, float]:
    if not len(measured):
        return math.nan, math.nan, math.nan
    gap = (predicted - measured).reshape(-1, 3)
    value = np.sqrt(np.mean(gap * gap, axis=0))
    return float(value[0]), float(value[1]), float(value[2])


@dataclass(frozen=True)
class Split:
    """The segments and steady windows of the fit and of the scores."""

    train: SegmentBatch
    test: SegmentBatch
    steady_train: SteadyData
    steady_test: SteadyData
    segments: int
    held_out_segments: int
    rejected: Counter[str]


def split(recordings: list[Recording], holdout: float) -> Split:
    """Segments, steady windows, and which of them are held out (whole segments)."""
    segments = segments_of(recordings)
    if not segments:
        raise CalibrationError("the recordings hold no segment of valid samples to fit")
    windows, rejected = steady_windows(recordings, segments)
    if not windows:
        reasons = ", ".join(f"{count} {why}" for why, count in rejected.items()) or "none"
        raise CalibrationError(f"no steady window found in {len(segments)} segments ({reasons}); "
                               "record constant commands held for 3 s or more")  # fmt: skip
    held = held_out(recordings, segments, holdout)
    train_windows = [window for window in windows if not held[window.segment]]
    if not train_windows:
        raise CalibrationError(f"--holdout {holdout:g} leaves no steady window to fit; lower it")
    # Without a held-out part (--holdout 0) the scores are on the training data.
    test_windows = [w for w in windows if held[w.segment]] if held.any() else train_windows
    train_segments = [s for s, h in zip(segments, held, strict=True) if not h]
    test_segments = [s for s, h in zip(segments, held, strict=True) if h] or train_segments
    return Split(
        segment_batch(recordings, train_segments), segment_batch(recordings, test_segments),
        _steady_data(train_windows), _steady_data(test_windows), len(segments),
        int(held.sum()), rejected,
    )  # fmt: skip


def calibrate(recordings: list[Recording], request: Request) -> Calibration:
    """Fit the request's parameters to the recordings and score the fit on the held-out part."""
    data = split(recordings, request.holdout)
    commands = all(recording.commands is not None for recording in recordings)
    kept: dict[str, str] = {}
    ground_names, drive_names = _chosen(request, commands, kept)
    start = request.start
    fitted, ground = _fit_ground(start, ground_names, data, request, kept)
    fitted, powertrain = _fit_drive(fitted, drive_names, data, request, kept)
    wheel_rmse = _wheel_rmse(data.test, fitted, start) if powertrain is not None else None
    steady = data.steady_train
    multiplier = fit_track_multiplier(steady.wheels[:, 0], steady.wheels[:, 1],
                                      steady.twist[:, 2], start)  # fmt: skip
    steady_scores, sample_scores, figure = _scores(start, fitted, multiplier, data)
    return Calibration(
        start=start, fitted=fitted, ground=ground, powertrain=powertrain, kept=kept,
        multiplier=multiplier, windows=len(steady), held_out_windows=len(data.steady_test),
        segments=data.segments, held_out_segments=data.held_out_segments,
        rejected=data.rejected, skipped=sum(recording.skipped for recording in recordings),
        steady_scores=steady_scores, sample_scores=sample_scores, wheel_rmse=wheel_rmse,
        figure=figure,
    )  # fmt: skip


def _fit_ground(
    start: ModelParameters, names: list[str], data: Split, request: Request, kept: dict[str, str]
) -> tuple[ModelParameters, FitOutcome | None]:
    """The ground's fit (what of ``names`` the data move), and the parameters after it."""
    if not names:
        return start, None
    return _fit(GroundProblem(start, names, data.steady_train, data.train), request, kept)


def _fit_drive(
    fitted: ModelParameters, names: list[str], data: Split, request: Request, kept: dict[str, str]
) -> tuple[ModelParameters, FitOutcome | None]:
    """The drive's fit on the fitted ground (a motor powertrain from here on)."""
    if not names:
        return fitted, None
    # The default drive fit runs only on a motor params file, so an unexcited drive returns
    # ``fitted`` as it was; a requested one that is unexcited is refused in _excited.
    drive = PowertrainProblem(dataclasses.replace(fitted, powertrain="motor"), names, data.train)
    return _fit(drive, request, kept)


def _fit(
    problem: GroundProblem | PowertrainProblem, request: Request, kept: dict[str, str]
) -> tuple[ModelParameters, FitOutcome | None]:
    """Fit what of the problem's names the data move: the parameters after it, the outcome.

    Nothing excited: the problem's start parameters, and no outcome.
    """
    problem = problem.narrowed(_excited(problem, list(problem.names), request, kept))
    if not problem.names:
        return problem.start, None
    outcome = fit(problem, np.array([getattr(problem.start, name) for name in problem.names]))
    _check_identified(outcome, request, kept)
    return problem.parameters(outcome.values), outcome


def _chosen(request: Request, commands: bool, kept: dict[str, str]) -> tuple[list[str], list[str]]:
    """(ground names, powertrain names) to fit; the defaults' omissions noted in ``kept``."""
    if request.names is not None:
        drive = [name for name in request.names if name in POWERTRAIN_PARAMETERS]
        if drive and not commands:
            raise CalibrationError(f"--fit {', '.join(drive)} needs the commands: add --commands")
        return [name for name in request.names if name in GROUND_PARAMETERS], drive
    drive_names: list[str] = []
    if not commands:
        reason = "no --commands: the drive is not fitted"
    elif request.start.powertrain != "motor":
        reason = "powertrain 'ideal' in the params file (set it to 'motor' to fit the drive)"
    else:
        drive_names, reason = list(POWERTRAIN_PARAMETERS), ""
    if reason:
        kept.update(dict.fromkeys(POWERTRAIN_PARAMETERS, reason))
    return list(DEFAULT_GROUND), drive_names


def _excited(
    problem: GroundProblem | PowertrainProblem,
    names: list[str],
    request: Request,
    kept: dict[str, str],
) -> list[str]:
    """The names the data move; a requested one that it does not is an error."""
    values = np.array([getattr(problem.start, name) for name in names])
    _base, jacobian = sensitivities(problem, values)
    weak = unexcited(jacobian, values, names)
    if weak and request.names is not None:
        name = weak[0]
        raise CalibrationError(
            f"too little excitation to identify {name}: the recording does not depend on it "
            f"({EXCITATION_HINTS[name]})"
        )
    for name in weak:
        kept[name] = f"not excited, kept at the start value ({EXCITATION_HINTS[name]})"
    return [name for name in names if name not in weak]


def _check_identified(outcome: FitOutcome, request: Request, kept: dict[str, str]) -> None:
    for index, name in enumerate(outcome.names):
        relative = outcome.relative(index)
        if relative <= POORLY_IDENTIFIED:
            continue
        if request.names is not None:
            raise CalibrationError(
                f"too little excitation to identify {name}: fitted {outcome.values[index]:.4g} "
                f"+/- {relative:.0%} ({EXCITATION_HINTS[name]})"
            )
        kept[name] = f"poorly identified (+/- {relative:.0%}): {EXCITATION_HINTS[name]}"


def _wheel_rmse(
    test: SegmentBatch, fitted: ModelParameters, start: ModelParameters
) -> tuple[float, float] | None:
    """Held-out rim-speed RMSE of the drive with the start and with the fitted values.

    Both under the fitted ground's load: the drive's own parameters are what differs.
    """
    if not len(test) or test.commands is None:
        return None
    names = POWERTRAIN_PARAMETERS
    drive = PowertrainProblem(fitted, names, test)
    result = []
    for params in (start, fitted):
        gap, _ = drive.residuals(np.array([getattr(params, name) for name in names]))
        result.append(float(np.sqrt(np.mean(gap * gap))))
    return result[0], result[1]


def _scores(
    start: ModelParameters, fitted: ModelParameters, multiplier: float, data: Split
) -> tuple[Scores, Scores, FigureData]:
    """The four predictors' RMSE on the held-out windows and samples, and the figure's data."""
    steady, test = data.steady_test, data.test
    usable = multiplier if math.isfinite(multiplier) else 1.0
    steady_predictions = {
        PREDICTORS[0]: kinematic_twist(steady.wheels, start, 1.0),
        PREDICTORS[1]: kinematic_twist(steady.wheels, start, usable),
        PREDICTORS[2]: steady_prediction(start, steady),
        PREDICTORS[3]: steady_prediction(fitted, steady),
    }
    mask = test.predicted
    sample_predictions = {
        PREDICTORS[0]: kinematic_twist(test.wheels, start, 1.0),
        PREDICTORS[1]: kinematic_twist(test.wheels, start, usable),
        PREDICTORS[2]: simulate_batch_segments(start, test),
        PREDICTORS[3]: simulate_batch_segments(fitted, test),
    }
    steady_rmse = {name: _rmse(value, steady.twist) for name, value in steady_predictions.items()}
    sample_rmse = {name: _rmse(value[mask], test.twist[mask])
                   for name, value in sample_predictions.items()}  # fmt: skip
    figure = FigureData(
        training=data.steady_train, held_out=steady,
        held_out_fitted=steady_predictions[PREDICTORS[3]],
        samples_measured=test.twist[mask], samples_fitted=sample_predictions[PREDICTORS[3]][mask],
        samples_multiplier=sample_predictions[PREDICTORS[1]][mask],
    )  # fmt: skip
    return Scores(len(steady), steady_rmse), Scores(int(mask.sum()), sample_rmse), figure
