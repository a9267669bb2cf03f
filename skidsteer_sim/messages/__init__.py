"""The per-tick messages as CDR bytes: shared by the node's publishers and the bag writer.

- :mod:`skidsteer_sim.messages.cdr`: fixed-layout CDR encoders (the constant part of each
  message built once from its frame ids and joint names);
- :mod:`skidsteer_sim.messages.tick`: one tick's messages from its numbers, and the per-tick
  topic table (name, type, encoder) the publishers, the recorder and the reader share.

The model and the runtime's clock constants; no ROS, no bags.
"""

__all__ = ["cdr", "tick"]
