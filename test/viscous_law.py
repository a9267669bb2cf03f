"""A tyre law written outside the package, driving every part of the model (run by a test).

test_variants.py runs this file in a process of its own, with a numba cache of its own (see
the test).  Adding a law = its kernel (the numbers, the compiled equations) and its class.
"""

from __future__ import annotations

from typing import NamedTuple

import pytest

from skidsteer_sim.model import (
    TYRE_FORCE_LAWS,
    CommandProfile,
    FrictionCurve,
    ModelParameters,
    PlanarRigidBody,
    TyreForceLaw,
    rpm,
    simulate,
    solve_steady_state,
    solve_steady_states,
    vehicle_model,
)
from skidsteer_sim.model.compiled import compiled
from skidsteer_sim.parameter_spec import ParameterError, declared_parameters

PARAMS = ModelParameters()


class ViscousKernel(NamedTuple):
    """The numbers and compiled equations of a law written for this test: F = -N K s / D."""

    curve: FrictionCurve
    slip_speed_floor: float

    @staticmethod
    @compiled
    def force(law: ViscousKernel, rim_speed: float, sliding_x: float, sliding_y: float,
              load: float) -> tuple[float, float]:  # fmt: skip
        coefficient = load * law.curve.stiffness / max(abs(rim_speed), law.slip_speed_floor)
        return -coefficient * sliding_x, -coefficient * sliding_y

    @staticmethod
    @compiled
    def gradient(law: ViscousKernel, rim_speed: float, sliding_x: float, sliding_y: float,
                 load: float, floor_falling: bool,
                 ) -> tuple[float, float, float, float]:  # fmt: skip
        coefficient = load * law.curve.stiffness / max(abs(rim_speed), law.slip_speed_floor)
        return -coefficient, 0.0, 0.0, -coefficient


class ViscousTyreLaw(TyreForceLaw):
    """The viscous law (no peak, no saturation).

    Unnamed, so not registered at import: the test registers it for its own block.
    """

    def __init__(self, curve: FrictionCurve, slip_speed_floor: float) -> None:
        self.kernel = ViscousKernel(curve, slip_speed_floor)

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> TyreForceLaw:
        return cls(FrictionCurve.from_parameters(params), params.slip_speed_floor)


def check_the_law_is_one_class_passed_to_the_vehicle_model() -> None:
    curve = FrictionCurve.from_parameters(PARAMS)
    viscous = PlanarRigidBody(PARAMS, ViscousTyreLaw(curve, PARAMS.slip_speed_floor))
    spec = next(item for item in declared_parameters(ModelParameters)
                if item.name == "tyre_force_law").spec  # fmt: skip
    with TYRE_FORCE_LAWS.registered("viscous_for_test", ViscousTyreLaw):
        assert TYRE_FORCE_LAWS.named("viscous_for_test") is ViscousTyreLaw
        # The parameter's choices and description come from the registry: no list to edit.
        assert ModelParameters(tyre_force_law="viscous_for_test").tyre_force_law
        assert "'viscous_for_test' = " in spec.text()
    assert "viscous_for_test" not in TYRE_FORCE_LAWS.names()  # gone with the block
    with pytest.raises(ParameterError, match="'viscous_for_test' is invalid"):
        ModelParameters(tyre_force_law="viscous_for_test")
    forces = viscous.wheel_forces(0.4, 0.0, 0.0, 6.0, 6.0)  # rim 0.48 m/s, sliding -0.08
    expected = PARAMS.normal_load * PARAMS.friction_stiffness * 0.08 / 0.48  # by hand
    assert forces.longitudinal == pytest.approx((expected,) * 4)
    # Below the peak slip the viscous and the paper's law are the same physics.
    gentle = CommandProfile.constant(3.0, rpm(90), rpm(95))
    ours, papers = simulate(gentle, viscous), simulate(gentle, vehicle_model(PARAMS))
    assert ours.yaw_rate[-1] == pytest.approx(papers.yaw_rate[-1], rel=1e-6)
    steady = solve_steady_state(rpm(90), rpm(95), viscous)
    assert steady.yaw_rate == pytest.approx(ours.yaw_rate[-1], rel=1e-6)




def check_many_operating_points_at_once() -> None:
    law = ViscousTyreLaw(FrictionCurve.from_parameters(PARAMS), PARAMS.slip_speed_floor)
    viscous = PlanarRigidBody(PARAMS, law)
    left, right = [rpm(90), rpm(60)], [rpm(95), rpm(120)]
    steady = solve_steady_states(left, right, viscous)
    for index in range(2):
        alone = solve_steady_state(left[index], right[index], viscous)
        assert steady.yaw_rate[index] == pytest.approx(alone.yaw_rate)


if __name__ == "__main__":
    check_the_law_is_one_class_passed_to_the_vehicle_model()
    check_many_operating_points_at_once()
    print("every check passed")
