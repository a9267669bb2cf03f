"""Fit the model to a recording: the ground (wheels -> motion), the drive (commands -> wheels).

Two least-squares problems, solved one after the other with ``scipy.optimize.least_squares``
inside the parameter table's bounds:

- **ground** (the tyre law, the effective rolling radii and track, and whatever else of
  :data:`GROUND_PARAMETERS` is asked for): the measured wheel speeds are the input.  The run
  is simulated through, transients and all, in chunks (all at once, each from the steady
  state at its first wheel speeds and given a burn-in before its first window); the
  residuals are each window's mean reference twist minus the simulated mean over the same
  samples (integrated prediction error over short horizons, after Seegmiller et al.), per
  axis divided by that axis's scale (:class:`AxisScale`) and weighted by the square root of
  the window's samples.  A table of steady operating points (:class:`SteadyData`) can be
  fitted too, with the vectorised steady-state solver;
- **powertrain** (:data:`POWERTRAIN_PARAMETERS`): the commands are the input, the ground's load
  on each side comes from the fitted tyre law at the measured motion; the residuals are the
  measured rim speeds minus the simulated ones.

The Jacobian is taken by finite differences, the steady states of the perturbed parameters
(the steady windows' and each chunk's start) continued from those of the current ones (so a
perturbation never jumps to another branch, and costs a few Newton steps instead of a settling
from rest); each evaluation at a new point solves from rest.  Uncertainties are one standard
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

from skidsteer_sim.calibration.recording import FINE
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import (
    ModelParameters,
    MotorPowertrain,
    VehicleModel,
    rim_speeds,
    solve_steady_states,
    twist_for_wheel_speeds,
    vehicle_model,
)
from skidsteer_sim.model.vectorised import VelocityField, rosenbrock_substeps
from skidsteer_sim.parameter_spec import ParameterError, spec_of

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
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
# Substeps per calibration sample: a schedule fixed by the input alone (so the residuals are
# smooth in the parameters), fine where the wheel speeds change fast, SUBSTEPS elsewhere.
SUBSTEPS = 3  # the fewest
MOST_SUBSTEPS = 8
RIM_STEP = 0.1  # m/s of rim speed change per substep at the most
SUBSTEP_DECAY = 0.7  # after a fast change, the count decays by this per sample
CHUNK = 4.0  # s of windows simulated together at the most (chunks run side by side)
BURN_IN = 3.0  # s simulated before a chunk's first window, from a steady state
SCALE_FLOOR = (0.01, 0.005, 0.005)  # m/s, m/s, rad/s: the smallest axis scale


def substep_schedule(wheels: FloatArray, radius: float) -> list[int]:
    """Substeps of each interval of (C, T, 2) wheel speeds, the same for every chunk."""
    if wheels.shape[1] < 2:
        return []
    change = np.abs(np.diff(wheels, axis=1)).max(axis=(0, 2)) * radius
    counts: list[int] = np.clip(np.ceil(change / RIM_STEP), SUBSTEPS, MOST_SUBSTEPS).astype(
        int).tolist()  # fmt: skip
    for k in range(1, len(counts)):
        counts[k] = max(counts[k], math.ceil(counts[k - 1] * SUBSTEP_DECAY))
    return counts


WHEEL_SUBSTEPS = 10  # a multiple of FINE: each fine command is held over whole substeps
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
class SegmentBatch:
    """Segments padded to one length: inputs and measurements per sample, ``mask`` = real.

    ``wheels``/``twist``/``commands`` are (S, T + 1, k) at the samples; ``fine_commands``
    the commands held at ``FINE`` points per interval (a command that changes inside an
    interval acts from its own time, not the next sample's).
    """

    wheels: FloatArray
    twist: FloatArray
    commands: FloatArray | None
    mask: BoolArray
    period: float
    fine_commands: FloatArray

    @cached_property
    def predicted(self) -> BoolArray:
        """The real samples but each segment's first (the simulations' measured start)."""
        mask = self.mask.copy()
        mask[:, 0] = False
        return mask

    def __len__(self) -> int:
        return len(self.wheels)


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
class WindowBatch:
    """Chunks of recorded wheel speeds to simulate, and the windows scored on them.

    ``wheels`` (C, T, 2) at the samples, ``fine_wheels`` (C, (T - 1) FINE + 1, 2) between
    them (each substep takes its input at its midpoint), padded with the last value;
    window k covers samples [first[k], last[k]) of chunk ``chunk[k]`` and has the mean
    reference ``reference[k]``.  ``schedule``: the substeps of each interval.
    """

    wheels: FloatArray
    fine_wheels: FloatArray
    period: float
    schedule: list[int]
    chunk: npt.NDArray[np.int64]
    first: npt.NDArray[np.int64]
    last: npt.NDArray[np.int64]
    reference: FloatArray

    @cached_property
    def samples(self) -> FloatArray:
        """(N,) samples of each window."""
        return np.asarray(self.last - self.first, dtype=float)

    @cached_property
    def substep_inputs(self) -> list[tuple[FloatArray, FloatArray]]:
        """Per interval, the substep lengths (C,) and the wheel speeds (substeps, C, 2)."""
        count = len(self.wheels)
        fine = (self.fine_wheels.shape[1] - 1) // max(self.wheels.shape[1] - 1, 1)
        inputs = []
        for interval, substeps in enumerate(self.schedule):
            position = (interval + (np.arange(substeps) + 0.5) / substeps) * fine
            low = np.minimum(np.floor(position).astype(int), self.fine_wheels.shape[1] - 2)
            weight = (position - low)[:, None, None]
            lower = np.moveaxis(self.fine_wheels[:, low], 1, 0)
            upper = np.moveaxis(self.fine_wheels[:, low + 1], 1, 0)
            inputs.append((np.full(count, self.period / substeps),
                           np.asarray((1.0 - weight) * lower + weight * upper, dtype=float)))
        return inputs

    def __len__(self) -> int:
        return len(self.first)


def chunk_starts(
    params: ModelParameters, batch: WindowBatch, continued: FloatArray | None = None
) -> FloatArray:
    """(C, 3) the steady motion at each chunk's first wheel speeds.

    Where none is found, the rims' diff-drive twist.  ``continued``: the starts of nearby
    parameters to solve from (their branch kept), as the finite differences do; without, each
    is solved from rest.
    """
    start = batch.wheels[:, 0]
    solved = solve_steady_states(start[:, 0], start[:, 1], ground_model(params), start=continued)
    velocity = np.column_stack([solved.vx, solved.vy, solved.yaw_rate])
    rim_left, rim_right = rim_speeds(start[:, 0], start[:, 1], params)
    kinematic = np.zeros_like(velocity)
    kinematic[:, 0], kinematic[:, 2] = twist_for_wheel_speeds(  # rims: a unit radius
        rim_left, rim_right, wheel_radius=1.0, track=params.track_width
    )
    return np.where(np.isfinite(velocity), velocity, kinematic)


def simulate_chunks(
    params: ModelParameters, batch: WindowBatch, starts: FloatArray | None = None
) -> FloatArray:
    """(C, T, 3) twists of every chunk at its samples, from ``starts`` (default chunk_starts)."""
    model = ground_model(params)
    velocity = chunk_starts(params, batch) if starts is None else starts
    field = VelocityField(model)
    out = np.empty((*batch.wheels.shape[:2], 3))
    out[:, 0] = velocity
    for k, (length, inputs) in enumerate(batch.substep_inputs):
        for wheels in inputs:
            velocity, _error = rosenbrock_substeps(field, velocity, wheels, length,
                                                   secant_jacobian=True)  # fmt: skip
        out[:, k + 1] = velocity
    return out


def window_means(
    params: ModelParameters, batch: WindowBatch, starts: FloatArray | None = None
) -> FloatArray:
    """(N, 3) simulated mean twist over each window (chunks from ``starts``, see above)."""
    simulated = simulate_chunks(params, batch, starts)
    total = np.concatenate([np.zeros((len(simulated), 1, 3)), np.cumsum(simulated, axis=1)],
                           axis=1)  # fmt: skip
    sums = total[batch.chunk, batch.last] - total[batch.chunk, batch.first]
    return np.asarray(sums / batch.samples[:, None], dtype=float)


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
    """The steady motions an evaluation found, for nearby parameters to continue from.

    ``steady``: of the steady-window table (W, 3); ``chunks``: at the chunks' starts (C, 3).
    """

    steady: FloatArray | None
    chunks: FloatArray | None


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
    """What both problems share: the start parameters and the names of the fitted ones."""

    start: ModelParameters
    names: tuple[str, ...]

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

    ``scale``: the axes' units (default: contact speeds, m/s).
    """

    def __init__(
        self,
        start: ModelParameters,
        names: Sequence[str],
        steady: SteadyData | None,
        batch: WindowBatch | None,
        scale: AxisScale | None = None,
    ) -> None:
        self.start, self.names = start, tuple(names)
        self.steady, self.batch = steady, batch
        self.scale = scale or AxisScale.contact_speeds(start)
        self.weights = np.sqrt(steady.samples)[:, None] if steady is not None else None

    def residuals(
        self, values: FloatArray, near: Branches | None = None
    ) -> tuple[FloatArray, Branches | None]:
        """Residuals (m/s) and the steady motions found (to continue from).

        ``near``: those of nearby values, solved from instead of from rest (the finite
        differences: a perturbation keeps its branch, and costs a few Newton steps).  Values
        the table refuses get PENALTY everywhere: the search backs off from them.
        """
        try:
            params = self.parameters(values)
        except CalibrationError:
            size = 3 * (len(self.steady or ()) + len(self.batch or ()))
            return np.full(size, PENALTY), None
        parts: list[FloatArray] = []
        steady_twist = starts = None
        if self.steady is not None and len(self.steady):
            steady_twist = steady_prediction(params, self.steady, near.steady if near else None)
            gap = _twist_residual(steady_twist.copy(), self.steady.twist, self.scale)
            assert self.weights is not None
            parts.append((gap * self.weights).ravel())
        if self.batch is not None and len(self.batch):
            starts = chunk_starts(params, self.batch, near.chunks if near else None)
            gap = _twist_residual(window_means(params, self.batch, starts),
                                  self.batch.reference, self.scale)  # fmt: skip
            parts.append((gap * np.sqrt(self.batch.samples)[:, None]).ravel())
        residual = np.concatenate(parts) if parts else np.zeros(0)
        return residual, Branches(steady_twist, starts)


class PowertrainProblem(_Problem):
    """The drive's residuals: measured minus simulated rim speeds (m/s), commands as input."""

    def __init__(self, params: ModelParameters, names: Sequence[str], batch: SegmentBatch) -> None:
        if batch.commands is None:
            raise CalibrationError("the powertrain needs the commands (--commands)")
        self.start, self.names, self.batch = params, tuple(names), batch
        field = VelocityField(ground_model(params))
        count, samples = batch.wheels.shape[:2]
        flat_twist = batch.twist.reshape(-1, 3)
        flat_wheels = batch.wheels.reshape(-1, 2)
        loads = field.side_traction(flat_twist, flat_wheels).reshape(count, samples, 2)
        self.loads = 0.5 * (loads[:, 1:] + loads[:, :-1])  # held over each interval

    def simulate(self, params: ModelParameters) -> FloatArray:
        """(S, T + 1, 2) wheel speeds from the measured first ones, under the commands."""
        powertrain = MotorPowertrain.from_parameters(params)
        assert isinstance(powertrain, MotorPowertrain)
        batch = self.batch
        assert batch.commands is not None
        omegas = batch.wheels[:, 0].copy()
        out = np.empty_like(batch.wheels)
        out[:, 0] = omegas
        length = batch.period / WHEEL_SUBSTEPS
        per_point = WHEEL_SUBSTEPS // FINE
        for k in range(self.loads.shape[1]):
            loads = self.loads[:, k]
            for substep in range(WHEEL_SUBSTEPS):
                commands = batch.fine_commands[:, k * FINE + substep // per_point]
                omegas = powertrain.advance_wheels_of(commands, omegas, loads, length)
            out[:, k + 1] = omegas
        return out

    def residuals(
        self, values: FloatArray, near: Branches | None = None
    ) -> tuple[FloatArray, Branches | None]:
        """Rim-speed residuals, m/s (``near`` unused: the drive has no branches)."""
        del near
        params = self.parameters(values)
        gap = (self.simulate(params) - self.batch.wheels) * np.asarray(params.side_radii)
        return gap[self.batch.predicted].ravel(), None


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
    count, size = matrix.shape
    variance = 2.0 * float(solution.cost) / max(count - size, 1)
    covariance = variance * np.linalg.pinv(matrix.T @ matrix)
    uncertainties = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    # A column of zeros (the residuals ignore the parameter there): nothing is known of it.
    uncertainties[~(np.abs(matrix).max(axis=0) > 0.0)] = math.inf
    rms = math.sqrt(2.0 * float(solution.cost) / max(count, 1))
    return FitOutcome(problem.names, np.asarray(solution.x, dtype=float), uncertainties, rms,
                      evaluations, covariance)  # fmt: skip


def unexcited(jacobian: FloatArray, values: FloatArray, names: Sequence[str]) -> list[str]:
    """The names whose residuals barely move when they change by 10 %.

    A parameter is unexcited if a 10 % change moves the residuals by less than a thousandth
    of what the most influential parameter's 10 % change does (or not at all).
    """
    effect = np.linalg.norm(jacobian, axis=0) * np.maximum(np.abs(values), 1e-3) * 0.1
    strongest = float(effect.max(initial=0.0))
    return [name for name, size in zip(names, effect, strict=True)
            if not size > 1e-3 * strongest or size == 0.0]  # fmt: skip
