"""Scenario files: the shipped ones load; invalid ones are refused with file, line and reason."""

from __future__ import annotations

from pathlib import Path

import pytest

from skidsteer_sim.model import rpm
from skidsteer_sim.runtime import ScenarioError, load_scenario

SCENARIOS = Path(__file__).resolve().parent.parent / "config" / "scenarios"


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda path: path.stem)
def test_shipped_scenarios_load(path: Path) -> None:
    scenario = load_scenario(path)
    assert scenario.profile.duration > 0.0 and scenario.name == path.stem


def test_paper_scenario_is_60_120_rpm_for_20_s() -> None:
    scenario = load_scenario(SCENARIOS / "paper_left_turn.yaml")
    assert scenario.profile.duration == 20.0
    assert scenario.profile.wheel_speeds_at(0.0) == pytest.approx((rpm(60), rpm(120)))


def test_units_and_ramps(tmp_path: Path) -> None:
    path = tmp_path / "ramp.yaml"
    path.write_text(
        "segments:\n"
        "  - {duration: 1, left: 1.5, right: 2}\n"
        "  - {duration: 2, left: 3.5, right: 0, ramp: true}\n"
    )
    profile = load_scenario(path).profile
    assert profile.wheel_speeds_at(0.5) == (1.5, 2.0)  # rad/s by default
    assert profile.wheel_speeds_at(2.0) == pytest.approx((2.5, 1.0))


@pytest.mark.parametrize(
    ("text", "line", "reason"),
    [
        (
            "units: rpm\nsegments:\n  - {duration: -1, left: 1, right: 1}\n",
            3,
            "duration must be > 0 s",
        ),
        ("units: furlongs\nsegments: []\n", 1, "units must be 'rpm' or 'rad/s'"),
        (
            "segments:\n  - {duration: 1, left: fast, right: 1}\n",
            2,
            "left must be a finite number, not 'fast'",
        ),
        ("segments:\n  - {duration: 1, left: .nan, right: 1}\n", 2, "left must be a finite number"),
        ("segments:\n  - {duration: 1, right: 1}\n", 2, "missing 'left'"),
        (
            "segments:\n  - duration: 1\n    left: 1\n    right: 1\n    speed: 3\n",
            5,
            "unknown key 'speed'",
        ),
        (
            "segments:\n  - {duration: 1, left: 1, right: 1, ramp: maybe}\n",
            2,
            "ramp must be true or false",
        ),
        ("name: x\n", 1, "missing 'segments'"),
        ("segments: []\n", 1, "must be a non-empty list"),
        ("segments:\n  - [1, 2, 3]\n", 2, "segment 1 must be a mapping"),
        ("segments: [\n", 2, "not valid YAML"),
        ("", 1, "empty scenario file"),
        ("wheels: 4\nsegments: []\n", 1, "unknown key 'wheels'"),
    ],
)
def test_invalid_scenario_names_file_line_and_reason(
    tmp_path: Path, text: str, line: int, reason: str
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    assert str(caught.value).startswith(f"{path}:{line}: ")
    assert reason in str(caught.value)


def test_missing_scenario_file(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="cannot read the scenario file"):
        load_scenario(tmp_path / "nope.yaml")
