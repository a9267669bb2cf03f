"""Steady motion under constant wheel speeds: the root of the velocity right-hand side.

The solvers are given the :class:`~skidsteer_sim.model.vehicle.VehicleModel`; they solve for
the model's free velocities and impose the rest through the model's constraint.
:func:`solve_steady_state` solves one pair of commands (with the powertrain's wheel states);
:func:`solve_steady_states` solves many pairs of wheel speeds at once (numpy, Newton with the
exact Jacobian), for sweeps and calibration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.algebra import Vector3
from skidsteer_sim.model.commands import CommandProfile
from skidsteer_sim.model.observables import Observables, observe
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.state import State
from skidsteer_sim.model.trajectory import simulate
from skidsteer_sim.model.vectorised import VelocityField, advance
from skidsteer_sim.model.vehicle import VehicleModel, rim_speeds, vehicle_model

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

_RESIDUAL_TOLERANCE = 1e-9
SETTLE_FROM_REST = 5.0  # s simulated from rest before the root search (tyre time constants < 0.1 s)
SETTLE_AT_MOST = 60.0  # s: solve_steady_states goes on this long where Newton failed at 5 s
_SETTLE_CHUNK = 0.1  # s: solve_steady_states checks which points have settled this often
_SETTLED_RATE = 1e-3  # m/s^2 at the contacts: settled enough for Newton to finish the job
_NEWTON_ITERATIONS = 40
_SLOW_LIMIT = 4  # Newton iterations that do not halve the residual before giving up
_SETTLE_TOLERANCE = 30.0  # x substep_tolerance: the path from rest only has to stay in its basin


class SteadyStateError(RuntimeError):
    """The solver found no steady motion for these wheel speeds."""


@dataclass(frozen=True, slots=True)
class SteadyState(Observables):
    """Steady motion for constant wheel commands: its slips and ICRs, twist, radius, multiplier.

    Body frame, SI units.  ``omega_left`` / ``omega_right`` are the steady wheel speeds (the
    commands, with the ideal powertrain).  ``turn_radius`` is the signed radius of the mass
    centre's circle (+ = left turn), infinite for straight motion.
    ``effective_track_multiplier`` is the factor on the track width that no-slip diff-drive
    odometry needs: r (omega_r - omega_l) / W over the actual yaw rate; NaN where the yaw
    rate is zero.
    """

    vx: float
    vy: float
    yaw_rate: float
    turn_radius: float
    effective_track_multiplier: float
    omega_left: float = math.nan
    omega_right: float = math.nan


@dataclass(frozen=True)
class Equilibria:
    """The stable steady states for one pair of commands; ``reached`` is the one from rest."""

    reached: SteadyState
    others: tuple[SteadyState, ...]

    @property
    def several(self) -> bool:
        """Whether the history decides the motion: more than one stable equilibrium."""
        return bool(self.others)


def kinematic_guess(
    omega_left: float, omega_right: float, params: ModelParameters
) -> tuple[float, float]:
    """(vx, yaw_rate) of the linear-friction quasi-static solution with track (W^2+L^2)/W."""
    rim_left, rim_right = rim_speeds(omega_left, omega_right, params)
    effective_track = (params.track_width**2 + params.wheelbase**2) / params.track_width
    return 0.5 * (rim_left + rim_right), (rim_right - rim_left) / effective_track


def fit_track_multiplier(
    omega_left: npt.ArrayLike,
    omega_right: npt.ArrayLike,
    yaw_rate: npt.ArrayLike,
    params: ModelParameters,
) -> float:
    """The one wheel_separation_multiplier m that fits these turns best (least squares).

    Diff-drive odometry predicts the yaw rate k / m with k = r (omega_r - omega_l) / W; the m
    minimising sum (yaw_rate - k/m)^2 is sum k^2 / sum k yaw_rate.  NaN without any turn.
    """
    left, right = np.asarray(omega_left, dtype=float), np.asarray(omega_right, dtype=float)
    kinematic = params.wheel_radius * (right - left) / params.track_width
    fitted = float(np.sum(kinematic * np.asarray(yaw_rate, dtype=float)))
    if not fitted > 1e-12 * max(1.0, float(np.sum(kinematic * kinematic))):
        return math.nan
    return float(np.sum(kinematic * kinematic)) / fitted


def solve_steady_state(
    omega_left: float, omega_right: float, model: VehicleModel | None = None
) -> SteadyState:
    """Solve d(state)/dt = 0 (scipy.optimize.root) and derive the diagnostics.

    The unknowns are the model's free velocities and, with a powertrain that has state, the
    two wheel speeds.  Beyond the peak slip the friction law can have several equilibria for
    the same commands (e.g. 1.8/8.2 rad/s: the inner side sliding, or the outer side
    spinning); the one returned is the one the robot reaches from rest: the root search
    starts from the state after :data:`SETTLE_FROM_REST` s from rest, and from the kinematic
    guess only if that fails.  :func:`stable_equilibria` finds the others.
    """
    vehicle = model if model is not None else vehicle_model()
    commands = (omega_left, omega_right)
    profile = CommandProfile.constant(SETTLE_FROM_REST, omega_left, omega_right)
    settled = simulate(profile, vehicle).final_state()
    try:
        return _solve_from(settled, commands, vehicle)
    except SteadyStateError:
        vx_guess, yaw_rate_guess = kinematic_guess(omega_left, omega_right, vehicle.parameters)
        guess = State(vx=vx_guess, yaw_rate=yaw_rate_guess, omega_left=omega_left,
                      omega_right=omega_right)  # fmt: skip
        return _solve_from(guess, commands, vehicle)


def stable_equilibria(
    omega_left: float, omega_right: float, model: VehicleModel | None = None
) -> Equilibria:
    """Every stable steady state found for these commands, the one reached from rest first.

    Root searches start from a spread of yaw rates (0 to the no-slip rate) and forward speeds
    (each side's rim speed and their mean); a root is kept if the Jacobian of the exact
    dynamics (finite differences) has only eigenvalues with negative real parts.
    """
    vehicle = model if model is not None else vehicle_model()
    commands = (omega_left, omega_right)
    reached = solve_steady_state(omega_left, omega_right, vehicle)
    params = vehicle.parameters
    rim_left, rim_right = rim_speeds(omega_left, omega_right, params)
    no_slip_rate = (rim_right - rim_left) / params.track_width
    found: list[SteadyState] = [reached]
    for fraction in (0.02, 0.2, 0.4, 0.6, 0.8, 1.0):
        for speed in (rim_left, 0.5 * (rim_left + rim_right), rim_right):
            guess = State(vx=speed, yaw_rate=fraction * no_slip_rate, omega_left=omega_left,
                          omega_right=omega_right)  # fmt: skip
            try:
                candidate = _solve_from(guess, commands, vehicle)
            except SteadyStateError:
                continue
            known = any(_same(candidate, other) for other in found)
            if not known and _stable(candidate, commands, vehicle):
                found.append(candidate)
    return Equilibria(reached, tuple(found[1:]))


def _same(first: SteadyState, second: SteadyState) -> bool:
    scale = 1e-6 * (1.0 + abs(first.vx) + abs(first.yaw_rate))
    return (abs(first.vx - second.vx) < scale and abs(first.vy - second.vy) < scale
            and abs(first.yaw_rate - second.yaw_rate) < scale)  # fmt: skip


class _SteadyProblem:
    """The steady residual of one model and pair of commands, over its unknowns.

    The unknowns are the free velocities, then the wheel speeds if the powertrain has them;
    the constrained velocities come from the model, the others from ``template``.
    """

    def __init__(self, template: State, commands: tuple[float, float], model: VehicleModel):
        self.template, self.commands, self.model = template, commands, model
        self.free = list(model.free_velocities)
        self.wheels = model.powertrain.state_size > 0

    def unknowns(self, state: State) -> npt.NDArray[np.float64]:
        """The unknowns of ``state``."""
        velocity = (state.vx, state.vy, state.yaw_rate)
        values = [velocity[index] for index in self.free]
        if self.wheels:
            values += [state.omega_left, state.omega_right]
        return np.array(values)

    def state_of(self, unknowns: npt.NDArray[np.float64]) -> tuple[Vector3, tuple[float, float]]:
        """(velocity, wheel speeds) of ``unknowns``."""
        template = self.template
        full = [template.vx, template.vy, template.yaw_rate]
        for index, value in zip(self.free, unknowns, strict=False):
            full[index] = float(value)
        omegas = (float(unknowns[-2]), float(unknowns[-1])) if self.wheels else self.commands
        return self.model.constrained(full[0], full[1], full[2]), omegas

    def residual(self, unknowns: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The free accelerations (and wheel accelerations) at ``unknowns``."""
        velocity, omegas = self.state_of(unknowns)
        model = self.model
        rates, wheel_rates, _sides = model.driven_rates(velocity, omegas, self.commands)
        values = [rates[index] for index in self.free]
        return np.array([*values, *wheel_rates] if self.wheels else values)


def _solve_from(guess: State, commands: tuple[float, float], model: VehicleModel) -> SteadyState:
    # scipy.optimize takes longer to import than the node takes to start: only when solving.
    from scipy.optimize import root  # noqa: PLC0415

    problem = _SteadyProblem(guess, commands, model)
    solution = root(problem.residual, problem.unknowns(guess), method="hybr",
                    options={"xtol": 1e-13})  # fmt: skip
    final = np.abs(problem.residual(solution.x)).max()
    params = model.parameters
    if not final < _RESIDUAL_TOLERANCE * max(1.0, params.gravity * params.friction_stiffness):
        message = (
            f"no steady state found for omega_left = {commands[0]!r} rad/s, omega_right = "
            f"{commands[1]!r} rad/s (residual {final:.3g}): {solution.message}"
        )
        raise SteadyStateError(message)
    velocity, omegas = problem.state_of(solution.x)
    return _describe(velocity, omegas, params)


def _stable(steady: SteadyState, commands: tuple[float, float], model: VehicleModel) -> bool:
    """All eigenvalues of the exact dynamics' Jacobian (central differences) decay."""
    state = State(vx=steady.vx, vy=steady.vy, yaw_rate=steady.yaw_rate,
                  omega_left=steady.omega_left, omega_right=steady.omega_right)  # fmt: skip
    problem = _SteadyProblem(state, commands, model)
    point = problem.unknowns(state)
    step = 1e-7 * (1.0 + np.abs(point))
    columns = [
        (problem.residual(point + step[i] * unit) - problem.residual(point - step[i] * unit))
        / (2 * step[i])
        for i, unit in enumerate(np.eye(len(point)))
    ]
    eigenvalues = np.linalg.eigvals(np.array(columns).T)
    return bool(np.all(eigenvalues.real < 0.0))


def _describe(
    velocity: Vector3, wheel_speeds: tuple[float, float], params: ModelParameters
) -> SteadyState:
    """The steady state's slips, ICRs, radius and track multiplier at its wheel speeds."""
    vx, vy, yaw_rate = velocity
    omega_left, omega_right = wheel_speeds
    seen = observe(vx, vy, yaw_rate, omega_left, omega_right, params)
    speed = math.hypot(vx, vy)
    if abs(yaw_rate) <= 1e-12:
        turn_radius, multiplier = math.inf, math.nan
    else:
        turn_radius = speed / yaw_rate
        kinematic = params.wheel_radius * (omega_right - omega_left) / params.track_width
        multiplier = kinematic / yaw_rate
    return SteadyState(
        *seen.values(), vx=vx, vy=vy, yaw_rate=yaw_rate, turn_radius=turn_radius,
        effective_track_multiplier=multiplier, omega_left=omega_left, omega_right=omega_right,
    )  # fmt: skip


@dataclass(frozen=True)
class SteadyStates:
    """Steady motions of many operating points: one entry per pair of wheel speeds.

    ``converged`` is false where no steady state was found (its velocities are NaN).
    """

    omega_left: FloatArray
    omega_right: FloatArray
    vx: FloatArray
    vy: FloatArray
    yaw_rate: FloatArray
    converged: BoolArray
    parameters: ModelParameters

    def __len__(self) -> int:
        return len(self.vx)

    def point(self, index: int) -> SteadyState:
        """The :class:`SteadyState` of one operating point, with its slips and multiplier."""
        if not self.converged[index]:
            left, right = float(self.omega_left[index]), float(self.omega_right[index])
            message = (f"no steady state found for omega_left = {left!r} rad/s, "
                       f"omega_right = {right!r} rad/s")  # fmt: skip
            raise SteadyStateError(message)
        velocity = (float(self.vx[index]), float(self.vy[index]), float(self.yaw_rate[index]))
        wheels = (float(self.omega_left[index]), float(self.omega_right[index]))
        return _describe(velocity, wheels, self.parameters)


def solve_steady_states(
    omega_left: npt.ArrayLike,
    omega_right: npt.ArrayLike,
    model: VehicleModel | None = None,
    *,
    start: FloatArray | None = None,
) -> SteadyStates:
    """The steady motion at each pair of wheel speeds, all at once.

    The wheel speeds are held (the steady state of the velocities at given wheel speeds: the
    ideal powertrain's, or measured wheels').  As :func:`solve_steady_state`, the motion
    returned is the one reached from rest where several exist: every point is integrated
    from rest (the integrator's ROS2 method, vectorised) until it settles or for
    :data:`SETTLE_FROM_REST` s, then Newton's method with the exact Jacobian and a
    backtracking line search finishes.  A point where Newton fails there is still on its way
    (a slow passage by a vanished equilibrium can take seconds): it is integrated on, up to
    :data:`SETTLE_AT_MOST` s, and solved again; what still fails restarts from the kinematic
    guess.
    ``start``: (N, 3) velocities to start Newton from instead (a continuation in the
    parameters; it keeps the branch of ``start``).
    """
    vehicle = model if model is not None else vehicle_model()
    params = vehicle.parameters
    omegas = np.column_stack(np.broadcast_arrays(np.asarray(omega_left, dtype=float),
                                                 np.asarray(omega_right, dtype=float)))  # fmt: skip
    field = VelocityField(vehicle)
    if start is None:
        velocity = _settle(field, omegas, np.zeros((len(omegas), 3)), SETTLE_FROM_REST)
    else:
        velocity = np.array(start, dtype=float)
    velocity, converged = _newton(field, velocity, omegas)
    if start is None and not converged.all():  # still on its way (a slow passage): go on
        late = np.flatnonzero(~converged)
        settled = _settle(field, omegas[late], velocity[late], SETTLE_AT_MOST - SETTLE_FROM_REST)
        velocity[late], converged[late] = _newton(field, settled, omegas[late])
    if not converged.all():
        retry = np.flatnonzero(~converged)
        guess = np.zeros((len(retry), 3))
        guess[:, 0], guess[:, 2] = kinematic_guess(omegas[retry, 0], omegas[retry, 1], params)
        velocity[retry], converged[retry] = _newton(field, guess, omegas[retry])
    velocity = field.constrain(velocity)
    velocity[~converged] = np.nan
    return SteadyStates(omegas[:, 0].copy(), omegas[:, 1].copy(), velocity[:, 0], velocity[:, 1],
                        velocity[:, 2], converged, params)  # fmt: skip


def _settle(
    field: VelocityField, omegas: FloatArray, start: FloatArray, duration: float
) -> FloatArray:
    """Velocities after integrating from ``start`` until each point settles (or ``duration``)."""
    count = len(omegas)
    velocity = start.copy()
    proposal = np.full(count, _SETTLE_CHUNK)
    moving = np.arange(count)
    tolerance = _SETTLE_TOLERANCE * field.model.parameters.substep_tolerance
    for _chunk in range(round(duration / _SETTLE_CHUNK)):
        if not len(moving):
            break
        step = advance(field, velocity[moving], omegas[moving], _SETTLE_CHUNK, proposal[moving],
                       tolerance=tolerance)  # fmt: skip
        velocity[moving], proposal[moving] = step.velocity, step.proposal
        rates, _ = field.evaluate(velocity[moving], omegas[moving])
        sliding = np.abs(rates[:, :2]).max(axis=1)
        contact_rate = np.maximum(sliding, field.lever * np.abs(rates[:, 2]))
        moving = moving[~(contact_rate < _SETTLED_RATE)]
    return velocity


def _newton(
    field: VelocityField, start: FloatArray, omegas: FloatArray
) -> tuple[FloatArray, BoolArray]:
    """Newton's method on the free accelerations, each point with its own line search."""
    params = field.model.parameters
    scale = max(1.0, params.gravity * params.friction_stiffness)
    # Stop near 1e-13 of the velocity (well below the 1e-9 asked); accept as the scalar solver.
    accept_below, stop_below = _RESIDUAL_TOLERANCE * scale, 1e-12 * scale
    velocity = start.copy()
    residual, _ = field.free_residual(velocity, omegas, jacobian=False)
    norm = np.abs(residual).max(axis=1)
    norm[~np.isfinite(norm)] = np.inf
    working = np.flatnonzero(norm > stop_below)
    slow = np.zeros(len(velocity), dtype=int)  # iterations that did not halve the residual
    for _ in range(_NEWTON_ITERATIONS):
        if not len(working):
            break
        residual, matrix = field.free_residual(velocity[working], omegas[working], jacobian=True)
        assert matrix is not None  # asked for
        step = _solve(matrix, residual)
        before = norm[working].copy()
        improved = _line_search(field, velocity, omegas, norm, working, step)
        slow[working] += norm[working] > 0.5 * before
        # Far from a root (a slow passage, no root near): the caller continues or restarts.
        working = working[improved & (norm[working] > stop_below) & (slow[working] < _SLOW_LIMIT)]
    converged = norm < accept_below
    return velocity, converged


def _solve(matrix: FloatArray, residual: FloatArray) -> FloatArray:
    """Newton steps J^-1 f for a stack of small systems (least squares where J is singular)."""
    try:
        steps = np.asarray(np.linalg.solve(matrix, residual[..., None])[..., 0], dtype=float)
    except np.linalg.LinAlgError:
        steps = np.asarray(np.einsum("nij,nj->ni", np.linalg.pinv(matrix), residual), dtype=float)
    return steps


def _line_search(
    field: VelocityField,
    velocity: FloatArray,
    omegas: FloatArray,
    norm: FloatArray,
    working: npt.NDArray[np.intp],
    step: FloatArray,
) -> BoolArray:
    """Take the longest of steps 1, 1/2, 1/4, ... that lowers each point's residual.

    Updates ``velocity`` and ``norm`` in place; returns which points of ``working`` moved.
    """
    free = field.free
    factor = np.ones(len(working))
    pending = np.arange(len(working))
    moved = np.zeros(len(working), dtype=bool)
    for _ in range(12):  # beyond a 1/4096 step this point is not converging: give up on it
        points = working[pending]
        trial = velocity[points].copy()
        trial[:, free] -= factor[pending, None] * step[pending]
        residual, _ = field.free_residual(trial, omegas[points], jacobian=False)
        trial_norm = np.abs(residual).max(axis=1)
        better = np.isfinite(trial_norm) & (trial_norm < norm[points])
        velocity[points[better]] = trial[better]
        norm[points[better]] = trial_norm[better]
        moved[pending[better]] = True
        pending = pending[~better]
        if not len(pending):
            break
        factor[pending] *= 0.5
    return moved
