"""The whole calibration, in one pass a reader can follow.

recordings -> :func:`select` (segments, windows, the held-out split) -> :func:`evidence` (the
problems' data) -> :func:`fit_ground` (fit, identification, bounds, correlations) ->
:func:`check` (held out: better than the start values, or the start values are kept) ->
:func:`refit_on_everything` -> :func:`fit_drive` (where the wheels follow the commands) ->
:func:`held_out_scores` -> :class:`Calibration`, which the tool reports.  Each step is a
function of the previous steps' results.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skidsteer_sim.calibration.fitting import (
    CANDIDATES,
    DEFAULT_GROUND,
    EXCITATION_HINTS,
    GROUND_PARAMETERS,
    POORLY_IDENTIFIED,
    POWERTRAIN_PARAMETERS,
    AxisScale,
    CalibrationError,
    Candidate,
    FitOutcome,
    GroundProblem,
    Playback,
    PowertrainProblem,
    SteadyData,
    bound_of,
    fit,
    ground_model,
    playback_of,
    sensitivities,
    unexcited,
    window_means,
    with_values,
)
from skidsteer_sim.calibration.recording import (
    AT_REST,
    Recording,
    Segment,
    Window,
    at_rest,
    held_out,
    segments_of,
    windows_of,
)
from skidsteer_sim.model import ModelParameters, fit_track_multiplier, twist_for_wheel_speeds
from skidsteer_sim.model.vectorised import VelocityField

FloatArray = npt.NDArray[np.float64]
FITTABLE = (*GROUND_PARAMETERS, *POWERTRAIN_PARAMETERS)
PREDICTORS = ("ideal diff-drive", "diff-drive, fitted multiplier", "model, start parameters",
              "model, fitted parameters")  # fmt: skip
CORRELATED = 0.95  # |correlation| beyond which two fitted values are named as inseparable
AT_BOUND = 1e-3  # a fitted value this close to a bound (relative) is said to end there
AT_RULE = 1e-2  # a fitted value this close (relative) to one refused with the others ends there
REFIT_EVALUATIONS = 20  # the refit on every window starts at the checked values
# The drive: a segment's settled half is inconsistent with a speed loop when a wheel turns
# faster than its command by this share (plus the floor), or against a command.
FASTER_THAN_COMMANDED = 0.1
COMMAND_FLOOR = 0.2  # rad/s
INCONSISTENT_AT_MOST = 0.2  # share of moving segments beyond which the drive is not fitted


@dataclass(frozen=True)
class Request:
    """What to fit: ``names`` (None: the default set), the held-out fraction, the processes."""

    start: ModelParameters
    names: tuple[str, ...] | None = None
    holdout: float = 0.5
    jobs: int = 0  # processes fitting the candidates side by side (0: one per core)

    def __post_init__(self) -> None:
        if self.jobs < 0:
            raise CalibrationError(
                f"--jobs {self.jobs} is invalid: allowed is a whole number >= 0 (0: one per core)"
            )
        if not 0.0 <= self.holdout < 1.0:
            raise CalibrationError(
                f"--holdout {self.holdout!r} is invalid: allowed is 0 <= value < 1"
            )
        seen: set[str] = set()
        for name in self.names or ():
            if name not in FITTABLE:
                raise CalibrationError(
                    f"--fit: '{name}' cannot be fitted; allowed: {', '.join(FITTABLE)}"
                )
            if name in seen:
                raise CalibrationError(f"--fit names {name} twice: give each parameter once")
            seen.add(name)


# --- 1. selection --------------------------------------------------------------------------


@dataclass(frozen=True)
class Selection:
    """The recordings' segments and windows, and which windows are held out."""

    recordings: list[Recording]
    segments: list[Segment]
    windows: list[Window]
    held: npt.NDArray[np.bool_]  # per window

    @property
    def training(self) -> list[Window]:
        """The windows fitted."""
        return [window for window, held in zip(self.windows, self.held, strict=True) if not held]

    @property
    def test(self) -> list[Window]:
        """The windows held out (the training ones without a held-out part)."""
        chosen = [window for window, held in zip(self.windows, self.held, strict=True) if held]
        return chosen or self.training

    def without_window(self) -> int:
        """Moving segments in which the reference has no window."""
        covered = {window.segment for window in self.windows}
        return sum(1 for index, segment in enumerate(self.segments)
                   if index not in covered
                   and not at_rest(self.recordings[segment.recording], segment))  # fmt: skip


def select(recordings: list[Recording], holdout: float) -> Selection:
    """Segments, every window of valid reference, and the held-out split (whole segments)."""
    segments = segments_of(recordings)
    if not segments:
        raise CalibrationError("the recordings hold no segment of valid wheel speeds to fit")
    windows = windows_of(recordings, segments)
    if not any(not window.at_rest for window in windows):
        raise CalibrationError(
            f"no window of reference motion found in {len(segments)} segments: the reference "
            "covers no moving part of the run"
        )
    held = held_out(windows, holdout, recordings, segments)
    selection = Selection(recordings, segments, windows, held)
    if not selection.training:
        raise CalibrationError(f"--holdout {holdout:g} leaves no window to fit; lower it")
    return selection


# --- 2. evidence ---------------------------------------------------------------------------


@dataclass(frozen=True)
class WindowMeans:
    """Per window: mean wheel speeds (N, 2), mean reference (N, 3), samples, steady."""

    wheels: FloatArray
    twist: FloatArray
    samples: FloatArray
    steady: npt.NDArray[np.bool_]

    def steady_data(self) -> SteadyData:
        """The steady windows as a table of operating points."""
        return SteadyData(self.wheels[self.steady], self.twist[self.steady],
                          self.samples[self.steady])  # fmt: skip


def window_table(recordings: list[Recording], windows: list[Window]) -> WindowMeans:
    """The windows' means."""
    wheels, twist = np.zeros((len(windows), 2)), np.zeros((len(windows), 3))
    for row, window in enumerate(windows):
        recording, span = recordings[window.recording], slice(window.start, window.stop)
        wheels[row] = recording.wheel_speeds[span].mean(axis=0)
        twist[row] = recording.twist[span].mean(axis=0)
    samples = np.array([window.samples for window in windows], dtype=float)
    steady = np.array([window.steady and not window.at_rest for window in windows], dtype=bool)
    return WindowMeans(wheels, twist, samples, steady)


def window_playback(recordings: list[Recording], windows: list[Window]) -> Playback:
    """The spans that hold ``windows``, each from its start to its last window's end."""
    ends: dict[tuple[int, int], int] = {}
    for window in windows:
        span = next(span for span in recordings[window.recording].spans()
                    if span[0] <= window.start < span[1])  # fmt: skip
        key = (window.recording, span[0])
        ends[key] = max(ends.get(key, 0), window.stop)
    keys = sorted(ends)
    pieces = [(recordings[recording], first, ends[recording, first])
              for recording, first in keys]  # fmt: skip
    placed = []
    for window in windows:
        piece = next(index for index, (recording, first) in enumerate(keys)
                     if recording == window.recording and first <= window.start < ends[
                         recording, first])  # fmt: skip
        placed.append((piece, window.start, window.stop))
    return playback_of(pieces, placed)


def segment_playback(recordings: list[Recording], segments: list[Segment]) -> Playback:
    """The segments as spans of their own (the drive: commands in, wheels out)."""
    pieces = [(recordings[segment.recording], segment.start, segment.stop)
              for segment in segments]  # fmt: skip
    return playback_of(pieces, [])


def kinematic_twist(wheels: FloatArray, params: ModelParameters, multiplier: float) -> FloatArray:
    """Diff-drive odometry's twist for wheel speeds (..., 2) with track W * multiplier."""
    out = np.zeros((*wheels.shape[:-1], 3))
    out[..., 0], out[..., 2] = twist_for_wheel_speeds(
        wheels[..., 0], wheels[..., 1], wheel_radius=params.wheel_radius,
        track=params.track_width * multiplier,
    )  # fmt: skip
    return out


def _window_kinematics(
    recordings: list[Recording], windows: list[Window], params: ModelParameters, multiplier: float
) -> FloatArray:
    """(N, 3) diff-drive's mean twist over each window (its samples' mean)."""
    out = np.zeros((len(windows), 3))
    for row, window in enumerate(windows):
        wheels = recordings[window.recording].wheel_speeds[window.start : window.stop]
        out[row] = kinematic_twist(wheels, params, multiplier).mean(axis=0)
    return out


@dataclass(frozen=True)
class Evidence:
    """What the fits and the scores are given, built once from the selection."""

    training: Playback
    test: Playback
    everything: Playback
    train_table: WindowMeans
    test_table: WindowMeans
    multiplier: float
    scale: AxisScale


def evidence(selection: Selection, start: ModelParameters) -> Evidence:
    """The window batches, the multiplier fitted on the training steady windows, the scale."""
    recordings = selection.recordings
    training, test = selection.training, selection.test
    train_table, test_table = window_table(recordings, training), window_table(recordings, test)
    steady = train_table.steady_data()
    multiplier = fit_track_multiplier(steady.wheels[:, 0], steady.wheels[:, 1],
                                      steady.twist[:, 2], start)  # fmt: skip
    usable = multiplier if math.isfinite(multiplier) else 1.0
    baseline = _window_kinematics(recordings, training, start, usable)
    return Evidence(
        window_playback(recordings, training), window_playback(recordings, test),
        window_playback(recordings, selection.windows), train_table,
        test_table, multiplier, AxisScale.of_errors(baseline - train_table.twist),
    )  # fmt: skip


# --- 3. the ground's fit ---------------------------------------------------------------------


@dataclass(frozen=True)
class Fitted:
    """One fit's result: the parameters after it, the outcome, what was kept and noted."""

    params: ModelParameters
    outcome: FitOutcome | None
    kept: dict[str, str]
    notes: list[str]


def fit_ground(
    request: Request, data: Evidence, crossed: Evidence | None = None
) -> tuple[Fitted, Check]:
    """The ground's fit on the training windows, and its held-out check.

    With the default names, each of CANDIDATES is fitted and the one with the lowest cost on
    the held-out windows is kept: more parameters fit the noise of the training windows too,
    and the windows they did not see are what says whether they earned their place.  A fit
    that is not better than the start values there is given up for them by the caller.  The
    check also weighs the kept candidate against the next best one (:func:`lead_over`).
    ``crossed``: the same windows with the two halves swapped; each candidate is then fitted
    on either half too and judged by its costs on the halves it did not see, added up
    (two-fold cross-validation: every window votes, not half of them, and a few dozen
    held-out windows decide less by chance).  The fit kept is the training half's.
    """
    start_cost = held_out_cost(request.start, data)
    candidates = _candidates(request)
    folds = fit_all(candidates, request, data)
    other = fit_all(candidates, request, crossed) if crossed is not None else None
    if crossed is not None and other is not None:
        crossed_start = held_out_cost(request.start, crossed)
        start_cost += crossed_start
        folds = [(fitted, _summed(held, swapped[1], crossed_start))
                 for (fitted, held), swapped in zip(folds, other, strict=True)]  # fmt: skip
    results: list[tuple[Tried, Fitted, Fitted | None]] = []
    for index, (candidate, (fitted, held)) in enumerate(zip(candidates, folds, strict=True)):
        law = candidate.tyre_force_law or request.start.tyre_force_law
        tried = Tried(candidate.names, law, start_cost if held is None else held)
        results.append((tried, fitted, other[index][0] if other is not None else None))
    if not results:
        return Fitted(request.start, None, {}, []), Check(start_cost, start_cost, (), ())
    ranked = sorted(results, key=lambda result: result[0].cost)  # stable: first tried on a tie
    best, fitted, fitted_crossed = ranked[0]
    names = fitted.outcome.names if fitted.outcome else ()
    entries = tuple(entry for entry, _fitted, _crossed in results)
    runner_up = next((result for result in ranked[1:] if result[1].outcome is not None), None)
    if fitted.outcome is None or runner_up is None:
        return fitted, Check(start_cost, best.cost, names, entries)
    entry, rival, rival_crossed = runner_up
    lead = lead_over(
        (fitted.params, rival.params, data),
        (fitted_crossed.params, rival_crossed.params, crossed)
        if crossed is not None and fitted_crossed is not None and rival_crossed is not None
        else None)  # fmt: skip
    return fitted, Check(start_cost, best.cost, names, entries, entry, lead)


def _summed(held: float | None, crossed: float | None, crossed_start: float) -> float | None:
    """A candidate's cost over both halves: None where its fit moved nothing on the first.

    A half on which the data moved none of its names counts at the start values' cost.
    """
    if held is None:
        return None
    return held + (crossed_start if crossed is None else crossed)


Rivals = tuple[ModelParameters, ModelParameters, Evidence]


def lead_over(first: Rivals, crossed: Rivals | None = None) -> float:
    """The share of resamplings of the held-out windows in which the kept fit costs less.

    ``first``, ``crossed``: (kept, other, evidence) of each half; each window is judged by
    the fits that did not see it.  The candidates' costs are sums over a few dozen windows,
    some of which neither model explains: this says whether the kept one's lower cost
    outlasts another draw of them.
    """
    halves = [first] if crossed is None else [first, crossed]
    ours = np.concatenate([window_costs(kept, data) for kept, _other, data in halves])
    theirs = np.concatenate([window_costs(other, data) for _kept, other, data in halves])
    return float(share_of_draws_lower(theirs, ours))


@dataclass(frozen=True)
class Tried:
    """One candidate of the fit: its names, its tyre law, its held-out cost."""

    names: tuple[str, ...]
    tyre_force_law: str
    cost: float


def _candidates(request: Request) -> list[Candidate]:
    """The requested names (the ground's of them), or CANDIDATES under the start's law names."""
    if request.names is not None:
        chosen = tuple(name for name in request.names if name in GROUND_PARAMETERS)
        return [Candidate(chosen)] if chosen else []
    return list(dict.fromkeys(
        Candidate(candidate.names, candidate.start(request.start).tyre_force_law)
        for candidate in CANDIDATES))  # fmt: skip


def fit_all(
    candidates: list[Candidate], request: Request, data: Evidence
) -> list[tuple[Fitted, float | None]]:
    """:func:`fit_candidate` of each candidate, in up to ``request.jobs`` processes.

    A candidate that adds names to another one under the same law (:func:`nested_in`) starts
    where that one's fit ended, so it is fitted in a later stage: a local fit of more parameters
    then never ends worse on the training windows than the fewer did (from the start values
    it can stop in a worse valley).  The others start from the start values.  Fits of one
    stage do not depend on one another, so side by side they give what one after the other
    gives; the larger sets go first (they take longest).  Processes are spawned (a fork of
    a process with DDS threads can hang); where they cannot start (a script that calls this
    at import time without a ``__main__`` guard), the fits run here.
    """
    inner = [nested_in(candidate, candidates) for candidate in candidates]
    depth = [0] * len(candidates)
    for k in sorted(range(len(candidates)), key=lambda k: len(candidates[k].names)):
        base = inner[k]  # a proper subset: fewer names, so its depth is already known
        depth[k] = 0 if base is None else depth[base] + 1
    stages = [[k for k in range(len(candidates)) if depth[k] == level]
              for level in range(max(depth, default=-1) + 1)]  # fmt: skip
    results: dict[int, tuple[Fitted, float | None]] = {}

    def start_of(k: int) -> ModelParameters | None:
        base = inner[k]
        if base is None or results[base][0].outcome is None:
            return None
        return results[base][0].params

    jobs = min(len(candidates), request.jobs or os.cpu_count() or 1)
    if jobs > 1:
        try:
            with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
                for stage in stages:
                    order = sorted(stage, key=lambda k: -len(candidates[k].names))
                    futures = {k: pool.submit(fit_candidate, candidates[k], request, data,
                                              start_of(k)) for k in order}  # fmt: skip
                    results |= {k: future.result() for k, future in futures.items()}
            return [results[k] for k in range(len(candidates))]
        except BrokenProcessPool:
            results = {}
    for stage in stages:
        results |= {k: fit_candidate(candidates[k], request, data, start_of(k)) for k in stage}
    return [results[k] for k in range(len(candidates))]


def nested_in(candidate: Candidate, candidates: list[Candidate]) -> int | None:
    """The largest other candidate of the same law whose names are all among this one's."""
    inner = [k for k, other in enumerate(candidates)
             if other.tyre_force_law == candidate.tyre_force_law
             and set(other.names) < set(candidate.names)]  # fmt: skip
    return max(inner, key=lambda k: len(candidates[k].names), default=None)


def fit_candidate(
    candidate: Candidate,
    request: Request,
    data: Evidence,
    warm: ModelParameters | None = None,
) -> tuple[Fitted, float | None]:
    """One candidate fitted on the training windows, and its held-out cost.

    ``warm``: where the fit starts (a smaller candidate's fit), else the start values under
    the candidate's law.  None if the data move none of its names: then the start values
    stand, law and all.
    """
    start = candidate.start(request.start) if warm is None else warm
    problem = GroundProblem(start, candidate.names, None, data.training, data.scale)
    fitted = _fit(problem, request)
    if fitted.outcome is None:
        return dataclasses.replace(fitted, params=request.start), None
    return fitted, held_out_cost(fitted.params, data)


def _fit(problem: GroundProblem | PowertrainProblem, request: Request) -> Fitted:
    """Fit what of the problem's names the data move; name the poorly identified and bounds."""
    kept: dict[str, str] = {}
    names = list(problem.names)
    values = _values(problem.start, names)
    base, jacobian = sensitivities(problem, values)
    excited = _excited(jacobian, values, names, request, kept)
    if not excited:
        return Fitted(problem.start, None, kept, [])
    problem = problem.narrowed(excited)
    columns = [names.index(name) for name in excited]
    outcome = fit(problem, values[columns], known=(base, jacobian[:, columns]))
    blind = [name for name, sigma in zip(outcome.names, outcome.uncertainties, strict=True)
             if not math.isfinite(sigma)]  # fmt: skip
    if blind and request.names is None:  # moved at the start, nothing at the solution
        for name in blind:
            kept[name] = (f"not excited at the fitted values, kept at the start value "
                          f"({EXCITATION_HINTS[name]})")  # fmt: skip
        rest = [name for name in outcome.names if name not in blind]
        if not rest:
            return Fitted(problem.start, None, kept, [])
        problem = problem.narrowed(rest)
        outcome = fit(problem, np.array([outcome.values[outcome.names.index(name)]
                                         for name in rest]))  # fmt: skip
    fitted = problem.parameters(outcome.values)
    return Fitted(fitted, outcome, kept, _notes(outcome, fitted, request))


def _values(params: ModelParameters, names: list[str] | tuple[str, ...]) -> FloatArray:
    return np.array([getattr(params, name) for name in names], dtype=float)


def _excited(
    jacobian: FloatArray,
    values: FloatArray,
    names: list[str],
    request: Request,
    kept: dict[str, str],
) -> list[str]:
    """The names the data move; a requested one that it does not is an error."""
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


def untrusted(outcome: FitOutcome) -> dict[str, str]:
    """The fitted values whose one-sigma uncertainty the Jacobian cannot give, and why.

    At a bound of the table the fit is constrained, not a minimum; poorly identified (more
    than POORLY_IDENTIFIED of itself) or in a pair the data cannot separate, the linearised
    uncertainty is not the spread of such fits.  The report prints no number for them.
    """
    reasons: dict[str, str] = {}
    correlation = outcome.correlation
    for index, name in enumerate(outcome.names):
        bound, value = bound_of(name), float(outcome.values[index])
        if any(math.isfinite(limit) and abs(value - limit) <= AT_BOUND * max(1.0, abs(limit))
               for limit in (bound.lower, bound.upper)):  # fmt: skip
            reasons[name] = "at a bound"
        elif not outcome.relative(index) <= POORLY_IDENTIFIED:
            reasons[name] = "poorly identified"
        elif any(abs(correlation[index, other]) >= CORRELATED
                 for other in range(len(outcome.names)) if other != index):  # fmt: skip
            reasons[name] = "correlated"
    return reasons


def _notes(outcome: FitOutcome, fitted: ModelParameters, request: Request) -> list[str]:
    """What the report says of a fit's values: poorly identified, at a bound or a rule, paired."""
    return _poorly_identified(outcome, request) + _remarks(outcome) + _at_a_rule(outcome, fitted)


def _poorly_identified(outcome: FitOutcome, request: Request) -> list[str]:
    """A line for each fitted value known to worse than POORLY_IDENTIFIED (refused if asked).

    Its value stays: it fits the data as well as any other (the held-out check guards the
    prediction), but the number itself means little.
    """
    notes = []
    for index, name in enumerate(outcome.names):
        relative = outcome.relative(index)
        if relative <= POORLY_IDENTIFIED:
            continue
        if request.names is not None:
            raise CalibrationError(
                f"too little excitation to identify {name}: fitted {outcome.values[index]:.4g} "
                f"+/- {relative:.0%} ({EXCITATION_HINTS[name]})"
            )
        notes.append(f"{name} is poorly identified (+/- {relative:.0%}): the value predicts, "
                     f"but means little on its own ({EXCITATION_HINTS[name]})")  # fmt: skip
    return notes


def _remarks(outcome: FitOutcome) -> list[str]:
    """Values at a bound of the table, and pairs the data cannot separate."""
    notes = []
    for index, name in enumerate(outcome.names):
        bound, value = bound_of(name), float(outcome.values[index])
        for limit, word in ((bound.lower, "minimum"), (bound.upper, "maximum")):
            if math.isfinite(limit) and abs(value - limit) <= AT_BOUND * max(1.0, abs(limit)):
                notes.append(f"{name} ended at its {word} {limit:g}: the data push beyond what "
                             "the parameter allows (another effect may be at work)")  # fmt: skip
    correlation = outcome.correlation
    for i, first in enumerate(outcome.names):
        for j in range(i + 1, len(outcome.names)):
            if abs(correlation[i, j]) >= CORRELATED:
                notes.append(f"{first} and {outcome.names[j]} are correlated "
                             f"({correlation[i, j]:+.2f}): the data cannot separate them, "
                             "only their combination is known")  # fmt: skip
    return notes


def _at_a_rule(outcome: FitOutcome, fitted: ModelParameters) -> list[str]:
    """Values that the table would refuse with the others, moved by AT_RULE of themselves.

    A rule between parameters (the wheels' share of yaw_inertia, which wheel_mass and the
    track set, below the whole robot's) is no range bound: the search backs off from values
    it refuses, so a fit the data push against it stops a little short of it, where
    AT_BOUND's test does not see it.
    """
    notes = []
    for index, name in enumerate(outcome.names):
        value, bound = float(outcome.values[index]), bound_of(name)
        for moved in (value - AT_RULE * abs(value), value + AT_RULE * abs(value)):
            if not bound.lower <= moved <= bound.upper:
                continue
            try:
                with_values(fitted, (name,), [moved])
            except CalibrationError as error:
                notes.append(f"{name} ended next to values the table refuses with the others "
                             f"({error.__cause__ or error}): the data push it against that "
                             "rule (another effect may be at work)")  # fmt: skip
                break
    return notes


# --- 4. the held-out check and the refit -----------------------------------------------------


@dataclass(frozen=True)
class Check:
    """Held-out cost (sum of squared scaled residuals) of the start and the fitted values."""

    start_cost: float
    fitted_cost: float
    names: tuple[str, ...]  # of the fit checked
    tried: tuple[Tried, ...]  # the candidates, in order
    runner_up: Tried | None = None  # the next best candidate the data moved
    lead: float | None = None  # share of held-out resamplings the kept one costs less in

    @property
    def better(self) -> bool:
        """Whether the fit predicts the held-out windows better than the start values."""
        return self.fitted_cost < self.start_cost


def window_costs(params: ModelParameters, data: Evidence) -> FloatArray:
    """(N,) each held-out window's cost of ``params``: its squared scaled residuals, summed."""
    problem = GroundProblem(params, (), None, data.test, data.scale)
    gap, _ = problem.residuals(np.zeros(0))
    return np.asarray(np.sum(gap.reshape(-1, 3) ** 2, axis=1), dtype=float)


def held_out_cost(params: ModelParameters, data: Evidence) -> float:
    """The held-out windows' cost of ``params``."""
    return float(window_costs(params, data).sum())


def refit_on_everything(ground: Fitted, data: Evidence, request: Request) -> Fitted:
    """The checked fit refitted on every window (held-out ones too), from its values."""
    if ground.outcome is None or request.holdout == 0.0:
        return ground
    names = ground.outcome.names  # under the checked fit's tyre law
    problem = GroundProblem(ground.params, names, None, data.everything, data.scale)
    outcome = fit(problem, ground.outcome.values, evaluations=REFIT_EVALUATIONS)
    fitted = problem.parameters(outcome.values)
    return Fitted(fitted, outcome, ground.kept, _notes(outcome, fitted, request))


# --- 5. the drive ----------------------------------------------------------------------------


@dataclass(frozen=True)
class DriveSupport:
    """How the measured wheels follow the commands, segment by segment (settled halves)."""

    moving: int
    faster: int  # a wheel faster than its command
    reversing: int  # a wheel turning against its command
    consistent: list[Segment]

    @property
    def inconsistent(self) -> int:
        """Segments a speed loop with limits cannot produce."""
        return self.faster + self.reversing

    def reason(self) -> str:
        """Why the drive is not fitted, or the empty string."""
        if not self.moving or self.inconsistent <= INCONSISTENT_AT_MOST * self.moving:
            return ""
        return (f"the wheels do not follow the commands as a speed loop can: in "
                f"{self.inconsistent} of {self.moving} moving segments a wheel turns faster "
                f"than commanded ({self.faster}) or against its command ({self.reversing}); "
                "the robot's own controller sits between the commands and the wheels, so the "
                "drive is not fitted")  # fmt: skip


def drive_support(recordings: list[Recording], segments: list[Segment]) -> DriveSupport:
    """How the segments with commands bear out a speed loop with limits.

    Every segment with commands is judged (the wheels and commands suffice); the consistent
    ones that the reference also covers throughout (the fit needs the ground's load) are
    those the drive can be fitted on.
    """
    moving = faster = reversing = 0
    consistent = []
    for segment in segments:
        recording = recordings[segment.recording]
        if recording.commands is None:
            continue
        covered = bool(recording.valid[segment.start : segment.stop].all())
        half = slice(segment.start + segment.samples // 2, segment.stop)
        wheels = recording.wheel_speeds[half].mean(axis=0)
        commands = recording.commands[half].mean(axis=0)
        if np.all(np.abs(commands) < AT_REST) and np.all(np.abs(wheels) < AT_REST):
            if covered:
                consistent.append(segment)
            continue
        moving += 1
        against = (np.sign(wheels) != np.sign(commands)) & (np.abs(wheels) > COMMAND_FLOOR)
        over = np.abs(wheels) > (1 + FASTER_THAN_COMMANDED) * np.abs(commands) + COMMAND_FLOOR
        if against.any():
            reversing += 1
        elif over.any():
            faster += 1
        elif covered:
            consistent.append(segment)
    return DriveSupport(moving, faster, reversing, consistent)


def _drive_names(request: Request, recordings: list[Recording], kept: dict[str, str]) -> list[str]:
    """The drive's names to fit (the default's omissions noted in ``kept``)."""
    commands = all(recording.commands is not None for recording in recordings)
    if request.names is not None:
        drive = [name for name in request.names if name in POWERTRAIN_PARAMETERS]
        if drive and not commands:
            raise CalibrationError(f"--fit {', '.join(drive)} needs the commands: add --commands")
        return drive
    reason = ""
    if not commands:
        reason = "no --commands: the drive is not fitted"
    elif request.start.powertrain != "motor":
        reason = "powertrain 'ideal' in the params file (set it to 'motor' to fit the drive)"
    if reason:
        kept.update(dict.fromkeys(POWERTRAIN_PARAMETERS, reason))
        return []
    return list(POWERTRAIN_PARAMETERS)


@dataclass(frozen=True)
class Drive:
    """The drive's fit, and its held-out rim-speed RMSE with the start and fitted values."""

    fitted: Fitted
    support: DriveSupport | None
    wheel_rmse: tuple[float, float] | None  # start, fitted: m/s


def fit_drive(
    request: Request, selection: Selection, ground: ModelParameters, kept: dict[str, str]
) -> Drive:
    """The drive on the fitted ground, on the segments whose wheels follow their commands."""
    names = _drive_names(request, selection.recordings, kept)
    if not names:
        return Drive(Fitted(ground, None, {}, []), None, None)
    support = drive_support(selection.recordings, selection.segments)
    reason = support.reason()
    if reason and request.names is None:
        kept.update(dict.fromkeys(names, "the wheels do not follow the commands (see above)"))
        return Drive(Fitted(ground, None, {}, [reason]), support, None)
    held = {selection.segments[window.segment] for window, out in
            zip(selection.windows, selection.held, strict=True) if out}  # fmt: skip
    train = [segment for segment in support.consistent if segment not in held]
    test = [segment for segment in support.consistent if segment in held] or train
    if not train:
        missing = ("no segment has the commands, the wheel speeds and the reference (for the "
                   "ground's load) throughout")  # fmt: skip
        if request.names is not None:
            raise CalibrationError(f"the drive cannot be fitted: {missing}")
        kept.update(dict.fromkeys(names, "not fitted (see the note)"))
        return Drive(Fitted(ground, None, {}, [f"the drive is not fitted: {missing}"]), support,
                     None)  # fmt: skip
    motor = dataclasses.replace(ground, powertrain="motor")
    problem = PowertrainProblem(motor, names, segment_playback(selection.recordings, train))
    problem = _torque_limit_in_reach(problem)
    fitted = _fit(problem, request)
    notes = [reason] if reason else []
    if support.inconsistent:
        notes.append(f"the drive is fitted on the {len(support.consistent)} segments whose "
                     f"wheels follow their commands; {support.inconsistent} are left out "
                     "(a wheel faster than commanded, or against its command)")  # fmt: skip
    kept.update(fitted.kept)
    drive = dataclasses.replace(fitted, notes=[*notes, *fitted.notes])
    wheel_rmse = _wheel_rmse(segment_playback(selection.recordings, test), drive.params, ground)
    return Drive(drive, support, wheel_rmse)


def _torque_limit_in_reach(problem: PowertrainProblem) -> PowertrainProblem:
    """Start the torque limit no higher than the recording shows the drive delivering.

    A start far above what the drive ever delivered never saturates, so the recording would
    look as if it did not depend on the limit.  The largest torque seen is that of the
    measured wheels' acceleration and the ground's load, J dω/dt + r F (each side's r).
    """
    start = problem.start
    if "motor_max_torque" not in problem.names:
        return problem
    playback = problem.playback
    field = VelocityField(ground_model(start))
    loads = field.side_traction(playback.twist, playback.wheels)
    steps = np.where(playback.durations > 0.0, playback.durations, np.inf)[:-1, None]
    rates = np.diff(playback.wheels, axis=0) / steps
    inside = playback.predicted[1:] & playback.twist_valid[1:] & playback.twist_valid[:-1]
    held = 0.5 * (loads[1:] + loads[:-1]) * np.asarray(start.side_radii)
    torque = np.abs(start.drive_inertia * rates + held)[inside]
    seen = float(torque.max(initial=0.0))
    if not 0.0 < 1.5 * seen < start.motor_max_torque:
        return problem
    moved = problem.narrowed(problem.names)  # its loads shared
    moved.start = dataclasses.replace(start, motor_max_torque=1.5 * seen)
    return moved


def _wheel_rmse(
    test: Playback, fitted: ModelParameters, start: ModelParameters
) -> tuple[float, float] | None:
    """Held-out rim-speed RMSE of the drive with the start and with the fitted values."""
    if not len(test):
        return None
    names = POWERTRAIN_PARAMETERS
    drive = PowertrainProblem(dataclasses.replace(fitted, powertrain="motor"), names, test)
    result = []
    for params in (start, fitted):
        gap, _ = drive.residuals(_values(params, names))
        result.append(float(np.sqrt(np.mean(gap * gap))))
    return result[0], result[1]


# --- 6. scores and the outcome ---------------------------------------------------------------


RESAMPLES = 2000  # bootstrap draws of the held-out windows behind a worse axis's note
CLEAR = 0.95  # the share of draws one predictor must win for its lead to be called clear


@dataclass(frozen=True)
class Scores:
    """Each predictor's gaps (prediction - measurement) on ``count`` held-out windows."""

    count: int
    gaps: dict[str, FloatArray]  # per predictor: (count, 3), vx, vy, yaw rate

    @property
    def rmse(self) -> dict[str, tuple[float, float, float]]:
        """RMSE of (vx, vy, yaw rate) per predictor (NaN without windows)."""
        return {name: _rmse(gap) for name, gap in self.gaps.items()}


@dataclass(frozen=True)
class FigureData:
    """What the figure draws: the windows' means, and the held-out predictions."""

    training: SteadyData
    held_out: WindowMeans
    held_out_fitted: FloatArray
    held_out_multiplier: FloatArray


def _rmse(gap: FloatArray) -> tuple[float, float, float]:
    if not len(gap):
        return math.nan, math.nan, math.nan
    value = np.sqrt(np.mean(gap * gap, axis=0))
    return float(value[0]), float(value[1]), float(value[2])


def share_of_draws_won(ours: FloatArray, theirs: FloatArray, *, seed: int = 0) -> FloatArray:
    """Per column, the share of bootstrap draws of the windows where ``theirs`` is the lower RMS.

    ``ours``, ``theirs``: two predictors' gaps on the same windows, (count, axes).  A few
    windows that neither predictor explains can decide a small lead, and this says whether
    the lead outlasts a different draw of windows (:func:`share_of_draws_lower`).
    """
    return share_of_draws_lower(ours * ours, theirs * theirs, seed=seed)


def share_of_draws_lower(ours: FloatArray, theirs: FloatArray, *, seed: int = 0) -> FloatArray:
    """The share of bootstrap draws of the windows where ``theirs`` has the lower mean.

    ``ours``, ``theirs``: per-window squared errors or costs on the same windows, (count,)
    or (count, columns), compared per column (a 0-d share for the first).  RESAMPLES draws
    of ``count`` windows with replacement, from a fixed seed (the same run, the same share).
    """
    picks = np.random.default_rng(seed).integers(0, len(ours), (RESAMPLES, len(ours)))
    won = np.zeros(ours.shape[1:])
    for draw in picks:  # one draw at a time: memory stays one window set, not RESAMPLES
        won += theirs[draw].mean(axis=0) < ours[draw].mean(axis=0)
    return np.asarray(won / RESAMPLES, dtype=float)


def held_out_scores(
    selection: Selection, data: Evidence, start: ModelParameters, checked: ModelParameters
) -> tuple[Scores, Scores, FigureData]:
    """The four predictors' RMSE on the held-out steady windows and on all held-out windows."""
    test, table = selection.test, data.test_table
    usable = data.multiplier if math.isfinite(data.multiplier) else 1.0
    predictions = {
        PREDICTORS[0]: _window_kinematics(selection.recordings, test, start, 1.0),
        PREDICTORS[1]: _window_kinematics(selection.recordings, test, start, usable),
        PREDICTORS[2]: window_means(start, data.test),
        PREDICTORS[3]: window_means(checked, data.test),
    }
    steady = table.steady
    gaps = {name: (value - table.twist).reshape(-1, 3) for name, value in predictions.items()}
    every = Scores(len(test), gaps)
    settled = Scores(int(steady.sum()), {name: gap[steady] for name, gap in gaps.items()})
    figure = FigureData(data.train_table.steady_data(), table, predictions[PREDICTORS[3]],
                        predictions[PREDICTORS[1]])  # fmt: skip
    return settled, every, figure


AXES = (("vx", "m/s"), ("vy", "m/s"), ("yaw rate", "rad/s"))


def worse_than_the_multiplier(scores: Scores) -> list[str]:
    """A line per axis on which the fitted model does worse held out than the multiplier.

    The user then knows which predictor to trust on that axis of the run, and, from the
    resampled windows, whether the multiplier's lead is clear or within the windows' spread.
    """
    model, multiplier = scores.rmse[PREDICTORS[3]], scores.rmse[PREDICTORS[1]]
    worse = [ours > theirs for ours, theirs in zip(model, multiplier, strict=True)]
    if not scores.count or not any(worse):
        return []  # nothing to weigh: the redraws are not needed
    won = share_of_draws_won(scores.gaps[PREDICTORS[3]], scores.gaps[PREDICTORS[1]])
    return [f"on the held-out steady windows the fitted model predicts {axis} worse than "
            f"diff-drive with the fitted multiplier ({ours:.3g} against {theirs:.3g} {unit}; "
            f"the multiplier is better in {share:.0%} of {RESAMPLES} resamplings of the "
            f"{scores.count} windows: {'a clear' if share >= CLEAR else 'not a clear'} lead)"
            for (axis, unit), ours, theirs, share, is_worse
            in zip(AXES, model, multiplier, won, worse, strict=True) if is_worse]  # fmt: skip


@dataclass
class Calibration:
    """The outcome: fitted parameters, what was kept and why, the scores, the figure's data."""

    start: ModelParameters
    fitted: ModelParameters  # what the params file gets
    ground: FitOutcome | None  # the values written (refitted on every window)
    powertrain: FitOutcome | None
    kept: dict[str, str]
    notes: list[str]
    check: Check
    multiplier: float
    selection: Selection
    steady_scores: Scores
    window_scores: Scores
    wheel_rmse: tuple[float, float] | None  # start, fitted: rim speed, m/s
    figure: FigureData


def calibrate(recordings: list[Recording], request: Request) -> Calibration:
    """Fit the request's parameters to the recordings and score the fit on the held-out part."""
    selection = select(recordings, request.holdout)
    data = evidence(selection, request.start)
    crossed = None
    if request.holdout == 0.5 and selection.held.any() and not selection.held.all():
        crossed = evidence(dataclasses.replace(selection, held=~selection.held), request.start)
    ground, verdict = fit_ground(request, data, crossed)
    kept, notes = dict(ground.kept), list(ground.notes)
    checked = ground.params
    if ground.outcome is not None and not verdict.better:
        notes = [f"the fit does not predict the held-out windows better than the start values "
                 f"(cost {verdict.fitted_cost:.4g} against {verdict.start_cost:.4g}): the start "
                 "values are kept"]  # fmt: skip
        kept.update(dict.fromkeys(ground.outcome.names, "the fit is not better held out"))
        ground, checked = Fitted(request.start, None, {}, []), request.start
    else:
        ground = refit_on_everything(ground, data, request)
        notes = list(ground.notes)
    if request.names is None and ground.outcome is not None:
        for name in DEFAULT_GROUND:
            if name not in ground.outcome.names and name not in kept:
                kept[name] = "kept: the held-out windows are predicted better without it"
    drive = fit_drive(request, selection, ground.params, kept)
    settled, every, figure = held_out_scores(selection, data, request.start, checked)
    if ground.outcome is not None:
        notes += worse_than_the_multiplier(settled)
    return Calibration(
        start=request.start, fitted=drive.fitted.params, ground=ground.outcome,
        powertrain=drive.fitted.outcome, kept=kept, notes=[*notes, *drive.fitted.notes],
        check=verdict, multiplier=data.multiplier, selection=selection,
        steady_scores=settled, window_scores=every, wheel_rmse=drive.wheel_rmse,
        figure=figure,
    )  # fmt: skip
