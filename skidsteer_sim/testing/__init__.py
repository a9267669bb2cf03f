"""Testing against the simulator: the node as a process, and the pytest plugin.

- :mod:`skidsteer_sim.testing.process`: the node as a process on its own domain
  (``SimulatorProcess``, ``play_scenario``, ``next_domain_id``); no pytest, so ``make demo``
  and the benchmarks run from a plain install;
- :mod:`skidsteer_sim.testing.plugin`: the pytest plugin (entry point ``pytest11``), its
  fixtures built on the process helpers.

Importing this package imports neither pytest nor rclpy.
"""

__all__ = ["plugin", "process"]
