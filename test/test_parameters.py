"""The parameter table: defaults, validation messages, one declaration per parameter."""

from __future__ import annotations

import math
import re

import pytest

from skidsteer_sim.model import ModelParameters, model_parameters
from skidsteer_sim.parameter_spec import (
    DeclaredParameter,
    ParameterError,
    declared_parameters,
    from_mapping,
)
from skidsteer_sim.runtime import NodeParameters, Simulator


def test_defaults_are_the_papers_robot() -> None:
    params = ModelParameters()
    assert (params.wheel_radius, params.track_width, params.wheelbase) == (0.08, 0.43, 0.28)
    assert (params.mass, params.yaw_inertia) == (5.0, 0.45)
    assert params.normal_load == pytest.approx(5.0 * 9.81 / 4)


@pytest.mark.parametrize(
    ("name", "value", "allowed"),
    [
        ("wheel_radius", 0.0, "0 < value <= 2"),
        ("mass", -5.0, "0 < value <= 10000"),
        ("friction_stiffness", 0.0, "0 < value <= 50"),
        ("friction_stiffness", 51.0, "0 < value <= 50"),
        ("peak_slip", 1.0, "0 < value < 1"),
        ("peak_slip", 0.0, "0 < value < 1"),
        ("sliding_ratio", 1.5, "0 <= value <= 1"),
        ("gravity", math.nan, "0 < value <= 30"),
        ("model", "kinematic", "one of 'full', 'reduced'"),
        ("max_substeps", 0, "1 <= value <= 100000"),
    ],
)
def test_invalid_value_names_parameter_value_and_range(
    name: str, value: object, allowed: str
) -> None:
    with pytest.raises(ParameterError) as caught:
        model_parameters(**{name: value})
    message = str(caught.value)
    assert f"'{name}'" in message and repr(value) in message and allowed in message


def test_wrong_type_is_refused() -> None:
    with pytest.raises(ParameterError, match="'mass'.*a number"):
        model_parameters(mass="heavy")
    with pytest.raises(ParameterError, match="'rotating_frame_terms'.*boolean"):
        model_parameters(rotating_frame_terms=1)
    with pytest.raises(ParameterError, match="'max_substeps'.*integer"):
        model_parameters(max_substeps=2.5)


def test_integers_are_accepted_for_floats_and_stored_as_floats() -> None:
    params = model_parameters(mass=7, max_substeps=10.0)
    assert params.mass == 7.0 and isinstance(params.mass, float)
    assert params.max_substeps == 10 and isinstance(params.max_substeps, int)


def test_unknown_parameter_is_refused() -> None:
    with pytest.raises(ParameterError, match="unknown parameter.*wheel_radios"):
        model_parameters(wheel_radios=0.1)


def test_operative_constraint_bounds_reduced_model_skid() -> None:
    with pytest.raises(ParameterError, match="'reduced_model_skid' = 0.2.*wheelbase/2 = 0.14"):
        model_parameters(model="reduced", reduced_model_skid=0.2)
    assert model_parameters(model="full", reduced_model_skid=0.2).reduced_model_skid == 0.2


SI_UNITS = {"m", "kg", "kg*m^2", "m/s", "m/s^2", "m/s^3", "rad", "rad/s", "rad/s^2", "rad/s^3",
            "s", "Hz", "N*m", "1"}  # fmt: skip
NOISE_DENSITY_UNITS = {"rad/s/sqrt(Hz)", "rad/s^2/sqrt(Hz)", "m/s^2/sqrt(Hz)", "m/s^3/sqrt(Hz)"}


@pytest.mark.parametrize("table", [ModelParameters, NodeParameters], ids=lambda t: t.__name__)
def test_every_parameter_has_an_si_unit_a_description_and_a_valid_default(table: type) -> None:
    for declared in declared_parameters(table):
        spec = declared.spec
        assert len(spec.text()) > 20, declared.name
        assert declared.coerce(declared.default) == declared.default, declared.name
        if declared.value_type in (float, int):
            assert spec.unit in SI_UNITS, f"{declared.name}: unit {spec.unit!r}"
        elif (
            spec.unit in NOISE_DENSITY_UNITS or spec.unit == "m/s, m/s, rad/s"
        ):  # per-axis noise densities (IMU)
            assert spec.length == 3, declared.name
        elif declared.value_type is tuple and not declared.is_string_array:
            # Mixed units (covariances): the description names them.
            assert re.search(r"m/?s?\)?\^2 and \(?rad", spec.description), declared.name
        else:
            assert spec.unit == "", f"{declared.name} is not a quantity but has {spec.unit!r}"


def _extremes(declared: DeclaredParameter) -> list[float]:
    """The smallest and largest allowed values of a number parameter (inside open bounds)."""
    spec, values = declared.spec, []
    for bound, exclusive, inward in ((spec.minimum, spec.minimum_exclusive, 1.0),
                                     (spec.maximum, spec.maximum_exclusive, -1.0)):  # fmt: skip
        if bound is not None:
            step = max(abs(bound), 1.0) * 1e-6 if exclusive else 0.0
            values.append(bound + inward * step)
    return values


@pytest.mark.parametrize("table", [ModelParameters, NodeParameters], ids=lambda t: t.__name__)
def test_every_allowed_extreme_value_runs(table: type) -> None:
    """An allowed value must run: each number parameter at each end of its range, 20 ticks.

    The refusals are cross-checks with their own messages: com_offset_x beyond wheelbase/2,
    and a wheel_mass the default robot's mass and yaw inertia cannot hold.
    """
    for declared in declared_parameters(table):
        if declared.value_type not in (float, int):
            continue
        for value in _extremes(declared):
            number = int(value) if declared.value_type is int else value
            model_params, node_params = ModelParameters(), NodeParameters()
            try:
                if table is ModelParameters:
                    model_params = from_mapping(ModelParameters, {declared.name: number})
                else:
                    node_params = from_mapping(NodeParameters, {declared.name: number})
            except ParameterError as error:
                crossed = {"com_offset_x": "wheelbase/2", "wheel_mass": "must weigh less than"}
                assert crossed.get(declared.name, "-") in str(error), error
                continue
            simulator = Simulator.from_parameters(model_params, node_params)
            for _ in range(20):
                simulator.tick((10.0, 12.0), node_params.tick_period)
            assert simulator.fault is None, f"{declared.name} = {number}: {simulator.fault}"
