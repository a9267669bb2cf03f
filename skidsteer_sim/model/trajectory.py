"""Batch simulation of a command profile: the integrator, tick by tick, into arrays."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.commands import CommandProfile
from skidsteer_sim.model.integrator import Integrator
from skidsteer_sim.model.observables import observe
from skidsteer_sim.model.powertrain import CommandDelay
from skidsteer_sim.model.state import State
from skidsteer_sim.model.vehicle import VehicleModel, vehicle_model

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    """Sampled run, one row per tick (the state at the tick, the command held over it).

    Poses are global (x, y, yaw); velocities body-frame; ``omega_*`` the wheel speeds in
    force (with the ideal powertrain, the commands), ``command_*`` the commands as given;
    ICR y-coordinates in the body frame with x = skid; forces per wheel 1-4 (columns), N.
    """

    time: FloatArray
    x: FloatArray
    y: FloatArray
    yaw: FloatArray
    vx: FloatArray
    vy: FloatArray
    yaw_rate: FloatArray
    omega_left: FloatArray
    omega_right: FloatArray
    slip_left: FloatArray
    slip_right: FloatArray
    skid: FloatArray
    icr_left_y: FloatArray
    icr_right_y: FloatArray
    icr_body_y: FloatArray
    longitudinal_force: FloatArray
    lateral_force: FloatArray
    command_left: FloatArray
    command_right: FloatArray
    substeps: npt.NDArray[np.int64]

    def final_state(self) -> State:
        """The state at the last sample."""
        return State(
            float(self.x[-1]),
            float(self.y[-1]),
            float(self.yaw[-1]),
            float(self.vx[-1]),
            float(self.vy[-1]),
            float(self.yaw_rate[-1]),
            float(self.omega_left[-1]),
            float(self.omega_right[-1]),
        )


def simulate(
    profile: CommandProfile,
    model: VehicleModel | None = None,
    *,
    tick: float = 0.01,
    initial_state: State | None = None,
    integrator: Integrator | None = None,
) -> Trajectory:
    """Run ``profile`` as the node does: wheel speeds sampled at each tick and held over it.

    ``model`` is the vehicle model to integrate (default: the paper's robot, built by
    :func:`~skidsteer_sim.model.vehicle.vehicle_model`); the commands reach it after its
    ``command_dead_time``.  Bit-identical to the node's run of the same scenario at
    ``update_rate = 1/tick``.
    """
    if not (math.isfinite(tick) and tick > 0.0):
        raise ValueError(f"tick = {tick!r} s is invalid: allowed is > 0")
    vehicle = model if model is not None else vehicle_model()
    stepper = integrator if integrator is not None else Integrator()
    state = initial_state if initial_state is not None else State()
    ticks = max(1, round(profile.duration / tick))
    rows: list[Sequence[float]] = []
    substeps: list[int] = []
    delay = CommandDelay(vehicle.parameters.command_dead_time)
    tick_ns = round(tick * 1e9)  # times as the node computes them, from integer nanoseconds
    for index in range(ticks + 1):
        time = index * tick_ns / 1e9
        given = profile.wheel_speeds_at(time)
        commands = delay(given, tick)
        rows.append(_sample(time, state, commands, vehicle) + given)
        if index < ticks:
            state, stats = stepper.step(state, commands, tick, vehicle)
            substeps.append(stats.substeps)
    substeps.append(0)
    table = np.array(rows, dtype=float)
    names = (
        "time", "x", "y", "yaw", "vx", "vy", "yaw_rate", "omega_left", "omega_right",
        "slip_left", "slip_right", "skid", "icr_left_y", "icr_right_y", "icr_body_y",
    )  # fmt: skip
    return Trajectory(
        **{name: table[:, column] for column, name in enumerate(names)},
        longitudinal_force=table[:, 15:19],
        lateral_force=table[:, 19:23],
        command_left=table[:, 23],
        command_right=table[:, 24],
        substeps=np.array(substeps, dtype=np.int64),
    )


def _sample(
    time: float, state: State, commands: tuple[float, float], model: VehicleModel
) -> tuple[float, ...]:
    omega_left, omega_right = model.powertrain.wheel_speeds(state, commands)
    seen = observe(state.vx, state.vy, state.yaw_rate, omega_left, omega_right, model.parameters)
    forces = model.wheel_forces(state.vx, state.vy, state.yaw_rate, omega_left, omega_right)
    return (
        time, *state[:6], omega_left, omega_right, *seen.values(), *forces.longitudinal,
        *forces.lateral,
    )  # fmt: skip
