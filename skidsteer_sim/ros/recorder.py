"""The bag of a run: opened with its topics and parameters, written to, closed with a line.

:class:`RunRecorder` is the bag's whole life for the node: the writer process of
``bag_path`` (every publication, command and the parameters), serialisation of what the
node hands it, the writer's failure reported once, and the lines to log when it closes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import yaml
from rclpy.serialization import serialize_message

from skidsteer_sim.errors import MissingDependencyError
from skidsteer_sim.ros.parameters import PARAMETERS, Tables, to_ros_value
from skidsteer_sim.runtime.loop import RecorderHealth

if TYPE_CHECKING:
    from skidsteer_sim.bag import BagWriterProcess

EXIT_BAG_INCOMPLETE = 3  # exit code of a run whose bag writer failed (README: recording)
FAST_MODE_WRITER_WAIT = 10.0  # s a fast-mode tick waits for room in the bag writer's queue
# Batches queued behind the sender thread in fast mode.  Fast mode waits for the writer, so a
# long queue buys no throughput; it is what a SIGKILL of the node loses, so it stays short.
FAST_MODE_QUEUE_BATCHES = 4


def recorded_parameters(tables: Tables) -> dict[str, Any]:
    """Every declared parameter's value in ROS form, as the bag's metadata holds them."""
    by_table = {type(table): table for table in tables}
    return {name: to_ros_value(getattr(by_table[table], declared.field_name))
            for name, (table, declared) in PARAMETERS.items()}  # fmt: skip


class RunRecorder:
    """The writer process of one bag, and what the node needs to say about it."""

    def __init__(self, writer: BagWriterProcess) -> None:
        self._writer = writer
        self._said_failure = False

    @classmethod
    def open(
        cls, tables: Tables, topics: dict[str, str], latched: tuple[str, ...]
    ) -> RunRecorder:
        """The bag at ``bag_path`` with ``topics`` (name -> type; ``latched`` kept latched).

        Fast mode waits for a writer that falls behind: a run off the wall clock loses time
        rather than messages.  Real time never waits (the ticks keep their schedule).
        """
        _model_params, node_params = tables
        try:
            from skidsteer_sim.bag import PARAMETERS_KEY, BagWriterProcess, bag_spec  # noqa: PLC0415 (rosbags only when recording)
        except ModuleNotFoundError as error:
            if error.name != "rosbags" and not str(error.name).startswith("rosbags."):
                raise
            raise MissingDependencyError(
                f"bag_path '{node_params.bag_path}': recording needs the Python package "
                "'rosbags', which is not installed; install it with: pip install rosbags "
                "(rosdep has no key for it)"
            ) from error
        parameters = yaml.safe_dump(recorded_parameters(tables), sort_keys=False)
        spec = bag_spec(node_params.bag_path, topics=topics, storage=node_params.bag_storage,
                        flush_period=node_params.bag_flush_period,
                        custom_data={PARAMETERS_KEY: parameters}, latched=latched)  # fmt: skip
        if node_params.fast_mode:
            return cls(BagWriterProcess(spec, queue_batches=FAST_MODE_QUEUE_BATCHES,
                                        full_queue_wait=FAST_MODE_WRITER_WAIT))  # fmt: skip
        return cls(BagWriterProcess(spec))

    @property
    def writer(self) -> BagWriterProcess:
        """The writer process (the tick publishers batch their messages into it)."""
        return self._writer

    def write(self, topic: str, stamp_ns: int, message: Any) -> None:
        """One ROS message, serialised, at ``stamp_ns``."""
        self._writer.write(topic, stamp_ns, serialize_message(message))

    def new_failure(self) -> str | None:
        """The writer's failure, the first time it is asked after it failed."""
        if self._said_failure or not self._writer.failure:
            return None
        self._said_failure = True
        return f"recording stopped, the simulation goes on: {self._writer.failure}"

    def health(self) -> RecorderHealth:
        """Entries dropped and the failure, for the diagnostics."""
        return RecorderHealth(self._writer.dropped, self._writer.failure)

    @property
    def incomplete(self) -> bool:
        """Whether recording failed (the bag lacks its summary or messages)."""
        return self._writer.failure is not None

    def close(self) -> list[tuple[str, str]]:
        """Close the bag (summary and metadata written): the (level, line) pairs to log."""
        info = self._writer.close()
        if self._writer.failure:
            lines = [("error", f"the bag {info.path} is incomplete: {self._writer.failure}; "
                               "recover what was written with: skidsteer_sim_recover_bag "
                               f"{info.path} {info.path}_recovered (exit code "
                               f"{EXIT_BAG_INCOMPLETE})")]  # fmt: skip
        else:
            lines = [("info", f"bag closed: {info.path} ({sum(info.counts.values())} messages)")]
        if self._writer.dropped:
            lines.append(("warn", f"{self._writer.dropped} bag entries were dropped"))
        return lines
