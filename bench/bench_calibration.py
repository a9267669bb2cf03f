"""Benchmark of the calibration: the vectorised steady-state solver and whole calibrations.

Side by side in one run:
- ``solve_steady_states`` on 400 operating points against ``solve_steady_state`` called point
  by point (the largest difference between their answers is printed too);
- the fit of friction_stiffness, peak_slip and sliding_ratio to 400 steady windows (the
  model's steady states at 400 random wheel speeds, with noise), against the same number of
  solver calls point by point (estimated from the per-point time: running it takes minutes);
- ``skidsteer_sim_calibrate`` end to end on a 20-minute bag recorded by the node (a preset
  with a hidden ground and drive, noise on the reference and the encoders; 24,000 samples at
  20 Hz): bag reading, transient segments and the drive included.
Run: ``make bench`` or ``python bench/bench_calibration.py``.
"""

from __future__ import annotations

import contextlib
import io
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from skidsteer_sim.calibration.fitting import GroundProblem, SteadyData, fit
from skidsteer_sim.cli.calibrate import main as calibrate_main
from skidsteer_sim.model import (
    ModelParameters,
    SteadyStateError,
    solve_steady_state,
    solve_steady_states,
    vehicle_model,
)
from skidsteer_sim.testing.process import play_scenario

ROOT = Path(__file__).resolve().parent.parent
HUSKY = ROOT / "config" / "robots" / "husky.yaml"
POINTS = 400
TYRE = ("friction_stiffness", "peak_slip", "sliding_ratio")
SCALAR_POINTS = 20
HIDDEN = ("-p", "friction_stiffness:=4.0", "-p", "peak_slip:=0.2", "-p", "sliding_ratio:=0.6",
          "-p", "motor_time_constant:=0.08")  # fmt: skip
NOISE = ("-p", "encoder_speed_noise:=0.05", "-p", "odom_twist_noise:=[0.01,0.01,0.02]",
         "-p", "noise_seed:=1")  # fmt: skip
TRUE = ModelParameters(friction_stiffness=4.0, peak_slip=0.2, sliding_ratio=0.6)


def operating_points(count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Wheel speeds over the paper robot's command space (+/- 10 rad/s)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-10.0, 10.0, count), rng.uniform(-10.0, 10.0, count)


def solver_speed(repeat: int) -> tuple[float, float, float, int]:
    """(vectorised s/point, scalar s/point, largest difference, points the scalar missed).

    The two are timed in turns (400 points at once, then a share of the point-by-point
    points), so that a burst of load on the machine falls on both.
    """
    model = vehicle_model(TRUE)
    left, right = operating_points(POINTS)
    vectorised, scalar, difference, missed = [], [], 0.0, 0
    shares = np.array_split(np.arange(SCALAR_POINTS), repeat)
    for share in shares:
        began = time.perf_counter()
        solved = solve_steady_states(left, right, model)
        vectorised.append((time.perf_counter() - began) / POINTS)
        for index in share:
            began = time.perf_counter()
            try:
                steady = solve_steady_state(float(left[index]), float(right[index]), model)
            except SteadyStateError:
                missed += 1
                continue
            finally:
                scalar.append(time.perf_counter() - began)
            gaps = (steady.vx - solved.vx[index], steady.vy - solved.vy[index],
                    steady.yaw_rate - solved.yaw_rate[index])  # fmt: skip
            difference = max(difference, *(abs(gap) for gap in gaps))
    return statistics.median(vectorised), statistics.median(scalar), difference, missed


def steady_fit_time(repeat: int) -> tuple[float, int, tuple[float, ...]]:
    """(median s, evaluations, fitted values) of the 400-window fit from the default start."""
    left, right = operating_points(2 * POINTS, seed=1)
    truth = solve_steady_states(left, right, vehicle_model(TRUE))
    kept = np.flatnonzero(truth.converged)[:POINTS]  # a point still creeping after 60 s: none
    rng = np.random.default_rng(2)
    twist = np.column_stack([truth.vx, truth.vy, truth.yaw_rate])[kept]
    twist += rng.normal(0.0, [0.003, 0.003, 0.006], twist.shape)
    data = SteadyData(np.column_stack([left, right])[kept], twist, np.full(POINTS, 40.0))
    start = ModelParameters()
    problem = GroundProblem(start, TYRE, data, None)
    values = np.array([getattr(start, name) for name in TYRE])
    times, outcome = [], None
    for _ in range(repeat):
        began = time.perf_counter()
        outcome = fit(problem, values)
        times.append(time.perf_counter() - began)
    assert outcome is not None
    return statistics.median(times), outcome.evaluations, tuple(outcome.values.tolist())


def random_steps(path: Path, duration: float = 1200.0) -> Path:
    """A scenario of 4 s random steps with 1.5 s at rest between them, ``duration`` s long."""
    rng = np.random.default_rng(7)
    segments, elapsed = [], 0.0
    while elapsed < duration - 5.5:
        left, right = rng.uniform(-1.0, 1.0, 2)
        segments += [{"duration": 4.0, "left": round(float(left), 3),
                      "right": round(float(right), 3)},
                     {"duration": 1.5, "left": 0.0, "right": 0.0}]  # fmt: skip
        elapsed += 5.5
    path.write_text(yaml.safe_dump({"name": "random_steps", "units": "top_speed",
                                    "segments": segments}))  # fmt: skip
    return path


def bag_calibration_time(folder: Path) -> tuple[float, str]:
    """Wall time of skidsteer_sim_calibrate on a 20-minute node bag, and its report."""
    scenario = random_steps(folder / "steps.yaml")
    bag = folder / "bag"
    arguments = ("--params-file", str(HUSKY), "-p", "max_wheel_speed:=6.0", *HIDDEN, *NOISE)
    recorded = play_scenario(scenario, bag=bag, arguments=arguments, timeout=600)
    if recorded.returncode != 0:
        raise RuntimeError(recorded.stderr)
    report = io.StringIO()
    began = time.perf_counter()
    with contextlib.redirect_stdout(report):
        code = calibrate_main([str(bag), "--params-file", str(HUSKY),
                               "--commands", "wheel_speed_cmd"])  # fmt: skip
    elapsed = time.perf_counter() - began
    if code != 0:
        raise RuntimeError(report.getvalue())
    return elapsed, report.getvalue()


def summary_rows(repeat: int = 3) -> list[tuple[str, float, str, str, float, str]]:
    """(figure, value, unit, baseline, baseline value, target) for `make bench`."""
    vectorised, scalar, difference, _missed = solver_speed(repeat)
    fit_time, evaluations, _values = steady_fit_time(1)
    with tempfile.TemporaryDirectory() as folder:
        bag_time, _report = bag_calibration_time(Path(folder))
    estimated = evaluations * POINTS * scalar
    return [
        (f"steady states, vectorised, {POINTS} points (max diff {difference:.0e})",
         1.0 / vectorised, "pts/s", "solve_steady_state point by point", 1.0 / scalar, ">= 50"),
        (f"calibration, {POINTS} steady windows (3 parameters)", 1.0 / fit_time, "1/s",
         "the same solves point by point (estimated)", 1.0 / estimated, "fit <= 10 s"),
        (f"  the same: wall time ({evaluations} evaluations)", fit_time, "s",
         "point by point (estimated)", estimated, "<= 10 s"),
        ("calibrate a 20-min bag (transients, drive)", bag_time, "s",
         "the bag's duration", 1200.0, "<= 60 s"),
    ]  # fmt: skip


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    vectorised, scalar, difference, missed = solver_speed(repeat)
    print(f"steady states: vectorised {vectorised * 1e3:.3f} ms/point ({POINTS} points), "
          f"point by point {scalar * 1e3:.2f} ms/point: {scalar / vectorised:.0f}x; "
          f"largest difference {difference:.1e}; point by point found none at {missed} of "
          f"{SCALAR_POINTS}")  # fmt: skip
    fit_time, evaluations, values = steady_fit_time(repeat)
    print(f"fit of {POINTS} steady windows: {fit_time:.2f} s, {evaluations} evaluations, "
          f"values {', '.join(f'{v:.4g}' for v in values)} (truth 4, 0.2, 0.6); point by point "
          f"~{evaluations * POINTS * scalar:.0f} s")  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        bag_time, report = bag_calibration_time(Path(folder))
    print(f"skidsteer_sim_calibrate on a 20-minute node bag: {bag_time:.1f} s")
    print(report)


if __name__ == "__main__":
    main()
