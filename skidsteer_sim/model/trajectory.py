"""Batch simulation of a command profile: the integrator, tick by tick, into arrays."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.commands import CommandProfile
from skidsteer_sim.model.integrator import Integrator, State
from skidsteer_sim.model.observables import observe
from skidsteer_sim.model.vehicle import VehicleModel, vehicle_model

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    """Sampled run, one row per tick (the state at the tick, the command held over it).

    Poses are global (x, y, yaw); velocities body-frame; ICR y-coordinates in the body
    frame with x = skid; forces per wheel 1-4 (columns), N.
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
    :func:`~skidsteer_sim.model.vehicle.vehicle_model`).  Bit-identical to the node's run of
    the same scenario at ``update_rate = 1/tick``.
    """
    if not (math.isfinite(tick) and tick > 0.0):
        raise ValueError(f"tick = {tick!r} s is invalid: allowed is > 0")
    vehicle = model if model is not None else vehicle_model()
    stepper = integrator if integrator is not None else Integrator()
    state = initial_state if initial_state is not None else State()
    ticks = max(1, round(profile.duration / tick))
    rows: list[Sequence[float]] = []
    substeps: list[int] = []
    tick_ns = round(tick * 1e9)  # times as the node computes them, from integer nanoseconds
    for index in range(ticks + 1):
        time = index * tick_ns / 1e9
        wheel_speeds = profile.wheel_speeds_at(time)
        rows.append(_sample(time, state, wheel_speeds, vehicle))
        if index < ticks:
            state, stats = stepper.step(state, wheel_speeds, tick, vehicle)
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
        substeps=np.array(substeps, dtype=np.int64),
    )


def _sample(
    time: float, state: State, wheel_speeds: tuple[float, float], model: VehicleModel
) -> tuple[float, ...]:
    omega_left, omega_right = wheel_speeds
    seen = observe(state.vx, state.vy, state.yaw_rate, omega_left, omega_right, model.parameters)
    forces = model.wheel_forces(state.vx, state.vy, state.yaw_rate, omega_left, omega_right)
    return (
        time, *state, omega_left, omega_right, *seen.values(), *forces.longitudinal,
        *forces.lateral,
    )  # fmt: skip
