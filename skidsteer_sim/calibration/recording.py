"""A recorded run as the calibration sees it: inputs and reference on one clock, in windows.

The streams of a bag (measured wheel speeds, reference twist, optional commands) are put on a
regular clock of :data:`SAMPLE_RATE` (linear interpolation of the measurements, zero-order
hold of the commands) and cut into segments of constant command.  The reference is compared
over *windows*: where it holds one value for several messages (a window mean, a lower rate
than the wheels) each held value is a window; otherwise it is cut into windows of
:data:`HORIZON`.  Every window with a valid reference and valid wheels is used, settled or
not: the fit simulates through the transients.  numpy only: the bag reader fills
:class:`Streams`.
"""

from __future__ import annotations

import itertools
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
HORIZON = 1.0  # s: a reference that is not held is compared over windows this long
MIN_WINDOW_SAMPLES = 4  # the shortest window compared
HELD = 0.5  # share of reference messages repeating the last one beyond which it is held
STEADY_SPREAD = 0.1  # a window is steady if each side's spread is below this share of its speed
STEADY_FLOOR = 0.1  # rad/s, plus this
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
    """One run on the calibration clock.

    ``wheels_valid`` / ``reference_valid`` are false inside gaps of that stream;
    ``reference_run`` numbers the held values of a held reference (-1 elsewhere, and
    everywhere for a reference that is not held).  ``fine_*`` are the input between the
    samples too, at FINE x SAMPLE_RATE: the wheels interpolated, the commands held.
    """

    name: str
    time: FloatArray  # (T,), s
    wheel_speeds: FloatArray  # (T, 2), rad/s
    twist: FloatArray  # (T, 3)
    commands: FloatArray | None  # (T, 2), rad/s, held
    wheels_valid: BoolArray
    reference_valid: BoolArray
    reference_run: npt.NDArray[np.int64]
    skipped: int
    fine_wheels: FloatArray  # ((T - 1) FINE + 1, 2)
    fine_commands: FloatArray | None = None  # ((T - 1) FINE + 1, 2)

    @property
    def valid(self) -> BoolArray:
        """Both measurements valid."""
        return self.wheels_valid & self.reference_valid

    @property
    def held_reference(self) -> bool:
        """Whether the reference holds values (window means, a low rate)."""
        return bool(np.any(self.reference_run >= 0))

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


def _runs(time: FloatArray, values: FloatArray, grid: FloatArray) -> npt.NDArray[np.int64]:
    """The held value each grid time lies in (-1: between two values, or not held at all).

    A run is a stretch of messages repeating one value, none more than MAX_GAP apart; the
    reference is held if most messages repeat the last one.
    """
    runs = np.full(len(grid), -1, dtype=np.int64)
    if len(time) < 2:
        return runs
    repeats = np.all(values[1:] == values[:-1], axis=1) & (np.diff(time) <= MAX_GAP)
    if repeats.mean() < HELD:
        return runs
    run_of = np.concatenate([[0], np.cumsum(~repeats)])
    tolerance = 1e-6 * SAMPLE_PERIOD
    before = np.clip(np.searchsorted(time, grid + tolerance, side="right") - 1, 0, len(time) - 1)
    after = np.clip(np.searchsorted(time, grid - tolerance, side="left"), 0, len(time) - 1)
    inside = (run_of[before] == run_of[after]) & (grid >= time[0] - tolerance)
    inside &= grid <= time[-1] + tolerance
    runs[inside] = run_of[before[inside]]
    return runs


def resample(streams: Streams) -> Recording:
    """The streams on the calibration clock, over the time the wheel speeds cover.

    The reference may start late, end early and have gaps: its samples are valid only
    where it has messages no more than MAX_GAP apart.
    """
    start, stop = streams.wheel_time[0], streams.wheel_time[-1]
    count = int(np.floor((stop - start) / SAMPLE_PERIOD + 1e-9)) + 1 if stop > start else 0
    grid = start + SAMPLE_PERIOD * np.arange(count)
    wheels, wheels_ok = _interpolate(streams.wheel_time, streams.wheel_speeds, grid)
    fine_grid = start + (SAMPLE_PERIOD / FINE) * np.arange(max(count - 1, 0) * FINE + 1)
    fine_wheels, _ok = _interpolate(streams.wheel_time, streams.wheel_speeds, fine_grid)
    twist, twist_ok = _interpolate(streams.reference_time, streams.twist, grid)
    first, last = streams.reference_time[0], streams.reference_time[-1]
    covered = (grid >= first - 1e-9) & (grid <= last + 1e-9)
    commands = fine_commands = None
    if streams.command_time is not None and streams.commands is not None:
        commands = _held(streams.command_time, streams.commands, grid)
        fine_commands = _held(streams.command_time, streams.commands, fine_grid)
    runs = _runs(streams.reference_time, streams.twist, grid)
    return Recording(streams.name, grid - start, wheels, twist, commands, wheels_ok,
                     twist_ok & covered, runs, streams.skipped, fine_wheels,
                     fine_commands)  # fmt: skip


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
    change[1:] |= recording.wheels_valid[1:] & ~recording.wheels_valid[:-1]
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
    """Every recording cut at its changes and wheel gaps, in pieces of at most MAX_SEGMENT s.

    The reference need not cover a segment: the windows say where it does.
    """
    longest = round(MAX_SEGMENT * SAMPLE_RATE)
    found: list[Segment] = []
    for index, recording in enumerate(recordings):
        starts = [*np.flatnonzero(_changes(recording)).tolist(), len(recording.time)]
        for start, stop in itertools.pairwise(starts):
            valid = np.flatnonzero(recording.wheels_valid[start:stop])
            if not len(valid):
                continue
            first, last = start + int(valid[0]), start + int(valid[-1]) + 1
            for piece in range(first, last, longest):
                end = min(piece + longest, last)
                if end - piece >= MIN_SEGMENT_SAMPLES and recording.wheels_valid[piece:end].all():
                    found.append(Segment(index, piece, end))
    return found


@dataclass(frozen=True)
class Window:
    """Samples [start, stop) of a recording over which the reference is compared.

    ``steady``: the wheel speeds hold still over it; ``at_rest``: they are near zero.
    """

    recording: int
    start: int
    stop: int
    segment: int  # index in the segment list
    steady: bool
    at_rest: bool

    @property
    def samples(self) -> int:
        """Number of samples."""
        return self.stop - self.start


def spans_of(mask: BoolArray) -> list[tuple[int, int]]:
    """[start, stop) of every run of True in ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist(),
                    strict=True))  # fmt: skip


def _horizons(start: int, stop: int) -> list[tuple[int, int]]:
    """[start, stop) cut into pieces of about HORIZON."""
    size = round(HORIZON * SAMPLE_RATE)
    count = max(1, round((stop - start) / size))
    edges = np.linspace(start, stop, count + 1).round().astype(int).tolist()
    return list(itertools.pairwise(edges))


def _pieces(recording: Recording, start: int, stop: int) -> list[tuple[int, int]]:
    """The windows of one span of valid reference: its held values, HORIZON pieces between.

    A value held for fewer than MIN_WINDOW_SAMPLES samples is no window of its own (a
    reference that only repeats itself where the motion is steady, as a noise-free one does,
    is cut into horizons where it changes).
    """
    runs = recording.reference_run[start:stop]
    cuts = [0, *(np.flatnonzero(np.diff(runs) != 0) + 1).tolist(), stop - start]
    pieces: list[tuple[int, int]] = []
    loose = None  # the start of samples in no long run
    for a, b in itertools.pairwise(cuts):
        if runs[a] >= 0 and b - a >= MIN_WINDOW_SAMPLES:
            if loose is not None:
                pieces += _horizons(start + loose, start + a)
                loose = None
            pieces.append((start + a, start + b))
        elif loose is None:
            loose = a
    if loose is not None:
        pieces += _horizons(start + loose, stop)
    return pieces


def windows_of(recordings: list[Recording], segments: list[Segment]) -> list[Window]:
    """Every window of valid reference and valid wheels, in time order.

    A held value is one window whatever the commands do inside it (its mean is all that is
    known); a reference per sample is cut at the segments' ends, then into HORIZON pieces.
    Each window belongs to the segment its first sample is in.
    """
    windows: list[Window] = []
    for index, recording in enumerate(recordings):
        own = [(number, segment) for number, segment in enumerate(segments)
               if segment.recording == index]  # fmt: skip
        if not own:
            continue
        starts = np.array([segment.start for _number, segment in own])
        if recording.held_reference:
            spans = spans_of(recording.valid)
        else:
            spans = [(segment.start + a, segment.start + b) for _number, segment in own
                     for a, b in spans_of(recording.valid[segment.start : segment.stop])
                     ]  # fmt: skip
        for first, last in spans:
            for start, stop in _pieces(recording, first, last):
                owner = int(np.searchsorted(starts, start, side="right")) - 1
                if stop - start < MIN_WINDOW_SAMPLES or owner < 0:
                    continue
                wheels = recording.wheel_speeds[start:stop]
                rest = bool(np.all(np.abs(wheels.mean(axis=0)) < AT_REST))
                windows.append(Window(index, start, stop, own[owner][0], _steady(wheels), rest))
    return windows


def _steady(wheels: FloatArray) -> bool:
    """Each side's spread is within STEADY_SPREAD of the faster side's speed (+ a floor)."""
    allowed = STEADY_SPREAD * float(np.abs(wheels.mean(axis=0)).max()) + STEADY_FLOOR
    return bool(np.all(wheels.std(axis=0) <= allowed))


def at_rest(recording: Recording, segment: Segment) -> bool:
    """Whether the segment asks the robot to stand still.

    Its commands are zero or, without commands, its wheels stand still over most of it
    (both sides' medians).
    """
    span = slice(segment.start, segment.stop)
    speeds = recording.commands[span] if recording.commands is not None else (
        recording.wheel_speeds[span])  # fmt: skip
    return bool(np.all(np.abs(np.median(speeds, axis=0)) < AT_REST))


def held_out(
    windows: list[Window], fraction: float, recordings: list[Recording], segments: list[Segment]
) -> BoolArray:
    """Which windows are held out: whole segments, spread evenly over the moving ones.

    ``fraction`` 0.5 holds out every other moving segment that has a window; the windows
    of a segment at rest (:func:`at_rest`, even if it starts with the robot slowing down) go
    with the segment before (they hold that one's stop), so a run of steps and rests splits
    by steps.
    """
    chosen = np.zeros(len(windows), dtype=bool)
    groups: dict[int, list[int]] = {}
    for index, window in enumerate(windows):
        groups.setdefault(window.segment, []).append(index)
    moving, previous = 0, False
    for segment, members in groups.items():
        if at_rest(recordings[segments[segment].recording], segments[segment]):
            chosen[members] = previous
            continue
        previous = bool(np.floor((moving + 1) * fraction) > np.floor(moving * fraction))
        chosen[members] = previous
        moving += 1
    return chosen
