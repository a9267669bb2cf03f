"""More axles: six- and eight-wheel skid-steers (and a track as a row of contacts).

The contacts are a sequence of 2n wheels (``axle_count`` n per side, evenly spaced over the
wheelbase); the same tyre laws act at each.  Checked against a hand derivation of the
turning resistance, the statics of the load split, the vectorised field, and end to end
through the node (joint_states, /tf, robot_description with 2n wheels).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from skidsteer_sim.model import (
    CommandProfile,
    ModelParameters,
    simulate,
    solve_steady_states,
    vehicle_model,
)
from skidsteer_sim.model.vectorised import VelocityField
from skidsteer_sim.parameter_spec import ParameterError
from skidsteer_sim.runtime import NodeParameters
from skidsteer_sim.runtime.tables import check_together

SIX_JOINTS = ("lf", "lm", "lr", "rf", "rm", "rr")


def _hand_multiplier(params: ModelParameters) -> float:
    """Sliding-speed contacts below the peak, equal loads, no rotating-frame terms.

    Each contact pushes back -C N s / v_ref along its sliding velocity s.  Sum F = 0 gives
    vx = r (w_l + w_r) / 2; sum P = 0 gives vy = 0 (the axles are symmetric, sum a_k = 0);
    the moment, with 2 wheels per axle at x = a_k and n per side at y = +/-W/2:
    n (W/2) (r (w_r - w_l) - W r_z) - 2 k sum_k a_k^2 r_z = 0, so
    r_z = r (w_r - w_l) / (W chi) with chi = 1 + 4 k sum_k a_k^2 / (n W^2): for four wheels
    1 + k L^2 / W^2, for six evenly spaced 1 + 2 k L^2 / (3 W^2) (the middle axle does not
    resist the turn), for eight 1 + 5 k L^2 / (9 W^2).
    """
    n, track, base = params.axle_count, params.track_width, params.wheelbase
    axles = [0.5 * base * (1.0 - 2.0 * k / (n - 1)) for k in range(n)]
    return 1.0 + 4.0 * params.lateral_stiffness_ratio * sum(a * a for a in axles) / (n * track**2)


@pytest.mark.parametrize("axles", [2, 3, 4, 8])
def test_more_axles_turn_as_diff_drive_with_the_hand_derived_multiplier(axles: int) -> None:
    params = ModelParameters(tyre_force_law="sliding_speed", sliding_reference_speed=20.0,
                             lateral_stiffness_ratio=1.4, rotating_frame_terms=False,
                             axle_count=axles)  # fmt: skip
    radius, track, base = params.wheel_radius, params.track_width, params.wheelbase
    multiplier = _hand_multiplier(params)
    named = {2: 1.0 + 1.4 * base**2 / track**2, 3: 1.0 + 2.0 * 1.4 * base**2 / (3.0 * track**2),
             4: 1.0 + 5.0 * 1.4 * base**2 / (9.0 * track**2)}  # fmt: skip
    assert multiplier == pytest.approx(named.get(axles, multiplier), rel=1e-12)
    left = np.array([2.0, 1.0, -1.0, 0.5, -3.0])
    right = np.array([2.5, 3.0, 1.0, -0.5, -1.0])
    solved = solve_steady_states(left, right, vehicle_model(params))
    assert solved.converged.all()
    assert solved.vx == pytest.approx(radius * (left + right) / 2, rel=1e-6, abs=1e-9)
    assert solved.yaw_rate == pytest.approx(radius * (right - left) / (track * multiplier),
                                            rel=1e-6)  # fmt: skip


def test_a_six_wheeler_resists_a_turn_less_than_four_wheels_on_the_same_wheelbase() -> None:
    four = ModelParameters()
    six = dataclasses.replace(four, axle_count=3)
    turns = [solve_steady_states(np.array([1.0]), np.array([3.0]), vehicle_model(params))
             for params in (four, six)]  # fmt: skip
    assert turns[1].yaw_rate[0] > turns[0].yaw_rate[0] > 0.0


def test_the_wheel_loads_carry_the_weight_and_balance_its_moment() -> None:
    for axles in (2, 3, 5):
        params = ModelParameters(axle_count=axles, com_offset_x=0.03)
        loads, positions = params.wheel_loads, params.wheel_positions
        assert len(loads) == len(positions) == 2 * axles
        assert sum(loads) == pytest.approx(params.mass * params.gravity, rel=1e-12)
        # moments about the mass centre (the x_i are measured from it)
        assert sum(q * x for q, (x, _y) in zip(loads, positions, strict=True)) == pytest.approx(
            0.0, abs=1e-12)  # fmt: skip
        assert loads[0] > loads[axles - 1]  # the mass centre ahead: the front carries more
    two = ModelParameters(com_offset_x=0.03)
    shift = 2.0 * 0.03 / two.wheelbase
    assert two.axle_loads == (two.normal_load * (1.0 + shift), two.normal_load * (1.0 - shift))


def test_a_mass_centre_that_would_lift_an_end_axle_is_refused() -> None:
    ModelParameters(com_offset_x=0.1)  # four wheels: between the axles is enough
    with pytest.raises(ParameterError, match=r"'com_offset_x' = 0\.1 m is invalid with "
                                             r"axle_count = 3: an end axle"):  # fmt: skip
        ModelParameters(com_offset_x=0.1, axle_count=3)


def test_every_wheel_needs_its_joint_name() -> None:
    six = ModelParameters(axle_count=3)
    check_together(six, NodeParameters(wheel_joint_names=SIX_JOINTS))
    with pytest.raises(ParameterError, match=r"'wheel_joint_names' has 4 names but axle_count "
                                             r"= 3 makes 6 wheels"):  # fmt: skip
        check_together(six, NodeParameters())


def test_the_vectorised_field_of_a_six_wheeler_is_the_scalar_model() -> None:
    params = ModelParameters(axle_count=3, com_offset_x=0.02, rolling_resistance=0.03)
    model = vehicle_model(params)
    rng = np.random.default_rng(4)
    velocity = rng.normal(0.0, 0.5, (20, 3))
    omegas = rng.normal(0.0, 8.0, (20, 2))
    field, _ = VelocityField(model).evaluate(velocity, omegas)
    for row in range(20):
        scalar = model.velocity_derivative(*velocity[row], *omegas[row])
        assert field[row] == pytest.approx(scalar, rel=1e-12, abs=1e-12)
    forces = model.wheel_forces(0.5, 0.0, 0.0, 6.25, 6.25)
    assert len(forces.longitudinal) == len(forces.lateral) == 6


def test_a_six_wheeler_driven_straight_keeps_its_heading() -> None:
    model = vehicle_model(ModelParameters(axle_count=3))
    run = simulate(CommandProfile.constant(2.0, 5.0, 5.0), model, tick=0.01)
    assert run.longitudinal_force.shape[1] == run.lateral_force.shape[1] == 6
    assert np.abs(run.yaw).max() < 1e-12 and np.abs(run.vy).max() < 1e-12
    assert run.vx[-1] > 0.3


@pytest.mark.ros
def test_a_six_wheeler_end_to_end_joint_states_tf_and_urdf(tmp_path: Path) -> None:
    pytest.importorskip("tf2_msgs.msg", reason="run skidsteer_sim_build_interfaces")
    from rclpy.parameter import Parameter  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415
    from tf2_msgs.msg import TFMessage  # noqa: PLC0415

    from ros_harness import harness  # noqa: PLC0415

    with harness() as h:
        joints = h.collect(JointState, "/joint_states")
        transforms = h.collect(TFMessage, "/tf")
        h.add_simulator(parameter_overrides=[
            Parameter("axle_count", value=3), Parameter("wheel_joint_names", value=SIX_JOINTS),
            Parameter("publish_wheel_tf", value=True),
        ])  # fmt: skip
        h.drive(4.0, 8.0)
        assert h.spin_until(lambda: len(joints) > 20 and len(transforms) > 20)
        latest = joints[-1]
        assert tuple(latest.name) == SIX_JOINTS
        assert len(latest.position) == len(latest.effort) == 6
        speeds = list(latest.velocity)
        assert speeds[:3] == [speeds[0]] * 3 and speeds[3:] == [speeds[3]] * 3
        assert speeds[3] > speeds[0] > 0.0
        robot = h.robot_description(tmp_path)
        moving = [joint for joint in robot.robot.joints if joint.type == "continuous"]
        assert [joint.name for joint in moving] == list(SIX_JOINTS)
        middle = robot.joint_map["lm"].origin
        assert middle[0, 3] == pytest.approx(robot.joint_map["rm"].origin[0, 3])
        front, rear = robot.joint_map["lf"].origin, robot.joint_map["lr"].origin
        assert front[0, 3] > middle[0, 3] > rear[0, 3]
        wheels = transforms[-1].transforms[1:]
        assert [wheel.child_frame_id for wheel in wheels] == [joint.child for joint in moving]
