"""Scenario files: a wheel-speed command profile in YAML, checked with file and line.

Format (config/scenarios/ has examples)::

    name: paper_left_turn          # optional, for reports
    units: rpm                     # rpm, rad/s (default), or top_speed: fractions of a top
                                   # wheel speed given when the file is played
    segments:                      # played one after the other from t = 0
      - {duration: 20.0, left: 60, right: 120}
      - {duration: 2.0, left: 0, right: 0, ramp: true}   # linear from the previous speeds

After the last segment the last speeds are held.  Numbers and booleans are read as YAML
1.2 has them (``1e3`` is a number, as in JSON); a key given twice in one mapping is refused.
Files are parsed with libyaml where PyYAML has it, in time linear in the size (about 4 s
for 100,000 segments); a file beyond :data:`MAX_FILE_BYTES`, :data:`MAX_SEGMENTS` segments
or :data:`MAX_DURATION` seconds is refused, before it is parsed where the size says so.  No ROS
imports here.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from skidsteer_sim.errors import InputError
from skidsteer_sim.model import RAD_PER_S_PER_RPM, CommandProfile, Segment

UNITS = {"rpm": RAD_PER_S_PER_RPM, "rad/s": 1.0}
MAX_SEGMENTS = 100_000  # PyYAML takes ~40 us per segment: a million would take a minute
MAX_FILE_BYTES = 8 * 1024 * 1024  # checked before parsing: ~180,000 segments of one line
MAX_DURATION = 1e9  # s (about 31 years): simulated nanoseconds stay far inside int64
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml: ~10x faster
# YAML 1.2 core schema, https://yaml.org/spec/1.2.2/#1032-tag-resolution
_INTEGER = re.compile(r"[-+]?[0-9]+")
_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")
_SPECIAL = re.compile(r"[-+]?\.(inf|Inf|INF)|\.(nan|NaN|NAN)")
_BOOLEANS = {"true": True, "True": True, "TRUE": True, "false": False, "False": False,
             "FALSE": False}  # fmt: skip
_TOP_KEYS = {"name", "units", "segments"}
_DURATION_KEY = re.compile(r"""["']?\bduration["']?\s*:""")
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
    lines: dict[str, int] = {}
    for key, value in node.value:
        if not isinstance(key, yaml.ScalarNode):
            raise _fail(path, key, f"{what}: keys must be names")
        if key.value in items:
            raise _fail(path, key, f"{what}: key {key.value!r} given twice (first on line "
                        f"{lines[key.value]})")  # fmt: skip
        items[key.value], lines[key.value] = value, key.start_mark.line + 1
    return items


def _plain(node: yaml.Node) -> str | None:
    """The text of an unquoted scalar (quoted text is never a number or a boolean)."""
    if isinstance(node, yaml.ScalarNode) and not node.style:  # None or "": plain
        return str(node.value)
    return None


def _number(path: Path, node: yaml.Node, what: str) -> float:
    text = _plain(node)
    value = math.nan
    if text is not None and (_INTEGER.fullmatch(text) or _FLOAT.fullmatch(text)):
        value = float(text)
    elif text is not None and _SPECIAL.fullmatch(text):
        value = math.inf
    if not math.isfinite(value):
        shown = node.value if isinstance(node, yaml.ScalarNode) else "a collection"
        raise _fail(path, node, f"{what} must be a finite number, not {shown!r}")
    return value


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
        ramp_value = _BOOLEANS.get(_plain(items["ramp"]) or "")
        if ramp_value is None:
            raise _fail(path, items["ramp"], "ramp must be true or false")
        ramp = ramp_value
    left = _number(path, items["left"], "left") * scale
    right = _number(path, items["right"], "right") * scale
    return Segment(duration, left, right, ramp=ramp)


def _scale(source: Path, units: yaml.Node | None, top_speed: float | None) -> float:
    """rad/s per unit of the file's ``units`` (rpm, rad/s, or fractions of ``top_speed``)."""
    unit = "rad/s" if units is None else str(units.value)
    if unit not in (*UNITS, "top_speed"):
        assert units is not None
        raise _fail(source, units, f"units must be 'rpm', 'rad/s' or 'top_speed', not {unit!r}")
    if unit == "top_speed":
        assert units is not None
        if top_speed is None:
            reason = ("units: top_speed needs a top wheel speed (skidsteer_sim_play "
                      "--top-speed; the node uses max_wheel_speed)")  # fmt: skip
            raise _fail(source, units, reason)
        return top_speed
    return UNITS[unit]


def load_scenario(path: str | Path, *, top_speed: float | None = None) -> Scenario:
    """Read and check a scenario file; raises ScenarioError with file, line and reason.

    ``top_speed`` (rad/s) scales a file in ``units: top_speed`` (fractions of it).
    """
    source = Path(path)
    try:
        size = source.stat().st_size
        if size > MAX_FILE_BYTES:
            limit = f"{MAX_FILE_BYTES} bytes ({MAX_SEGMENTS} segments)"
            message = f"{source}: {size} bytes: scenario files of at most {limit} are read"
            raise ScenarioError(message)
        text = source.read_text(encoding="utf-8")
    except OSError as error:
        raise ScenarioError(f"{source}: cannot read the scenario file: {error.strerror}") from error
    except UnicodeDecodeError as error:
        line = source.read_bytes()[: error.start].count(b"\n") + 1
        raise ScenarioError(
            f"{source}:{line}: not UTF-8 text (byte {error.object[error.start]:#04x} at offset "
            f"{error.start}); scenario files are YAML in UTF-8"
        ) from error
    # Before parsing: every segment names its duration, so more 'duration' keys than allowed
    # segments is a file refused without PyYAML's ~40 us and ~3 kB per segment.
    keys = len(_DURATION_KEY.findall(text))
    if keys > MAX_SEGMENTS:
        raise ScenarioError(f"{source}: {keys} 'duration' keys, so at least as many segments: at "
                            f"most {MAX_SEGMENTS} are allowed (refused before parsing)")
    try:
        root = yaml.compose(text, Loader=_LOADER)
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
    scale = _scale(source, items.get("units"), top_speed)
    segments = items.get("segments")
    if segments is None:
        raise _fail(source, root, "missing 'segments'")
    if not isinstance(segments, yaml.SequenceNode) or not segments.value:
        raise _fail(source, segments, "'segments' must be a non-empty list")
    if len(segments.value) > MAX_SEGMENTS:
        raise _fail(source, segments, f"{len(segments.value)} segments: at most "
                    f"{MAX_SEGMENTS} are allowed")  # fmt: skip
    profile = CommandProfile(
        tuple(_segment(source, node, scale, index) for index, node in enumerate(segments.value))
    )
    if profile.duration > MAX_DURATION:
        raise _fail(source, segments, f"the segments last {profile.duration:.6g} s: at most "
                    f"{MAX_DURATION:g} s are allowed")  # fmt: skip
    name_node = items.get("name")
    name = source.stem if name_node is None else str(name_node.value)
    return Scenario(name=name, profile=profile, source=source)
