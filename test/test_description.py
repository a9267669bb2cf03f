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
from skidsteer_sim.parameter_spec import ParameterError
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
    footprint = robot.joint_map["r1/base_footprint_joint"]
    assert footprint.type == "fixed" and footprint.parent == "r1/base_link"
    np.testing.assert_allclose(
        robot.get_transform("r1/base_footprint")[:3, 3], [0.0, 0.0, -model_params.wheel_radius]
    )


PRESETS = sorted((HUSKY.parent).glob("*.yaml"))


def _totals(robot: yourdfpy.URDF) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, mass centre and inertia about base_link's origin of every link, from the URDF."""
    mass, moment, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    for link in robot.robot.links:
        if link.inertial is None:
            continue
        pose = robot.get_transform(link.name) @ link.inertial.origin
        rotation, centre = pose[:3, :3], pose[:3, 3]
        part = link.inertial.mass
        mass += part
        moment += part * centre
        inertia += rotation @ link.inertial.inertia @ rotation.T
        inertia += part * (centre @ centre * np.eye(3) - np.outer(centre, centre))
    return mass, moment / mass, inertia


@pytest.mark.parametrize("preset", PRESETS, ids=[path.stem for path in PRESETS])
def test_every_link_is_physically_valid_and_the_links_add_up_to_the_model(
    preset: Path, tmp_path: Path
) -> None:
    """Each link as Gazebo, MuJoCo and Drake check it, and the links' sum as the model says.

    Positive masses, principal moments positive and within the triangle inequality; the
    links' mass and yaw inertia are ``mass`` and ``yaw_inertia``, and their mass centre is
    under base_link's origin (at the axles' height) at ``com_height`` above the ground.
    """
    model_params, node_params = tables_from_params_file(preset)
    robot = _parse(robot_description(model_params, node_params), tmp_path)
    assert robot.validate()
    for link in robot.robot.links:
        if link.inertial is None:
            assert link.name == node_params.footprint_frame_id  # a frame, no body
            continue
        assert link.inertial.mass > 0.0, link.name
        moments = np.linalg.eigvalsh(link.inertial.inertia)
        assert moments.min() > 0.0, link.name  # positive definite
        assert moments[0] + moments[1] >= moments[2], link.name  # triangle inequality
    mass, centre, inertia = _totals(robot)
    assert mass == pytest.approx(model_params.mass, rel=1e-9)
    height = model_params.com_height
    above = height - model_params.wheel_radius if height else 0.0  # 0: not given, as before
    np.testing.assert_allclose(centre, [0.0, 0.0, above], atol=1e-9)
    assert inertia[2, 2] == pytest.approx(model_params.yaw_inertia, rel=1e-9)
    for link in wheel_link_names(node_params):
        assert robot.link_map[link].inertial.mass == model_params.wheel_link_mass


def test_the_husky_wheels_weigh_what_its_urdf_says() -> None:
    model_params, _node_params = tables_from_params_file(HUSKY)
    assert model_params.wheel_mass == 2.637  # husky_description's wheel.urdf.xacro


def test_wheels_heavier_than_the_totals_allow_are_refused_naming_wheel_mass() -> None:
    with pytest.raises(ParameterError, match="'wheel_mass' = 1.5 kg .* mass = 5 kg"):
        model_parameters(wheel_mass=1.5)
    with pytest.raises(ParameterError, match="'wheel_mass' = 1.0 kg .* yaw_inertia = 0.05"):
        model_parameters(wheel_mass=1.0, yaw_inertia=0.05)


def test_a_footprint_frame_equal_to_the_base_frame_is_refused() -> None:
    with pytest.raises(ParameterError, match="'footprint_frame_id' = 'base_link'"):
        NodeParameters(footprint_frame_id="base_link")
    with pytest.raises(ParameterError, match="'base_frame_id' = 'odom'"):
        NodeParameters(base_frame_id="odom")
    automatic = model_parameters(track_width=10.0, wheel_radius=2.0)  # wheels far out
    assert automatic.wheels_yaw_inertia == pytest.approx(0.5 * automatic.yaw_inertia)
    assert model_parameters().wheel_link_mass == pytest.approx(0.05)  # 1 % of 5 kg
    assert "base_footprint" not in robot_description(
        model_parameters(), NodeParameters(footprint_frame_id="")
    )


@pytest.mark.process
def test_skidsteer_sim_urdf_prints_the_same_urdf_for_a_preset() -> None:
    printed = subprocess.run(
        [sys.executable, "-m", "skidsteer_sim.cli.urdf", "--params-file", str(HUSKY)],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    model_params, node_params = tables_from_params_file(HUSKY)
    assert printed == robot_description(model_params, node_params)


@pytest.mark.process
def test_skidsteer_sim_urdf_refuses_a_missing_file_in_one_line() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "skidsteer_sim.cli.urdf", "--params-file", "/nonexistent.yaml"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "/nonexistent.yaml" in result.stderr
