"""Batch simulation of a wheel-speed command profile: the integrator, tick by tick, into arrays."""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from skidsteer_sim.dynamics import wheel_forces
from skidsteer_sim.integrator import Integrator, State
from skidsteer_sim.observables import observe
from skidsteer_sim.parameters import ModelParameters

FloatArray = npt.NDArray[np.float64]

RAD_PER_S_PER_RPM = 2.0 * math.pi / 60.0


def rpm(revolutions_per_minute: float) -> float:
    """Angular speed in rad/s of a wheel speed given in rpm."""
    return revolutions_per_minute * RAD_PER_S_PER_RPM


@dataclass(frozen=True, slots=True)
class Segment:
    """``duration`` seconds of wheel speeds (rad/s, + forward).

    With ``ramp`` the speeds go linearly from the end of the previous segment (or the
    profile's ``initial`` speeds) to ``omega_left`` / ``omega_right``; else they are held.
    """

    duration: float
    omega_left: float
    omega_right: float
    ramp: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            message = f"segment duration = {self.duration!r} s is invalid: allowed is > 0"
            raise ValueError(message)
        for name in ("omega_left", "omega_right"):
            if not math.isfinite(getattr(self, name)):
                message = (
                    f"segment {name} = {getattr(self, name)!r} rad/s is invalid: must be finite"
                )
                raise ValueError(message)


@dataclass(frozen=True, slots=True)
class CommandProfile:
    """Wheel speeds as a function of time: consecutive segments; after the last, held."""

    segments: tuple[Segment, ...]
    initial: tuple[float, float] = (0.0, 0.0)
    _ends: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.segments:
            raise ValueError("a command profile needs at least one segment")
        ends = tuple(itertools.accumulate(segment.duration for segment in self.segments))
        object.__setattr__(self, "_ends", ends)

    @classmethod
    def constant(cls, duration: float, omega_left: float, omega_right: float) -> CommandProfile:
        """One segment of constant wheel speeds (the paper's section 4 runs)."""
        return cls((Segment(duration, omega_left, omega_right),))

    @property
    def duration(self) -> float:
        """Total duration of the segments, s."""
        return self._ends[-1]

    def wheel_speeds_at(self, time: float) -> tuple[float, float]:
        """(omega_left, omega_right) at ``time`` (segments are half-open [start, end))."""
        index = bisect.bisect_right(self._ends, time)
        if index >= len(self.segments):
            last = self.segments[-1]
            return last.omega_left, last.omega_right
        segment = self.segments[index]
        if not segment.ramp:
            return segment.omega_left, segment.omega_right
        start_left, start_right = self._end_speeds(index - 1)
        start_time = self._ends[index] - segment.duration
        fraction = (time - start_time) / segment.duration
        return (
            start_left + fraction * (segment.omega_left - start_left),
            start_right + fraction * (segment.omega_right - start_right),
        )

    def _end_speeds(self, index: int) -> tuple[float, float]:
        if index < 0:
            return self.initial
        segment = self.segments[index]
        return segment.omega_left, segment.omega_right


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
    params: ModelParameters | None = None,
    *,
    tick: float = 0.01,
    initial_state: State | None = None,
    integrator: Integrator | None = None,
) -> Trajectory:
    """Run ``profile`` as the node does: wheel speeds sampled at each tick and held over it.

    Bit-identical to the node's run of the same scenario at ``update_rate = 1/tick``.
    """
    if not (math.isfinite(tick) and tick > 0.0):
        raise ValueError(f"tick = {tick!r} s is invalid: allowed is > 0")
    model = params if params is not None else ModelParameters()
    stepper = integrator if integrator is not None else Integrator()
    state = initial_state if initial_state is not None else State()
    ticks = max(1, round(profile.duration / tick))
    rows: list[Sequence[float]] = []
    substeps: list[int] = []
    tick_ns = round(tick * 1e9)  # times as the node computes them, from integer nanoseconds
    for index in range(ticks + 1):
        time = index * tick_ns / 1e9
        wheel_speeds = profile.wheel_speeds_at(time)
        rows.append(_sample(time, state, wheel_speeds, model))
        if index < ticks:
            state, stats = stepper.step(state, wheel_speeds, tick, model)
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
    time: float, state: State, wheel_speeds: tuple[float, float], params: ModelParameters
) -> tuple[float, ...]:
    omega_left, omega_right = wheel_speeds
    seen = observe(state.vx, state.vy, state.yaw_rate, omega_left, omega_right, params)
    forces = wheel_forces(state.vx, state.vy, state.yaw_rate, omega_left, omega_right, params)
    return (time, *state, omega_left, omega_right, *seen, *forces.longitudinal, *forces.lateral)
