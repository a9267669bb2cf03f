"""A recorded input sequence played through the node's tick: the calibration's forward model.

:func:`replay` runs :func:`~skidsteer_sim.model.integrator.tick` once per interval between two
samples, exactly as the node runs one tick per period: the same compiled function, tolerance
and substep rule.  Its inputs are either the commands, held over each interval (the vehicle's
own powertrain turns the wheels), or the measured wheel speeds (:func:`replay_wheels`: the
wheels are states on a given course over each interval: a line from one speed to another, a
held speed where the two are equal, or an exponential approach).  ``*_frozen`` replay with
the substep lengths of an earlier replay and no error control, so that their result is a
smooth function of the parameters: the finite differences of a fit take them (internal
numerical differentiation, Bock 1981), and at the parameters of the earlier replay they
give its states bit for bit.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.compiled import compiled
from skidsteer_sim.model.integrator import StateTuple, substep, tick
from skidsteer_sim.model.powertrain import MeasuredKernel
from skidsteer_sim.model.vehicle import VehicleKernel

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@compiled
def _state_of(row: FloatArray) -> StateTuple:
    return row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7]


@compiled
def _ticked(
    vehicle: Any, state: StateTuple, commands: tuple[float, float], duration: float,
    proposal: float, lengths: FloatArray, used: int,
) -> tuple[StateTuple, float, FloatArray, int]:  # fmt: skip
    """One tick, its accepted substep lengths appended to ``lengths`` (grown if need be)."""
    new, accepted, _rejected, proposed, _turns = tick(vehicle, state, commands, duration,
                                                      proposal, lengths[used:])  # fmt: skip
    if used + accepted > len(lengths):  # no room for them all: again, with room
        grown = np.empty(2 * (used + accepted))
        grown[:used] = lengths[:used]
        lengths = grown
        new, accepted, _rejected, proposed, _turns = tick(vehicle, state, commands, duration,
                                                          proposal, lengths[used:])  # fmt: skip
    return new, proposed, lengths, used + accepted


@compiled
def course(begin: float, end: float, curve: float, duration: float) -> tuple[float, float, float]:
    """(target, gain, rate) of a wheel going from ``begin`` to ``end`` over ``duration``.

    ``curve`` 0: a line; else the exponential omega(t) = c + (begin - c) exp(-curve t / T).
    """
    if curve == 0.0:
        return 0.0, 0.0, (end - begin) / duration
    decay = math.exp(-curve)
    return (end - decay * begin) / (1.0 - decay), curve / duration, 0.0


@compiled
def measured(
    vehicle: VehicleKernel, begin: FloatArray, end: FloatArray, curve: FloatArray, duration: float
) -> Any:
    """The vehicle with its wheels on their courses (2 each: left, right) over ``duration``."""
    left = course(begin[0], end[0], curve[0], duration)
    right = course(begin[1], end[1], curve[1], duration)
    drive = MeasuredKernel(left[0], right[0], left[1], right[1], left[2], right[2])
    return VehicleKernel(vehicle.contacts, vehicle.law, vehicle.body, drive, vehicle.tolerance,
                         vehicle.lever, vehicle.wheel_radius)  # fmt: skip


@compiled
def replay(
    vehicle: VehicleKernel,
    starts: FloatArray,
    offsets: IntArray,
    durations: FloatArray,
    commands: FloatArray,
) -> tuple[FloatArray, FloatArray, IntArray]:
    """The states at every sample of every span under held commands, and the substeps taken.

    Span s covers samples [offsets[s], offsets[s + 1]) and starts in ``starts[s]`` (8 state
    components); ``durations[k]`` and ``commands[k]`` (2) are the interval from sample k to
    the next (the last sample of a span has none).  Returns (N, 8) states, the accepted
    substep lengths in order, and per sample the index of its interval's first one (N + 1).
    """
    states = np.empty((len(durations), 8))
    lengths = np.empty(4 * len(durations) + 64)
    first = np.zeros(len(durations) + 1, dtype=np.int64)
    used = 0
    for span in range(len(offsets) - 1):
        state, proposal = _state_of(starts[span]), math.nan
        for k in range(offsets[span], offsets[span + 1]):
            states[k, :] = state
            first[k] = used
            if k < offsets[span + 1] - 1:
                state, proposal, lengths, used = _ticked(
                    vehicle, state, (commands[k, 0], commands[k, 1]), durations[k], proposal,
                    lengths, used)  # fmt: skip
        first[offsets[span + 1]] = used
    return states, lengths[:used], first


@compiled
def replay_wheels(
    vehicle: VehicleKernel,
    starts: FloatArray,
    offsets: IntArray,
    durations: FloatArray,
    begin: FloatArray,
    end: FloatArray,
    curve: FloatArray,
) -> tuple[FloatArray, FloatArray, IntArray]:
    """:func:`replay` with the wheels measured.

    From ``begin[k]`` to ``end[k]`` over interval k, on the course ``curve[k]`` (see
    :func:`course`).
    """
    states = np.empty((len(durations), 8))
    lengths = np.empty(4 * len(durations) + 64)
    first = np.zeros(len(durations) + 1, dtype=np.int64)
    used = 0
    for span in range(len(offsets) - 1):
        state, proposal = _state_of(starts[span]), math.nan
        for k in range(offsets[span], offsets[span + 1]):
            states[k, :] = state
            first[k] = used
            if k < offsets[span + 1] - 1:
                state = (state[0], state[1], state[2], state[3], state[4], state[5], begin[k, 0],
                         begin[k, 1])  # fmt: skip
                state, proposal, lengths, used = _ticked(
                    measured(vehicle, begin[k], end[k], curve[k], durations[k]), state, (0.0, 0.0),
                    durations[k], proposal, lengths, used)  # fmt: skip
        first[offsets[span + 1]] = used
    return states, lengths[:used], first


@compiled
def replay_wheels_frozen(
    vehicle: VehicleKernel,
    starts: FloatArray,
    offsets: IntArray,
    durations: FloatArray,
    begin: FloatArray,
    end: FloatArray,
    curve: FloatArray,
    lengths: FloatArray,
    first: IntArray,
) -> FloatArray:
    """:func:`replay_wheels` with the given substeps (those of an earlier replay)."""
    states = np.empty((len(durations), 8))
    for span in range(len(offsets) - 1):
        state = _state_of(starts[span])
        for k in range(offsets[span], offsets[span + 1]):
            states[k, :] = state
            if k == offsets[span + 1] - 1:
                continue
            state = (state[0], state[1], state[2], state[3], state[4], state[5], begin[k, 0],
                     begin[k, 1])  # fmt: skip
            moving = measured(vehicle, begin[k], end[k], curve[k], durations[k])
            for index in range(first[k], first[k + 1]):
                state = substep(moving, state, (0.0, 0.0), lengths[index])[0]
    return states
