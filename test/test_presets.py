"""Robot presets under config/robots/: valid, sourced, and turning like the vendors' robots."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.model import ModelParameters, solve_steady_state, vehicle_model
from skidsteer_sim.parameter_spec import declared_parameters, from_mapping
from skidsteer_sim.runtime import NodeParameters

ROBOTS = Path(__file__).resolve().parent.parent / "config" / "robots"
PRESETS = sorted(ROBOTS.glob("*.yaml"))
KNOWN = {item.name for table in (ModelParameters, NodeParameters)
         for item in declared_parameters(table)}  # fmt: skip
# The wheel_separation_multiplier each vendor ships for its diff_drive_controller.
VENDOR_MULTIPLIERS = {"jackal": 1.5, "husky": 1.875}


def values_of(path: Path) -> dict[str, object]:
    document = yaml.safe_load(path.read_text())
    assert list(document) == ["/**"], f"{path.name} must be keyed /** (any namespace)"
    values: dict[str, object] = document["/**"]["ros__parameters"]
    return values


def gentle_turn_multiplier(params: ModelParameters) -> float:
    """The multiplier diff-drive odometry needs in a gentle turn at 40 % of the top speed."""
    mean = 0.4 * min(params.motor_max_speed, 1.0 / params.wheel_radius)
    steady = solve_steady_state(0.95 * mean, 1.05 * mean, vehicle_model(params))
    return steady.effective_track_multiplier


@pytest.mark.parametrize("path", PRESETS, ids=lambda path: path.stem)
def test_every_value_is_a_declared_parameter_with_its_source(path: Path) -> None:
    values = values_of(path)
    assert set(values) <= KNOWN, sorted(set(values) - KNOWN)
    node = {name: value for name, value in values.items()
            if name in {item.name for item in declared_parameters(NodeParameters)}}  # fmt: skip
    from_mapping(
        NodeParameters, {k: tuple(v) if isinstance(v, list) else v for k, v in node.items()}
    )
    for line in path.read_text().splitlines():
        if ":" in line and not line.strip().startswith(("#", "/**", "ros__parameters")):
            name = line.split(":")[0].strip()
            if name not in ("tyre_force_law", "powertrain", "wheel_joint_names"):
                assert "#" in line, f"{path.name}: {name} has no source comment"


@pytest.mark.parametrize("robot", sorted(VENDOR_MULTIPLIERS))
def test_preset_multiplier_is_within_three_percent_of_the_vendors(robot: str) -> None:
    params = model_from_params_file(ROBOTS / f"{robot}.yaml")
    model_multiplier = gentle_turn_multiplier(params)
    assert model_multiplier == pytest.approx(VENDOR_MULTIPLIERS[robot], rel=0.03)


def test_pioneer_multiplier_is_inside_mandows_measurements() -> None:
    params = model_from_params_file(ROBOTS / "pioneer3at.yaml")
    assert 1.31 <= gentle_turn_multiplier(params) <= 1.44


def test_a_husky_never_exceeds_its_top_speed_whatever_is_commanded() -> None:
    params = model_from_params_file(ROBOTS / "husky.yaml")
    steady = solve_steady_state(30.0, 30.0, vehicle_model(params))
    assert steady.vx <= 1.0 + 1e-9
    assert steady.omega_left == pytest.approx(params.motor_max_speed)


@pytest.mark.parametrize("path", PRESETS, ids=lambda path: path.stem)
def test_every_preset_pivots(path: Path) -> None:
    params = model_from_params_file(path)
    top = min(params.motor_max_speed, 20.0)
    steady = solve_steady_state(-0.5 * top, 0.5 * top, vehicle_model(params))
    assert steady.yaw_rate > 0.2  # a spin in place turns: no pinning
