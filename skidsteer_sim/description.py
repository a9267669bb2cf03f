"""The robot description (URDF) generated from the parameters, and the frame names it uses.

The node publishes it on ``robot_description`` and ``skidsteer_sim_urdf`` prints it: a base
link with the body box at the mass centre, four wheel links on continuous joints named by
``wheel_joint_names`` at the wheel positions of the model, inertias from the parameters.
Standard library and the model only.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from skidsteer_sim.model import ModelParameters
from skidsteer_sim.model.vehicle import wheel_positions
from skidsteer_sim.runtime.parameters import NodeParameters

# The model lumps the wheels' mass into ``mass``; the URDF gives each wheel link this share
# of it (for simulators that need a positive mass) and the base the rest.
WHEEL_MASS_SHARE = 0.01


def frame(node_params: NodeParameters, name: str) -> str:
    """A frame id as the node publishes it: with ``tf_frame_prefix``."""
    return node_params.tf_frame_prefix + name


def wheel_link_names(node_params: NodeParameters) -> tuple[str, ...]:
    """The wheel links of wheels 1-4: each joint's name without its ``_joint`` suffix."""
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
        max(model_params.track_width - wheel_width(model_params), 0.5 * model_params.track_width),
        radius,
    )


def wheel_width(model_params: ModelParameters) -> float:
    """A drawn wheel's width (not a parameter of the model): 0.4 r, at most a fifth of W."""
    return min(0.4 * model_params.wheel_radius, 0.2 * model_params.track_width)


def _box_inertia(mass: float, length: float, width: float, height: float) -> tuple[float, float]:
    """(Ixx, Iyy) of a uniform box."""
    return mass * (width**2 + height**2) / 12.0, mass * (length**2 + height**2) / 12.0


def _inertial(mass: float, ixx: float, iyy: float, izz: float) -> str:
    return (
        f'    <inertial><mass value="{mass:.9g}"/>'
        f'<inertia ixx="{ixx:.9g}" ixy="0" ixz="0" iyy="{iyy:.9g}" iyz="0" izz="{izz:.9g}"/>'
        "</inertial>\n"
    )


def robot_description(
    model_params: ModelParameters, node_params: NodeParameters, *, name: str = "skidsteer_sim"
) -> str:
    """The URDF of the robot these parameters describe (frames with ``tf_frame_prefix``)."""
    base = frame(node_params, node_params.base_frame_id)
    length, width, height = body_box(model_params)
    wheel_mass = WHEEL_MASS_SHARE * model_params.mass
    base_mass = model_params.mass - 4.0 * wheel_mass
    ixx, iyy = _box_inertia(base_mass, length, width, height)
    radius, thickness = model_params.wheel_radius, wheel_width(model_params)
    # The spin inertia of a wheel: half its side's drive inertia (the motor powertrain's);
    # the other axes as a uniform disc.
    spin = max(0.5 * model_params.drive_inertia, 0.5 * wheel_mass * radius**2)
    across = wheel_mass * (3.0 * radius**2 + thickness**2) / 12.0
    parts = [
        '<?xml version="1.0"?>\n',
        f"<robot name={quoteattr(name)}>\n",
        f"  <link name={quoteattr(base)}>\n",
        f'    <visual><geometry><box size="{length:.9g} {width:.9g} {height:.9g}"/></geometry>'
        "</visual>\n",
        f'    <collision><geometry><box size="{length:.9g} {width:.9g} {height:.9g}"/>'
        "</geometry></collision>\n",
        _inertial(base_mass, ixx, iyy, model_params.yaw_inertia),
        "  </link>\n",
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
            _inertial(wheel_mass, across, spin, across),
            "  </link>\n",
            f'  <joint name={quoteattr(joint)} type="continuous">\n',
            f"    <parent link={quoteattr(base)}/><child link={quoteattr(wheel)}/>\n",
            f'    <origin xyz="{x:.9g} {y:.9g} 0" rpy="0 0 0"/><axis xyz="0 1 0"/>\n',
            "  </joint>\n",
        ]
    parts.append("</robot>\n")
    return "".join(parts)
