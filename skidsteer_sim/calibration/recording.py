"""A recorded run as the calibration sees it: inputs and reference on one clock, in segments.

The streams of a bag (measured wheel speeds, reference twist, optional commands) are put on a
regular clock of :data:`SAMPLE_RATE` (linear interpolation of the measurements, zero-order
hold of the commands), cut into segments of constant command, and the settled tail of each
segment becomes a steady window.  numpy only: the bag reader fills :class:`Streams`.
"""

from __future__ import annotations

import itertools
from collections import Counter
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
SAMPLE_RATE = 20.0  # Hz: the calibration's clock
SAMPLE_PERIOD = 1.0 / SAMPLE_RATE
FINE = 5  # the wheel speeds (the model's input) are also kept at FINE x SAMPLE_RATE
MAX_GAP = 0.25  # s: a longer gap in a measured stream breaks the run there
MAX_SEGMENT = 10.0  # s: longer spans of one command are simulated in pieces of this length
MIN_SEGMENT_SAMPLES = 4
SETTLE_TIME = 1.0  # s: a steady window starts this long (or half its segment) after a change
MIN_WINDOW = 1.0  # s of settled samples for a steady window
AT_REST = 0.1  # rad/s: wheel speeds below this on both sides carry no information


@dataclass(frozen=True)
class Streams:
    """The raw samples of one bag: times in s, values one row per message."""

    name: str
    wheel_time: FloatArray
    wheel_speeds: FloatArray  # (n, 2): left, right
    reference_time: FloatArray
    twist: FloatArray  # (m, 3): vx, vy, yaw rate in the child (body) frame
    command_time: FloatArray | None = None
    commands: FloatArray | None = None  # (c, 2): left, right wheel speed commands
    skipped: int = 0  # non-finite samples left out


@dataclass(frozen=True)
class Recording:
    """One run on the calibration clock: ``valid`` is false inside gaps of a measured stream."""

    name: str
    time: FloatArray  # (T,), s
    wheel_speeds: FloatArray  # (T, 2), rad/s
    twist: FloatArray  # (T, 3)
    commands: FloatArray | None  # (T, 2), rad/s, held
    valid: BoolArray
    skipped: int
    fine_wheels: FloatArray  # ((T - 1) FINE + 1, 2): the input between the samples too

    @property
    def duration(self) -> float:
        """Seconds between the first and the last sample."""
        return float(self.time[-1] - self.time[0]) if len(self.time) else 0.0


def _interpolate(
    time: FloatArray, values: FloatArray, grid: FloatArray
) -> tuple[FloatArray, BoolArray]:
    """Linear interpolation at ``grid``, and where the bracketing samples are <= MAX_GAP apart."""
    columns = [np.interp(grid, time, values[:, j]) for j in range(values.shape[1])]
    after = np.clip(np.searchsorted(time, grid, side="left"), 1, len(time) - 1)
    bracket = time[after] - time[after - 1]
    exact = np.isin(grid, time)
    return np.column_stack(columns), (bracket <= MAX_GAP) | exact


def _held(time: FloatArray, values: FloatArray, grid: FloatArray) -> FloatArray:
    """Zero-order hold: the last value at or before each grid time (0 before the first)."""
    index = np.searchsorted(time, grid + 1e-9, side="right") - 1
    held = values[np.clip(index, 0, len(values) - 1)]
    held[index < 0] = 0.0
    return held


def resample(streams: Streams) -> Recording:
    """The streams on the calibration clock, over the time both measurements cover."""
    start = max(streams.wheel_time[0], streams.reference_time[0])
    stop = min(streams.wheel_time[-1], streams.reference_time[-1])
    count = int(np.floor((stop - start) / SAMPLE_PERIOD + 1e-9)) + 1 if stop > start else 0
    grid = start + SAMPLE_PERIOD * np.arange(count)
    wheels, wheels_ok = _interpolate(streams.wheel_time, streams.wheel_speeds, grid)
    fine_grid = start + (SAMPLE_PERIOD / FINE) * np.arange(max(count - 1, 0) * FINE + 1)
    fine_wheels, _ok = _interpolate(streams.wheel_time, streams.wheel_speeds, fine_grid)
    twist, twist_ok = _interpolate(streams.reference_time, streams.twist, grid)
    commands = None
    if streams.command_time is not None and streams.commands is not None:
        commands = _held(streams.command_time, streams.commands, grid)
    return Recording(streams.name, grid - start, wheels, twist, commands, wheels_ok & twist_ok,
                     streams.skipped, fine_wheels)  # fmt: skip


@dataclass(frozen=True)
class Segment:
    """Samples [start, stop) of one recording under one command (or one wheel-speed level)."""

    recording: int
    start: int
    stop: int

    @property
    def samples(self) -> int:
        """Number of samples."""
        return self.stop - self.start


def _changes(recording: Recording) -> BoolArray:
    """Where a new segment starts: the command changes (or, without commands, the wheels)."""
    count = len(recording.time)
    change = np.zeros(count, dtype=bool)
    if count:
        change[0] = True
    if recording.commands is not None:
        change[1:] |= np.any(recording.commands[1:] != recording.commands[:-1], axis=1)
    else:
        change |= _wheel_level_changes(recording.wheel_speeds)
    change[1:] |= recording.valid[1:] & ~recording.valid[:-1]
    return change


def _wheel_level_changes(wheels: FloatArray) -> BoolArray:
    """Without commands: a new level where the smoothed wheel speeds leave the current one.

    The band is 5 % of the largest wheel speed recorded, or four times the sample-to-sample
    noise, whichever is larger.
    """
    width = max(1, round(0.25 * SAMPLE_RATE))
    padded = np.pad(wheels, ((width, width), (0, 0)), mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * width + 1, axis=0)
    smooth = np.median(windows, axis=-1)
    noise = np.median(np.abs(np.diff(wheels, axis=0)), axis=0) / 0.6745 if len(wheels) > 1 else 0
    band = np.maximum(0.05 * np.abs(wheels).max(initial=0.0), 4.0 * np.asarray(noise))
    change = np.zeros(len(wheels), dtype=bool)
    level = smooth[0] if len(wheels) else None
    for k in range(1, len(wheels)):
        if np.any(np.abs(smooth[k] - level) > band):
            change[k], level = True, smooth[k]
    return change


def segments_of(recordings: list[Recording]) -> list[Segment]:
    """Every recording cut at its changes and gaps, in pieces of at most MAX_SEGMENT s."""
    longest = round(MAX_SEGMENT * SAMPLE_RATE)
    found: list[Segment] = []
    for index, recording in enumerate(recordings):
        starts = [*np.flatnonzero(_changes(recording)).tolist(), len(recording.time)]
        for start, stop in itertools.pairwise(starts):
            valid = np.flatnonzero(recording.valid[start:stop])
            if not len(valid):
                continue
            first, last = start + int(valid[0]), start + int(valid[-1]) + 1
            for piece in range(first, last, longest):
                end = min(piece + longest, last)
                if end - piece >= MIN_SEGMENT_SAMPLES and recording.valid[piece:end].all():
                    found.append(Segment(index, piece, end))
    return found


@dataclass(frozen=True)
class SteadyWindow:
    """The settled tail of a segment: mean inputs and mean reference motion."""

    segment: int  # index in the segment list
    wheel_speeds: FloatArray  # (2,)
    twist: FloatArray  # (3,)
    samples: int


def steady_windows(
    recordings: list[Recording], segments: list[Segment]
) -> tuple[list[SteadyWindow], Counter[str]]:
    """The steady windows of the segments, and how many segments gave none, by reason."""
    windows: list[SteadyWindow] = []
    rejected: Counter[str] = Counter()
    settle = round(SETTLE_TIME * SAMPLE_RATE)
    shortest = round(MIN_WINDOW * SAMPLE_RATE)
    for index, segment in enumerate(segments):
        recording = recordings[segment.recording]
        begin = segment.start + max(settle, segment.samples // 2)
        wheels = recording.wheel_speeds[begin : segment.stop]
        twist = recording.twist[begin : segment.stop]
        if len(wheels) and np.all(np.abs(wheels.mean(axis=0)) < AT_REST):
            rejected["at rest (no information)"] += 1
        elif len(wheels) < shortest:
            rejected[f"shorter than {SETTLE_TIME + MIN_WINDOW:g} s (no settled tail)"] += 1
        elif not (_settled(wheels) and _settled(twist)):
            rejected["not settled (its two halves differ)"] += 1
        else:
            windows.append(SteadyWindow(index, wheels.mean(axis=0), twist.mean(axis=0),
                                        len(wheels)))  # fmt: skip
    return windows, rejected


def _settled(values: FloatArray) -> bool:
    """The two halves' means agree within four standard errors and 1 % (plus 0.005)."""
    half = len(values) // 2
    first, second = values[:half], values[half:]
    error = np.sqrt(first.var(axis=0) / len(first) + second.var(axis=0) / len(second))
    gap = np.abs(first.mean(axis=0) - second.mean(axis=0))
    allowed = 4.0 * error + 0.01 * np.abs(values.mean(axis=0)) + 0.005
    return bool(np.all(gap <= allowed))


def at_rest(recordings: list[Recording], segment: Segment) -> bool:
    """Whether the wheels stand still over most of the segment (both sides)."""
    wheels = recordings[segment.recording].wheel_speeds[segment.start : segment.stop]
    return bool(np.all(np.abs(np.median(wheels, axis=0)) < AT_REST))


def held_out(recordings: list[Recording], segments: list[Segment], fraction: float) -> BoolArray:
    """Which segments are held out: whole segments, spread evenly over the moving ones.

    ``fraction`` 0.5 holds out every other moving segment; a segment at rest goes with the
    one before it (it holds that one's stop), so a grid of steps and rests splits by steps.
    """
    chosen = np.zeros(len(segments), dtype=bool)
    moving = 0
    for index, segment in enumerate(segments):
        if at_rest(recordings, segment) and index > 0:
            chosen[index] = chosen[index - 1]
            continue
        chosen[index] = np.floor((moving + 1) * fraction) > np.floor(moving * fraction)
        moving += 1
    return chosen
