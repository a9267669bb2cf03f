"""The velocity block of a vehicle model over many states at once (arrays in, arrays out).

The steady-state solver needs the dynamics at hundreds of operating points at once.
:class:`VelocityField` evaluates d(vx, vy, yaw_rate)/dt and its Jacobian for N states, and
:func:`advance` integrates N states over an interval with the integrator's own tick (each
state with its own substep lengths), by compiled loops over the same functions the node's
integrator calls.  Wheel speeds are inputs here (the ideal powertrain, or measured wheels).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.compiled import compiled
from skidsteer_sim.model.integrator import tick
from skidsteer_sim.model.powertrain import IdealKernel
from skidsteer_sim.model.vehicle import (
    VehicleKernel,
    VehicleModel,
    constrained,
    exact_velocity_jacobian,
    resultant,
    velocity_derivative,
)

FloatArray = npt.NDArray[np.float64]


@compiled
def rates_of(vehicle: VehicleKernel, velocity: FloatArray, omegas: FloatArray) -> FloatArray:
    """(N, 3) accelerations of (N, 3) velocities at (N, 2) wheel speeds."""
    out = np.empty((len(velocity), 3))
    for row in range(len(velocity)):
        rates = velocity_derivative(vehicle, (velocity[row, 0], velocity[row, 1],
                                              velocity[row, 2]),
                                    (omegas[row, 0], omegas[row, 1]))  # fmt: skip
        out[row, 0], out[row, 1], out[row, 2] = rates
    return out


@compiled
def jacobians_of(
    vehicle: VehicleKernel, velocity: FloatArray, omegas: FloatArray, floor_falling: bool
) -> FloatArray:
    """(N, 3, 3) Jacobians of the accelerations (exact unless ``floor_falling``)."""
    out = np.empty((len(velocity), 3, 3))
    for row in range(len(velocity)):
        matrix = exact_velocity_jacobian(
            vehicle, (velocity[row, 0], velocity[row, 1], velocity[row, 2]),
            (omegas[row, 0], omegas[row, 1]), floor_falling)  # fmt: skip
        for i in range(3):
            out[row, i, 0], out[row, i, 1], out[row, i, 2] = matrix[i]
    return out


@compiled
def constrained_of(vehicle: VehicleKernel, velocity: FloatArray) -> FloatArray:
    """(N, 3) velocities with the model's constraint imposed."""
    out = np.empty((len(velocity), 3))
    for row in range(len(velocity)):
        held = constrained(vehicle.body, velocity[row, 0], velocity[row, 1], velocity[row, 2])
        out[row, 0], out[row, 1], out[row, 2] = held
    return out


@compiled
def tractions_of(vehicle: VehicleKernel, velocity: FloatArray, omegas: FloatArray) -> FloatArray:
    """(N, 2) traction of each side's contacts (tyre forces only: the drive's load)."""
    out = np.empty((len(velocity), 2))
    for row in range(len(velocity)):
        held = constrained(vehicle.body, velocity[row, 0], velocity[row, 1], velocity[row, 2])
        forces = resultant(vehicle.contacts, vehicle.law, held, (omegas[row, 0], omegas[row, 1]))
        out[row, 0], out[row, 1] = forces[3], forces[4]
    return out


@compiled
def advance_of(
    vehicle: VehicleKernel, velocity: FloatArray, omegas: FloatArray, duration: float,
    proposal: FloatArray,
) -> tuple[FloatArray, FloatArray]:  # fmt: skip
    """Each state ``duration`` s later (the integrator's tick), and its next proposal."""
    out, proposed, none = np.empty_like(velocity), np.empty(len(velocity)), np.empty(0)
    for row in range(len(velocity)):
        state = (0.0, 0.0, 0.0, velocity[row, 0], velocity[row, 1], velocity[row, 2],
                 omegas[row, 0], omegas[row, 1])  # fmt: skip
        new, _accepted, _rejected, proposed[row], _turns = tick(
            vehicle, state, (omegas[row, 0], omegas[row, 1]), duration, proposal[row], none)
        out[row, 0], out[row, 1], out[row, 2] = new[3], new[4], new[5]
    return out, proposed


class VelocityField:
    """d(vx, vy, yaw_rate)/dt of ``model`` and its Jacobian, for (N, 3) velocities.

    ``omegas`` are (N, 2) wheel speeds (left, right), held as inputs.
    """

    def __init__(self, model: VehicleModel) -> None:
        self.model = model
        self.kernel = model.kernel._replace(drive=IdealKernel())  # the wheels are inputs
        self.free = list(model.free_velocities)
        self.lever = model.parameters.contact_lever

    def evaluate(
        self,
        velocity: FloatArray,
        omegas: FloatArray,
        *,
        jacobian: bool = False,
        floor_falling: bool = True,
    ) -> tuple[FloatArray, FloatArray | None]:
        """(N, 3) accelerations and, if asked, the (N, 3, 3) Jacobian.

        ``floor_falling``: the integrator's Jacobian (falling friction slope floored at 0);
        false gives the exact one, for Newton's method.
        """
        velocity, omegas = _rows(velocity, 3), _rows(omegas, 2)
        rates = rates_of(self.kernel, velocity, omegas)
        if not jacobian:
            return rates, None
        return rates, jacobians_of(self.kernel, velocity, omegas, floor_falling)

    def free_residual(
        self, velocity: FloatArray, omegas: FloatArray, *, jacobian: bool
    ) -> tuple[FloatArray, FloatArray | None]:
        """The free accelerations (N, n) and their exact Jacobian over the free velocities."""
        derivative, matrix = self.evaluate(velocity, omegas, jacobian=jacobian,
                                           floor_falling=False)  # fmt: skip
        free = self.free
        residual = derivative[:, free]
        if matrix is None:
            return residual, None
        return residual, matrix[:, free][:, :, free]

    def constrain(self, velocity: FloatArray) -> FloatArray:
        """(N, 3) velocities with the model's constraint imposed."""
        return constrained_of(self.kernel, _rows(velocity, 3))

    def side_traction(self, velocity: FloatArray, omegas: FloatArray) -> FloatArray:
        """(N, 2) traction of each side's contacts (tyre forces only: the drive's load)."""
        return tractions_of(self.kernel, _rows(velocity, 3), _rows(omegas, 2))


def _rows(values: npt.ArrayLike, width: int) -> FloatArray:
    """A C-contiguous (N, width) float array."""
    return np.ascontiguousarray(np.asarray(values, dtype=float).reshape(-1, width))


@dataclass
class Advance:
    """N states after an interval, and the substep length each proposes for the next one."""

    velocity: FloatArray
    proposal: FloatArray


def advance(
    field: VelocityField,
    velocity: FloatArray,
    omegas: FloatArray,
    duration: float,
    proposal: FloatArray | None = None,
    *,
    tolerance: float | None = None,
) -> Advance:
    """Each of N states ``duration`` s later at its constant wheel speeds.

    Every substep is kept within ``tolerance`` (default ``substep_tolerance``: the
    integrator's rule), each state with its own substep lengths; a state that turns
    non-finite stays so (the caller sees it).
    """
    kernel = field.kernel if tolerance is None else field.kernel._replace(tolerance=tolerance)
    lengths = np.full(len(velocity), math.nan) if proposal is None else _rows(proposal, 1)[:, 0]
    moved, proposed = advance_of(kernel, _rows(velocity, 3), _rows(omegas, 2), duration,
                                 np.ascontiguousarray(lengths))  # fmt: skip
    return Advance(moved, proposed)
