"""The simulated state and the work a tick took (plain records, no behaviour)."""

from __future__ import annotations

import math
from typing import NamedTuple


class State(NamedTuple):
    """Global pose (x, y, yaw), body-frame twist (vx, vy, yaw_rate), wheel speeds; SI units.

    ``omega_left`` and ``omega_right`` are the wheel speeds the powertrain has reached (with
    the ideal powertrain, the last command).
    """

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0
    omega_left: float = 0.0
    omega_right: float = 0.0

    def is_finite(self) -> bool:
        """True when no component is NaN or infinite."""
        return all(math.isfinite(value) for value in self)


class TickStats(NamedTuple):
    """Work done for one tick: accepted and rejected substeps; over the max_substeps budget.

    ``wheel_turns``: the angle each side's wheels turned over the tick (left, right), rad.
    """

    substeps: int
    rejected: int
    over_budget: bool
    wheel_turns: tuple[float, float] = (0.0, 0.0)
