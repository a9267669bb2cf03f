"""The parameter tables as ROS 2 parameters: descriptors, values, and the start-up overrides."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)
from rclpy.node import Node

from skidsteer_sim.model import ModelParameters
from skidsteer_sim.parameter_spec import (
    DeclaredParameter,
    ParameterValue,
    declared_parameters,
    from_mapping,
)
from skidsteer_sim.runtime import NodeParameters
from skidsteer_sim.runtime.tables import PARAMETER_TABLES, check_together

Tables = tuple[ModelParameters, NodeParameters]

_ROS_TYPES = {
    float: ParameterType.PARAMETER_DOUBLE,
    int: ParameterType.PARAMETER_INTEGER,
    bool: ParameterType.PARAMETER_BOOL,
    str: ParameterType.PARAMETER_STRING,
    tuple: ParameterType.PARAMETER_DOUBLE_ARRAY,
}


def descriptor(declared: DeclaredParameter) -> ParameterDescriptor:
    """ParameterDescriptor with type, description (unit, allowed values) and range."""
    spec = declared.spec
    unit = f" Unit: {spec.unit}." if spec.unit else ""
    result = ParameterDescriptor(
        name=declared.name,
        type=ParameterType.PARAMETER_STRING_ARRAY
        if declared.is_string_array
        else _ROS_TYPES[declared.value_type],
        description=f"{spec.text()}{unit}",
        additional_constraints=f"allowed: {spec.allowed()}",
        read_only=spec.read_only,
    )
    if spec.minimum is not None and spec.maximum is not None and not declared.is_string_array:
        if declared.value_type is int:
            result.integer_range = [
                IntegerRange(from_value=int(spec.minimum), to_value=int(spec.maximum), step=1)
            ]
        elif declared.value_type in (float, tuple):
            result.floating_point_range = [
                FloatingPointRange(from_value=spec.minimum, to_value=spec.maximum, step=0.0)
            ]
    return result


def to_ros_value(value: ParameterValue) -> Any:
    """A table value as rclpy stores it (tuples become lists)."""
    return list(value) if isinstance(value, tuple) else value


def parameters_of(tables: Iterable[type[Any]]) -> dict[str, tuple[type[Any], DeclaredParameter]]:
    """Name -> (table, declaration) for every parameter of ``tables``."""
    return {item.name: (table, item) for table in tables for item in declared_parameters(table)}


PARAMETERS = parameters_of(PARAMETER_TABLES)


def start_up_overrides(node: Node) -> dict[str, Any]:
    """The values given at start (``-p``, ``--params-file``, ``parameter_overrides``) by name.

    rclpy has no public view of the overrides before declaration: ``declare_parameter``
    applies them itself, checks them against the descriptor with its own message (not one
    that names the allowed range in our words) and refuses an integer for a double.  So
    this one function reads rclpy's ``Node._parameter_overrides``;
    test_ros_parameters checks it on the installed rclpy, so an upgrade that renames it
    fails loudly there.
    """
    overrides: Mapping[str, Any] = node._parameter_overrides
    return {name: parameter.value for name, parameter in overrides.items()}


def tables_from(values: Mapping[str, ParameterValue], base: Tables | None = None) -> Tables:
    """Both tables from validated ``values`` by name, on top of ``base`` (or the defaults)."""
    grouped: dict[type, dict[str, ParameterValue]] = {ModelParameters: {}, NodeParameters: {}}
    for name, value in values.items():
        grouped[PARAMETERS[name][0]][name] = value
    model_base, node_base = base if base is not None else (None, None)
    model_params = from_mapping(ModelParameters, grouped[ModelParameters], base=model_base)
    node_params = from_mapping(NodeParameters, grouped[NodeParameters], base=node_base)
    check_together(model_params, node_params)
    return model_params, node_params


def declare_tables(node: Node) -> Tables:
    """Check the start-up overrides with the tables' messages, then declare every parameter.

    Raises ParameterError (naming the parameter, value and allowed range) on a bad value.
    """
    overrides = start_up_overrides(node)
    values: dict[str, ParameterValue] = {
        name: declared.coerce(overrides[name]) if name in overrides else declared.default
        for name, (_table, declared) in PARAMETERS.items()
    }
    tables = tables_from(values)
    node.declare_parameters(
        "",
        [
            (name, to_ros_value(values[name]), descriptor(declared))
            for name, (_table, declared) in PARAMETERS.items()
        ],
        ignore_override=True,
    )
    return tables


def tables_with(changes: Iterable[Any], current: Tables) -> Tables:
    """``current`` with the rclpy Parameters ``changes`` applied; raises ParameterError."""
    values = {
        change.name: PARAMETERS[change.name][1].coerce(change.value)
        for change in changes
        if change.name in PARAMETERS
    }
    return tables_from(values, current)


def ros_parameter_refusal(error: Exception) -> str:
    """One line for a ROS parameter rclpy refuses at start (use_sim_time:=abc: its type)."""
    reason = str(error.args[0] if error.args else error)
    return f"invalid ROS parameter: {reason} (see --ros-args -p NAME:=VALUE)"
