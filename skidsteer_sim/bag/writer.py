"""rosbag2 recording with rosbags (Jazzy typestore): raw CDR in, MCAP or sqlite3 out.

The node hands over messages already serialised (rclpy's own CDR serializer) to a writer
process (:class:`BagWriterProcess`), so recording costs the tick loop a list append per
message; batches go to the process through a bounded queue and a sender thread, so a slow,
stopped or dead writer never stalls the ticks (batches that do not fit are dropped and
counted) and a failed one (a full disk, a killed process) stops the recording, never the
simulation: :attr:`BagWriterProcess.failure` says why.  Durability: every ``flush_period`` seconds
of simulated time the pending data is made durable (MCAP: the open chunk is closed and the
file flushed; sqlite3: the transaction is committed), so a hard crash loses at most that much;
a clean close (SIGINT, SIGTERM, end of scenario) writes the summary and metadata.yaml, and so
does the writer process when the node dies (end of pipe), losing only what was not yet handed
over: the open batch (at most :data:`BATCH_ENTRIES` entries, at most :data:`BATCH_AGE` s old)
and any batch still queued behind the sender thread.
No ROS imports here.
"""

from __future__ import annotations

import atexit
import contextlib
import multiprocessing
import queue
import signal
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from functools import partial
from multiprocessing.connection import Connection
from pathlib import Path

from rosbags.interfaces import Connection as BagConnection
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore

from skidsteer_sim.errors import InputError
from skidsteer_sim.messages import cdr
from skidsteer_sim.messages.tick import (
    TICK_TOPICS,
    TickEncoder,
    TickFrames,
    TickSample,
)
from skidsteer_sim.model import ModelParameters, motion_outputs, vehicle_model
from skidsteer_sim.runtime.parameters import BAG_STORAGES
from skidsteer_sim.runtime.schedule import NS_PER_S

STORAGES = {name: StoragePlugin[name.upper()] for name in BAG_STORAGES}  # bag_storage's choices
PARAMETERS_KEY = "skidsteer_sim.parameters"  # custom_data: the run's parameters as YAML


class RecordingError(InputError, RuntimeError):
    """The bag cannot be created or written (the message names the path)."""


@dataclass(frozen=True)
class BagInfo:
    """What was written: messages per topic."""

    path: Path
    counts: dict[str, int]


def refuse_existing(path: Path) -> None:
    """RecordingError if ``path`` exists: a bag is never overwritten."""
    if path.exists():
        message = (
            f"bag_path '{path}' exists already; refusing to overwrite it "
            "(choose a new bag_path or remove the old bag)"
        )
        raise RecordingError(message)


@dataclass(frozen=True)
class BagSpec:
    """What to record: a new bag at ``path`` with these topics (name -> message type).

    ``flush_period`` is the simulated time between durable flushes, s; ``custom_data``
    goes to metadata.yaml.  ``latched`` topics were offered transient local (as
    robot_description is), and their QoS in the metadata says so, so that ``ros2 bag play``
    offers them the same way.  An unknown ``storage`` is a RecordingError.
    """

    path: Path
    topics: dict[str, str]
    storage: str = "mcap"
    flush_period: float = 1.0
    custom_data: dict[str, str] = field(default_factory=dict)
    latched: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        if self.storage not in STORAGES:
            message = (
                f"bag_storage '{self.storage}' is invalid: allowed is one of {sorted(STORAGES)}"
            )
            raise RecordingError(message)


def bag_spec(
    path: str | Path,
    *,
    topics: Mapping[str, str],
    storage: str = "mcap",
    flush_period: float = 1.0,
    custom_data: Mapping[str, str] | None = None,
    latched: Iterable[str] = (),
) -> BagSpec:
    """A :class:`BagSpec` from keywords (any mappings, a path as text)."""
    return BagSpec(
        Path(path), dict(topics), storage, flush_period, dict(custom_data or {}), frozenset(latched)
    )


_INFINITE = QosTime(sec=9223372036, nsec=854775807)  # rmw's "no limit", as rosbag2 records it


def offered_qos(*, latched: bool) -> Qos:
    """The QoS a topic was offered with, as ``ros2 bag record`` writes it in the metadata.

    The node's publishers are reliable, keep-last; robot_description is transient local
    with depth 1 (robot_state_publisher's), every other topic volatile.
    """
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=1 if latched else 10,
        reliability=QosReliability.RELIABLE,
        durability=QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
        deadline=_INFINITE,
        lifespan=_INFINITE,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_INFINITE,
        avoid_ros_namespace_conventions=False,
    )


class BagRecorder:
    """Writes messages of the spec's topics to a new rosbag2 (an existing path is refused)."""

    def __init__(self, spec: BagSpec) -> None:
        self.path = spec.path
        refuse_existing(self.path)
        self._flush_period_ns = round(spec.flush_period * 1e9)
        self._next_flush_ns: int | None = None
        self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[spec.storage])
        for key, value in spec.custom_data.items():
            self._writer.set_custom_data(key, value)
        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        try:
            self._writer.open()
        except (OSError, WriterError) as error:
            raise RecordingError(
                f"bag_path '{self.path}': cannot create the bag: {error}"
            ) from error
        self._topics = dict(spec.topics)
        self._latched = spec.latched
        # A topic's connection is declared with its first message: a channel without messages
        # (cmd_vel in a run driven by wheel speeds) is what MCAP checkers report as an error.
        self._connections: dict[str, BagConnection] = {}
        self.counts = dict.fromkeys(spec.topics, 0)
        self._closed = False

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Append one serialised message of ``topic``, logged at ``stamp_ns`` (simulated)."""
        connection = self._connections.get(topic)
        if connection is None:
            connection = self._connections[topic] = self._writer.add_connection(
                topic,
                self._topics[topic],
                typestore=self._typestore,
                offered_qos_profiles=[offered_qos(latched=topic in self._latched)],
            )
        self._writer.write(connection, stamp_ns, data)
        self.counts[topic] += 1
        if self._next_flush_ns is None:
            self._next_flush_ns = stamp_ns + self._flush_period_ns
        elif stamp_ns >= self._next_flush_ns:
            self.flush()
            self._next_flush_ns = stamp_ns + self._flush_period_ns

    def flush(self) -> None:
        """Make everything written so far durable (see the module docstring)."""
        flush_storage(self._writer, self.path)

    def close(self) -> BagInfo:
        """Write summary and metadata; idempotent."""
        if not self._closed:
            self._closed = True
            self._writer.close()
        return BagInfo(self.path, dict(self.counts))


def flush_storage(writer: Writer, path: Path) -> None:
    """Make what ``writer`` wrote so far durable, without closing the bag.

    rosbags has no public flush: its ``Writer`` offers open, add_connection, write,
    set_custom_data, close and abort only, and its documentation names no way to bound
    what a crash loses.  So this one function reaches into the storage plugins: MCAP's open
    chunk (``close_chunk``, ``chunk.bio``) and file (``bio``), sqlite3's connection
    (``conn``).  test_bag_writer checks these on the installed rosbags, so an upgrade that
    moves them fails loudly there; here a storage without them is a RecordingError.
    """
    storage = writer.storage
    close_chunk = getattr(storage, "close_chunk", None)
    pending = getattr(getattr(storage, "chunk", None), "bio", None)
    handles = [getattr(storage, name, None) for name in ("bio", "conn")]
    if not any(handle is not None for handle in handles):
        message = f"bag_path '{path}': this rosbags storage offers no way to flush the bag"
        raise RecordingError(message)
    if close_chunk is not None and pending is not None and pending.tell():
        close_chunk()
    for handle in handles:
        if handle is not None and hasattr(handle, "flush"):
            handle.flush()
        if handle is not None and hasattr(handle, "commit"):
            handle.commit()


BATCH_ENTRIES = 64  # entries (messages or whole ticks) per hand-over to the writer process
BATCH_AGE = 0.02  # s of wall time: an older open batch is handed over with its next entry
_TICK, _CONFIGURE = -1, -2  # batch entries that are not one message of a topic


class _TickWriter:
    """In the writer process: the per-tick messages of each tick record, encoded and written."""

    def __init__(self, recorder: BagRecorder) -> None:
        self._recorder = recorder
        self._encoders: list[tuple[str, Callable[[TickSample], bytes]]] = []
        self._clock = ""

    def configure(
        self, frames: TickFrames, topics: dict[str, str], clock: str, model: ModelParameters
    ) -> None:
        """New frames, joint names or model: encoders from now on (absolute topic names)."""
        encoders = TickEncoder(frames, partial(motion_outputs, vehicle_model(model))).encoders()
        self._encoders = [(topics[name], encoders[name]) for name in TICK_TOPICS if name in topics]
        self._clock = clock

    def write(self, sample: TickSample) -> None:
        """/clock (if any) and every per-tick topic, in the order the node publishes them."""
        stamp_ns, recorder = sample.stamp_ns, self._recorder
        if self._clock:
            recorder.write(self._clock, stamp_ns, cdr.clock(*divmod(stamp_ns, NS_PER_S)))
        for topic, encode in self._encoders:
            recorder.write(topic, stamp_ns, encode(sample))


def _serve(connection: Connection, spec: BagSpec) -> None:
    """Writer process: receive batches, write them with :class:`BagRecorder`, close on EOF.

    Ignores SIGINT, SIGTERM and SIGHUP (a Ctrl-C, or a closed terminal, reaches the whole
    process group): the node decides when the bag ends.  If the node dies, the pipe's EOF
    still closes the bag properly.
    """
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_IGN)
    names = list(spec.topics)
    try:
        recorder = BagRecorder(spec)
    except RecordingError as error:
        connection.send(("error", str(error)))
        return
    connection.send(("ok", ""))
    ticks = _TickWriter(recorder)
    try:
        while True:
            try:
                batch = connection.recv()
            except (EOFError, OSError):
                break
            if batch is None:
                break
            for topic_index, stamp_ns, payload in batch:
                if topic_index == _TICK:
                    ticks.write(payload)
                elif topic_index == _CONFIGURE:
                    ticks.configure(*payload)
                else:
                    recorder.write(names[topic_index], stamp_ns, payload)
    except Exception as error:  # a full disk, a bad storage: reported, not raised
        with contextlib.suppress(OSError):
            connection.send(("failed", f"bag_path '{spec.path}': writing failed: {error}"))
    finally:
        try:
            counts = recorder.close().counts
        except Exception as error:  # the summary on a full disk
            counts = dict(recorder.counts)
            with contextlib.suppress(OSError):
                connection.send(("failed", f"bag_path '{spec.path}': closing failed: {error}"))
        with contextlib.suppress(OSError):
            connection.send(("closed", counts))


class BagWriterProcess:
    """:class:`BagRecorder` in a process of its own, so writing never stalls the tick loop.

    ``write`` only appends to a batch; every :data:`BATCH_ENTRIES` entries, or with the first
    entry after :data:`BATCH_AGE` s (so a real-time run hands over every few ticks, and a
    crash loses little), the batch goes to a bounded queue (``queue_batches`` batches) that
    a sender thread pickles into the pipe, so the node's cost per message is a few
    microseconds and the rosbags work runs on another core.
    When the writer falls behind (a slow disk, a stopped process) and the queue is full,
    ``write`` waits up to ``full_queue_wait`` seconds for room (fast mode: a run not tied to
    the wall clock goes at the writer's pace rather than lose messages; 0, real time: never
    wait), then drops whole batches, counted in :attr:`dropped`, without waiting again until
    the queue has taken a batch.  When the writer fails (a full disk, a killed process),
    :attr:`failure` says why and nothing more is sent.  :meth:`close` finishes within
    ``timeout`` seconds whatever the writer does.  Errors at creation
    (existing path, no permission) are raised here, before the run starts.
    """

    def __init__(
        self, spec: BagSpec, *, queue_batches: int = 256, full_queue_wait: float = 0.0
    ) -> None:
        self.path = spec.path
        refuse_existing(self.path)  # before a process is spent on it
        context = multiprocessing.get_context("spawn")  # no fork of the DDS threads
        self._connection, child = context.Pipe()
        self._process = context.Process(
            target=_serve, args=(child, spec), name="skidsteer_sim_bag_writer"
        )
        self._process.start()
        child.close()
        try:
            status, message = self._connection.recv()
        except EOFError:
            status, message = (
                "error",
                f"bag_path '{self.path}': the bag writer process died at start",
            )
        if status != "ok":
            self._process.join()
            raise RecordingError(message)
        self._index = {topic: index for index, topic in enumerate(spec.topics)}
        self._batch: list[tuple[int, int, object]] = []
        self._batch_due = 0.0  # monotonic time at which the open batch is handed over
        self._full_queue_wait = full_queue_wait
        self._waited_in_vain = False  # a wait for room timed out: drop until the queue takes one
        self._info: BagInfo | None = None
        self.dropped = 0  # entries (a tick, or one message) lost to a full queue
        self.failure: str | None = None  # why recording stopped, if it did
        self._outbox: queue.Queue[list[tuple[int, int, object]] | None] = queue.Queue(
            maxsize=queue_batches
        )
        self._sender = threading.Thread(
            target=self._send_batches, name="skidsteer_sim_bag_sender", daemon=True
        )
        self._sender.start()
        # If the interpreter exits without close() (an exception in the node), end the pipe
        # first: the writer then closes the bag, and multiprocessing's own exit handler,
        # which joins the writer, does not wait forever.  atexit runs this before it.
        atexit.register(self._abandon)

    def _abandon(self) -> None:
        if self._info is None:
            self._connection.close()

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Queue one serialised message of ``topic`` logged at ``stamp_ns``."""
        self._queue((self._index[topic], stamp_ns, data))

    def write_tick(self, sample: TickSample) -> None:
        """Queue a tick: the writer encodes its messages (the node only hands over numbers)."""
        self._queue((_TICK, sample.stamp_ns, sample))

    def configure_ticks(
        self, frames: TickFrames, topics: dict[str, str], clock: str, model: ModelParameters
    ) -> None:
        """Frames, absolute per-tick topic names, /clock's name ('' for none), and the model.

        The model parameters are what the slips, skid, ICRs and efforts are derived with.
        """
        self._queue((_CONFIGURE, 0, (frames, topics, clock, model)))

    def _queue(self, entry: tuple[int, int, object]) -> None:
        if self.failure is not None:
            return
        batch = self._batch
        if not batch:
            self._batch_due = time.monotonic() + BATCH_AGE
        batch.append(entry)
        if len(batch) >= BATCH_ENTRIES or time.monotonic() >= self._batch_due:
            self._hand_over(batch)
            self._batch = []

    def _hand_over(self, batch: list[tuple[int, int, object]]) -> None:
        """``batch`` to the sender thread's queue, waiting for room as configured, or dropped."""
        try:
            self._outbox.put_nowait(batch)
            self._waited_in_vain = False
            return
        except queue.Full:
            pass
        if self._full_queue_wait > 0.0 and not self._waited_in_vain:
            try:
                self._outbox.put(batch, timeout=self._full_queue_wait)
                return
            except queue.Full:
                self._waited_in_vain = True
        self.dropped += len(batch)

    def _send_batches(self) -> None:
        """Sender thread: the queued batches into the pipe, until the end or a failure."""
        while True:
            batch = self._outbox.get()
            if self.failure is None:
                try:
                    self._connection.send(batch)
                    reply = self._reply(0.0)  # the writer only speaks mid-run to fail
                except (OSError, EOFError) as error:
                    reply = self._reply(0.0) or (
                        "failed", f"bag_path '{self.path}': the bag writer process stopped "
                        f"(exit code {self._process.exitcode}; {type(error).__name__})",
                    )  # fmt: skip
                if reply is not None and reply[0] == "failed" and self.failure is None:
                    self.failure = str(reply[1])
            if batch is None:
                return

    def _reply(self, timeout: float) -> tuple[str, object] | None:
        """A message from the writer process, if one comes within ``timeout`` s."""
        with contextlib.suppress(OSError, EOFError):
            if self._connection.poll(timeout):
                status, payload = self._connection.recv()
                return str(status), payload
        return None

    def close(self, timeout: float = 5.0) -> BagInfo:
        """Hand over the rest, let the writer close the bag; idempotent, at most ``timeout`` s.

        A writer that has not finished by then (stopped, stuck on a slow disk) is killed;
        :attr:`failure` then says so, and the bag lacks its summary (README: recovering).
        """
        if self._info is not None:
            return self._info
        deadline = time.monotonic() + timeout

        def remaining() -> float:
            return max(0.0, deadline - time.monotonic())

        if self._batch and self.failure is None:
            with contextlib.suppress(queue.Full):
                self._outbox.put(self._batch, timeout=remaining())
        with contextlib.suppress(queue.Full):
            self._outbox.put(None, timeout=remaining())
        self._sender.join(remaining())
        counts: dict[str, int] = {}
        while not self._sender.is_alive():
            reply = self._reply(remaining())
            if reply is None:
                break
            if reply[0] == "failed" and self.failure is None:
                self.failure = str(reply[1])
            if reply[0] == "closed":
                counts = dict(reply[1])  # type: ignore[call-overload]
                break
        self._process.join(remaining())
        if self._process.is_alive():
            # Said before the kill: the sender thread, blocked on the full pipe, then fails too.
            self.failure = self.failure or (
                f"bag_path '{self.path}': the bag writer did not finish within {timeout:g} s "
                "and was killed; the bag has no summary (see README: recovering a bag)"
            )
            self._process.kill()
            self._process.join(1.0)
        self._connection.close()
        atexit.unregister(self._abandon)
        self._info = BagInfo(self.path, counts)
        return self._info
