"""The model parameters of a ROS params file, for the tools that take ``--params-file``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from skidsteer_sim.model import ModelParameters
from skidsteer_sim.parameter_spec import ParameterError, declared_parameters, from_mapping
from skidsteer_sim.runtime import NodeParameters

__all__ = ["model_from_params_file", "ros_parameters_of", "tables_from_params_file"]


def model_from_params_file(path: Path) -> ModelParameters:
    """The model parameters of a ROS params file (``/**`` or any node's ros__parameters)."""
    return tables_from_params_file(path)[0]


def ros_parameters_of(path: Path) -> dict[str, Any]:
    """The first ros__parameters section of a ROS params file (``/**`` or any node's)."""
    try:
        document: Any = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ParameterError(f"{path}: cannot read the params file ({error})") from error
    sections = [
        node["ros__parameters"]
        for node in (document.values() if isinstance(document, dict) else ())
        if isinstance(node, dict) and "ros__parameters" in node
    ]
    if not sections:
        raise ParameterError(f"{path}: no ros__parameters section")
    return dict(sections[0])


def tables_from_params_file(path: Path) -> tuple[ModelParameters, NodeParameters]:
    """Both parameter tables of a ROS params file; names of neither table are left out."""
    section = ros_parameters_of(path)
    tables = []
    for table in (ModelParameters, NodeParameters):
        names = {item.name for item in declared_parameters(table)}
        values = {name: value for name, value in section.items() if name in names}
        tables.append(from_mapping(table, values))
    model_params, node_params = tables
    assert isinstance(model_params, ModelParameters) and isinstance(node_params, NodeParameters)
    return model_params, node_params
