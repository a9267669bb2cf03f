"""Wheel-speed command profiles: segments of held or ramped speeds as a function of time."""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass, field

RAD_PER_S_PER_RPM = 2.0 * math.pi / 60.0


def rpm(revolutions_per_minute: float) -> float:
    """Angular speed in rad/s of a wheel speed given in rpm."""
    return revolutions_per_minute * RAD_PER_S_PER_RPM


@dataclass(frozen=True, slots=True)
class Segment:
    """``duration`` seconds of wheel speeds (rad/s, + forward).

    With ``ramp`` the speeds go linearly from the end of the previous segment (or the
    profile's ``initial`` speeds) to ``omega_left`` / ``omega_right``; else they are held.
    """

    duration: float
    omega_left: float
    omega_right: float
    ramp: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            message = f"segment duration = {self.duration!r} s is invalid: allowed is > 0"
            raise ValueError(message)
        for name in ("omega_left", "omega_right"):
            if not math.isfinite(getattr(self, name)):
                message = (
                    f"segment {name} = {getattr(self, name)!r} rad/s is invalid: must be finite"
                )
                raise ValueError(message)


@dataclass(frozen=True, slots=True)
class CommandProfile:
    """Wheel speeds as a function of time: consecutive segments; after the last, held."""

    segments: tuple[Segment, ...]
    initial: tuple[float, float] = (0.0, 0.0)
    _ends: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.segments:
            raise ValueError("a command profile needs at least one segment")
        ends = tuple(itertools.accumulate(segment.duration for segment in self.segments))
        object.__setattr__(self, "_ends", ends)

    @classmethod
    def constant(cls, duration: float, omega_left: float, omega_right: float) -> CommandProfile:
        """One segment of constant wheel speeds (the paper's section 4 runs)."""
        return cls((Segment(duration, omega_left, omega_right),))

    @property
    def duration(self) -> float:
        """Total duration of the segments, s."""
        return self._ends[-1]

    def wheel_speeds_at(self, time: float) -> tuple[float, float]:
        """(omega_left, omega_right) at ``time`` (segments are half-open [start, end))."""
        index = bisect.bisect_right(self._ends, time)
        if index >= len(self.segments):
            last = self.segments[-1]
            return last.omega_left, last.omega_right
        segment = self.segments[index]
        if not segment.ramp:
            return segment.omega_left, segment.omega_right
        start_left, start_right = self._end_speeds(index - 1)
        start_time = self._ends[index] - segment.duration
        fraction = (time - start_time) / segment.duration
        return (
            start_left + fraction * (segment.omega_left - start_left),
            start_right + fraction * (segment.omega_right - start_right),
        )

    def held_until(self, time: float) -> float | None:
        """When the commands in force at ``time`` next change (inf: never); None in a ramp."""
        index = bisect.bisect_right(self._ends, time)
        if index >= len(self.segments):
            return math.inf
        return None if self.segments[index].ramp else self._ends[index]

    def _end_speeds(self, index: int) -> tuple[float, float]:
        if index < 0:
            return self.initial
        segment = self.segments[index]
        return segment.omega_left, segment.omega_right
