"""tools/drive_run_bag.py: a DRIVE run's steps laid out in a bag, and what it refuses."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from drive_run_bag import BREAK, PERIOD_NS, DriveWindow, laid_out, main, read_drive_run
from real_run import GRASS
from rosbags.highlevel import AnyReader

from skidsteer_sim.errors import InputError
from skidsteer_sim.runtime import NodeParameters

WARTHOG = Path(__file__).resolve().parent.parent / "config" / "robots" / "warthog.yaml"


def _window(step: int, steady: bool, speed: float) -> DriveWindow:
    wheels = np.full((40, 2), speed)
    return DriveWindow(step, steady, wheels, wheels, (speed, 0.0, 0.0))


# steps 0 (transitory, steady), 1 (transitory, steady), 2 (steady)
WINDOWS = [_window(0, False, 1.0), _window(0, True, 1.0), _window(1, False, 2.0),
           _window(1, True, 2.0), _window(2, True, 3.0)]  # fmt: skip


def _first_message(bag: Path, topic: str) -> tuple[int, Any]:
    """The stamp and the message of the bag's first message on ``topic``."""
    with AnyReader([bag]) as reader:
        connection = next(c for c in reader.connections if c.topic == topic)
        _, stamp, raw = next(iter(reader.messages(connections=[connection])))
        return stamp, reader.deserialize(raw, connection.msgtype)


def test_the_checker_layout_puts_the_even_steps_back_to_back() -> None:
    placed = laid_out(WINDOWS, "checker")
    assert [item.window.step for item in placed] == [0, 0, 2]
    assert [item.first for item in placed] == [0, 40, 80]
    assert [item.referenced for item in placed] == [False, True, True]


def test_the_breaks_layout_pauses_between_two_steps() -> None:
    pause = round(BREAK * 1e9 / PERIOD_NS)
    assert [item.first for item in laid_out(WINDOWS, "breaks")] == [0, 40, 80 + pause]


def test_the_whole_layout_keeps_every_step_and_the_even_ones_references() -> None:
    placed = laid_out(WINDOWS, "whole")
    assert [item.first for item in placed] == [0, 40, 80, 120, 160]
    assert [item.referenced for item in placed] == [False, True, False, False, True]
    with pytest.raises(InputError, match="layout .odd. is invalid"):
        laid_out(WINDOWS, "odd")


def test_a_whole_run_bag_holds_every_sample_and_the_even_steps_references(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    windows = read_drive_run(GRASS)
    bag = tmp_path / "whole"
    assert main([str(GRASS), str(bag), "--layout", "whole", "--params-file", str(WARTHOG)]) == 0
    referenced = [w for w in windows if w.steady and w.step % 2 == 0]
    assert f"{len(windows)} windows (whole), {len(referenced)} with their reference" in (
        capsys.readouterr().out)  # fmt: skip
    samples = sum(len(window.wheels) for window in windows)
    with AnyReader([bag]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    stamp, first = _first_message(bag, "/joint_states")
    odom_stamp, reference = _first_message(bag, "/odom")
    assert counts["/joint_states"] == counts["/wheel_speed_cmd/left"] == samples
    assert counts["/odom"] == 40 * len(referenced)
    left, right = windows[0].wheels[0]
    assert list(first.name) == ["fl_wheel_jnt", "bl_wheel_jnt", "fr_wheel_jnt", "br_wheel_jnt"]
    assert list(first.velocity) == [left, left, right, right]
    assert first.header.stamp.sec * 10**9 + first.header.stamp.nanosec == stamp
    sample = (odom_stamp - stamp) // PERIOD_NS  # the first referenced window's first sample
    assert sample == 40 * windows.index(referenced[0])
    assert (reference.twist.twist.linear.x, reference.twist.twist.linear.y,
            reference.twist.twist.angular.z) == referenced[0].twist  # fmt: skip


def test_the_tool_refuses_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    existing = tmp_path / "bag"
    existing.mkdir()
    not_a_run = tmp_path / "other.csv"
    not_a_run.write_text("a,b\n1,2\n")
    misspelt = tmp_path / "robot.yaml"
    misspelt.write_text("/**:\n  ros__parameters:\n    wheel_joint_name: [a, b, c, d]\n")
    assert main([str(GRASS), str(existing)]) == 2
    assert main([str(tmp_path / "missing.csv"), str(tmp_path / "a")]) == 2
    assert main([str(not_a_run), str(tmp_path / "b"), "--params-file", str(WARTHOG)]) == 2
    assert main([str(GRASS), str(tmp_path / "c"), "--params-file", str(misspelt)]) == 2
    error = capsys.readouterr().err.splitlines()
    assert len(error) == 4 and all(line.startswith("drive_run_bag: ") for line in error)
    assert "exists already" in error[0] and "does not exist" in error[1]
    assert "is not a DRIVE-format run" in error[2]
    assert "unknown parameter 'wheel_joint_name'" in error[3]  # as the node refuses it
    assert not (tmp_path / "b").exists() and not (tmp_path / "c").exists()


def test_a_params_file_without_joint_names_gives_the_tables_default(tmp_path: Path) -> None:
    robot = tmp_path / "robot.yaml"
    robot.write_text("/**:\n  ros__parameters:\n    mass: 10.0\n")
    bag = tmp_path / "bag"
    assert main([str(GRASS), str(bag), "--params-file", str(robot)]) == 0
    _stamp, first = _first_message(bag, "/joint_states")
    assert tuple(first.name) == NodeParameters().wheel_joint_names
