"""Scenario files: a wheel-speed command profile in YAML, checked with file and line.

Format (config/scenarios/ has examples)::

    name: paper_left_turn          # optional, for reports
    units: rpm                     # rpm or rad/s (default rad/s)
    segments:                      # played one after the other from t = 0
      - {duration: 20.0, left: 60, right: 120}
      - {duration: 2.0, left: 0, right: 0, ramp: true}   # linear from the previous speeds

After the last segment the last speeds are held.  No ROS imports here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml

from skidsteer_sim.errors import InputError
from skidsteer_sim.model import RAD_PER_S_PER_RPM, CommandProfile, Segment

UNITS = {"rpm": RAD_PER_S_PER_RPM, "rad/s": 1.0}
_TOP_KEYS = {"name", "units", "segments"}
_SEGMENT_KEYS = {"duration", "left", "right", "ramp"}


class ScenarioError(InputError, ValueError):
    """An invalid scenario file: the message starts with ``file:line:``."""


@dataclass(frozen=True)
class Scenario:
    """A named command profile read from a file."""

    name: str
    profile: CommandProfile
    source: Path


def _fail(path: Path, node: yaml.Node, reason: str) -> ScenarioError:
    return ScenarioError(f"{path}:{node.start_mark.line + 1}: {reason}")


def _mapping(path: Path, node: yaml.Node, what: str) -> dict[str, yaml.Node]:
    if not isinstance(node, yaml.MappingNode):
        raise _fail(path, node, f"{what} must be a mapping")
    items: dict[str, yaml.Node] = {}
    for key, value in node.value:
        if not isinstance(key, yaml.ScalarNode):
            raise _fail(path, key, f"{what}: keys must be names")
        items[key.value] = value
    return items


def _number(path: Path, node: yaml.Node, what: str) -> float:
    value = yaml.safe_load(yaml.serialize(node)) if isinstance(node, yaml.ScalarNode) else None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        shown = node.value if isinstance(node, yaml.ScalarNode) else "a collection"
        raise _fail(path, node, f"{what} must be a finite number, not {shown!r}")
    return float(value)


def _segment(path: Path, node: yaml.Node, scale: float, index: int) -> Segment:
    items = _mapping(path, node, f"segment {index + 1}")
    unknown = sorted(set(items) - _SEGMENT_KEYS)
    if unknown:
        raise _fail(
            path,
            items[unknown[0]],
            f"segment {index + 1}: unknown key {unknown[0]!r} "
            "(allowed: duration, left, right, ramp)",
        )
    for required in ("duration", "left", "right"):
        if required not in items:
            raise _fail(path, node, f"segment {index + 1}: missing {required!r}")
    duration = _number(path, items["duration"], "duration")
    if duration <= 0.0:
        raise _fail(path, items["duration"], f"duration must be > 0 s, not {duration:g}")
    ramp = False
    if "ramp" in items:
        ramp_value = yaml.safe_load(yaml.serialize(items["ramp"]))
        if not isinstance(ramp_value, bool):
            raise _fail(path, items["ramp"], "ramp must be true or false")
        ramp = ramp_value
    left = _number(path, items["left"], "left") * scale
    right = _number(path, items["right"], "right") * scale
    return Segment(duration, left, right, ramp=ramp)


def load_scenario(path: str | Path) -> Scenario:
    """Read and check a scenario file; raises ScenarioError with file, line and reason."""
    source = Path(path)
    try:
        text = source.read_text()
    except OSError as error:
        raise ScenarioError(f"{source}: cannot read the scenario file: {error.strerror}") from error
    try:
        root = yaml.compose(text)
    except yaml.YAMLError as error:
        line = getattr(getattr(error, "problem_mark", None), "line", 0) + 1
        raise ScenarioError(
            f"{source}:{line}: not valid YAML: {getattr(error, 'problem', error)}"
        ) from error
    if root is None:
        raise ScenarioError(f"{source}:1: empty scenario file")
    items = _mapping(source, root, "the scenario")
    unknown = sorted(set(items) - _TOP_KEYS)
    if unknown:
        raise _fail(
            source,
            items[unknown[0]],
            f"unknown key {unknown[0]!r} (allowed: name, units, segments)",
        )
    units = items.get("units")
    unit = "rad/s" if units is None else str(units.value)
    if unit not in UNITS:
        assert units is not None
        raise _fail(source, units, f"units must be 'rpm' or 'rad/s', not {unit!r}")
    segments = items.get("segments")
    if segments is None:
        raise _fail(source, root, "missing 'segments'")
    if not isinstance(segments, yaml.SequenceNode) or not segments.value:
        raise _fail(source, segments, "'segments' must be a non-empty list")
    profile = CommandProfile(
        tuple(
            _segment(source, node, UNITS[unit], index) for index, node in enumerate(segments.value)
        )
    )
    name_node = items.get("name")
    name = source.stem if name_node is None else str(name_node.value)
    return Scenario(name=name, profile=profile, source=source)
