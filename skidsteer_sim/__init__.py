"""skidsteer_sim: a four-wheel skid-steered UGV with slip and skid, and its ROS 2 node.

The parts, each a subpackage whose ``__init__`` names its public surface:

- :mod:`skidsteer_sim.model`: the physics (numpy/scipy only);
- :mod:`skidsteer_sim.runtime`: what the node does, without ROS (simulator, watchdog,
  tick schedule, diagnostics, scenario files, the node's parameter table);
- :mod:`skidsteer_sim.ros`: the ROS 2 adapter (rclpy wiring only);
- :mod:`skidsteer_sim.bag`: rosbag2 recording and reading (rosbags);
- :mod:`skidsteer_sim.cli`: the command-line tools;
- :mod:`skidsteer_sim.testing`: the node as a process, and the pytest plugin.

:mod:`skidsteer_sim.parameter_spec` and :mod:`skidsteer_sim.errors` are shared by all.
"""
