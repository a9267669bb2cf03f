"""Fit the model to a recording: the ground (wheels -> motion), the drive (commands -> wheels).

Two least-squares problems, solved one after the other with ``scipy.optimize.least_squares``
inside the parameter table's bounds:

- **ground** (friction, and whatever else of :data:`GROUND_PARAMETERS` is asked for): the
  measured wheel speeds are the input; the residuals are the reference twist minus the model's
  (vx, vy and the yaw rate times the contact lever, all m/s), in the steady windows (each
  window's mean, weighted by the square root of its samples, solved with the vectorised
  steady-state solver) and at every sample of the transient segments (each simulated from its
  measured initial twist, all segments at once);
- **powertrain** (:data:`POWERTRAIN_PARAMETERS`): the commands are the input, the ground's load
  on each side comes from the fitted tyre law at the measured motion; the residuals are the
  measured rim speeds minus the simulated ones.

The Jacobian is taken by finite differences, the steady states of the perturbed parameters
continued from those of the current ones (so a perturbation never jumps to another branch);
each evaluation at a new point solves from rest.  Uncertainties are one standard deviation from
the Jacobian at the solution, s^2 (J^T J)^-1.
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

from skidsteer_sim.errors import InputError
from skidsteer_sim.model import (
    ModelParameters,
    MotorPowertrain,
    VehicleModel,
    solve_steady_states,
    vehicle_model,
)
from skidsteer_sim.model.vectorised import VelocityField, rosenbrock_substeps
from skidsteer_sim.parameter_spec import ParameterError, declared_parameters

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
GROUND_PARAMETERS = ("friction_stiffness", "peak_slip", "sliding_ratio",
                     "lateral_stiffness_ratio", "rolling_resistance", "yaw_inertia")  # fmt: skip
POWERTRAIN_PARAMETERS = ("motor_time_constant", "motor_max_torque", "motor_max_speed")
DEFAULT_GROUND = GROUND_PARAMETERS[:3]
# Substeps per calibration sample: a fixed schedule (so the residuals are smooth in the
# parameters), fine at the segment's start (a step of the command) and coarser as it settles.
FIRST_SUBSTEPS = 96
SUBSTEP_DECAY = 0.7  # per sample
SUBSTEPS = 2  # the fewest


def substep_schedule(samples: int) -> list[int]:
    """Substeps of each interval: FIRST_SUBSTEPS, decaying geometrically to SUBSTEPS."""
    return [max(SUBSTEPS, math.ceil(FIRST_SUBSTEPS * SUBSTEP_DECAY**k)) for k in range(samples)]


WHEEL_SUBSTEPS = 10
RELATIVE_STEP = 1e-4  # of the finite differences
POORLY_IDENTIFIED = 0.5  # relative standard deviation beyond which a value means little
EXCITATION_HINTS = {
    "friction_stiffness": "record starts and stops, and faster turns",
    "peak_slip": "record pivots and spins, where the wheels slide",
    "sliding_ratio": "record pivots and spins, where the wheels slide",
    "lateral_stiffness_ratio": "record turns of several radii",
    "rolling_resistance": "record straight runs at several speeds",
    "yaw_inertia": "record turns that start and stop",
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
    spec = next(item.spec for item in declared_parameters(ModelParameters) if item.name == name)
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

    ``wheels``/``twist``/``commands`` are (S, T + 1, k) at the samples; ``fine_wheels`` the
    wheel speeds at ``fine`` points per interval, from which each substep takes its input at
    its midpoint (a drive with a short time constant changes within one sample).  The
    commands are held over each interval.
    """

    wheels: FloatArray
    twist: FloatArray
    commands: FloatArray | None
    mask: BoolArray
    period: float
    fine_wheels: FloatArray

    @cached_property
    def predicted(self) -> BoolArray:
        """The real samples but each segment's first (the simulations' measured start)."""
        mask = self.mask.copy()
        mask[:, 0] = False
        return mask

    @cached_property
    def substep_inputs(self) -> list[tuple[FloatArray, FloatArray]]:
        """Per interval, the substep lengths (S,) and the wheel speeds (substeps, S, 2).

        On :func:`substep_schedule`; computed once, for every simulation of the fit.
        """
        schedule = substep_schedule(self.wheels.shape[1] - 1)
        return [(np.full(len(self), self.period / substeps), self.wheels_at(k, substeps))
                for k, substeps in enumerate(schedule)]  # fmt: skip

    def wheels_at(self, interval: int, substeps: int) -> FloatArray:
        """(substeps, S, 2) wheel speeds at the substeps' midpoints of ``interval``."""
        fine = (self.fine_wheels.shape[1] - 1) // max(self.wheels.shape[1] - 1, 1)
        position = (interval + (np.arange(substeps) + 0.5) / substeps) * fine
        low = np.minimum(np.floor(position).astype(int), self.fine_wheels.shape[1] - 2)
        weight = (position - low)[:, None, None]
        lower = np.moveaxis(self.fine_wheels[:, low], 1, 0)
        upper = np.moveaxis(self.fine_wheels[:, low + 1], 1, 0)
        return np.asarray((1.0 - weight) * lower + weight * upper, dtype=float)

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


def simulate_batch_segments(params: ModelParameters, batch: SegmentBatch) -> FloatArray:
    """(S, T + 1, 3) twists of every segment from its measured first twist (ideal wheels)."""
    field = VelocityField(ground_model(params))
    velocity = batch.twist[:, 0].copy()
    out = np.empty_like(batch.twist)
    out[:, 0] = velocity
    for k, (length, inputs) in enumerate(batch.substep_inputs):
        for wheels in inputs:
            velocity, _error = rosenbrock_substeps(field, velocity, wheels, length,
                                                   secant_jacobian=True)  # fmt: skip
        out[:, k + 1] = velocity
    return out


def steady_prediction(
    params: ModelParameters, data: SteadyData, start: FloatArray | None = None
) -> FloatArray:
    """(W, 3) steady twists at the windows' wheel speeds (NaN where none is found)."""
    if not len(data):
        return np.zeros((0, 3))
    solved = solve_steady_states(data.wheels[:, 0], data.wheels[:, 1], ground_model(params),
                                 start=start)  # fmt: skip
    return np.column_stack([solved.vx, solved.vy, solved.yaw_rate])


def _twist_residual(predicted: FloatArray, measured: FloatArray, scale: float) -> FloatArray:
    """(predicted - measured) in m/s at the contacts, non-finite predictions heavily penalised."""
    gap = predicted - measured
    gap[..., 2] *= scale
    return np.where(np.isfinite(gap), gap, 10.0)


@dataclass(frozen=True)
class FitOutcome:
    """A finished fit: values, one-sigma uncertainties, the residual RMS and the work done."""

    names: tuple[str, ...]
    values: FloatArray
    uncertainties: FloatArray
    rms: float
    evaluations: int

    def relative(self, index: int) -> float:
        """Uncertainty over |value| of parameter ``index``."""
        value = abs(float(self.values[index]))
        return float(self.uncertainties[index]) / value if value > 0 else math.inf


class _Problem:
    """What both problems share: the start parameters and the names of the fitted ones."""

    start: ModelParameters
    names: tuple[str, ...]

    def parameters(self, values: FloatArray) -> ModelParameters:
        """The start parameters with these fitted values."""
        return with_values(self.start, self.names, values)

    def narrowed(self, names: Sequence[str]) -> Self:
        """The same problem (its prepared data shared) fitting only ``names``."""
        problem = copy.copy(self)
        problem.names = tuple(names)
        return problem


class GroundProblem(_Problem):
    """The ground's residuals for values of ``names`` (the rest from ``start``)."""

    def __init__(
        self,
        start: ModelParameters,
        names: Sequence[str],
        steady: SteadyData | None,
        batch: SegmentBatch | None,
    ) -> None:
        self.start, self.names = start, tuple(names)
        self.steady, self.batch = steady, batch
        self.scale = start.contact_lever
        self.weights = np.sqrt(steady.samples)[:, None] if steady is not None else None

    def residuals(
        self, values: FloatArray, start: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray | None]:
        """Residuals (m/s) and the steady twists found (to continue from)."""
        params = self.parameters(values)
        parts: list[FloatArray] = []
        steady_twist = None
        if self.steady is not None and len(self.steady):
            steady_twist = steady_prediction(params, self.steady, start)
            gap = _twist_residual(steady_twist.copy(), self.steady.twist, self.scale)
            assert self.weights is not None
            parts.append((gap * self.weights).ravel())
        if self.batch is not None and len(self.batch):
            simulated = simulate_batch_segments(params, self.batch)
            gap = _twist_residual(simulated, self.batch.twist, self.scale)
            parts.append(gap[self.batch.predicted].ravel())
        return np.concatenate(parts) if parts else np.zeros(0), steady_twist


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
        for k in range(self.loads.shape[1]):
            commands, loads = batch.commands[:, k], self.loads[:, k]
            for _ in range(WHEEL_SUBSTEPS):
                omegas = powertrain.advance_wheels_of(commands, omegas, loads, length)
            out[:, k + 1] = omegas
        return out

    def residuals(
        self, values: FloatArray, start: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray | None]:
        """Rim-speed residuals, m/s (``start`` unused: the drive has no branches)."""
        del start
        params = self.parameters(values)
        gap = (self.simulate(params) - self.batch.wheels) * params.wheel_radius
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
    base, steady = problem.residuals(values, None)
    return base, _jacobian(problem, values, base, steady)


def _jacobian(
    problem: GroundProblem | PowertrainProblem,
    values: FloatArray,
    base: FloatArray,
    steady: FloatArray | None,
) -> FloatArray:
    bounds = [bound_of(name) for name in problem.names]
    columns = []
    for index, bound in enumerate(bounds):
        step = RELATIVE_STEP * max(abs(float(values[index])), 1e-3)
        if values[index] + step > bound.upper:
            step = -step
        moved = values.copy()
        moved[index] += step
        shifted, _ = problem.residuals(moved, steady)
        columns.append((shifted - base) / step)
    return np.column_stack(columns)


def fit(problem: GroundProblem | PowertrainProblem, start: FloatArray) -> FitOutcome:
    """Least squares within the table's bounds, and the uncertainties at the solution."""
    from scipy.optimize import least_squares  # noqa: PLC0415  (slow to import; tools only)

    bounds = [bound_of(name) for name in problem.names]
    lower = np.array([bound.lower for bound in bounds])
    upper = np.array([bound.upper for bound in bounds])
    cache: dict[bytes, tuple[FloatArray, FloatArray | None]] = {}
    evaluations = 0

    def residuals(values: FloatArray) -> FloatArray:
        nonlocal evaluations
        evaluations += 1
        cache[values.tobytes()] = problem.residuals(values, None)
        return cache[values.tobytes()][0]

    def jacobian(values: FloatArray) -> FloatArray:
        nonlocal evaluations
        base, steady = cache.get(values.tobytes()) or problem.residuals(values, None)
        evaluations += len(values)
        return _jacobian(problem, values, base, steady)

    initial = np.clip(np.asarray(start, dtype=float), lower, upper)
    solution = least_squares(residuals, initial, jac=jacobian, bounds=(lower, upper),
                             x_scale="jac", xtol=1e-8, ftol=1e-10, max_nfev=60)  # fmt: skip
    matrix = np.asarray(solution.jac, dtype=float)
    count, size = matrix.shape
    variance = 2.0 * float(solution.cost) / max(count - size, 1)
    covariance = variance * np.linalg.pinv(matrix.T @ matrix)
    uncertainties = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    # A column of zeros (the residuals ignore the parameter there): nothing is known of it.
    uncertainties[~(np.abs(matrix).max(axis=0) > 0.0)] = math.inf
    rms = math.sqrt(2.0 * float(solution.cost) / max(count, 1))
    return FitOutcome(problem.names, np.asarray(solution.x, dtype=float), uncertainties, rms,
                      evaluations)  # fmt: skip


def unexcited(jacobian: FloatArray, values: FloatArray, names: Sequence[str]) -> list[str]:
    """The names whose residuals barely move when they change by 10 %.

    A parameter is unexcited if a 10 % change moves the residuals by less than a thousandth
    of what the most influential parameter's 10 % change does (or not at all).
    """
    effect = np.linalg.norm(jacobian, axis=0) * np.maximum(np.abs(values), 1e-3) * 0.1
    strongest = float(effect.max(initial=0.0))
    return [name for name, size in zip(names, effect, strict=True)
            if not size > 1e-3 * strongest or size == 0.0]  # fmt: skip
