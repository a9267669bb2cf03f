"""Compile every variant's physics once, so that the node and the tools start from the cache.

numba compiles a function for each combination of variants it is called with (the tyre law,
the vehicle body, the powertrain) on its first call, which takes seconds; the cache
(:func:`~skidsteer_sim.model.compiled.cache_folder`) keeps the machine code for every later
process.  ``python -m skidsteer_sim.model.warm_up`` calls each compiled entry point with
every registered combination: ``make venv`` runs it.
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from skidsteer_sim.model.commands import CommandProfile, Segment
from skidsteer_sim.model.compiled import cache_folder
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.powertrain import POWERTRAINS
from skidsteer_sim.model.replay import replay, replay_wheels, replay_wheels_frozen
from skidsteer_sim.model.steady_state import solve_steady_states
from skidsteer_sim.model.trajectory import simulate
from skidsteer_sim.model.tyre import TYRE_FORCE_LAWS
from skidsteer_sim.model.vehicle import VEHICLE_MODELS, vehicle_model

PROFILE = CommandProfile((Segment(0.05, 2.0, 3.0), Segment(0.05, -1.0, 1.0)))


def combinations() -> list[ModelParameters]:
    """The parameters of every registered tyre law x vehicle model x powertrain."""
    return [ModelParameters(tyre_force_law=law, model=model, powertrain=powertrain)
            for law, model, powertrain in itertools.product(
                TYRE_FORCE_LAWS.names(), VEHICLE_MODELS.names(), POWERTRAINS.names())]  # fmt: skip


def warm(params: ModelParameters) -> None:
    """Call each compiled entry point its variants are used with, once.

    The node's tick with every powertrain; the calibration's replays of measured wheels (the
    powertrain then is the measured wheels', whatever ``params`` say) and the steady states
    with the ideal one; the drive's replay of commands with the motor.
    """
    model = vehicle_model(params)
    simulate(PROFILE, model)
    starts, offsets = np.zeros((1, 8)), np.array([0, 3], dtype=np.int64)
    durations, wheels = np.full(3, 0.01), np.full((3, 2), 2.0)
    if params.powertrain == "ideal":
        solve_steady_states([2.0], [3.0], model)
        curve = np.zeros((3, 2))
        _states, lengths, first = replay_wheels(model.kernel, starts, offsets, durations, wheels,
                                                wheels, curve)  # fmt: skip
        replay_wheels_frozen(model.kernel, starts, offsets, durations, wheels, wheels, curve,
                             lengths, first)  # fmt: skip
    else:
        replay(model.kernel, starts, offsets, durations, wheels)


def main() -> int:
    """Warm the cache for every combination, in a process per core; one line of what it took."""
    began = time.perf_counter()
    chosen = combinations()
    context = multiprocessing.get_context("spawn")  # no fork of a process with threads
    with ProcessPoolExecutor(os.cpu_count() or 1, mp_context=context) as pool:
        list(pool.map(warm, chosen))
    print(f"warm_up: {len(chosen)} combinations of variants compiled or loaded in "
          f"{time.perf_counter() - began:.1f} s ({cache_folder()})")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
