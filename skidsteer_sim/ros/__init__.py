"""The ROS 2 adapter: the node, its parameters as ROS parameters, its messages as CDR.

Wiring only (rclpy): the behaviour is in :mod:`skidsteer_sim.runtime`, the physics in
:mod:`skidsteer_sim.model`; :mod:`skidsteer_sim.bag` is imported only when recording.
"""

from skidsteer_sim.ros.main import main
from skidsteer_sim.ros.node import NODE_NAME, SkidSteerSimNode

__all__ = ["NODE_NAME", "SkidSteerSimNode", "main"]
