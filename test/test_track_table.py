"""skidsteer_sim_track_table: the multiplier sweep and its CLI (no ROS)."""

from __future__ import annotations

from pathlib import Path

import pytest

from skidsteer_sim.cli.track_table import format_table, sweep
from skidsteer_sim.cli.track_table import main as track_table
from skidsteer_sim.model import ModelParameters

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
