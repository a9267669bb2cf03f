"""The generated URDF, read by a real URDF parser (yourdfpy)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yourdfpy

from skidsteer_sim.cli.params_file import tables_from_params_file
from skidsteer_sim.description import robot_description, wheel_link_names
from skidsteer_sim.model import model_parameters
from skidsteer_sim.model.vehicle import wheel_positions
from skidsteer_sim.runtime import NodeParameters

HUSKY = Path(__file__).resolve().parent.parent / "config" / "robots" / "husky.yaml"


def _parse(urdf: str, tmp_path: Path) -> yourdfpy.URDF:
    path = tmp_path / "robot.urdf"
    path.write_text(urdf)
    return yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=True)


def test_urdf_has_the_base_and_four_continuous_wheel_joints_at_the_wheel_positions(
    tmp_path: Path,
) -> None:
    model_params = model_parameters(com_offset_x=0.05)
    node_params = NodeParameters(tf_frame_prefix="r1/")
    robot = _parse(robot_description(model_params, node_params), tmp_path)
    assert robot.validate()
    assert robot.base_link == "r1/base_link"
    assert [joint for joint in robot.actuated_joint_names] == list(node_params.wheel_joint_names)
    for joint_name, link, (x, y) in zip(node_params.wheel_joint_names,
                                        wheel_link_names(node_params),
                                        wheel_positions(model_params), strict=True):  # fmt: skip
        joint = robot.joint_map[joint_name]
        assert joint.type == "continuous" and list(joint.axis) == [0, 1, 0]
        assert joint.child == f"r1/{link}"
        np.testing.assert_allclose(robot.get_transform(f"r1/{link}")[:3, 3], [x, y, 0.0])
    masses = [link.inertial.mass for link in robot.robot.links]
    assert sum(masses) == pytest.approx(model_params.mass)
    assert robot.link_map["r1/base_link"].inertial.inertia[2, 2] == model_params.yaw_inertia


def test_skidsteer_sim_urdf_prints_the_same_urdf_for_a_preset() -> None:
    printed = subprocess.run(
        [sys.executable, "-m", "skidsteer_sim.cli.urdf", "--params-file", str(HUSKY)],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    model_params, node_params = tables_from_params_file(HUSKY)
    assert printed == robot_description(model_params, node_params)


def test_skidsteer_sim_urdf_refuses_a_missing_file_in_one_line() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "skidsteer_sim.cli.urdf", "--params-file", "/nonexistent.yaml"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "/nonexistent.yaml" in result.stderr
