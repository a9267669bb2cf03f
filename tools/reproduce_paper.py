"""Reproduce section 4 of Rousseau & Ha (2013) and write docs/paper_reproduction.md + figures.

Runs the paper's two scenarios (60/120 and 120/60 rpm from rest, 20 s), draws figures like
its Figs. 6-13, and adds what the paper does not show: the dependence on K, what dropping the
rotating-frame terms changes, and the two tyre-force laws in a pivot.  Every number in the
markdown comes from this run.  Usage: ``make reproduce`` (or ``python tools/reproduce_paper.py``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from skidsteer_sim.model import (
    CommandProfile,
    ModelParameters,
    SteadyState,
    Trajectory,
    rpm,
    simulate,
    solve_steady_state,
    vehicle_model,
)

DOCS = Path(__file__).resolve().parent.parent / "docs"
FIGURES = DOCS / "figures"
DURATION = 20.0
PAPER_SLIP, PAPER_SKID = 0.107, 0.152
SCENARIOS = {"left_turn": (60.0, 120.0), "right_turn": (120.0, 60.0)}


def run(left_rpm: float, right_rpm: float, params: ModelParameters) -> Trajectory:
    return simulate(
        CommandProfile.constant(DURATION, rpm(left_rpm), rpm(right_rpm)), vehicle_model(params)
    )


def figure_scenario(name: str, title: str, runs: dict[str, Trajectory]) -> Path:
    """Figs. 6-9 (or 10-13) of the paper: trajectory, X/Y/phi(t), slips(t), S(t)."""
    figure, axes = plt.subplots(2, 2, figsize=(11, 8))
    trajectory, position, slips, skid = axes.flat
    for label, data in runs.items():
        style = "-" if label == "model" else "--"
        trajectory.plot(data.x, data.y, style, label=label)
        position.plot(data.time, data.x, style, label=f"X ({label})")
        position.plot(data.time, data.y, style, label=f"Y ({label})")
        position.plot(data.time, data.yaw, style, label=f"phi ({label})")
        slips.plot(data.time, data.slip_left, style, label=f"left ({label})")
        slips.plot(data.time, data.slip_right, style, label=f"right ({label})")
        skid.plot(data.time, data.skid, style, label=label)
    trajectory.set(title="Trajectory (Fig. 6/10)", xlabel="X [m]", ylabel="Y [m]")
    trajectory.set_aspect("equal", adjustable="datalim")
    position.set(
        title="Position responses (Fig. 7/11)", xlabel="t [s]", ylabel="X, Y [m]; phi [rad]"
    )
    slips.set(title="Longitudinal slip (Fig. 8/12)", xlabel="t [s]", ylabel="lambda [-]")
    slips.axhline(PAPER_SLIP, color="grey", lw=0.8, ls=":")
    slips.axhline(-PAPER_SLIP, color="grey", lw=0.8, ls=":")
    skid.set(title="Lateral skid S (Fig. 9/13)", xlabel="t [s]", ylabel="S [m]")
    skid.axhline(PAPER_SKID, color="red", lw=0.8, ls=":", label="paper: 0.152 m")
    skid.axhline(0.14, color="black", lw=0.8, ls="-.", label="L/2 (operative limit)")
    for axis in axes.flat:
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=7)
    figure.suptitle(title)
    figure.tight_layout()
    path = FIGURES / f"{name}.png"
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return path


def stiffness_sweep(values: tuple[float, ...]) -> list[tuple[float, SteadyState]]:
    return [
        (
            value,
            solve_steady_state(
                rpm(60),
                rpm(120),
                vehicle_model(ModelParameters(friction_stiffness=value, tyre_force_law="paper")),
            ),
        )
        for value in values
    ]


def figure_sweep(rows: list[tuple[float, SteadyState]]) -> Path:
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.5))
    stiffness = [value for value, _ in rows]
    axes[0].plot(stiffness, [s.slip_right for _, s in rows], "o-", label="right")
    axes[0].plot(stiffness, [s.slip_left for _, s in rows], "o-", label="left")
    axes[0].set(xlabel="K", ylabel="steady slip", xscale="log")
    axes[1].plot(stiffness, [s.skid * 1000 for _, s in rows], "o-")
    axes[1].set(xlabel="K", ylabel="S [mm]", xscale="log", yscale="log")
    axes[2].plot(stiffness, [s.turn_radius for _, s in rows], "o-")
    axes[2].set(xlabel="K", ylabel="turn radius [m]", xscale="log")
    for axis in axes:
        axis.grid(True, alpha=0.3)
    axes[0].legend()
    figure.suptitle("60/120 rpm steady state against friction stiffness K")
    figure.tight_layout()
    path = FIGURES / "stiffness_sweep.png"
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return path


def figure_pivot(paper: Trajectory, circle: Trajectory) -> Path:
    figure, axes = plt.subplots(1, 2, figsize=(10, 4))
    for label, data in (("paper law (eqs. 10-13)", paper), ("friction circle", circle)):
        axes[0].plot(data.x, data.y, label=label)
        axes[1].plot(data.time, data.yaw_rate, label=label)
    axes[0].set(title="Pivot: left 0, right 120 rpm", xlabel="X [m]", ylabel="Y [m]")
    axes[0].set_aspect("equal", adjustable="datalim")
    axes[1].set(title="Yaw rate", xlabel="t [s]", ylabel="rad/s")
    for axis in axes:
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=8)
    figure.tight_layout()
    path = FIGURES / "pivot.png"
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return path


def settle_time(data: Trajectory, final: float, band: float) -> float:
    """First time after which |slip_right - final| stays within ``band``."""
    outside = [
        t for t, value in zip(data.time, data.slip_right, strict=True) if abs(value - final) > band
    ]
    return float(outside[-1]) if outside else 0.0


def markdown(parts: dict[str, object]) -> str:
    return TEMPLATE.format(**parts)


def fmt(value: float, digits: int = 4) -> str:
    return f"{value:+.{digits}f}"


def main() -> None:
    FIGURES.mkdir(parents=True, exist_ok=True)
    params = ModelParameters(tyre_force_law="paper")  # the reproduction: the paper's law
    dropped = dataclasses.replace(params, rotating_frame_terms=False)
    runs = {}
    for name, (left_rpm, right_rpm) in SCENARIOS.items():
        runs[name] = {
            "model": run(left_rpm, right_rpm, params),
            "paper eqs. 14/16 (no rotating terms)": run(left_rpm, right_rpm, dropped),
        }
        title = f"{left_rpm:g}/{right_rpm:g} rpm from rest, defaults (K = {params.friction_stiffness:g})"
        figure_scenario(name, title, runs[name])
    left = solve_steady_state(rpm(60), rpm(120), vehicle_model(params))
    right = solve_steady_state(rpm(120), rpm(60), vehicle_model(params))
    left_dropped = solve_steady_state(rpm(60), rpm(120), vehicle_model(dropped))
    sweep = stiffness_sweep((0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0))
    figure_sweep(sweep)
    circle = dataclasses.replace(params, tyre_force_law="friction_circle")
    pivot_paper = simulate(CommandProfile.constant(10.0, 0.0, rpm(120)), vehicle_model(params))
    pivot_circle = simulate(CommandProfile.constant(10.0, 0.0, rpm(120)), vehicle_model(circle))
    figure_pivot(pivot_paper, pivot_circle)
    circle_turn = solve_steady_state(rpm(60), rpm(120), vehicle_model(circle))
    law_rows = []
    for name, law in (("paper (eqs. 10-13)", params), ("friction_circle (default)", circle)):
        turn = solve_steady_state(rpm(60), rpm(120), vehicle_model(law))
        pivots = [
            solve_steady_state(
                0.0, rpm(120), vehicle_model(dataclasses.replace(law, slip_speed_floor=floor))
            ).yaw_rate
            for floor in (0.001, 0.01, 0.05)
        ]
        pivot = solve_steady_state(0.0, rpm(120), vehicle_model(law))
        law_rows.append(
            f"| {name} | {turn.slip_left:+.4f} / {turn.slip_right:+.4f} | {turn.skid * 1000:.2f} | "
            f"{turn.effective_track_multiplier:.3f} | "
            f"{' / '.join(f'{rate:.4f}' for rate in pivots)} | "
            f"{pivot.effective_track_multiplier:.2f} |"
        )
    skid_needed_stiffness = (
        2
        * left.vx
        * (0.08 * rpm(60))
        * (0.08 * rpm(120))
        / (params.gravity * PAPER_SKID * 0.08 * (rpm(60) + rpm(120)))
    )
    sweep_rows = "\n".join(
        f"| {value:g} | {s.slip_left:+.4f} | {s.slip_right:+.4f} | {s.skid * 1000:.2f} | "
        f"{s.yaw_rate:.4f} | {s.turn_radius:.4f} | {s.effective_track_multiplier:.3f} |"
        for value, s in sweep
    )
    peak_rows = []
    for peak in (0.08, 0.10, 0.15, 0.20):
        for alpha in (0.5, 0.8, 1.0):
            variant = dataclasses.replace(params, peak_slip=peak, sliding_ratio=alpha)
            steady = solve_steady_state(rpm(60), rpm(120), vehicle_model(variant))
            peak_rows.append(
                f"| {peak:g} | {alpha:g} | {steady.slip_left:+.4f} | {steady.slip_right:+.4f} | "
                f"{steady.skid * 1000:.2f} | {steady.turn_radius:.4f} |"
            )
    left_run = runs["left_turn"]["model"]
    parts = {
        "K": params.friction_stiffness, "peak": params.peak_slip, "alpha": params.sliding_ratio,
        "left_slip_l": fmt(left.slip_left), "left_slip_r": fmt(left.slip_right),
        "right_slip_l": fmt(right.slip_left), "right_slip_r": fmt(right.slip_right),
        "d_left_l": fmt(left.slip_left + PAPER_SLIP), "d_left_r": fmt(left.slip_right - PAPER_SLIP),
        "d_right_l": fmt(right.slip_left - PAPER_SLIP), "d_right_r": fmt(right.slip_right + PAPER_SLIP),
        "skid_mm": f"{left.skid * 1000:.2f}", "skid_right_mm": f"{right.skid * 1000:.2f}",
        "skid_dropped": f"{abs(left_dropped.skid) * 1000:.3f}",
        "radius": f"{left.turn_radius:.4f}", "yaw_rate": f"{left.yaw_rate:.4f}",
        "vx": f"{left.vx:.4f}", "multiplier": f"{left.effective_track_multiplier:.3f}",
        "radius_dropped": f"{left_dropped.turn_radius:.4f}",
        "slip_dropped_l": fmt(left_dropped.slip_left), "slip_dropped_r": fmt(left_dropped.slip_right),
        "settle": f"{settle_time(left_run, left.slip_right, 1e-3):.2f}",
        "final_x": f"{left_run.x[-1]:.3f}", "final_y": f"{left_run.y[-1]:.3f}",
        "final_yaw": f"{left_run.yaw[-1]:.3f}",
        "dropped_final_x": f"{runs['left_turn']['paper eqs. 14/16 (no rotating terms)'].x[-1]:.3f}",
        "dropped_final_y": f"{runs['left_turn']['paper eqs. 14/16 (no rotating terms)'].y[-1]:.3f}",
        "k_for_paper_skid": f"{skid_needed_stiffness:.2f}",
        "mu_p_needed": f"{skid_needed_stiffness * params.peak_slip:.3f}",
        "grip_needed": f"{skid_needed_stiffness * params.peak_slip * params.mass * params.gravity:.1f}",
        "centripetal": f"{params.mass * left.vx * left.yaw_rate:.1f}",
        "sweep_rows": sweep_rows, "peak_rows": "\n".join(peak_rows),
        "pivot_paper_rate": f"{pivot_paper.yaw_rate[-1]:.3f}",
        "pivot_circle_rate": f"{pivot_circle.yaw_rate[-1]:.3f}",
        "circle_slip_l": fmt(circle_turn.slip_left), "circle_slip_r": fmt(circle_turn.slip_right),
        "circle_skid": f"{circle_turn.skid * 1000:.2f}",
        "lateral_ratio": f"{abs(left_run.lateral_force[-1][0]) / params.normal_load:.2f}",
        "mu_p": f"{params.peak_friction:.2f}",
        "closed_form": f"{closed_form_slip():.5f}",
        "law_rows": "\n".join(law_rows),
    }  # fmt: skip
    (DOCS / "paper_reproduction.md").write_text(markdown(parts))
    print(f"wrote {DOCS / 'paper_reproduction.md'} and {len(list(FIGURES.glob('*.png')))} figures")


def closed_form_slip() -> float:
    """The slip lambda of the quasi-static linear-friction solution (docs/model.md)."""
    a, b = 0.08 * rpm(60), 0.08 * rpm(120)
    width, base = 0.43, 0.28
    return (b - a) / ((a + b) + 4 * a * b * width**2 / (base**2 * (a + b)))


TEMPLATE = """# Reproducing section 4 of Rousseau & Ha (2013)

Generated by `make reproduce` (`tools/reproduce_paper.py`); every number below comes from
that run.  Robot: W 0.43 m, L 0.28 m, r 0.08 m, m 5 kg, I_g 0.45 kg m^2 (the paper's);
friction: K = {K:g}, lambda_m = {peak:g}, alpha = {alpha:g}, g = 9.81 m/s^2 (ours; the paper gives
none, see docs/model.md).  Full model, the paper's tyre law (`tyre_force_law: paper`, set
explicitly: the product's default is the bounded law), ideal wheels, rotating-frame terms kept.

## The two scenarios

![60/120 rpm](figures/left_turn.png)
![120/60 rpm](figures/right_turn.png)

Dashed lines: the same run with the rotating-frame terms dropped, as the paper's eqs. 14/16
are written.

| quantity | paper | ours | difference | reason |
| --- | --- | --- | --- | --- |
| slip left, 60/120 rpm | -0.107 | {left_slip_l} | {d_left_l} | reproduced: the quasi-static linear-friction value is ±{closed_form}, independent of K (docs/model.md) |
| slip right, 60/120 rpm | +0.107 | {left_slip_r} | {d_left_r} | as above; the small asymmetry is the centripetal load m S r^2 on the x balance |
| slip left, 120/60 rpm | +0.107 | {right_slip_l} | {d_right_l} | mirror image, exactly (test_swapping_sides_mirrors_the_run) |
| slip right, 120/60 rpm | -0.107 | {right_slip_r} | {d_right_r} | mirror image |
| S, 60/120 rpm | 0.152 m | {skid_mm} mm | not reproduced | S = 2 vx a b / (g K (a + b)) (centripetal force carried by lateral sliding); 0.152 m would need K = {k_for_paper_skid} (mu_p = {mu_p_needed}): that ground could give at most mu_p m g = {grip_needed} N, less than the centripetal force m vx r = {centripetal} N of the turn; and 0.152 m exceeds the paper's own operative limit L/2 = 0.14 m |
| S, 120/60 rpm | 0.152 m | {skid_right_mm} mm | not reproduced | same; S > 0 in both turns, as the paper says |
| S without rotating-frame terms | - | {skid_dropped} mm | - | without m vx r in the y balance nothing pushes the robot outwards: S = 0 exactly; the paper's eqs. 16 give no S at all |
| trajectory | "circular" | circle of radius {radius} m | - | vx = {vx} m/s, yaw rate = {yaw_rate} rad/s |
| time to steady state | "after some time" | {settle} s (slip within 0.001) | - | the tyre time constant r omega/(g K) is 8-17 ms at K = {K:g} |
| pose after 20 s | - | X {final_x}, Y {final_y} m, phi {final_yaw} rad | - | (without rotating terms: X {dropped_final_x}, Y {dropped_final_y}) |

The paper's slips are reproduced; its S is not, and cannot be with any friction parameters
for which the slips stay in the linear range: S scales as 1/K, and S = 0.152 m would need a
ground that cannot carry the centripetal force of the turn.  We do not tune K to match it.

The effective-track multiplier that no-slip diff-drive odometry would need for this turn is
{multiplier} (for gentle turns it tends to 1 + L^2/W^2 = 1.424).

## What dropping the rotating-frame terms changes

The paper's eqs. 14 and 16 equate m times the derivative of the body-frame velocity to the
forces; the correct Newton-Euler equations in the rotating body frame are
m (dvx/dt - vy r) = Fx, m (dvy/dt + vx r) = Fy.  Dropped (dashed curves above):

| | with (correct) | dropped (paper eqs. 14/16) |
| --- | --- | --- |
| slip left / right | {left_slip_l} / {left_slip_r} | {slip_dropped_l} / {slip_dropped_r} |
| S | {skid_mm} mm | {skid_dropped} mm |
| turn radius | {radius} m | {radius_dropped} m |

The slips barely change (the x balance is only touched by m vy r, which is small), but the
lateral skid disappears: S is caused by exactly the term the paper leaves out.  The paper's
eq. 17 carries a term c = m phi' [[0,1,0],[-1,0,0],[0,0,0]] Q' that makes it the global image of
the uncorrected eq. 16 (test_paper_eq17_is_the_image_of_body_equations_without_rotating_terms);
in an inertial frame there is no such velocity term.

## Dependence on the friction stiffness K

![K sweep](figures/stiffness_sweep.png)

| K | slip left | slip right | S [mm] | yaw rate [rad/s] | turn radius [m] | track multiplier |
| --- | --- | --- | --- | --- | --- | --- |
{sweep_rows}

Slips, radius and multiplier hardly depend on K while the slips stay below lambda_m; S falls
as 1/K.  At K = 0.5 (mu_p = 0.075) the centripetal term is no longer small: S approaches
0.1 m, the slips lose their symmetry and the turn widens.

## Dependence on the peak slip lambda_m and the sliding ratio alpha

| lambda_m | alpha | slip left | slip right | S [mm] | turn radius [m] |
| --- | --- | --- | --- | --- | --- |
{peak_rows}

Below lambda_m ≈ 0.108 the paper's 0.107 cannot appear: the wheels are then beyond the peak,
the result depends on alpha, and the symmetry lambda_l = -lambda_r is lost.  The paper's
symmetric ±0.107 therefore tells us its simulation ran in the linear range, with lambda_m above
about 0.11; our default 0.15 is consistent with that and with rubber on hard ground.

## Where the paper's lateral law fails: a pivot about a stopped side

![pivot](figures/pivot.png)

Eqs. 10-13 give each wheel the lateral force P = F tan(theta): its magnitude follows the
longitudinal slip alone and is not bounded by the friction circle.  In the paper's own turn
the front-left lateral force is already {lateral_ratio} N per newton of load, above
mu_p = {mu_p}.  With the left wheels stopped and the right at 120 rpm, the stopped side's
lateral force grows without bound as its longitudinal sliding vanishes, so it pins the robot:
yaw rate {pivot_paper_rate} rad/s after 10 s.  With `tyre_force_law: friction_circle` (the resultant
from the whole sliding speed, never above mu_p N; identical below the peak) the robot pivots
at {pivot_circle_rate} rad/s.  For the paper's turn the friction-circle law gives slips
{circle_slip_l} / {circle_slip_r} and S = {circle_skid} mm: the left wheels' combined slip is beyond the peak.

The two laws side by side (steady states; pivot = left side stopped, right at 120 rpm, for
three values of the slip regulariser `slip_speed_floor` 0.001 / 0.01 / 0.05 m/s):

| law | slips 60/120 rpm | S [mm] | multiplier 60/120 | pivot yaw rate [rad/s] | pivot multiplier |
| --- | --- | --- | --- | --- | --- |
{law_rows}

Under the paper's law the pivot rate is set by the regulariser, not by physics, and tight
turns need track multipliers of tens; under the bounded law it is a property of the ground and
independent of the regulariser.  The product's default is therefore `friction_circle`; this
reproduction sets `tyre_force_law: paper` explicitly (docs/model.md, "Bounded contact law").
"""


if __name__ == "__main__":
    main()
