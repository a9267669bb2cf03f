"""ROS 2 parameter declarations derived from the parameter tables (the only ROS view of them)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, TypeVar

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)

from skidsteer_sim.parameters import (
    DeclaredParameter,
    ParameterValue,
    declared_parameters,
)

Table = TypeVar("Table")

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
        else _ROS_TYPES[declared.kind],
        description=f"{spec.description}{unit}",
        additional_constraints=f"allowed: {spec.allowed()}",
        read_only=spec.read_only,
    )
    if spec.minimum is not None and spec.maximum is not None and not declared.is_string_array:
        if declared.kind is int:
            result.integer_range = [
                IntegerRange(from_value=int(spec.minimum), to_value=int(spec.maximum), step=1)
            ]
        elif declared.kind in (float, tuple):
            result.floating_point_range = [
                FloatingPointRange(from_value=spec.minimum, to_value=spec.maximum, step=0.0)
            ]
    return result


def to_ros_value(value: ParameterValue) -> Any:
    """A table value as rclpy stores it (tuples become lists of floats)."""
    return list(value) if isinstance(value, tuple) else value


def parameters_of(tables: Iterable[type[Any]]) -> dict[str, tuple[type[Any], DeclaredParameter]]:
    """Name -> (table, declaration) for every parameter of ``tables``."""
    return {item.name: (table, item) for table in tables for item in declared_parameters(table)}
