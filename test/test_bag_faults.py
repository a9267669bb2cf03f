"""A failing bag writer never stops the simulation or loses the run (real processes, signals).

The writer process is killed, stopped, or its disk fills up (a 1 MB tmpfs where this machine
allows mounting one, else that case is skipped, saying so); the node keeps simulating,
reports the cause, exits within a bounded time, and what was written can be recovered.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry

from ros_harness import probe, stamp_seconds
from skidsteer_sim.bag import BagSpec, BagWriterProcess, read_run
from skidsteer_sim.cli.recover_bag import main as recover_main
from skidsteer_sim.messages.tick import TICK_TOPICS
from skidsteer_sim.ros.recorder import EXIT_BAG_INCOMPLETE
from skidsteer_sim.testing.process import SimulatorProcess

pytestmark = pytest.mark.ros
SCENARIOS = Path(__file__).resolve().parent.parent / "config" / "scenarios"


def children(pid: int) -> list[int]:
    """The child processes of ``pid`` (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            with contextlib.suppress(OSError):
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                if int(fields[1]) == pid:
                    found.append(int(entry.name))
    return found


def writer_of(simulator: SimulatorProcess) -> int:
    assert simulator.process is not None
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        for child in children(simulator.process.pid):
            with contextlib.suppress(OSError):  # multiprocessing's spawned child, not its tracker
                if b"spawn_main" in Path(f"/proc/{child}/cmdline").read_bytes():
                    return child
        time.sleep(0.05)
    raise AssertionError("no bag writer process")


def _collect(check: Any, message_type: Any, topic: str) -> list[Any]:
    messages: list[Any] = []
    check.node.create_subscription(message_type, topic, messages.append, 100)
    return messages


def _spin_until(check: Any, condition: Any, timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        check.executor.spin_once(timeout_sec=0.05)
        if condition():
            return True
    return False


@pytest.fixture
def recording(ros_domain_id: int, tmp_path: Path) -> Iterator[SimulatorProcess]:
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={
        "bag_path": str(tmp_path / "run"), "bag_flush_period": 0.2})  # fmt: skip
    simulator.start()
    yield simulator
    simulator.stop()


def test_a_killed_writer_stops_the_recording_not_the_simulation(
    recording: SimulatorProcess, ros_context: Any, tmp_path: Path
) -> None:
    recording.wait_for_odom(ros_context)
    with probe(ros_context, "fault_check") as check:
        odoms = _collect(check, Odometry, "/odom")
        reports = _collect(check, DiagnosticArray, "/diagnostics")
        # 2 s: several batches of 64 ticks handed over, and flushed every 0.2 s.
        assert _spin_until(check, lambda: len(odoms) > 200)
        os.kill(writer_of(recording), signal.SIGKILL)
        killed = stamp_seconds(odoms[-1])
        assert _spin_until(check, lambda: stamp_seconds(odoms[-1]) > killed + 2.0)
        errors = [status.message for report in reports for status in report.status
                  if status.level == b"\x02"]  # fmt: skip
        assert errors and "recording stopped (the simulation goes on)" in errors[-1]
        assert "bag writer process stopped" in errors[-1]
    assert recording.stop() == EXIT_BAG_INCOMPLETE  # the run ends saying its bag is incomplete
    output = recording.output()
    assert "recording stopped, the simulation goes on" in output
    assert "[ERROR]" in output and f"skidsteer_sim_recover_bag {tmp_path / 'run'}" in output
    assert "bag closed" not in output  # no INFO line counting messages that were lost
    # The MCAP has no summary and no metadata.yaml: recovered, it reads again.
    recovered = tmp_path / "recovered"
    assert recover_main([str(tmp_path / "run"), str(recovered)]) == 0
    run = read_run(recovered)
    assert len(run.series["time"]) > 20


def test_a_stopped_writer_never_stalls_the_ticks_and_shutdown_is_bounded(
    recording: SimulatorProcess, ros_context: Any
) -> None:
    recording.wait_for_odom(ros_context)
    writer = writer_of(recording)
    with probe(ros_context, "stall_check") as check:
        odoms = _collect(check, Odometry, "/odom")
        assert _spin_until(check, lambda: len(odoms) > 10)
        os.kill(writer, signal.SIGSTOP)
        try:
            stopped = stamp_seconds(odoms[-1])
            assert _spin_until(check, lambda: stamp_seconds(odoms[-1]) > stopped + 4.0, 8.0)
            during = [odom for odom in odoms if stamp_seconds(odom) > stopped]
            assert len(during) > 0.9 * 400  # 100 Hz on: no tick waited for the writer
            assert recording.process is not None
            recording.process.send_signal(signal.SIGTERM)
            started = time.monotonic()
            code = recording.process.wait(timeout=15)
            assert time.monotonic() - started < 8.0  # close() gives the writer 5 s
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.kill(writer, signal.SIGCONT)
    assert code == EXIT_BAG_INCOMPLETE
    assert "did not finish within 5 s and was killed" in recording.output()


ENTRIES = 64 * 200  # messages of 4 kB: far more than a queue of two batches and the pipe


def _stopped_writer(tmp_path: Path, full_queue_wait: float) -> tuple[BagWriterProcess, int]:
    """A writer process with a queue of two batches, stopped (SIGSTOP); and its pid."""
    spec = BagSpec(tmp_path / "bag", {"/odom": "nav_msgs/msg/Odometry"})
    writer = BagWriterProcess(spec, queue_batches=2, full_queue_wait=full_queue_wait)
    pid = writer._process.pid
    assert pid is not None
    os.kill(pid, signal.SIGSTOP)
    return writer, pid


def _write_entries(writer: BagWriterProcess) -> float:
    """Write :data:`ENTRIES` messages; the wall time it took, s."""
    started, payload = time.monotonic(), bytes(4096)
    for index in range(ENTRIES):
        writer.write("/odom", index, payload)
    return time.monotonic() - started


def test_a_full_queue_drops_batches_and_write_never_blocks(tmp_path: Path) -> None:
    writer, pid = _stopped_writer(tmp_path, full_queue_wait=0.0)
    try:
        assert _write_entries(writer) < 2.0
        assert writer.dropped > 0
    finally:
        os.kill(pid, signal.SIGCONT)
    writer.close()
    assert writer.failure is None


def test_with_a_wait_a_full_queue_holds_the_caller_back_and_drops_nothing(
    tmp_path: Path,
) -> None:
    """Fast mode's setting: a writer stopped for a while slows the run down, loses nothing."""
    writer, pid = _stopped_writer(tmp_path, full_queue_wait=30.0)
    resume = threading.Timer(1.0, os.kill, args=(pid, signal.SIGCONT))
    resume.start()
    try:
        assert _write_entries(writer) >= 0.9  # held back until the writer went on
    finally:
        resume.join()
    info = writer.close()
    assert writer.dropped == 0
    assert writer.failure is None
    assert info.counts["/odom"] == ENTRIES


def test_a_wait_that_times_out_drops_without_waiting_again(tmp_path: Path) -> None:
    writer, pid = _stopped_writer(tmp_path, full_queue_wait=0.5)
    try:
        assert 0.5 <= _write_entries(writer) < 3.0  # one wait in vain, not one per batch
        assert writer.dropped > 0
    finally:
        os.kill(pid, signal.SIGCONT)
    writer.close()
    assert writer.failure is None


@pytest.fixture
def tiny_disk(tmp_path: Path) -> Iterator[Path]:
    """A 1 MB tmpfs (root and mount(2) needed; otherwise the test is skipped, saying why)."""
    mount = tmp_path / "tiny"
    mount.mkdir()
    result = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mount)],
                            capture_output=True, text=True, check=False)  # fmt: skip
    if result.returncode != 0:
        pytest.skip(f"cannot mount a 1 MB tmpfs here ({result.stderr.strip()})")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_full_disk_stops_the_recording_and_keeps_what_was_flushed(
    tiny_disk: Path, ros_domain_id: int, tmp_path: Path, storage: str
) -> None:
    bag = tiny_disk / "run"
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={
        "bag_path": str(bag), "bag_storage": storage, "bag_flush_period": 0.5,
        "fast_mode": True, "scenario_file": str(SCENARIOS / "straight.yaml"),
        "shutdown_after_scenario": True})  # fmt: skip
    simulator.start()
    assert simulator.process is not None
    code = simulator.process.wait(timeout=120)
    output = simulator.output()
    assert code == EXIT_BAG_INCOMPLETE, output  # the scenario ran to its end, the bag did not
    assert "simulated 5.00 s" in output or "real-time factor" in output, output
    # Said when it happens, or, when the disk fills in the last batches, when the bag closes.
    assert "recording stopped" in output or "is incomplete" in output, output
    # MCAP: ENOSPC from the file; sqlite3 says it in its own words.
    assert "No space left on device" in output or "database or disk is full" in output, output
    recovered = tmp_path / "recovered"
    assert recover_main([str(bag), str(recovered)]) == 0, output
    run = read_run(recovered)
    assert len(run.series["time"]) > 50
    assert run.message_count > len(TICK_TOPICS) * len(run.series["time"]) * 0.9
