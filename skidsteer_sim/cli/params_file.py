"""The model parameters of a ROS params file, for the tools that take ``--params-file``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from skidsteer_sim.model import ModelParameters
from skidsteer_sim.parameter_spec import ParameterError, declared_parameters, from_mapping
from skidsteer_sim.runtime import NodeParameters
from skidsteer_sim.runtime.ros_arguments import load_params_file, unknown_parameter
from skidsteer_sim.runtime.tables import PARAMETER_TABLES, check_together

__all__ = ["model_from_params_file", "ros_parameters_of", "tables_from_params_file"]


def model_from_params_file(path: Path) -> ModelParameters:
    """The model parameters of a ROS params file (``/**`` or any node's ros__parameters)."""
    return tables_from_params_file(path)[0]


def ros_parameters_of(path: Path) -> dict[str, Any]:
    """The first ros__parameters section of a ROS params file (``/**`` or any node's).

    Read as the node reads it (:func:`load_params_file`: UTF-8, YAML, a key given twice
    refused, each with the file and line), so a tool refuses what the node refuses.
    """
    sections = load_params_file(path)
    if not sections:
        raise ParameterError(f"{path}: no ros__parameters section")
    return dict(next(iter(sections.values())))


def tables_from_params_file(path: Path) -> tuple[ModelParameters, NodeParameters]:
    """Both parameter tables of a ROS params file; a name of neither is refused (a typo)."""
    section = ros_parameters_of(path)
    known = [item.name for table in PARAMETER_TABLES for item in declared_parameters(table)]
    for name in section:
        reason = unknown_parameter(name, known)
        if reason:
            raise ParameterError(f"--params-file {path}: {reason}")
    tables = []
    for table in PARAMETER_TABLES:
        names = {item.name for item in declared_parameters(table)}
        values = {name: value for name, value in section.items() if name in names}
        tables.append(from_mapping(table, values))
    model_params, node_params = tables
    assert isinstance(model_params, ModelParameters) and isinstance(node_params, NodeParameters)
    try:
        check_together(model_params, node_params)
    except ParameterError as error:
        raise ParameterError(f"--params-file {path}: {error}") from None
    return model_params, node_params
