"""A missing optional dependency gives one line naming what to install, never a traceback.

Each case runs a fresh interpreter in which the module cannot be imported (its sys.modules
entry set to None, which makes ``import`` raise ImportError as for a package not installed).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.process


def run_without(module: str, code: str) -> subprocess.CompletedProcess[str]:
    """Run ``code`` in a fresh interpreter where ``module`` is not importable."""
    prelude = f"import sys\nsys.modules[{module!r}] = None\n"
    return subprocess.run(
        [sys.executable, "-c", prelude + code],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_analysis_without_matplotlib_names_the_extra_before_any_work(tmp_path: Path) -> None:
    code = (
        "from skidsteer_sim.cli.analyze import main\n"
        f"raise SystemExit(main([{str(tmp_path / 'no_such_bag')!r}]))\n"
    )
    result = run_without("matplotlib", code)
    assert result.returncode == 2, result.stderr  # refused before the bag is even read
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "'matplotlib'" in lines[0] and "pip install 'skidsteer_sim[analysis]'" in lines[0]
    assert "--no-figures" in lines[0]


def test_track_table_plot_without_matplotlib_names_the_extra(tmp_path: Path) -> None:
    code = (
        "from skidsteer_sim.cli.track_table import main\n"
        f"raise SystemExit(main(['--plot', {str(tmp_path / 'table.png')!r}]))\n"
    )
    result = run_without("matplotlib", code)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and "skidsteer_sim[analysis]" in result.stderr


def test_calibrate_plot_without_matplotlib_names_the_extra_before_reading(tmp_path: Path) -> None:
    code = (
        "from skidsteer_sim.cli.calibrate import main\n"
        f"raise SystemExit(main([{str(tmp_path / 'no_such_bag')!r}, '--params-file', "
        f"'robot.yaml', '--plot', {str(tmp_path / 'fit.png')!r}]))\n"
    )
    result = run_without("matplotlib", code)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and "skidsteer_sim[analysis]" in result.stderr


def test_track_table_without_matplotlib_still_prints_the_table() -> None:
    code = "from skidsteer_sim.cli.track_table import main\nraise SystemExit(main([]))\n"
    result = run_without("matplotlib", code)
    assert result.returncode == 0, result.stderr
    assert "Effective track multiplier" in result.stdout


def test_node_without_rclpy_names_both_ways_to_get_it() -> None:
    code = "from skidsteer_sim.node_entry_point import main\nraise SystemExit(main([]))\n"
    result = run_without("rclpy", code)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("skidsteer_sim_node: the ROS 2 Python package 'rclpy'")
    assert "source /opt/ros/jazzy/setup.bash" in lines[0]
    assert "pip install 'skidsteer_sim[ros]'" in lines[0]


def test_the_installed_executable_is_the_entry_point() -> None:
    """The console script goes through the entry point that catches a missing ROS 2."""
    script = Path(sys.executable).with_name("skidsteer_sim_node").read_text()
    assert "from skidsteer_sim.node_entry_point import main" in script


def test_node_without_tf2_msgs_says_once_that_tf_is_off_and_runs() -> None:
    scenario = Path(__file__).resolve().parent.parent / "config" / "scenarios" / "straight.yaml"
    code = (
        "sys.modules['robot_localization'] = None\n"
        "from skidsteer_sim.node_entry_point import main\n"
        "raise SystemExit(main(['--ros-args', '-p', 'fast_mode:=true', '-p', "
        f"'scenario_file:={scenario}', '-p', 'shutdown_after_scenario:=true']))\n"
    )
    result = run_without("tf2_msgs", code)
    assert result.returncode == 0, result.stderr
    tf_lines = [line for line in result.stderr.splitlines() if "/tf is off" in line]
    assert len(tf_lines) == 1, result.stderr
    assert "skidsteer_sim_build_interfaces" in tf_lines[0] and "tf2_msgs" in tf_lines[0]
    assert "~/set_pose is off" in result.stderr
