"""skidsteer_sim_recover_bag: a readable bag from one whose writer died before closing it.

A bag whose writer was killed (SIGKILL, power loss, a full disk) has no metadata.yaml, and an
MCAP file without its summary; rosbags refuses to open either.  Everything flushed before
the end is still in the file: this tool reads it record by record (MCAP: the ``mcap``
package's stream reader, up to the first truncated record; sqlite3: the database itself) and
writes a new, complete bag with rosbags.  Usage::

    skidsteer_sim_recover_bag runs/broken runs/recovered
"""

from __future__ import annotations

import argparse
import sqlite3
import struct
import sys
from collections.abc import Iterator
from pathlib import Path

from skidsteer_sim.errors import InputError, import_optional

Record = tuple[str, str, int, bytes]  # topic, message type, log time (ns), CDR data


class RecoveryError(InputError):
    """Nothing to recover from the given path (the message names it)."""


def _mcap_records(path: Path) -> Iterator[Record]:
    """Messages of an MCAP file, in file order, up to the first truncated record."""
    stream_reader = import_optional(
        "mcap.stream_reader", extra="analysis", needed_for="recovering an MCAP bag"
    )
    exceptions = import_optional(
        "mcap.exceptions", extra="analysis", needed_for="recovering an MCAP bag"
    )
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    with path.open("rb") as stream:
        reader = stream_reader.StreamReader(stream, skip_magic=False)
        try:
            for record in reader.records:
                if isinstance(record, stream_reader.Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, stream_reader.Channel):
                    channels[record.id] = (record.topic, schemas.get(record.schema_id, ""))
                elif isinstance(record, stream_reader.Message) and record.channel_id in channels:
                    topic, message_type = channels[record.channel_id]
                    yield topic, message_type, record.log_time, bytes(record.data)
        except (exceptions.McapError, EOFError, ValueError, OSError, struct.error, KeyError,
                IndexError):  # fmt: skip
            return  # a truncated end or damage (zeros, garbage): everything before it is kept


def _sqlite_records(path: Path) -> Iterator[Record]:
    """Messages of a rosbag2 sqlite3 database, by time."""
    connection = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        topics = {
            topic_id: (name, message_type)
            for topic_id, name, message_type in connection.execute(
                "SELECT id, name, type FROM topics"
            )
        }
        rows = connection.execute(
            "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id"
        )
        for topic_id, timestamp, data in rows:
            topic, message_type = topics[topic_id]
            yield topic, message_type, int(timestamp), bytes(data)
    except sqlite3.DatabaseError as error:
        raise RecoveryError(f"{path}: not a readable rosbag2 database ({error})") from error
    finally:
        connection.close()


def storage_file(source: Path) -> tuple[Path, str]:
    """The storage file of a bag directory (or the file itself) and its storage id."""
    if source.is_file():
        candidates = [source]
    else:
        candidates = [*sorted(source.glob("*.mcap")), *sorted(source.glob("*.db3"))]
    if not candidates:
        raise RecoveryError(f"{source}: no .mcap or .db3 file to recover")
    path = candidates[0]
    return path, "sqlite3" if path.suffix == ".db3" else "mcap"


def recover(source: Path, destination: Path) -> dict[str, int]:
    """Write every recoverable message of ``source`` to a new bag ``destination``."""
    from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: PLC0415 (after the checks)
    from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415

    path, storage = storage_file(source)
    if destination.exists():
        raise RecoveryError(f"{destination} exists already; choose a new destination")
    records = _sqlite_records(path) if storage == "sqlite3" else _mcap_records(path)
    typestore = get_typestore(Stores.ROS2_JAZZY)
    counts: dict[str, int] = {}
    plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
    writer = Writer(destination, version=9, storage_plugin=plugin)
    writer.open()
    connections = {}
    try:
        for topic, message_type, log_time, data in records:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, message_type, typestore=typestore)
            writer.write(connections[topic], log_time, data)
            counts[topic] = counts.get(topic, 0) + 1
    finally:
        writer.close()
    if not counts:
        raise RecoveryError(f"{path}: no complete message to recover")
    return counts


def main(argv: list[str] | None = None) -> int:
    """CLI entry point: 0 and a summary; 2 and one line on bad input."""
    parser = argparse.ArgumentParser(
        prog="skidsteer_sim_recover_bag", description=__doc__.splitlines()[0]
    )
    parser.add_argument("source", type=Path, help="the broken bag directory (or its file)")
    parser.add_argument("destination", type=Path, help="the new bag directory")
    arguments = parser.parse_args(argv)
    try:
        counts = recover(arguments.source, arguments.destination)
    except (InputError, OSError) as error:
        print(f"skidsteer_sim_recover_bag: {error}", file=sys.stderr)
        return 2
    total = sum(counts.values())
    print(f"recovered {total} messages on {len(counts)} topics into {arguments.destination}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
