"""Run ``skidsteer_sim_node`` as a user runs it: a process on a domain of its own.

The helpers behind the pytest plugin (:mod:`skidsteer_sim.testing`) and ``make demo``;
no pytest here, so the demo runs from a plain wheel install.  rclpy is imported only by
:meth:`SimulatorProcess.wait_for_odom`.
"""

from __future__ import annotations

import collections
import contextlib
import fcntl
import itertools
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from skidsteer_sim.node_entry_point import EXECUTABLE

__all__ = [
    "DOMAIN_IDS",
    "EXECUTABLE",
    "SimulatorProcess",
    "executable_path",
    "next_domain_id",
    "play_scenario",
    "ros_environment",
    "ros_value",
]

# Jazzy's documentation calls 0-101 safe on every platform; 0 is everyone's default domain
# (where real robots talk), so the tests take 1-101.
DOMAIN_IDS = range(1, 102)
_DOMAIN_COUNTER = itertools.count()
_HELD_DOMAINS: collections.deque[tuple[int, int]] = collections.deque()  # (domain, lock fd)
_HOLD = 32  # domains this process keeps claimed: a reused one has been idle for 32 others
_LOCKS = Path(tempfile.gettempdir()) / "skidsteer_sim_domains"


def next_domain_id() -> int:
    """A domain id in 1-101 that no other process using this function holds right now.

    Each call claims a domain with an advisory lock file (released when the process ends,
    or after 32 further calls), skipping the domain of this process's ROS_DOMAIN_ID, so test
    processes running in parallel never share one; calls in one process rotate through the
    free ones.  If every domain is claimed, the least recently considered one is reused.
    """
    avoid = {domain for domain, _fd in _HELD_DOMAINS}
    with contextlib.suppress(ValueError):
        avoid.add(int(os.environ.get("ROS_DOMAIN_ID", "")))
    _LOCKS.mkdir(parents=True, exist_ok=True)
    start = os.getpid() * 7 + next(_DOMAIN_COUNTER)
    for offset in range(len(DOMAIN_IDS)):
        domain = DOMAIN_IDS[(start + offset) % len(DOMAIN_IDS)]
        if domain in avoid:
            continue
        descriptor = os.open(_LOCKS / f"{domain}.lock", os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(descriptor)
            continue
        _HELD_DOMAINS.append((domain, descriptor))
        if len(_HELD_DOMAINS) > _HOLD:
            os.close(_HELD_DOMAINS.popleft()[1])  # closing releases the lock
        return domain
    return DOMAIN_IDS[start % len(DOMAIN_IDS)]


def ros_environment(domain_id: int) -> dict[str, str]:
    """The environment of this process with DDS confined to localhost and ``domain_id``."""
    environment = dict(os.environ)
    environment["ROS_DOMAIN_ID"] = str(domain_id)
    environment["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return environment


def executable_path() -> str:
    """The installed ``skidsteer_sim_node`` next to this Python, else the one on PATH."""
    beside = Path(sys.executable).with_name(EXECUTABLE)
    if beside.exists():
        return str(beside)
    found = shutil.which(EXECUTABLE)
    if found is None:
        message = f"{EXECUTABLE} is not installed (pip install -e . or colcon build)"
        raise FileNotFoundError(message)
    return found


def ros_value(value: object) -> str:
    """A value as ``-p name:=value`` takes it (YAML syntax)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return "[" + ",".join(ros_value(item) for item in value) + "]"
    return str(value)


def play_scenario(
    scenario: str | os.PathLike[str],
    *,
    bag: str | os.PathLike[str] | None = None,
    domain_id: int | None = None,
    arguments: tuple[str, ...] = (),
    timeout: float = 300.0,
) -> subprocess.CompletedProcess[str]:
    """Run ``skidsteer_sim_node`` on a scenario file in fast mode until its end.

    With ``bag`` the run is recorded there.  Returns the finished process (output captured).
    """
    command = [
        executable_path(), "--ros-args", "-p", f"scenario_file:={scenario}",
        "-p", "fast_mode:=true", "-p", "shutdown_after_scenario:=true",
    ]  # fmt: skip
    if bag is not None:
        command += ["-p", f"bag_path:={bag}"]
    environment = ros_environment(next_domain_id() if domain_id is None else domain_id)
    return subprocess.run(
        [*command, *arguments],
        env=environment,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


class SimulatorProcess:
    """``skidsteer_sim_node`` run as a user runs it, with its own domain and namespace."""

    def __init__(
        self,
        *,
        domain_id: int,
        namespace: str = "",
        parameters: Mapping[str, object] | None = None,
        params_file: str | os.PathLike[str] | None = None,
        extra_arguments: tuple[str, ...] = (),
    ) -> None:
        self.domain_id = domain_id
        self.namespace = namespace.rstrip("/")
        self._arguments = [executable_path(), "--ros-args"]
        if self.namespace:
            self._arguments += ["-r", f"__ns:={self.namespace}"]
        if params_file is not None:
            self._arguments += ["--params-file", str(params_file)]
        for name, value in (parameters or {}).items():
            self._arguments += ["-p", f"{name}:={ros_value(value)}"]
        self._arguments += list(extra_arguments)
        self._log = tempfile.TemporaryFile(mode="w+")  # noqa: SIM115 (lives as long as self)
        self.process: subprocess.Popen[str] | None = None
        self.started_at = 0.0

    def topic(self, name: str) -> str:
        """The absolute name of one of the simulator's topics, e.g. ``odom``."""
        return f"{self.namespace}/{name}" if self.namespace else f"/{name}"

    def start(self) -> SimulatorProcess:
        """Start the process (does not wait; see :meth:`wait_for_odom`)."""
        self.started_at = time.monotonic()
        self.process = subprocess.Popen(
            self._arguments,
            env=ros_environment(self.domain_id),
            stdout=self._log,
            stderr=subprocess.STDOUT,
            text=True,
        )
        return self

    def output(self) -> str:
        """Everything the process printed so far."""
        self._log.flush()
        self._log.seek(0)
        return self._log.read()

    def wait_for_odom(self, context: Any, timeout: float = 20.0) -> Any:
        """Block until the first odom message arrives (returned); raise if the node died."""
        from nav_msgs.msg import Odometry
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.task import Future

        node = Node("skidsteer_sim_waiter", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        first: Future = Future()
        node.create_subscription(
            Odometry,
            self.topic("odom"),
            lambda message: first.done() or first.set_result(message),
            10,
        )
        deadline = time.monotonic() + timeout
        try:
            while not first.done() and time.monotonic() < deadline:
                executor.spin_until_future_complete(first, timeout_sec=0.2)
                if self.process is not None and self.process.poll() is not None:
                    break
        finally:
            executor.shutdown()
            node.destroy_node()
        if not first.done():
            state = "exited" if self.process and self.process.poll() is not None else "is silent"
            message = f"{EXECUTABLE} {state} without publishing odom:\n{self.output()}"
            raise RuntimeError(message)
        return first.result()

    def stop(self, timeout: float = 10.0) -> int:
        """SIGINT, as Ctrl-C; returns the exit code (SIGKILL after ``timeout``)."""
        if self.process is None:
            return 0
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode
