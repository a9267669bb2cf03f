"""Scenario files: the shipped ones load; invalid ones are refused with file, line and reason."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest

import skidsteer_sim.runtime.scenario as scenario_module
from skidsteer_sim.model import rpm
from skidsteer_sim.runtime import ScenarioError, load_scenario

SCENARIOS = Path(__file__).resolve().parent.parent / "config" / "scenarios"


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda path: path.stem)
def test_shipped_scenarios_load(path: Path) -> None:
    scenario = load_scenario(path, top_speed=10.0)  # the calibration grid is in top_speed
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
        ("units: furlongs\nsegments: []\n", 1, "units must be 'rpm', 'rad/s' or 'top_speed'"),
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


def _write(tmp_path: Path, text: str | bytes) -> Path:
    path = tmp_path / "scenario.yaml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def test_yaml_1_2_numbers_and_booleans_are_read_as_json_would() -> None:
    path = _write(Path(tempfile.mkdtemp()), "segments:\n"
                  "  - {duration: 1e3, left: 1.0e6, right: -2E-1}\n"
                  "  - {duration: 1, left: +5, right: .5, ramp: True}\n")  # fmt: skip
    first, second = load_scenario(path).profile.segments
    assert (first.duration, first.omega_left, first.omega_right) == (1000.0, 1e6, -0.2)
    assert (second.omega_left, second.omega_right, second.ramp) == (5.0, 0.5, True)


def test_a_quoted_number_is_text_and_refused(tmp_path: Path) -> None:
    path = _write(tmp_path, "segments:\n  - {duration: 1, left: '5', right: 1}\n")
    with pytest.raises(ScenarioError, match=r":2: left must be a finite number, not '5'"):
        load_scenario(path)


def test_a_key_given_twice_is_refused_with_both_lines(tmp_path: Path) -> None:
    path = _write(tmp_path, "segments:\n  - duration: 1\n    left: 1\n    right: 2\n"
                  "    left: 3\n")  # fmt: skip
    with pytest.raises(ScenarioError, match=r":5: segment 1: key 'left' given twice "
                       r"\(first on line 3\)"):  # fmt: skip
        load_scenario(path)


def test_a_file_that_is_not_utf8_is_refused_with_its_line(tmp_path: Path) -> None:
    path = _write(tmp_path, b"name: caf\xe9\nsegments:\n  - {duration: 1, left: 1, right: 1}\n")
    with pytest.raises(ScenarioError, match=r"scenario.yaml:1: not UTF-8 text \(byte 0xe9"):
        load_scenario(path)


def test_durations_beyond_thirty_years_are_refused(tmp_path: Path) -> None:
    path = _write(tmp_path, "segments:\n  - {duration: 1.0e+300, left: 1, right: 1}\n")
    with pytest.raises(ScenarioError, match=r":2: the segments last 1e\+300 s: at most 1e\+09"):
        load_scenario(path)


def test_too_many_segments_or_bytes_are_refused_before_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(scenario_module, "MAX_SEGMENTS", 3)
    path = _write(tmp_path, "segments:\n" + "  - {duration: 1, left: 1, right: 1}\n" * 4)
    with pytest.raises(ScenarioError, match=r"4 'duration' keys.*refused before parsing"):
        load_scenario(path)
    # Aliases repeat a segment without repeating its text: counted after parsing.
    aliased = tmp_path / "aliased.yaml"
    aliased.write_text("segments:\n  - &s {duration: 1, left: 1, right: 1}\n" + "  - *s\n" * 3)
    with pytest.raises(ScenarioError, match=r":2: 4 segments: at most 3 are allowed"):
        load_scenario(aliased)
    monkeypatch.setattr(scenario_module, "MAX_FILE_BYTES", 100)
    with pytest.raises(ScenarioError, match=r"bytes: scenario files of at most 100 bytes"):
        load_scenario(path)


def test_top_speed_units_need_a_top_speed_and_scale_by_it(tmp_path: Path) -> None:
    text = "units: top_speed\nsegments:\n  - {duration: 1, left: 0.5, right: -1}\n"
    path = _write(tmp_path, text)
    with pytest.raises(ScenarioError, match=r":1: units: top_speed needs a top wheel speed"):
        load_scenario(path)
    (segment,) = load_scenario(path, top_speed=20.0).profile.segments
    assert (segment.omega_left, segment.omega_right) == (10.0, -20.0)
