"""Fit the model to a recording: the ground (wheels -> motion), the drive (commands -> wheels).

Two least-squares problems, solved one after the other with ``scipy.optimize.least_squares``
inside the parameter table's bounds.  Both simulate what the node simulates: each span of
the recording is replayed through the node's own tick (:func:`~skidsteer_sim.model.replay`),
one tick per interval between two samples with its inputs held.

- **ground** (the tyre law, the effective rolling radii and track, and whatever else of
  :data:`GROUND_PARAMETERS` is asked for): the wheel speeds held over each interval are the
  input (the ideal powertrain).  Each span starts in the steady state of its first wheel
  speeds (at rest, rest).  The residuals are each window's mean reference twist minus the
  simulated mean over the same samples (integrated prediction error, after Seegmiller et
  al.), per axis divided by that axis's scale (:class:`AxisScale`) and weighted by the
  square root of the window's samples;
- **powertrain** (:data:`POWERTRAIN_PARAMETERS`): the commands are the input, the fitted
  ground the load, each span starting at its measured wheel speeds; the residuals are the
  measured rim speeds minus the simulated ones.

The Jacobian is taken by forward differences of replays that keep the substeps of the replay
at the current values (:func:`~skidsteer_sim.model.replay.replay_frozen`), so that the
adaptive substep rule adds no noise to the differences; the span starts of the perturbed
parameters are solved from those of the current ones.  Uncertainties are one standard
deviation from the Jacobian at the solution, s^2 (J^T J)^-1.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Self

import numpy as np
import numpy.typing as npt

from skidsteer_sim.calibration.recording import Recording
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import (
    ModelParameters,
    VehicleModel,
    rim_speeds,
    solve_steady_states,
    twist_for_wheel_speeds,
    vehicle_model,
)
from skidsteer_sim.model.replay import replay, replay_wheels, replay_wheels_frozen
from skidsteer_sim.parameter_spec import ParameterError, spec_of

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]
# What odometry calibrations fit (UMBmark's two errors): the mean rolling radius, the sides'
# ratio of diameters and the effective track.
ODOMETRY = ("wheel_radius", "wheel_diameter_ratio", "track_width")
GROUND_PARAMETERS = ("friction_stiffness", "peak_slip", "sliding_ratio",
                     "lateral_stiffness_ratio", *ODOMETRY, "rolling_resistance",
                     "yaw_inertia", "com_height")  # fmt: skip
POWERTRAIN_PARAMETERS = ("motor_time_constant", "motor_max_torque", "motor_max_speed")
DEFAULT_GROUND = GROUND_PARAMETERS[:7]


@dataclass(frozen=True)
class Candidate:
    """One model the default fit tries: the names fitted under a tyre law.

    ``tyre_force_law``: a registered law's name, or None for the start parameters' own.
    """

    names: tuple[str, ...]
    tyre_force_law: str | None = None

    def start(self, params: ModelParameters) -> ModelParameters:
        """``params`` under this candidate's law (the curve's values as they are)."""
        if self.tyre_force_law is None or self.tyre_force_law == params.tyre_force_law:
            return params
        return dataclasses.replace(params, tyre_force_law=self.tyre_force_law)


# The default fit tries these, in order, and keeps the one that predicts the held-out windows
# best: the effective rolling radii and track alone (odometry's own calibration, the tyre law
# as it is), then the tyre law and its lateral stiffness too, then the same under the sliding
# speed law (the ground may behave as a Coulomb contact rather than by slip ratio: it keeps
# the mean rim speed in turns).
CANDIDATES = (
    Candidate(ODOMETRY),
    Candidate(DEFAULT_GROUND),
    Candidate(ODOMETRY, "sliding_speed"),
    Candidate(DEFAULT_GROUND, "sliding_speed"),
)
# How the report names the default sets (any other: its names, or how many).
SET_LABELS = {ODOMETRY: "the geometry", DEFAULT_GROUND: "geometry and tyre law"}
SCALE_FLOOR = (0.01, 0.005, 0.005)  # m/s, m/s, rad/s: the smallest axis scale
RELATIVE_STEP = 1e-4  # of the finite differences
PENALTY = 100.0  # the residual of a non-finite prediction, and of values the table refuses
POORLY_IDENTIFIED = 0.5  # relative standard deviation beyond which a value means little
EXCITATION_HINTS = {
    "friction_stiffness": "record starts and stops, and faster turns",
    "peak_slip": "record pivots and spins, where the wheels slide",
    "sliding_ratio": "record pivots and spins, where the wheels slide",
    "lateral_stiffness_ratio": "record turns of several radii",
    "wheel_radius": "record straight runs",
    "wheel_diameter_ratio": "record straight runs and turns both ways",
    "track_width": "record turns and pivots",
    "rolling_resistance": "record straight runs at several speeds",
    "yaw_inertia": "record turns that start and stop",
    "com_height": "record fast turns: the load it moves grows with speed times yaw rate",
    "motor_time_constant": "record command steps",
    "motor_max_torque": "no command drove a wheel to its torque limit: record hard starts "
    "and pivots",
    "motor_max_speed": "no command asked for more than the top speed",
}


class CalibrationError(InputError):
    """The data cannot identify what was asked, or the fit cannot start (exit code 2)."""


@dataclass(frozen=True)
class Bound:
    """The allowed range of one fitted parameter, from the parameter table."""

    name: str
    unit: str
    lower: float
    upper: float


def bound_of(name: str) -> Bound:
    """The table's range of ``name`` (open ends pulled in by a hair)."""
    spec = spec_of(ModelParameters, name)
    lower = -math.inf if spec.minimum is None else float(spec.minimum)
    upper = math.inf if spec.maximum is None else float(spec.maximum)
    if spec.minimum_exclusive:
        lower = lower + 1e-9 * max(1.0, abs(lower))
    if spec.maximum_exclusive:
        upper = upper - 1e-9 * max(1.0, abs(upper))
    return Bound(name, spec.unit, lower, upper)


@dataclass(frozen=True)
class SteadyData:
    """The steady windows: mean wheel speeds (W, 2), mean twist (W, 3), samples (W,)."""

    wheels: FloatArray
    twist: FloatArray
    samples: FloatArray

    def __len__(self) -> int:
        return len(self.wheels)


def ground_model(params: ModelParameters) -> VehicleModel:
    """The vehicle model with the ideal powertrain: the wheel speeds are the input."""
    return vehicle_model(dataclasses.replace(params, powertrain="ideal"))


@dataclass(frozen=True)
class Playback:
    """Spans of recorded samples to replay through the node's tick, and the windows on them.

    The spans' samples are concatenated: span s covers [offsets[s], offsets[s + 1]);
    ``durations[k]`` is the interval from sample k to the next, over which the wheel speeds
    go from ``begin[k]`` to ``end[k]`` on the course ``curve[k]``, under the commands
    ``commands[k]`` (None: not recorded);
    ``wheels[k]`` the wheel speeds measured at sample k and ``twist[k]`` the reference there
    (``twist_valid``).  Window j covers samples [first[j], last[j]) and has the mean
    reference ``reference[j]``.
    """

    offsets: IntArray
    durations: FloatArray
    begin: FloatArray
    end: FloatArray
    curve: FloatArray
    commands: FloatArray | None
    wheels: FloatArray
    twist: FloatArray
    twist_valid: BoolArray
    first: IntArray
    last: IntArray
    reference: FloatArray

    @cached_property
    def samples(self) -> FloatArray:
        """(N,) samples of each window."""
        return np.asarray(self.last - self.first, dtype=float)

    @cached_property
    def predicted(self) -> BoolArray:
        """Every sample but each span's first (where a replay starts from the measurements)."""
        mask = np.ones(len(self.durations), dtype=bool)
        mask[self.offsets[:-1]] = False
        return mask

    def span_firsts(self) -> IntArray:
        """The first sample of each span."""
        return self.offsets[:-1]

    def __len__(self) -> int:
        return len(self.first)


def playback_of(pieces: Sequence[tuple[Recording, int, int]],
                windows: Sequence[tuple[int, int, int]]) -> Playback:  # fmt: skip
    """A playback of ``pieces`` (a recording's samples [start, stop)) and ``windows``.

    Window j is (piece, start, stop) in the piece's recording's samples; its mean reference
    is the recording's over them.
    """
    offsets, durations, wheels, twist, valid, commands = [0], [], [], [], [], []
    begin, end, curve = [], [], []
    for recording, start, stop in pieces:
        offsets.append(offsets[-1] + stop - start)
        steps = np.diff(recording.time[start:stop])
        durations.append(np.append(steps, 0.0))
        begin.append(recording.begin[start:stop])
        end.append(recording.end[start:stop])
        curve.append(recording.curve[start:stop])
        wheels.append(recording.wheel_speeds[start:stop])
        twist.append(recording.twist[start:stop])
        valid.append(recording.reference_valid[start:stop])
        if recording.commands is not None:
            commands.append(recording.commands[start:stop])
    first = np.array([offsets[piece] + a - pieces[piece][1] for piece, a, _b in windows],
                     dtype=np.int64)  # fmt: skip
    last = np.array([offsets[piece] + b - pieces[piece][1] for piece, _a, b in windows],
                    dtype=np.int64)  # fmt: skip
    reference = np.array([pieces[piece][0].twist[a:b].mean(axis=0) for piece, a, b in windows],
                         dtype=float).reshape(-1, 3)  # fmt: skip
    return Playback(
        np.array(offsets, dtype=np.int64), np.concatenate(durations) if durations else np.zeros(0),
        _joined(begin, 2), _joined(end, 2), _joined(curve, 2),
        _joined(commands, 2) if len(commands) == len(pieces) else None,
        _joined(wheels, 2), _joined(twist, 3),
        np.concatenate(valid) if valid else np.zeros(0, dtype=bool), first, last, reference,
    )  # fmt: skip


def _joined(parts: list[FloatArray], width: int) -> FloatArray:
    """The rows of ``parts`` in one C-contiguous array ((0, width) without any)."""
    return np.ascontiguousarray(np.concatenate(parts)) if parts else np.zeros((0, width))


def span_starts(
    params: ModelParameters, playback: Playback, near: FloatArray | None = None
) -> FloatArray:
    """(S, 8) each span's start: the steady motion of its first sample's wheel speeds.

    At rest, rest: the wheel speeds measured at the sample, not the interval's after it.
    Where none is found, the rims' diff-drive twist.  ``near``: the starts of nearby
    parameters to solve from (their branch kept), as the finite differences do.
    """
    wheels = playback.wheels[playback.span_firsts()]
    continued = None if near is None else near[:, 3:6]
    velocity = steady_twists(params, wheels, continued)
    rim_left, rim_right = rim_speeds(wheels[:, 0], wheels[:, 1], params)
    kinematic = np.zeros_like(velocity)
    kinematic[:, 0], kinematic[:, 2] = twist_for_wheel_speeds(  # rims: a unit radius
        rim_left, rim_right, wheel_radius=1.0, track=params.track_width
    )
    starts = np.zeros((len(wheels), 8))
    starts[:, 3:6] = np.where(np.isfinite(velocity), velocity, kinematic)
    starts[:, 6:8] = wheels
    return starts


@dataclass(frozen=True)
class Schedule:
    """A replay's span starts and substeps: what nearby parameters are replayed with."""

    starts: FloatArray
    lengths: FloatArray
    first: IntArray


def ground_states(
    params: ModelParameters, playback: Playback, schedule: Schedule | None = None
) -> tuple[FloatArray, Schedule]:
    """(N, 8) states at every sample, the measured wheels held as the input, and the schedule.

    With ``schedule``: its substeps (no error control), its starts continued.
    """
    kernel = ground_model(params).kernel
    if schedule is None:
        starts = span_starts(params, playback)
        states, lengths, first = replay_wheels(kernel, starts, playback.offsets,
                                               playback.durations, playback.begin,
                                               playback.end, playback.curve)  # fmt: skip
        return states, Schedule(starts, lengths, first)
    starts = span_starts(params, playback, schedule.starts)
    states = replay_wheels_frozen(kernel, starts, playback.offsets, playback.durations,
                                  playback.begin, playback.end, playback.curve,
                                  schedule.lengths, schedule.first)  # fmt: skip
    return states, Schedule(starts, schedule.lengths, schedule.first)


def window_means(
    params: ModelParameters, playback: Playback, schedule: Schedule | None = None
) -> FloatArray:
    """(N, 3) simulated mean twist over each window (see :func:`ground_states`)."""
    return means_of(ground_states(params, playback, schedule)[0][:, 3:6], playback)


def means_of(values: FloatArray, playback: Playback) -> FloatArray:
    """(N, k) the mean of per-sample ``values`` over each window."""
    total = np.concatenate([np.zeros((1, values.shape[1])), np.cumsum(values, axis=0)])
    sums = total[playback.last] - total[playback.first]
    return np.asarray(sums / playback.samples[:, None], dtype=float)




@dataclass(frozen=True)
class AxisScale:
    """What one unit of residual is on each axis (vx m/s, vy m/s, yaw rate rad/s).

    The calibration takes the RMS error of diff-drive with the fitted multiplier on the
    training windows: each axis then counts by how much better than that kinematic fudge the
    model does, so no axis is given up for another's sake.
    """

    vx: float
    vy: float
    yaw_rate: float

    @classmethod
    def of_errors(cls, errors: FloatArray) -> AxisScale:
        """From (N, 3) errors of a baseline: their RMS per axis, floored."""
        rms = np.sqrt(np.mean(errors**2, axis=0)) if len(errors) else np.zeros(3)
        values = np.maximum(rms, SCALE_FLOOR)
        return cls(float(values[0]), float(values[1]), float(values[2]))

    @classmethod
    def contact_speeds(cls, params: ModelParameters) -> AxisScale:
        """m/s everywhere, the yaw rate as the speed it gives the contacts."""
        return cls(1.0, 1.0, 1.0 / params.contact_lever)

    def array(self) -> FloatArray:
        """(3,) scales."""
        return np.array([self.vx, self.vy, self.yaw_rate])


def steady_twists(
    params: ModelParameters, wheels: FloatArray, start: FloatArray | None = None
) -> FloatArray:
    """(N, 3) the ground's steady twists at (N, 2) wheel speeds (NaN where none is found)."""
    if not len(wheels):
        return np.zeros((0, 3))
    solved = solve_steady_states(wheels[:, 0], wheels[:, 1], ground_model(params), start=start)
    return np.column_stack([solved.vx, solved.vy, solved.yaw_rate])


def steady_prediction(
    params: ModelParameters, data: SteadyData, start: FloatArray | None = None
) -> FloatArray:
    """(W, 3) steady twists at the windows' wheel speeds (NaN where none is found)."""
    return steady_twists(params, data.wheels, start)


@dataclass(frozen=True)
class Branches:
    """What an evaluation found, for nearby parameters to continue from.

    ``steady``: the steady-window table's motions (W, 3); ``schedule``: the replay's.
    """

    steady: FloatArray | None
    schedule: Schedule | None


def _twist_residual(predicted: FloatArray, measured: FloatArray, scale: AxisScale) -> FloatArray:
    """(predicted - measured) in units of ``scale``, non-finite predictions heavily penalised."""
    gap = (predicted - measured) / scale.array()
    return np.where(np.isfinite(gap), gap, PENALTY)


@dataclass(frozen=True)
class FitOutcome:
    """A finished fit: values, one-sigma uncertainties, the residual RMS and the work done."""

    names: tuple[str, ...]
    values: FloatArray
    uncertainties: FloatArray
    rms: float
    evaluations: int

    covariance: FloatArray | None = None

    def relative(self, index: int) -> float:
        """Uncertainty over |value| of parameter ``index``."""
        value = abs(float(self.values[index]))
        return float(self.uncertainties[index]) / value if value > 0 else math.inf

    @property
    def correlation(self) -> FloatArray:
        """The fitted values' correlation matrix (identity where unknown)."""
        size = len(self.names)
        if self.covariance is None:
            return np.eye(size)
        sigma = np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))
        with np.errstate(divide="ignore", invalid="ignore"):
            matrix = self.covariance / np.outer(sigma, sigma)
        return np.where(np.isfinite(matrix), matrix, np.eye(size))


class _Problem:
    """What both problems share: start parameters, fitted names, the residuals' axes.

    ``axes``: how many axes the residuals cycle through (each with its own noise).
    """

    start: ModelParameters
    names: tuple[str, ...]
    axes: int = 1

    def parameters(self, values: FloatArray) -> ModelParameters:
        """The start parameters with these fitted values."""
        return with_values(self.start, self.names, values)

    def accepts(self, values: FloatArray) -> bool:
        """Whether the table takes these values together.

        Each is inside its bounds, but together they may break a rule between parameters (four
        wheels heavier in yaw than the robot).
        """
        try:
            self.parameters(values)
        except CalibrationError:
            return False
        return True

    def narrowed(self, names: Sequence[str]) -> Self:
        """The same problem (its prepared data shared) fitting only ``names``."""
        problem = copy.copy(self)
        problem.names = tuple(names)
        return problem


class GroundProblem(_Problem):
    """The ground's residuals for values of ``names`` (the rest from ``start``).

    ``steady``: a table of steady operating points to fit (solved as steady states);
    ``playback``: recorded spans to replay; ``scale``: the axes' units (default: contact
    speeds, m/s).
    """

    def __init__(
        self,
        start: ModelParameters,
        names: Sequence[str],
        steady: SteadyData | None,
        playback: Playback | None,
        scale: AxisScale | None = None,
    ) -> None:
        self.start, self.names = start, tuple(names)
        self.steady, self.playback = steady, playback
        self.axes = 3  # vx, vy, yaw rate of each window
        self.scale = scale or AxisScale.contact_speeds(start)
        self.weights = np.sqrt(steady.samples)[:, None] if steady is not None else None

    def residuals(
        self, values: FloatArray, near: Branches | None = None
    ) -> tuple[FloatArray, Branches | None]:
        """Residuals (m/s) and what was found (to continue from).

        ``near``: what nearby values found: their steady motions are solved from instead of
        from rest (a perturbation keeps its branch, and costs a few Newton steps) and their
        substeps replayed (the finite differences).  Values the table refuses get PENALTY
        everywhere: the search backs off from them.
        """
        try:
            params = self.parameters(values)
        except CalibrationError:
            size = 3 * (len(self.steady or ()) + len(self.playback or ()))
            return np.full(size, PENALTY), None
        parts: list[FloatArray] = []
        steady_twist = schedule = None
        if self.steady is not None and len(self.steady):
            steady_twist = steady_prediction(params, self.steady, near.steady if near else None)
            gap = _twist_residual(steady_twist.copy(), self.steady.twist, self.scale)
            assert self.weights is not None
            parts.append((gap * self.weights).ravel())
        if self.playback is not None and len(self.playback):
            states, schedule = ground_states(params, self.playback,
                                             near.schedule if near else None)  # fmt: skip
            gap = _twist_residual(means_of(states[:, 3:6], self.playback),
                                  self.playback.reference, self.scale)  # fmt: skip
            parts.append((gap * np.sqrt(self.playback.samples)[:, None]).ravel())
        residual = np.concatenate(parts) if parts else np.zeros(0)
        return residual, Branches(steady_twist, schedule)


class PowertrainProblem(_Problem):
    """The drive's residuals: measured minus simulated rim speeds (m/s), commands as input.

    ``params`` hold the fitted ground; each span of ``playback`` starts at its measured
    wheel speeds and the reference's motion there (the steady motion where it has none).
    """

    def __init__(self, params: ModelParameters, names: Sequence[str], playback: Playback) -> None:
        if playback.commands is None:
            raise CalibrationError("the powertrain needs the commands (--commands)")
        self.start, self.names, self.playback = params, tuple(names), playback
        self.axes = 2  # each side's rim speed at each sample
        firsts = playback.span_firsts()
        starts = span_starts(params, playback)
        measured = playback.twist_valid[firsts]
        starts[measured, 3:6] = playback.twist[firsts][measured]
        starts[:, 6:8] = playback.wheels[firsts]
        self.starts = starts

    def simulate(self, params: ModelParameters) -> FloatArray:
        """(N, 2) wheel speeds at every sample, from the measured first ones, under the commands."""
        commands = self.playback.commands
        assert commands is not None
        kernel = vehicle_model(dataclasses.replace(params, powertrain="motor")).kernel
        states, _lengths, _first = replay(kernel, self.starts, self.playback.offsets,
                                          self.playback.durations, commands)  # fmt: skip
        return states[:, 6:8]

    def residuals(
        self, values: FloatArray, near: Branches | None = None
    ) -> tuple[FloatArray, Branches | None]:
        """Rim-speed residuals, m/s (``near`` unused: the drive has no branches)."""
        del near
        params = self.parameters(values)
        gap = (self.simulate(params) - self.playback.wheels) * np.asarray(params.side_radii)
        return gap[self.playback.predicted].ravel(), None


def with_values(
    params: ModelParameters, names: Sequence[str], values: npt.ArrayLike
) -> ModelParameters:
    """``params`` with ``names`` set to ``values`` (CalibrationError if the table refuses)."""
    numbers = np.asarray(values, dtype=float).tolist()
    changes: dict[str, Any] = dict(zip(names, numbers, strict=True))
    try:
        return dataclasses.replace(params, **changes)
    except ParameterError as error:
        raise CalibrationError(f"the fitted values are refused: {error}") from error


def sensitivities(
    problem: GroundProblem | PowertrainProblem, values: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Residuals at ``values`` and their Jacobian by forward differences (continued branches)."""
    base, near = problem.residuals(values, None)
    return base, _jacobian(problem, values, base, near)


def _jacobian(
    problem: GroundProblem | PowertrainProblem,
    values: FloatArray,
    base: FloatArray,
    near: Branches | None,
) -> FloatArray:
    bounds = [bound_of(name) for name in problem.names]
    columns = []
    for index, bound in enumerate(bounds):
        step = RELATIVE_STEP * max(abs(float(values[index])), 1e-3)
        moved = values.copy()
        moved[index] += step
        if values[index] + step > bound.upper or not problem.accepts(moved):
            step = -step
            moved[index] = values[index] + step
        shifted, _ = problem.residuals(moved, near)
        columns.append((shifted - base) / step)
    return np.column_stack(columns)


def fit(
    problem: GroundProblem | PowertrainProblem,
    start: FloatArray,
    *,
    evaluations: int = 60,
    known: tuple[FloatArray, FloatArray] | None = None,
) -> FitOutcome:
    """Least squares within the table's bounds, and the uncertainties at the solution.

    ``evaluations``: the most residual evaluations (Jacobians not counted); ``known``: the
    residuals and Jacobian at ``start`` if already computed.  The tolerances stop where a
    step changes the cost or the values by less than a hundred-thousandth: far below what a
    recording's noise resolves (the uncertainties are a per cent and more).
    """
    from scipy.optimize import least_squares  # noqa: PLC0415  (slow to import; tools only)

    bounds = [bound_of(name) for name in problem.names]
    lower = np.array([bound.lower for bound in bounds])
    upper = np.array([bound.upper for bound in bounds])
    cache: dict[bytes, tuple[FloatArray, Branches | None]] = {}
    budget, evaluations = evaluations, 0
    initial = np.clip(np.asarray(start, dtype=float), lower, upper)
    known_jacobian: dict[bytes, FloatArray] = {}
    if known is not None and np.array_equal(initial, start):
        cache[initial.tobytes()] = (known[0], None)
        known_jacobian[initial.tobytes()] = known[1]

    def residuals(values: FloatArray) -> FloatArray:
        nonlocal evaluations
        key = values.tobytes()
        if key not in cache:
            evaluations += 1
            cache[key] = problem.residuals(values, None)
        return cache[key][0]

    def jacobian(values: FloatArray) -> FloatArray:
        nonlocal evaluations
        key = values.tobytes()
        if key in known_jacobian:
            return known_jacobian.pop(key)
        base, near = cache.get(key) or problem.residuals(values, None)
        evaluations += len(values)
        return _jacobian(problem, values, base, near)

    solution = least_squares(residuals, initial, jac=jacobian, bounds=(lower, upper),
                             x_scale="jac", xtol=1e-5, ftol=1e-5, max_nfev=budget)  # fmt: skip
    matrix = np.asarray(solution.jac, dtype=float)
    count = matrix.shape[0]
    covariance = _covariance(matrix, np.asarray(solution.fun, dtype=float), problem.axes)
    uncertainties = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    # A column of zeros (the residuals ignore the parameter there): nothing is known of it.
    uncertainties[~(np.abs(matrix).max(axis=0) > 0.0)] = math.inf
    rms = math.sqrt(2.0 * float(solution.cost) / max(count, 1))
    return FitOutcome(problem.names, np.asarray(solution.x, dtype=float), uncertainties, rms,
                      evaluations, covariance)  # fmt: skip


def _covariance(jacobian: FloatArray, residual: FloatArray, axes: int) -> FloatArray:
    """The fitted values' covariance, each axis of the residuals with its own noise.

    The residuals cycle through ``axes`` axes (vx, vy, yaw rate of a window; a rim speed of
    each side), whose noise differs (a lidar's yaw rate is noisier than its speed): the
    least-squares estimate's covariance is then J+ S J+^T, S the residuals' variance per axis
    (its sum of squares over its share of the degrees of freedom) and J+ the Jacobian's
    pseudo-inverse, not one pooled variance times (J^T J)^-1.
    """
    count, size = jacobian.shape
    axis = np.arange(count) % max(axes, 1)
    variance = np.zeros(count)
    for which in range(max(axes, 1)):
        mine = axis == which
        freedom = max(int(mine.sum()) * (count - size) / max(count, 1), 1.0)
        variance[mine] = float(np.sum(residual[mine] ** 2)) / freedom
    inverse = np.linalg.pinv(jacobian)
    return np.asarray((inverse * variance) @ inverse.T, dtype=float)


def unexcited(jacobian: FloatArray, values: FloatArray, names: Sequence[str]) -> list[str]:
    """The names whose residuals barely move when they change by 10 %.

    A parameter is unexcited if a 10 % change moves the residuals by less than a thousandth
    of what the most influential parameter's 10 % change does (or not at all).
    """
    effect = np.linalg.norm(jacobian, axis=0) * np.maximum(np.abs(values), 1e-3) * 0.1
    strongest = float(effect.max(initial=0.0))
    return [name for name, size in zip(names, effect, strict=True)
            if not size > 1e-3 * strongest or size == 0.0]  # fmt: skip
