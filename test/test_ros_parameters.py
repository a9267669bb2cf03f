"""The tables as ROS parameters, and the one private rclpy attribute the node relies on."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from rcl_interfaces.msg import ParameterType
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter

from skidsteer_sim.ros.parameters import PARAMETERS, descriptor, start_up_overrides
from skidsteer_sim.testing.process import next_domain_id

pytestmark = pytest.mark.ros


@pytest.fixture
def context() -> Iterator[Context]:
    context = Context()
    rclpy.init(context=context, domain_id=next_domain_id())
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


def test_installed_rclpy_still_exposes_the_start_up_overrides(context: Context) -> None:
    """Rclpy has no public getter for overrides; if an upgrade renames it, this says so."""
    node = Node(
        "overrides_probe",
        context=context,
        cli_args=["--ros-args", "-p", "mass:=7.5", "-p", "max_substeps:=3"],
        parameter_overrides=[Parameter("model", value="reduced")],
    )
    try:
        assert start_up_overrides(node) == {"mass": 7.5, "max_substeps": 3, "model": "reduced"}
    finally:
        node.destroy_node()


def test_descriptors_carry_type_unit_range_and_read_only() -> None:
    _table, declared = PARAMETERS["friction_stiffness"]
    stiffness = descriptor(declared)
    assert stiffness.type == ParameterType.PARAMETER_DOUBLE
    assert "Unit: 1." in stiffness.description
    assert stiffness.additional_constraints == "allowed: 0 < value <= 50"
    assert (
        stiffness.floating_point_range[0].from_value,
        stiffness.floating_point_range[0].to_value,
    ) == (0.0, 50.0)
    joints = descriptor(PARAMETERS["wheel_joint_names"][1])
    assert joints.type == ParameterType.PARAMETER_STRING_ARRAY and joints.read_only
    substeps = descriptor(PARAMETERS["max_substeps"][1])
    assert substeps.type == ParameterType.PARAMETER_INTEGER
    assert substeps.integer_range[0].to_value == 100000
