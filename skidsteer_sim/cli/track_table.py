"""``skidsteer_sim_track_table``: the wheel_separation_multiplier a skid-steer robot needs.

Sweeps turn commands at a fixed mean rim speed, from a gentle arc to a spin in place, with the
steady-state solver, and prints (and optionally plots) for each: the steady slips, S, the turn
radius and the effective-track multiplier r (omega_r - omega_l) / W over the actual yaw rate —
the factor diff-drive odometry (``wheel_separation_multiplier``) must apply for that turn.
For gentle turns in the linear friction range it tends to 1 + L^2/W^2, which is where the
hand-tuned 1.45-1.875 of real skid-steer configurations come from (L/W of 0.67-0.94).
Reads the robot from a params file (``--params-file``, ROS form) or uses the defaults.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import numpy.typing as npt
import yaml

from skidsteer_sim.cli.figures import require_matplotlib
from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import (
    Equilibria,
    ModelParameters,
    SteadyStateError,
    fit_track_multiplier,
    solve_steady_states,
    stable_equilibria,
    vehicle_model,
)
from skidsteer_sim.parameter_spec import spec_of
from skidsteer_sim.runtime import NodeParameters

FloatArray = npt.NDArray[np.float64]

DEFAULT_RATIOS = (0.02, 0.05, 0.1, 0.2, 0.33, 0.5, 0.75, 1.0, 1.5, 2.0)


Row = tuple[float, Equilibria | None]


def sweep(
    params: ModelParameters, *, mean_rim_speed: float, ratios: tuple[float, ...] = DEFAULT_RATIOS
) -> list[Row]:
    """Stable steady states for omega_l,r = (1 -/+ k) v / r over the differential ratios k.

    k = (omega_r - omega_l) / (omega_r + omega_l): 0 is straight, 1 a pivot about the stopped
    left side, beyond 1 the left side turns backwards, and a spin in place has k -> infinity.
    Each row holds the equilibrium reached from rest and any other stable one.
    """
    mean = mean_rim_speed / params.wheel_radius
    model = vehicle_model(params)
    rows: list[Row] = []
    for ratio in ratios:
        try:
            rows.append((ratio, stable_equilibria(mean * (1 - ratio), mean * (1 + ratio), model)))
        except SteadyStateError:
            rows.append((ratio, None))
    return rows


def format_table(params: ModelParameters, rows: list[Row], speed: float) -> str:
    """The sweep as a text table."""
    geometric = 1.0 + params.wheelbase**2 / params.track_width**2
    lines = [
        f"Effective track multiplier, W = {params.track_width:g} m, L = {params.wheelbase:g} m, "
        f"K = {params.friction_stiffness:g}, peak slip {params.peak_slip:g}, "
        f"law '{params.tyre_force_law}', mean rim speed {speed:g} m/s",
        f"gentle-turn limit 1 + L^2/W^2 = {geometric:.3f}"
        + (
            f"; with lateral_stiffness_ratio k = {params.lateral_stiffness_ratio:g}: "
            f"1 + k L^2/W^2 = {1 + params.lateral_stiffness_ratio * (geometric - 1):.3f}"
            if params.lateral_stiffness_ratio != 1.0
            else ""
        ),
        f"{'k':>5} {'omega_l':>8} {'omega_r':>8} {'slip_l':>8} {'slip_r':>8} {'S [mm]':>8} "
        f"{'radius':>8} {'multiplier':>10}",
    ]
    mean = speed / params.wheel_radius
    several = []
    for ratio, equilibria in rows:
        left, right = mean * (1 - ratio), mean * (1 + ratio)
        if equilibria is None:
            lines.append(f"{ratio:>5.2f} {left:>8.3f} {right:>8.3f}  (no steady state found)")
            continue
        steady = equilibria.reached
        slips = f"{steady.slip_left:>8.4f} {steady.slip_right:>8.4f}"
        geometry = f"{steady.skid * 1000:>8.2f} {steady.turn_radius:>8.3f}"
        multiplier = f"{steady.effective_track_multiplier:>10.3f}"
        mark = " *" if equilibria.several else ""
        lines.append(
            f"{ratio:>5.2f} {left:>8.3f} {right:>8.3f} {slips} {geometry} {multiplier}{mark}"
        )
        if equilibria.several:
            others = ", ".join(f"{other.yaw_rate:.4f}" for other in equilibria.others)
            several.append(f"  k = {ratio:.2f}: also stable at yaw rate {others} rad/s")
    if several:
        lines.append(
            "* several stable equilibria for these wheel speeds (history decides); the row is "
            "the one reached from rest:"
        )
        lines.extend(several)
    # At the wheel speeds reached: a drive may cap them at its top speed.
    states = [found.reached for _ratio, found in rows if found is not None]
    reached = np.array([(state.omega_left, state.omega_right, state.yaw_rate) for state in states])
    if len(reached):
        one = fit_track_multiplier(reached[:, 0], reached[:, 1], reached[:, 2], params)
        lines.append(f"one multiplier for all these turns (least squares on yaw rate): {one:.4f}")
    return "\n".join(lines)


# The largest wheel speed the node accepts at all (max_wheel_speed's own maximum): beyond it
# the steady-state solver's slips and forces overflow.
MAX_WHEEL_SPEED: float = spec_of(NodeParameters, "max_wheel_speed").maximum or math.inf


def parse_wheel_speeds(pairs: list[str]) -> tuple[FloatArray, FloatArray]:
    """(omega_left, omega_right) arrays of 'LEFT,RIGHT' pairs (InputError naming a bad one)."""
    left, right = [], []
    if not pairs:
        raise InputError("--wheel-speeds is empty: allowed is 'LEFT,RIGHT ...' in rad/s")
    for pair in pairs:
        parts = pair.split(",")
        try:
            values = [float(part) for part in parts]
        except ValueError:
            values = []
        if len(values) != 2 or not all(abs(value) <= MAX_WHEEL_SPEED for value in values):
            raise InputError(f"--wheel-speeds: '{pair}' is invalid: allowed is LEFT,RIGHT in "
                             f"rad/s, each within +-{MAX_WHEEL_SPEED:g} (max_wheel_speed's range)")
        left.append(values[0])
        right.append(values[1])
    return np.array(left), np.array(right)


def format_points(params: ModelParameters, left: FloatArray, right: FloatArray) -> str:
    """Steady states of the given wheel speeds (vectorised solver) and their one multiplier."""
    solved = solve_steady_states(left, right, vehicle_model(params))
    lines = [f"{'omega_l':>8} {'omega_r':>8} {'vx':>8} {'yaw_rate':>9} {'multiplier':>10}"]
    for index in range(len(solved)):
        if not solved.converged[index]:
            lines.append(f"{left[index]:>8.3f} {right[index]:>8.3f}  (no steady state found)")
            continue
        steady = solved.point(index)
        multiplier = steady.effective_track_multiplier
        values = f"{steady.vx:>8.4f} {steady.yaw_rate:>9.4f} {multiplier:>10.4f}"
        lines.append(f"{left[index]:>8.3f} {right[index]:>8.3f} {values}")
    found = solved.converged
    one = fit_track_multiplier(left[found], right[found], solved.yaw_rate[found], params)
    lines.append(f"one multiplier for these points (least squares on the yaw rate): {one:.4f}")
    return "\n".join(lines)


def plot(params: ModelParameters, rows: list[Row], path: Path) -> Path:
    """Multiplier and slips against the differential ratio k."""
    require_matplotlib("--plot")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    valid = [(ratio, found.reached) for ratio, found in rows if found is not None]
    ratios = np.array([ratio for ratio, _ in valid])
    figure, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    left.plot(ratios, [s.effective_track_multiplier for _, s in valid], "o-")
    left.axhline(
        1 + params.wheelbase**2 / params.track_width**2, ls=":", color="grey", label="1 + L²/W²"
    )
    left.set(
        xlabel="k = (ω_r − ω_l)/(ω_r + ω_l)", ylabel="wheel_separation_multiplier", xscale="log"
    )
    left.legend()
    right.plot(ratios, [s.slip_left for _, s in valid], "o-", label="slip left")
    right.plot(ratios, [s.slip_right for _, s in valid], "o-", label="slip right")
    right.set(xlabel="k", ylabel="steady slip", xscale="log")
    right.legend()
    for axis in (left, right):
        axis.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return path


def main(argv: list[str] | None = None) -> int:
    """CLI entry point."""
    parser = argparse.ArgumentParser(
        prog="skidsteer_sim_track_table", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "--params-file", type=Path, help="ROS params file of the robot (default: defaults)"
    )
    parser.add_argument(
        "--speed", type=float, default=0.5, help="mean rim speed, m/s (default 0.5)"
    )
    parser.add_argument("--plot", type=Path, help="write the figure to this PNG")
    parser.add_argument(
        "--wheel-speeds", metavar="'L,R L,R ...'",
        help="instead of the sweep: these operating points, rad/s, e.g. the steady windows of "
        "a calibration (write --wheel-speeds='-3,3 2,5' when the first is negative), and the "
        "one multiplier that fits them",
    )  # fmt: skip
    arguments = parser.parse_args(argv)
    try:
        if arguments.plot:  # before the sweep, not after the table
            require_matplotlib("--plot")
        params = (
            model_from_params_file(arguments.params_file)
            if arguments.params_file
            else ModelParameters()
        )
        points = (
            parse_wheel_speeds(arguments.wheel_speeds.replace(";", " ").split())
            if arguments.wheel_speeds is not None
            else None
        )
    except (OSError, InputError, yaml.YAMLError) as error:
        print(f"skidsteer_sim_track_table: {error}", file=sys.stderr)
        return 2
    if not (math.isfinite(arguments.speed) and arguments.speed > 0):
        print(
            f"skidsteer_sim_track_table: --speed {arguments.speed} is invalid: allowed is > 0",
            file=sys.stderr,
        )
        return 2
    if points is not None:
        print(format_points(params, *points))
        return 0
    rows = sweep(params, mean_rim_speed=arguments.speed)
    print(format_table(params, rows, arguments.speed))
    if arguments.plot:
        print(f"wrote {plot(params, rows, arguments.plot)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
