"""The node's command line checked before rcl sees it: params files, unknown parameter names.

rcl reports a missing or malformed params file, or an array that mixes integers and
floats, as an exception with its C source location; these checks say the same in one line
that names the file, the line and what is allowed.  No ROS imports here.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import yaml

from skidsteer_sim.errors import InputError

# Parameters every rclpy node has (declared by rclpy itself, not by the tables).
ROS_OWN_PARAMETERS = ("use_sim_time", "start_type_description_service")
ROS_OWN_PREFIXES = ("qos_overrides.",)


class RosArgumentError(InputError, ValueError):
    """A params file or parameter name that cannot work (the message names it)."""


def params_files(arguments: Sequence[str]) -> list[Path]:
    """The ``--params-file`` paths among the ROS arguments of a command line."""
    files, in_ros_arguments = [], False
    for index, argument in enumerate(arguments):
        if argument == "--ros-args":
            in_ros_arguments = True
        elif argument == "--":
            in_ros_arguments = False
        elif in_ros_arguments and argument == "--params-file" and index + 1 < len(arguments):
            files.append(Path(arguments[index + 1]))
    return files


def check_parameter_overrides(arguments: Sequence[str]) -> None:
    """Each ``-p`` of the ROS arguments is NAME:=VALUE with both parts.

    rcl logs an ERROR line of its own before refusing an empty one; refused here first.
    """
    in_ros_arguments = False
    for index, argument in enumerate(arguments):
        if argument == "--ros-args":
            in_ros_arguments = True
        elif argument == "--":
            in_ros_arguments = False
        elif in_ros_arguments and argument in ("-p", "--param"):
            rule = arguments[index + 1] if index + 1 < len(arguments) else ""
            name, separator, value = rule.partition(":=")
            if not (name and separator and value):
                raise RosArgumentError(
                    f"{argument} {rule!r}: a parameter override is NAME:=VALUE, with a value "
                    "(YAML: 0.1, true, 'text', [1, 2])"
                )


def _line(node: yaml.Node) -> int:
    return int(node.start_mark.line) + 1


def _check_array(path: Path, name: str, node: yaml.SequenceNode) -> None:
    """Refuse an array that mixes integers and floats (rcl needs one type per array)."""
    kinds = set()
    for item in node.value:
        if isinstance(item, yaml.ScalarNode):
            kinds.add(item.tag.rsplit(":", 1)[-1])
    if {"int", "float"} <= kinds:
        raise RosArgumentError(
            f"{path}:{_line(node)}: parameter '{name}' mixes integers and floats; ROS needs "
            "one type per array: write every number with a decimal point (1.0, not 1)"
        )


def load_params_file(path: Path) -> dict[str, dict[str, Any]]:
    """Node key -> its ros__parameters of a ROS params file, checked as rcl would."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise RosArgumentError(f"--params-file {path}: cannot read it: {reason}") from error
    loader = yaml.SafeLoader(text)  # one parse: nodes for the checks, values built from them
    try:
        root = loader.get_single_node()
        return _sections(path, root, loader)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = mark.line + 1 if mark is not None else 1
        problem = getattr(error, "problem", None) or error
        raise RosArgumentError(f"{path}:{line}: not valid YAML: {problem}") from error
    finally:
        loader.dispose()


def _sections(path: Path, root: yaml.Node | None, loader: yaml.SafeLoader) -> dict[str, Any]:
    """Node key -> flattened ros__parameters of a composed params file."""
    shape = "a mapping of node names to {ros__parameters: {name: value}}"
    if not isinstance(root, yaml.MappingNode):
        raise RosArgumentError(f"{path}:1: a params file is {shape}")
    sections: dict[str, dict[str, Any]] = {}
    for key, value in root.value:
        node_key = str(key.value)
        if node_key in sections:
            raise RosArgumentError(f"{path}:{_line(key)}: node key '{node_key}' is given twice")
        parameters = None
        if isinstance(value, yaml.MappingNode):
            for inner_key, inner_value in value.value:
                if inner_key.value == "ros__parameters":
                    parameters = inner_value
        if not isinstance(parameters, yaml.MappingNode):
            raise RosArgumentError(f"{path}:{_line(key)}: '{node_key}' has no ros__parameters "
                                   f"mapping (a params file is {shape})")  # fmt: skip
        sections[node_key] = _flatten(path, parameters, "", loader)
    return sections


def _flatten(
    path: Path, node: yaml.MappingNode, prefix: str, loader: yaml.SafeLoader
) -> dict[str, Any]:
    """Nested mappings become dotted names (linear.x.max_velocity), as rcl reads them."""
    values: dict[str, Any] = {}
    for key, value in node.value:
        name = f"{prefix}{key.value}"
        if name in values or any(known.startswith(f"{name}.") for known in values):
            raise RosArgumentError(f"{path}:{_line(key)}: '{name}' is given twice")
        if isinstance(value, yaml.MappingNode):
            values.update(_flatten(path, value, f"{name}.", loader))
            continue
        if isinstance(value, yaml.SequenceNode):
            _check_array(path, name, value)
        values[name] = loader.construct_object(value, deep=True)
    return values


def key_pattern(node_key: str) -> re.Pattern[str]:
    """A params-file node key (``/**``, ``/*/name``, ``name``) as a regex on a node's FQN."""
    tokens = node_key.strip("/").split("/") if node_key.strip("/") else []
    parts = []
    for token in tokens:
        if token == "**":
            parts.append(r"(?:/[^/]+)*")
        elif token == "*":
            parts.append(r"/[^/]+")
        else:
            parts.append("/" + re.escape(token))
    return re.compile("".join(parts) or "/")


def applying_sections(
    sections: dict[str, dict[str, Any]], fully_qualified_name: str
) -> dict[str, dict[str, Any]]:
    """The sections of a params file that apply to the node ``fully_qualified_name``."""
    return {key: values for key, values in sections.items()
            if key_pattern(key).fullmatch(fully_qualified_name)}  # fmt: skip


ParamsFiles = dict[Path, dict[str, dict[str, Any]]]  # file -> node key -> parameters


def check_params_files(arguments: Sequence[str]) -> ParamsFiles:
    """Every ``--params-file`` of the command line, loaded, and every ``-p`` well formed.

    RosArgumentError if one fails, before rcl sees them.
    """
    check_parameter_overrides(arguments)
    return {path: load_params_file(path) for path in params_files(arguments)}


def unused_params_files(files: ParamsFiles, fully_qualified_name: str) -> list[str]:
    """One warning per params file that sets no parameter of this node."""
    warnings = []
    for path, sections in files.items():
        applying = applying_sections(sections, fully_qualified_name)
        if not any(applying.values()):
            keys = ", ".join(f"'{key}'" for key in sections) or "none"
            warnings.append(f"--params-file {path}: sets no parameter of {fully_qualified_name} "
                            f"(its node keys: {keys}; '/**' applies to every node)")  # fmt: skip
    return warnings


def unknown_parameter(name: str, known: Iterable[str]) -> str | None:
    """Why ``name`` is refused (with the closest known name), or None if it is known."""
    known = list(known)
    if name in known or name in ROS_OWN_PARAMETERS or name.startswith(ROS_OWN_PREFIXES):
        return None
    close = difflib.get_close_matches(name, known, n=1)
    hint = f" — did you mean '{close[0]}'?" if close else " (see README.md: parameters)"
    return f"unknown parameter '{name}'{hint}"
