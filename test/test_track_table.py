"""skidsteer_sim_track_table: the multiplier sweep and its CLI (no ROS)."""

from __future__ import annotations

from pathlib import Path

import pytest

from skidsteer_sim.cli.track_table import format_table, sweep
from skidsteer_sim.cli.track_table import main as track_table
from skidsteer_sim.model import (
    ModelParameters,
    fit_track_multiplier,
    solve_steady_state,
    vehicle_model,
)

RESOURCES = Path(__file__).parent / "resources"


def test_track_table_shows_the_geometric_multiplier(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    rows = sweep(ModelParameters(), mean_rim_speed=0.5)
    gentle = rows[0][1]
    assert gentle is not None
    assert gentle.reached.effective_track_multiplier == pytest.approx(
        1 + 0.28**2 / 0.43**2, rel=2e-3
    )
    assert (
        track_table(
            [
                "--params-file",
                str(RESOURCES / "custom_robot.yaml"),
                "--plot",
                str(tmp_path / "t.png"),
            ]
        )
        == 0
    )
    output = capsys.readouterr().out
    assert "1 + L^2/W^2 = 1.424" in output and (tmp_path / "t.png").exists()
    assert track_table(["--speed", "-1"]) == 2


def test_rows_with_several_stable_equilibria_are_marked(capsys: pytest.CaptureFixture[str]) -> None:
    paper = ModelParameters(tyre_force_law="paper")
    rows = sweep(paper, mean_rim_speed=0.5, ratios=(0.1, 1.5))
    gentle, reversing = rows[0][1], rows[1][1]
    assert gentle is not None and not gentle.several
    assert reversing is not None and reversing.several
    table = format_table(paper, rows, 0.5)
    assert table.splitlines()[4].endswith(" *")  # the k = 1.50 row
    assert "k = 1.50: also stable at yaw rate" in table


def test_given_operating_points_get_their_steady_states_and_one_multiplier(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert track_table(["--wheel-speeds=-2,4 1,3 0,5 3,3"]) == 0
    output = capsys.readouterr().out
    params = ModelParameters()
    left, right = [-2.0, 1.0, 0.0, 3.0], [4.0, 3.0, 5.0, 3.0]
    rates = [solve_steady_state(a, b, vehicle_model(params)).yaw_rate for a, b in zip(left, right,
             strict=True)]  # fmt: skip
    expected = fit_track_multiplier(left, right, rates, params)
    assert f"(least squares on the yaw rate): {expected:.4f}" in output
    assert len(output.strip().splitlines()) == 6  # header, four points, the multiplier
    assert track_table(["--wheel-speeds", "1,x"]) == 2
    assert "--wheel-speeds: '1,x' is invalid" in capsys.readouterr().err
