"""A recorded run as the calibration sees it: inputs and reference on the wheels' own clock.

The calibration replays a recording as the node runs: tick by tick, one tick per interval
between two wheel-speed samples, each interval's wheel speeds held (:func:`recording_of`).
Nothing is resampled: the clock is the wheel samples' own stamps.  The wheel speed held over
an interval has the mean the wheel angles give it, where the JointState carries angles that
agree with its velocities (their difference over the interval: exact whichever instant the
velocities were sampled at, as an encoder counts): held at that mean where it is one end's
velocity (a speed that changed at a sample, as the node's commands do), or the exponential
from one end's velocity to the other's that has that mean (a speed that changes
continuously, as a motor's does: a line where the mean is the ends').  Without angles it is
the velocity sampled at the interval's start, held to the next sample (a zero-order hold, as
a scenario's segments are).  The reference and the commands are put on the same clock (the
reference interpolated, exact where it shares the wheels' stamps; the commands held).

The run is then cut into segments of constant command and the reference into *windows*:
where it holds one value for several messages (a window mean, a lower rate than the
wheels) each held value is a window; otherwise it is cut into windows of :data:`HORIZON`.
Every window with a valid reference and valid wheels is used, settled or not: the fit
simulates through the transients.  numpy only: the bag reader fills :class:`Streams`.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
MAX_GAP = 0.25  # s: a longer gap between two samples of a stream breaks the run there
MAX_SEGMENT = 10.0  # s: longer spans of one command are cut in pieces of this length
MIN_SEGMENT_SAMPLES = 4
HORIZON = 1.0  # s: a reference that is not held is compared over windows this long
MIN_WINDOW_SAMPLES = 4  # the shortest window compared
HELD = 0.5  # share of reference messages repeating the last one beyond which it is held
STEADY_SPREAD = 0.1  # a window is steady if each side's spread is below this share of its speed
STEADY_FLOOR = 0.1  # rad/s, plus this
AT_REST = 0.1  # rad/s: wheel speeds below this on both sides carry no information
ANGLE_AGREEMENT = 0.1  # rad/s: an angle rate this far outside its interval's velocities
STEP_SHARE = 1e-6  # a mean this near one end's velocity (share of the two): a step there
CURVE_LIMIT = 500.0  # the steepest exponential of an interval's course (e^-500: a step)
GROWTH_LIMIT = 8.0  # the steepest growing one (e^8-fold over the interval)
NOISE_BAND = 4.0  # ends closer than this many noise deviations: their shape is the noise's


@dataclass(frozen=True)
class Streams:
    """The raw samples of one bag: times in s, values one row per message.

    ``wheel_angles`` (n, 2), where the JointState carries positions (else None).
    """

    name: str
    wheel_time: FloatArray
    wheel_speeds: FloatArray  # (n, 2): left, right
    reference_time: FloatArray
    twist: FloatArray  # (m, 3): vx, vy, yaw rate in the child (body) frame
    command_time: FloatArray | None = None
    commands: FloatArray | None = None  # (c, 2): left, right wheel speed commands
    skipped: int = 0  # non-finite samples left out
    wheel_angles: FloatArray | None = None


@dataclass(frozen=True)
class Recording:
    """One run on its wheels' clock (sample k at ``time[k]``).

    ``begin[k]``, ``end[k]``, ``curve[k]``: the course of the wheel speeds over the interval
    from sample k to k + 1 (:func:`interval_speeds`; the last row repeats the one before);
    ``span_start[k]``: sample k starts a run of intervals no longer than MAX_GAP (the first
    sample, and the first after a gap); ``reference_valid``: the reference has messages no
    more than MAX_GAP apart around the sample; ``reference_run`` numbers the held values of a
    held reference (-1 elsewhere, and everywhere for a reference that is not held);
    ``commands``: the commands in force from each sample on.
    """

    name: str
    time: FloatArray  # (T,), s since the first sample
    wheel_speeds: FloatArray  # (T, 2), rad/s, as measured at the samples
    begin: FloatArray  # (T, 2), rad/s
    end: FloatArray  # (T, 2), rad/s
    curve: FloatArray  # (T, 2)
    twist: FloatArray  # (T, 3)
    commands: FloatArray | None  # (T, 2), rad/s
    span_start: BoolArray
    reference_valid: BoolArray
    reference_run: npt.NDArray[np.int64]
    skipped: int

    @property
    def valid(self) -> BoolArray:
        """Both measurements valid."""
        return self.reference_valid

    @property
    def held_reference(self) -> bool:
        """Whether the reference holds values (window means, a low rate)."""
        return bool(np.any(self.reference_run >= 0))

    @property
    def duration(self) -> float:
        """Seconds between the first and the last sample."""
        return float(self.time[-1] - self.time[0]) if len(self.time) else 0.0

    @property
    def sample_rate(self) -> float:
        """The wheels' median rate, Hz."""
        steps = np.diff(self.time)
        return float(1.0 / np.median(steps)) if len(steps) else 0.0

    def spans(self) -> list[tuple[int, int]]:
        """[start, stop) of each run of samples without a gap."""
        starts = [*np.flatnonzero(self.span_start).tolist(), len(self.time)]
        return list(itertools.pairwise(starts))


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
    tolerance = 1e-6 * float(np.median(np.diff(grid))) if len(grid) > 1 else 1e-9
    before = np.clip(np.searchsorted(time, grid + tolerance, side="right") - 1, 0, len(time) - 1)
    after = np.clip(np.searchsorted(time, grid - tolerance, side="left"), 0, len(time) - 1)
    inside = (run_of[before] == run_of[after]) & (grid >= time[0] - tolerance)
    inside &= grid <= time[-1] + tolerance
    runs[inside] = run_of[before[inside]]
    return runs


def interval_speeds(
    time: FloatArray, speeds: FloatArray, angles: FloatArray | None
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(begin, end, curve), each (T, 2): each interval's course of the wheel speeds.

    From ``begin`` to ``end`` on an exponential of ``curve`` (0: a line; see
    :func:`skidsteer_sim.model.replay.course`).  Where the angles' rate over the interval
    agrees with the velocities at its ends (within ANGLE_AGREEMENT of their range: a wrapped
    or reset angle does not), the course has that mean: held at it where it is one end's
    velocity (a speed that stepped at a sample, as the node's commands do); else the one
    exponential between the ends' velocities with that mean (a speed that approaches its
    target, as a first-order loop's does, or one a torque limit speeds up), growing at most
    e^GROWTH_LIMIT-fold over the interval; beyond, the line between them shifted to that mean
    (so steep a course is a noisy sample's, not a drive's).  Where the ends differ by less
    than NOISE_BAND times the velocities' noise (:func:`velocity_noise`), the mean held:
    their shape is the noise's.  Without angles, the velocity at the interval's start, held.
    The last row repeats the one before.
    """
    begin, end, curve = speeds.copy(), speeds.copy(), np.zeros_like(speeds)
    if len(time) < 2:
        return begin, end, curve
    first, last = speeds[:-1], speeds[1:]
    end[:-1] = first
    if angles is not None:
        mean = np.diff(angles, axis=0) / np.diff(time)[:, None]
        low = np.minimum(first, last) - ANGLE_AGREEMENT
        high = np.maximum(first, last) + ANGLE_AGREEMENT
        agree = np.isfinite(mean) & (mean >= low) & (mean <= high)
        span = first - last
        with np.errstate(divide="ignore", invalid="ignore"):
            share = np.where(np.abs(span) > 1e-12 * (1.0 + np.abs(first)), (mean - last) / span,
                             0.0)  # fmt: skip
        moving = agree & (share > STEP_SHARE) & (share < 1.0 - STEP_SHARE)
        moving &= np.abs(span) > NOISE_BAND * velocity_noise(speeds, mean, agree)
        approach = moving & (share < STEEPEST_GROWTH)
        shift = np.where(moving & ~approach, mean - 0.5 * (first + last), 0.0)
        begin[:-1] = np.where(moving, first + shift, np.where(agree, mean, first))
        end[:-1] = np.where(moving, last + shift, np.where(agree, mean, first))
        curve[:-1] = np.where(approach, exponent_of_share(np.where(approach, share, 0.5)), 0.0)
    begin[-1], end[-1], curve[-1] = begin[-2], end[-2], curve[-2]
    return begin, end, curve


def velocity_noise(speeds: FloatArray, mean: FloatArray, agree: BoolArray) -> FloatArray:
    """(2,) each side's velocity noise, rad/s (0 for exact data).

    The robust spread of a sample's velocity about its two intervals' mean speeds (the
    angles'), where both agree.
    """
    both = agree[:-1] & agree[1:]
    if not both.any():
        return np.zeros(2)
    gap = speeds[1:-1] - 0.5 * (mean[:-1] + mean[1:])
    return np.array([1.4826 * float(np.median(np.abs(gap[both[:, side], side])))
                     if both[:, side].any() else 0.0 for side in range(2)])  # fmt: skip


def exponent_of_share(share: FloatArray) -> FloatArray:
    """L with 1/L - 1/(e^L - 1) = ``share``: the exponential from A to B of mean B + share (A - B).

    0 for a line (share 1/2); share -> 0 and 1: a step at the start and at the end.  By
    bisection: the function falls from 1 to 0 over the reals.
    """
    low, high = np.full(share.shape, -CURVE_LIMIT), np.full(share.shape, CURVE_LIMIT)
    for _ in range(80):
        middle = 0.5 * (low + high)
        value = _share_of_exponent(middle)
        above = value > share  # the exponent must grow
        low, high = np.where(above, middle, low), np.where(above, high, middle)
    exponent = 0.5 * (low + high)
    return np.where(np.abs(share - 0.5) < 1e-9, 0.0, exponent)


def _share_of_exponent(exponent: FloatArray) -> FloatArray:
    """1/L - 1/(e^L - 1), 1/2 - L/12 near 0."""
    small = np.abs(exponent) < 1e-4
    safe = np.where(small, 1.0, exponent)
    with np.errstate(over="ignore"):
        value = 1.0 / safe - 1.0 / np.expm1(safe)
    return np.where(small, 0.5 - exponent / 12.0, value)


def recording_of(streams: Streams) -> Recording:
    """The streams on the wheels' clock (repeated stamps dropped, the first one kept).

    The reference may start late, end early and have gaps: its samples are valid only
    where it has messages no more than MAX_GAP apart.
    """
    time, keep = streams.wheel_time, np.ones(len(streams.wheel_time), dtype=bool)
    keep[1:] = np.diff(time) > 0.0
    time, speeds = time[keep], streams.wheel_speeds[keep]
    angles = None if streams.wheel_angles is None else streams.wheel_angles[keep]
    span_start = np.zeros(len(time), dtype=bool)
    if len(time):
        span_start[0] = True
        span_start[1:] = np.diff(time) > MAX_GAP
    twist, twist_ok = _interpolate(streams.reference_time, streams.twist, time)
    first, last = streams.reference_time[0], streams.reference_time[-1]
    covered = (time >= first - 1e-9) & (time <= last + 1e-9)
    commands = None
    if streams.command_time is not None and streams.commands is not None:
        commands = _held(streams.command_time, streams.commands, time)
    runs = _runs(streams.reference_time, streams.twist, time)
    start = time[0] if len(time) else 0.0
    begin, end, curve = interval_speeds(time, speeds, angles)
    return Recording(streams.name, time - start, speeds, begin, end, curve, twist, commands,
                     span_start, twist_ok & covered, runs, streams.skipped)  # fmt: skip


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
    """Where a new segment starts: the command changes (or, without commands, the wheels).

    Every span (after a gap) starts one too.
    """
    change = recording.span_start.copy()
    if recording.commands is not None:
        change[1:] |= np.any(recording.commands[1:] != recording.commands[:-1], axis=1)
    else:
        change |= _wheel_level_changes(recording.wheel_speeds, recording.sample_rate)
    return change


def _wheel_level_changes(wheels: FloatArray, rate: float) -> BoolArray:
    """Without commands: a new level where the smoothed wheel speeds leave the current one.

    Smoothed by the median over 0.5 s (``rate``: the samples' rate, Hz); the band is 5 % of
    the largest wheel speed recorded, or four times the sample-to-sample noise, whichever is
    larger.
    """
    width = max(1, round(0.25 * rate))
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

    A segment never spans a gap.  The reference need not cover a segment: the windows say
    where it does.
    """
    found: list[Segment] = []
    for index, recording in enumerate(recordings):
        longest = max(MIN_SEGMENT_SAMPLES, round(MAX_SEGMENT * recording.sample_rate))
        starts = [*np.flatnonzero(_changes(recording)).tolist(), len(recording.time)]
        for start, stop in itertools.pairwise(starts):
            for piece in range(start, stop, longest):
                end = min(piece + longest, stop)
                if end - piece >= MIN_SEGMENT_SAMPLES:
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


def _horizons(start: int, stop: int, rate: float) -> list[tuple[int, int]]:
    """[start, stop) cut into pieces of about HORIZON (``rate``: the samples', Hz)."""
    size = max(1, round(HORIZON * rate))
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
                pieces += _horizons(start + loose, start + a, recording.sample_rate)
                loose = None
            pieces.append((start + a, start + b))
        elif loose is None:
            loose = a
    if loose is not None:
        pieces += _horizons(start + loose, stop, recording.sample_rate)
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
            spans = [(first + a, first + b) for first, last in recording.spans()
                     for a, b in spans_of(recording.valid[first:last])]  # fmt: skip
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


STEEPEST_GROWTH = float(_share_of_exponent(np.array(-GROWTH_LIMIT)))  # its mean's share
