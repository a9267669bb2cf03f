"""skidsteer_sim_track_table: the multiplier sweep and its CLI (no ROS)."""

from __future__ import annotations

from pathlib import Path

import pytest

from skidsteer_sim.cli.track_table import main as track_table
from skidsteer_sim.cli.track_table import sweep
from skidsteer_sim.model import ModelParameters

RESOURCES = Path(__file__).parent / "resources"


def test_track_table_shows_the_geometric_multiplier(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    rows = sweep(ModelParameters(), mean_rim_speed=0.5)
    gentle = rows[0][1]
    assert gentle is not None
    assert gentle.effective_track_multiplier == pytest.approx(1 + 0.28**2 / 0.43**2, rel=2e-3)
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
    assert track_table(["--speed", "-1"]) == 1
