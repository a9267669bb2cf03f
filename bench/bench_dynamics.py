"""Benchmark of the dynamics core: cost per substep, and simulate() against solve_ivp.

For K = 1, 5, 20 it runs 60 s of the paper's left turn (60/120 rpm from rest) and measures,
side by side in this one run:
- ``simulate`` (Rosenbrock, adaptive substeps, 100 Hz ticks) at the default tolerance and at
  the loosest tolerance of a ladder that keeps the pose error <= 1 mm;
- ``scipy.integrate.solve_ivp`` on the same right-hand side (state_derivative), with the
  loosest rtol of a ladder that keeps the error <= 1 mm, for each method.
The error is the largest position error over the 100 Hz samples against solve_ivp DOP853 at
rtol 1e-12.  Times are medians of ``--repeat`` runs; the machine is noisy, so read the
ratios, not the absolute times.  Run: ``make bench`` or ``python bench/bench_dynamics.py``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time
import timeit
from collections.abc import Callable
from functools import partial

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp

from skidsteer_sim.model import (
    CommandProfile,
    ModelParameters,
    State,
    rpm,
    simulate,
    simulate_batch,
    vehicle_model,
)
from skidsteer_sim.model.integrator import rosenbrock_substep
from skidsteer_sim.model.vehicle import state_derivative

DURATION = 60.0
TICK = 0.01
WHEELS = (rpm(60), rpm(120))
TOLERANCE = 1e-3  # m
OUR_LADDER = (3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5)
SCIPY_LADDER = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
SCIPY_METHODS = ("RK45", "LSODA", "Radau", "BDF")

FloatArray = npt.NDArray[np.float64]


def median_time(function: Callable[[], object], repeat: int) -> float:
    """Median wall time of ``repeat`` calls, s."""
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def sample_times() -> FloatArray:
    return np.arange(round(DURATION / TICK) + 1, dtype=np.float64) * TICK


def run_scipy(params: ModelParameters, method: str, rtol: float) -> FloatArray:
    solution = solve_ivp(
        state_derivative, (0.0, DURATION), np.zeros(6), method=method, t_eval=sample_times(),
        rtol=rtol, atol=rtol * 1e-3, args=(WHEELS, vehicle_model(params)),
    )  # fmt: skip
    return np.asarray(solution.y[:2], dtype=float)


def run_scipy_per_tick(params: ModelParameters, method: str, rtol: float) -> FloatArray:
    """solve_ivp restarted every tick, as a fixed-rate node must (commands may change)."""
    state = np.zeros(6)
    model = vehicle_model(params)
    positions = [state[:2].copy()]
    for _ in range(round(DURATION / TICK)):
        solution = solve_ivp(
            state_derivative, (0.0, TICK), state, method=method, rtol=rtol, atol=rtol * 1e-3,
            args=(WHEELS, model),
        )  # fmt: skip
        state = solution.y[:, -1]
        positions.append(state[:2].copy())
    return np.asarray(positions, dtype=float).T


def run_ours(params: ModelParameters) -> FloatArray:
    run = simulate(CommandProfile.constant(DURATION, *WHEELS), vehicle_model(params), tick=TICK)
    return np.vstack([run.x, run.y])


def run_batch(params: ModelParameters) -> FloatArray:
    """simulate_batch with 1 Hz output: the states every second, steps not tied to the tick."""
    run = simulate_batch(
        CommandProfile.constant(DURATION, *WHEELS), vehicle_model(params), output_interval=1.0
    )
    return np.vstack([run.x, run.y])


def position_error(positions: FloatArray, reference: FloatArray) -> float:
    return float(np.hypot(*(positions - reference)).max())


def substep_costs(repeat: int) -> list[tuple[str, float]]:
    """Median cost of one substep and one right-hand side, per tyre law, s."""
    rows = []
    state = State(vx=0.727, vy=-0.0066, yaw_rate=0.791)
    for law in ("paper", "friction_circle"):
        model = vehicle_model(ModelParameters(tyre_force_law=law))
        for name, call in (
            ("substep", partial(rosenbrock_substep, state, WHEELS, TICK, model)),
            ("rhs", partial(model.velocity_derivative, 0.727, -0.0066, 0.791, *WHEELS)),
        ):
            number = 2000
            times = timeit.repeat(call, number=number, repeat=repeat)
            rows.append((f"{name} ({law})", statistics.median(times) / number))
    return rows


def tuned_ours(
    params: ModelParameters, reference: FloatArray, repeat: int
) -> tuple[float, float, float]:
    """(tolerance, error, median time) of the loosest ladder rung within TOLERANCE."""
    for tolerance in OUR_LADDER:
        tuned = dataclasses.replace(params, substep_tolerance=tolerance)
        error = position_error(run_ours(tuned), reference)
        if error <= TOLERANCE:
            return tolerance, error, median_time(partial(run_ours, tuned), repeat)
    return math.nan, math.nan, math.nan


def tuned_scipy(
    params: ModelParameters,
    reference: FloatArray,
    method: str,
    repeat: int,
    runner: Callable[[ModelParameters, str, float], FloatArray] = run_scipy,
) -> tuple[float, float, float]:
    """(rtol, error, median time) of the loosest rtol within TOLERANCE."""
    for rtol in SCIPY_LADDER:
        error = position_error(runner(params, method, rtol), reference)
        if error <= TOLERANCE:
            return rtol, error, median_time(partial(runner, params, method, rtol), repeat)
    return math.nan, math.nan, math.nan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing (median)")
    parser.add_argument("--stiffness", type=float, nargs="*", default=[1.0, 5.0, 20.0])
    arguments = parser.parse_args()

    print("Cost per call (median)")
    for name, seconds in substep_costs(arguments.repeat):
        print(f"  {name:<28} {seconds * 1e6:8.1f} us")
    print()
    print(
        f"60 s of the paper's left turn, position error <= {TOLERANCE * 1e3:g} mm over the "
        "100 Hz samples; RTF = simulated / wall time; ratio = this row's RTF / simulate's"
    )
    header = (
        f"{'K':>4}  {'integrator':<38} {'setting':>8} {'error mm':>9} {'time s':>8} "
        f"{'RTF':>7} {'ratio':>6}"
    )
    print(header)
    print("-" * len(header))
    for stiffness in arguments.stiffness:
        params = ModelParameters(friction_stiffness=stiffness)
        reference = run_scipy(params, "DOP853", 1e-12)
        default_error = position_error(run_ours(params), reference)
        default_time = median_time(partial(run_ours, params), arguments.repeat)
        rows = [
            ("simulate (default tolerance)", params.substep_tolerance, default_error, default_time)
        ]
        rows.append(
            ("simulate (loosest tolerance)", *tuned_ours(params, reference, arguments.repeat))
        )
        for method in SCIPY_METHODS:
            rows.append(
                (
                    f"solve_ivp {method}, whole run",
                    *tuned_scipy(params, reference, method, arguments.repeat),
                )
            )
        for method in ("LSODA", "Radau"):
            rows.append(
                (
                    f"solve_ivp {method}, restarted per tick",
                    *tuned_scipy(params, reference, method, 1, run_scipy_per_tick),
                )
            )
        for name, setting, error, seconds in rows:
            print(
                f"{stiffness:>4g}  {name:<38} {setting:>8.0e} {error * 1e3:>9.3f} "
                f"{seconds:>8.3f} {DURATION / seconds:>7.0f} {default_time / seconds:>6.2f}"
            )
        print()


if __name__ == "__main__":
    main()


def rk4_substep(state: State, duration: float, params: ModelParameters) -> State:
    """Baseline: one classical RK4 step of the same right-hand side (explicit, not stiff-safe)."""
    x0 = np.array(state[:6])  # pose and twist (the wheel speeds are the commands)
    model = vehicle_model(params)

    def rate(values: FloatArray) -> FloatArray:
        return state_derivative(0.0, values, WHEELS, model)

    k1 = rate(x0)
    k2 = rate(x0 + 0.5 * duration * k1)
    k3 = rate(x0 + 0.5 * duration * k2)
    k4 = rate(x0 + duration * k3)
    return State(*(x0 + duration / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)))


def summary_rows(repeat: int = 3) -> list[tuple[str, float, str, str, float, str]]:
    """(figure, value, unit, baseline, baseline value, target) for `make bench`."""
    state = State(vx=0.727, vy=-0.0066, yaw_rate=0.791)
    params = ModelParameters(friction_stiffness=5.0)
    number = 2000
    ours = (
        statistics.median(
            timeit.repeat(
                partial(rosenbrock_substep, state, WHEELS, 1e-3, vehicle_model(params)),
                number=number,
                repeat=repeat,
            )
        )
        / number
    )
    rk4 = (
        statistics.median(
            timeit.repeat(partial(rk4_substep, state, 1e-3, params), number=number, repeat=repeat)
        )
        / number
    )
    reference = run_scipy(params, "DOP853", 1e-12)
    simulate_time = median_time(partial(run_ours, params), repeat)
    error = position_error(run_ours(params), reference)
    _rtol, _error, lsoda = tuned_scipy(params, reference, "LSODA", repeat)
    _rtol, _error, per_tick = tuned_scipy(params, reference, "LSODA", 1, run_scipy_per_tick)
    motor = dataclasses.replace(params, powertrain="motor")
    driven_time = median_time(partial(run_ours, motor), repeat)
    batch_time = median_time(partial(run_batch, params), repeat)
    batch_error = position_error(run_batch(params), reference[:, ::100])
    return [
        ("dynamics: one substep (Rosenbrock)", ours * 1e6, "us", "pure-Python RK4 step, same rhs", rk4 * 1e6, ""),
        (f"simulate 60 s, K=5 ({error * 1e3:.2f} mm): RTF", DURATION / simulate_time, "x", "solve_ivp LSODA, whole run, <= 1 mm", DURATION / lsoda, ">= 200x"),
        ("simulate 60 s, K=5: RTF", DURATION / simulate_time, "x", "solve_ivp LSODA restarted per tick", DURATION / per_tick, ""),
        ("simulate 60 s, K=5, motor powertrain: RTF", DURATION / driven_time, "x", "the same, ideal powertrain", DURATION / simulate_time, ">= 0.67 (<= 1.5x slower)"),
        (f"simulate_batch 60 s, 1 Hz out ({batch_error * 1e3:.2f} mm): RTF", DURATION / batch_time, "x", "solve_ivp LSODA, whole run, <= 1 mm", DURATION / lsoda, ">= 0.5"),
    ]  # fmt: skip
