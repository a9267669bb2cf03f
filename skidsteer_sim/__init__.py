"""skidsteer_sim: dynamics of a four-wheel skid-steered UGV with slip and skid, and its ROS 2 node.

The physics (parameters, friction, dynamics, integrator, steady state, simulation) imports no
ROS; the node, the recorder and the analysis are built on top of it.
"""
