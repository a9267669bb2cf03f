"""Batch runs not tied to the tick: simulate_batch against the tick-by-tick simulate."""

from __future__ import annotations

import numpy as np
import pytest

from skidsteer_sim.model import (
    CommandProfile,
    ModelParameters,
    Segment,
    rpm,
    simulate,
    simulate_batch,
    vehicle_model,
)

PROFILE = CommandProfile((
    Segment(10.0, rpm(60), rpm(120)),
    Segment(1.0, rpm(-40), rpm(80), ramp=True),
    Segment(9.0, rpm(-40), rpm(80)),
    Segment(10.0, rpm(100), rpm(100)),
))  # fmt: skip


@pytest.mark.parametrize("law", ["friction_circle", "paper"])
def test_outputs_are_as_accurate_as_the_tick_by_tick_run(law: str) -> None:
    model = vehicle_model(ModelParameters(tyre_force_law=law))
    reference = simulate(
        PROFILE, vehicle_model(ModelParameters(tyre_force_law=law, substep_tolerance=1e-7))
    )
    ticks = simulate(PROFILE, model)
    batch = simulate_batch(PROFILE, model, output_interval=1.0)
    assert batch.time == pytest.approx(np.arange(31.0))
    rows = np.arange(0, len(ticks.time), 100)

    def position_error(x: np.ndarray, y: np.ndarray) -> float:
        return float(np.hypot(x - reference.x[rows], y - reference.y[rows]).max())

    # The same local accuracy control; the global errors of the two step sequences differ
    # within what the tolerance allows (mm over 30 s with a reversing side).
    tick_error = position_error(ticks.x[rows], ticks.y[rows])
    assert tick_error < 0.01
    assert position_error(batch.x, batch.y) < 3 * tick_error + 1e-3
    assert batch.vx == pytest.approx(reference.vx[rows], abs=2e-4)
    assert batch.yaw_rate == pytest.approx(reference.yaw_rate[rows], abs=2e-4)
    assert batch.command_left == pytest.approx(ticks.command_left[rows])
    assert batch.substeps.sum() < ticks.substeps.sum() / 3


def test_steps_grow_once_the_motion_is_settled() -> None:
    constant = CommandProfile.constant(60.0, rpm(60), rpm(120))
    ticks = simulate(constant)
    batch = simulate_batch(constant)
    assert len(batch.time) == 2  # initial and final state only
    assert batch.substeps.sum() < ticks.substeps.sum() / 5
    final, reference = batch.final_state(), ticks.final_state()
    assert np.hypot(final.x - reference.x, final.y - reference.y) < 1e-3
    assert final.yaw_rate == pytest.approx(reference.yaw_rate, abs=1e-6)


def test_ramps_are_followed_tick_by_tick() -> None:
    ramp = CommandProfile((Segment(1.0, 0.0, 0.0), Segment(2.0, 10.0, 12.0, ramp=True)))
    batch = simulate_batch(ramp, output_interval=0.5)
    ticks = simulate(ramp)
    assert batch.substeps[2:6].sum() >= 200  # at least one substep per tick of the ramp
    assert batch.x == pytest.approx(ticks.x[::50], abs=1e-5)


def test_with_a_dead_time_every_tick_is_a_step() -> None:
    model = vehicle_model(ModelParameters(command_dead_time=0.05))
    ticks = simulate(PROFILE, model)
    batch = simulate_batch(PROFILE, model, output_interval=2.0)
    assert batch.x.tolist() == ticks.x[::200].tolist()


@pytest.mark.parametrize("interval", [0.0, -1.0, float("nan")])
def test_an_invalid_output_interval_is_refused(interval: float) -> None:
    with pytest.raises(ValueError, match="output_interval"):
        simulate_batch(PROFILE, output_interval=interval)
