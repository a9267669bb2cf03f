"""The bag writer without ROS: durable flushes, and the rosbags internals they rely on."""

from __future__ import annotations

from pathlib import Path

import pytest
from rosbags.rosbag2 import Writer
from rosbags.typesys import Stores, get_typestore

from skidsteer_sim.bag import STORAGES, BagRecorder, RecordingError, bag_spec, flush_storage

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def test_recorder_flushes_durably_before_close(tmp_path: Path) -> None:
    """What a hard crash would leave: flushed chunks are on disk before close()."""
    spec = bag_spec(tmp_path / "crash", topics={"/chatter": "std_msgs/msg/String"}, flush_period=1)
    recorder = BagRecorder(spec)
    message = TYPESTORE.types["std_msgs/msg/String"](data="x" * 100)
    data = bytes(TYPESTORE.serialize_cdr(message, "std_msgs/msg/String"))
    for index in range(300):  # 3 s of simulated time at 100 Hz
        recorder.write("/chatter", index * 10_000_000, data)
    on_disk = (tmp_path / "crash" / "crash.mcap").stat().st_size
    assert on_disk > 200 * len(data)  # at least 2 s were flushed without closing
    recorder.close()


@pytest.mark.parametrize("storage", sorted(STORAGES))
def test_installed_rosbags_still_has_what_the_flush_relies_on(storage: str, tmp_path: Path) -> None:
    """Rosbags has no public flush; flush_storage uses its storage plugins' internals.

    If an upgrade of rosbags renames them, this fails here, naming what is gone.
    """
    writer = Writer(tmp_path / storage, version=9, storage_plugin=STORAGES[storage])
    writer.open()
    try:
        plugin = writer.storage
        if storage == "mcap":
            assert callable(getattr(plugin, "close_chunk", None)), "mcap: close_chunk is gone"
            assert hasattr(getattr(plugin, "chunk", None), "bio"), "mcap: chunk.bio is gone"
            assert hasattr(getattr(plugin, "bio", None), "flush"), "mcap: bio is gone"
        else:
            assert hasattr(getattr(plugin, "conn", None), "commit"), "sqlite3: conn is gone"
        flush_storage(writer, tmp_path / storage)
    finally:
        writer.close()


def test_a_storage_without_a_flush_is_an_error(tmp_path: Path) -> None:
    writer = Writer(tmp_path / "bag", version=9, storage_plugin=STORAGES["mcap"])
    with pytest.raises(RecordingError, match="offers no way to flush"):
        flush_storage(writer, tmp_path / "bag")  # not opened: no storage yet


def test_an_unknown_storage_names_the_parameter_and_the_choices(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match=r"bag_storage 'zip' is invalid: .*'mcap', 'sqlite3'"):
        bag_spec(tmp_path / "bag", topics={}, storage="zip")
