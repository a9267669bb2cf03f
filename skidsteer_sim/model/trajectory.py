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
from skidsteer_sim.model.state import State, TickStats
from skidsteer_sim.model.vehicle import VehicleModel, vehicle_model

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Trajectory:
    """Sampled run, one row per tick (the state at the tick, the command held over it).

    Poses are global (x, y, yaw); velocities body-frame; ``omega_*`` the wheel speeds in
    force (with the ideal powertrain, the commands), ``command_*`` the commands as given;
    ICR y-coordinates in the body frame with x = skid; forces per wheel 1..2n (columns), N;
    the wheel angles integrated over the substeps, as the node's encoders have them.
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
    angle_left: FloatArray  # the wheels' angles, rad: what the node's encoders count
    angle_right: FloatArray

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
    angles = [(0.0, 0.0)]
    for index in range(ticks + 1):
        time = index * tick_ns / 1e9
        given = profile.wheel_speeds_at(time)
        commands = delay(given, tick)
        rows.append(_sample(time, state, commands, vehicle) + given)
        if index < ticks:
            state, stats = stepper.step(state, commands, tick, vehicle)
            substeps.append(stats.substeps)
            angles.append(_turned(angles[-1], stats, commands, tick, vehicle))
    substeps.append(0)
    return _trajectory(rows, substeps, vehicle.parameters.wheel_count, angles)


def _turned(
    angles: tuple[float, float],
    stats: TickStats,
    commands: tuple[float, float],
    duration: float,
    vehicle: VehicleModel,
) -> tuple[float, float]:
    """The wheel angles after a tick, as the node's simulator adds them up."""
    if vehicle.powertrain.state_size:  # integrated with the tick's substeps
        return angles[0] + stats.wheel_turns[0], angles[1] + stats.wheel_turns[1]
    return angles[0] + commands[0] * duration, angles[1] + commands[1] * duration


def simulate_batch(
    profile: CommandProfile,
    model: VehicleModel | None = None,
    *,
    output_interval: float | None = None,
    tick: float = 0.01,
    initial_state: State | None = None,
    integrator: Integrator | None = None,
) -> Trajectory:
    """Run ``profile`` for its end state, with outputs only every ``output_interval`` s.

    The commands are those the node would see (sampled at each ``tick``), but while they
    stay constant the integrator is not stopped at every tick: one step spans the whole
    stretch up to the next output or command change, and its substeps grow as far as
    ``substep_tolerance`` allows (seconds, once the motion is settled).  Same method, same
    accuracy control: where outputs coincide, the states agree with :func:`simulate` to the
    tolerance.  Ramps are followed tick by tick, as the node does.  ``output_interval`` is
    rounded to whole ticks; None gives the initial and the final state only.  With a
    ``command_dead_time`` every tick is a step (the delay is counted in ticks).
    """
    if not (math.isfinite(tick) and tick > 0.0):
        raise ValueError(f"tick = {tick!r} s is invalid: allowed is > 0")
    if output_interval is not None and not (
        math.isfinite(output_interval) and output_interval > 0.0
    ):
        raise ValueError(f"output_interval = {output_interval!r} s is invalid: allowed is > 0")
    vehicle = model if model is not None else vehicle_model()
    if vehicle.parameters.command_dead_time:
        full = simulate(profile, vehicle, tick=tick, initial_state=initial_state,
                        integrator=integrator)  # fmt: skip
        return full if output_interval is None else _every(full, output_interval, tick)
    stepper = integrator if integrator is not None else Integrator()
    state = initial_state if initial_state is not None else State()
    ticks = max(1, round(profile.duration / tick))
    tick_ns = round(tick * 1e9)
    every = ticks if output_interval is None else max(1, round(output_interval / tick))
    first = profile.wheel_speeds_at(0.0)
    rows = [_sample(0.0, state, first, vehicle) + first]
    substeps: list[int] = []
    angles = [(0.0, 0.0)]
    turned = (0.0, 0.0)
    done, work = 0, 0
    while done < ticks:
        time = done * tick_ns / 1e9
        commands = profile.wheel_speeds_at(time)
        change = profile.held_until(time)
        next_output = min(ticks, (done // every + 1) * every)
        if change is None:  # a ramp: tick by tick, as the node samples it
            end = done + 1
        else:
            end = min(next_output, _first_tick_at(change, tick_ns, done))
        duration = (end - done) * tick_ns / 1e9
        state, stats = stepper.step(state, commands, duration, vehicle)
        turned = _turned(turned, stats, commands, duration, vehicle)
        work += stats.substeps
        done = end
        if done == next_output:
            now = done * tick_ns / 1e9
            given = profile.wheel_speeds_at(now)
            rows.append(_sample(now, state, given, vehicle) + given)
            substeps.append(work)
            angles.append(turned)
            work = 0
    substeps.append(0)
    return _trajectory(rows, substeps, vehicle.parameters.wheel_count, angles)


def _first_tick_at(time: float, tick_ns: int, after: int) -> int:
    """The first tick index whose time (as the node computes it) is at or past ``time``."""
    if math.isinf(time):
        return 2**62
    index = max(after + 1, math.ceil(time * 1e9 / tick_ns))
    while index - 1 > after and (index - 1) * tick_ns / 1e9 >= time:
        index -= 1
    while index * tick_ns / 1e9 < time:
        index += 1
    return index


def _every(run: Trajectory, output_interval: float, tick: float) -> Trajectory:
    """The rows of ``run`` every ``output_interval`` (whole ticks), and its last one."""
    step = max(1, round(output_interval / tick))
    rows = sorted({*range(0, len(run.time), step), len(run.time) - 1})
    return Trajectory(**{
        name: value[rows] for name, value in vars(run).items() if name != "substeps"
    }, substeps=np.add.reduceat(run.substeps, rows))  # fmt: skip


def _trajectory(
    rows: Sequence[Sequence[float]],
    substeps: list[int],
    wheels: int,
    angles: Sequence[tuple[float, float]],
) -> Trajectory:
    """A Trajectory of sampled rows (see :func:`_sample`), the substeps after each, the angles."""
    table = np.array(rows, dtype=float)
    names = (
        "time", "x", "y", "yaw", "vx", "vy", "yaw_rate", "omega_left", "omega_right",
        "slip_left", "slip_right", "skid", "icr_left_y", "icr_right_y", "icr_body_y",
    )  # fmt: skip
    first = len(names)  # the longitudinal forces follow the named columns, then the lateral
    forces = first + 2 * wheels
    return Trajectory(
        **{name: table[:, column] for column, name in enumerate(names)},
        longitudinal_force=table[:, first : first + wheels],
        lateral_force=table[:, first + wheels : forces],
        command_left=table[:, forces],
        command_right=table[:, forces + 1],
        substeps=np.array(substeps, dtype=np.int64),
        angle_left=np.array([angle[0] for angle in angles], dtype=float),
        angle_right=np.array([angle[1] for angle in angles], dtype=float),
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
