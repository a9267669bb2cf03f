"""The robot description (URDF) generated from the parameters, and the frame names it uses.

The node publishes it on ``robot_description`` and ``skidsteer_sim_urdf`` prints it: a base
link with the body box at the mass centre, a wheel link per wheel on continuous joints named by
``wheel_joint_names`` at the wheel positions of the model, a ``base_footprint`` on the
ground below, and masses and inertias that add up to the model's ``mass`` and
``yaw_inertia``.
Standard library and the model only.
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from skidsteer_sim.model import ModelParameters
from skidsteer_sim.model.vehicle import wheel_positions
from skidsteer_sim.runtime.parameters import NodeParameters


def frame(node_params: NodeParameters, name: str) -> str:
    """A frame id as the node publishes it: with ``tf_frame_prefix``."""
    return node_params.tf_frame_prefix + name


def wheel_link_names(node_params: NodeParameters) -> tuple[str, ...]:
    """The wheel links, one per wheel: each joint's name without its ``_joint`` suffix."""
    names = []
    for joint in node_params.wheel_joint_names:
        stem = joint.removesuffix("_joint")
        names.append(stem if stem and stem != joint else f"{joint}_link")
    return tuple(names)


def body_box(model_params: ModelParameters) -> tuple[float, float, float]:
    """Length, width and height of the body: the wheel rectangle between the wheels."""
    radius = model_params.wheel_radius
    return (
        model_params.wheelbase + radius,
        max(model_params.track_width - model_params.wheel_width, 0.5 * model_params.track_width),
        radius,
    )


@dataclass(frozen=True, slots=True)
class BaseInertial:
    """The base link's share of the model's mass and yaw inertia, at its own mass centre."""

    mass: float  # kg: mass less the wheels
    com_x: float  # m ahead of base_link (the whole robot's mass centre)
    com_z: float  # m above base_link (at the axles): the whole robot's at com_height
    moments: tuple[float, float, float]  # kg*m^2: principal ixx, iyy, izz about its centre


def base_inertial(model_params: ModelParameters) -> BaseInertial:
    """What is left of ``mass`` and ``yaw_inertia`` once the wheel links take theirs.

    The base's mass centre balances the wheels' about the robot's (the wheels sit about
    ``com_offset_x`` behind it, and at base_link's height, the axles'), so that the whole
    robot's is ``com_height`` above the ground (at base_link's height while it is 0, the
    model's "not given"), and its yaw moment is what the wheels and that offset leave
    (parallel axes).  Its roll and pitch moments are those of a uniform box of the
    body's height whose footprint, of the body's proportions, has that yaw moment: a
    physically valid inertia (the triangle inequality holds) whatever the totals.
    """
    wheels = model_params.wheel_count * model_params.wheel_link_mass
    mass = model_params.mass - wheels
    com_x = wheels * model_params.com_offset_x / mass
    given = model_params.com_height
    com_z = model_params.mass * (given - model_params.wheel_radius) / mass if given else 0.0
    yaw = model_params.yaw_inertia - model_params.wheels_yaw_inertia - mass * com_x**2
    length, width, height = body_box(model_params)
    scale = 12.0 * yaw / (mass * (length**2 + width**2))  # footprint's squared scale
    ixx = mass * (scale * width**2 + height**2) / 12.0
    iyy = mass * (scale * length**2 + height**2) / 12.0
    return BaseInertial(mass=mass, com_x=com_x, com_z=com_z, moments=(ixx, iyy, yaw))


def _inertial(
    mass: float, moments: tuple[float, float, float], x: float = 0.0, z: float = 0.0
) -> str:
    ixx, iyy, izz = moments
    return (
        f'    <inertial><origin xyz="{x:.9g} 0 {z:.9g}"/><mass value="{mass:.9g}"/>'
        f'<inertia ixx="{ixx:.9g}" ixy="0" ixz="0" iyy="{iyy:.9g}" iyz="0" izz="{izz:.9g}"/>'
        "</inertial>\n"
    )


def robot_description(
    model_params: ModelParameters, node_params: NodeParameters, *, name: str = "skidsteer_sim"
) -> str:
    """The URDF of the robot these parameters describe (frames with ``tf_frame_prefix``)."""
    base = frame(node_params, node_params.base_frame_id)
    length, width, height = body_box(model_params)
    body = base_inertial(model_params)
    radius, thickness = model_params.wheel_radius, model_params.wheel_width
    across, spin = model_params.wheel_inertia
    parts = [
        '<?xml version="1.0"?>\n',
        f"<robot name={quoteattr(name)}>\n",
        f"  <link name={quoteattr(base)}>\n",
        f'    <visual><geometry><box size="{length:.9g} {width:.9g} {height:.9g}"/></geometry>'
        "</visual>\n",
        f'    <collision><geometry><box size="{length:.9g} {width:.9g} {height:.9g}"/>'
        "</geometry></collision>\n",
        _inertial(body.mass, body.moments, body.com_x, body.com_z),
        "  </link>\n",
    ]
    if node_params.footprint_frame_id:
        footprint = frame(node_params, node_params.footprint_frame_id)
        parts += [  # REP-105: on the ground under base_link, which is at the axles' height
            f"  <link name={quoteattr(footprint)}/>\n",
            f'  <joint name={quoteattr(footprint + "_joint")} type="fixed">\n',
            f"    <parent link={quoteattr(base)}/><child link={quoteattr(footprint)}/>\n",
            f'    <origin xyz="0 0 {-radius:.9g}" rpy="0 0 0"/>\n',
            "  </joint>\n",
        ]
    cylinder = f'<cylinder radius="{radius:.9g}" length="{thickness:.9g}"/>'
    joints = node_params.wheel_joint_names
    links = wheel_link_names(node_params)
    for joint, link, (x, y) in zip(joints, links, wheel_positions(model_params), strict=True):
        wheel = frame(node_params, link)
        parts += [
            f"  <link name={quoteattr(wheel)}>\n",
            f'    <visual><origin rpy="1.5707963267949 0 0"/><geometry>{cylinder}</geometry>'
            "</visual>\n",
            f'    <collision><origin rpy="1.5707963267949 0 0"/><geometry>{cylinder}'
            "</geometry></collision>\n",
            _inertial(model_params.wheel_link_mass, (across, spin, across)),
            "  </link>\n",
            f'  <joint name={quoteattr(joint)} type="continuous">\n',
            f"    <parent link={quoteattr(base)}/><child link={quoteattr(wheel)}/>\n",
            f'    <origin xyz="{x:.9g} {y:.9g} 0" rpy="0 0 0"/><axis xyz="0 1 0"/>\n',
            "  </joint>\n",
        ]
    parts.append("</robot>\n")
    return "".join(parts)
