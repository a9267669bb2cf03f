"""Start-up refusals and stop signals of the installed executable, as real processes.

Every bad start gives exit code 2 and names the file or parameter, never a traceback; SIGHUP
(a closed terminal) ends a run as cleanly as SIGTERM; a Ctrl-C during start is quiet.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

from skidsteer_sim.bag import read_run
from skidsteer_sim.testing.process import SimulatorProcess, executable_path, ros_environment

pytestmark = pytest.mark.ros


def start(domain: int, *arguments: str) -> subprocess.CompletedProcess[str]:
    command = [executable_path(), "--ros-args", *arguments]
    return subprocess.run(command, capture_output=True, text=True, timeout=60,
                          env=ros_environment(domain), check=False)  # fmt: skip


BAD_STARTS = [
    ("missing", None, "cannot read it: No such file or directory"),
    ("malformed", "/**:\n  ros__parameters: [\n", ":3: not valid YAML"),
    ("mixed", "/**:\n  ros__parameters:\n    pose_covariance_diagonal: [1, 0.5, 1, 1, 1, 1]\n",
     ":3: parameter 'pose_covariance_diagonal' mixes integers and floats"),
    ("no_section", "/**:\n  wheel_radius: 0.1\n", "has no ros__parameters mapping"),
]  # fmt: skip


@pytest.mark.parametrize(("name", "text", "expected"), BAD_STARTS, ids=[b[0] for b in BAD_STARTS])
def test_a_bad_params_file_is_refused_in_one_line(
    ros_domain_id: int, tmp_path: Path, name: str, text: str | None, expected: str
) -> None:
    path = tmp_path / f"{name}.yaml"
    if text is not None:
        path.write_text(text)
    result = start(ros_domain_id, "--params-file", str(path))
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1, result.stderr  # one line, no traceback
    assert expected in result.stderr and str(path) in result.stderr


def test_an_unknown_parameter_is_refused_with_the_closest_name(ros_domain_id: int) -> None:
    result = start(ros_domain_id, "-p", "wheel_raduis:=0.5")
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "unknown parameter 'wheel_raduis' — did you mean 'wheel_radius'?" in result.stderr


def test_update_rate_below_its_meaningful_bound_is_refused(ros_domain_id: int) -> None:
    result = start(ros_domain_id, "-p", "update_rate:=1e-9")
    assert result.returncode == 2 and "'update_rate'" in result.stderr
    assert "0.1 <= value <= 10000" in result.stderr


def test_the_lowest_allowed_update_rate_runs(ros_domain_id: int, ros_context: Any) -> None:
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={"update_rate": 0.1})
    simulator.start()
    try:
        first = simulator.wait_for_odom(ros_context)
        assert first.header.stamp.sec > 0
    finally:
        assert simulator.stop() == 0


def test_a_params_file_for_another_node_is_named_in_a_warning(
    ros_domain_id: int, tmp_path: Path
) -> None:
    path = tmp_path / "other.yaml"
    path.write_text("/other_node:\n  ros__parameters:\n    wheel_radius: 0.2\n")
    simulator = SimulatorProcess(domain_id=ros_domain_id, params_file=path)
    simulator.start()
    deadline = time.monotonic() + 20.0
    while "sets no parameter" not in simulator.output() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert simulator.stop() == 0
    assert f"--params-file {path}: sets no parameter of /skidsteer_sim" in simulator.output()
    assert "'/other_node'" in simulator.output()


def test_sighup_closes_the_bag_like_sigterm(
    ros_domain_id: int, ros_context: Any, tmp_path: Path
) -> None:
    bag = tmp_path / "run"
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={"bag_path": str(bag)})
    simulator.start()
    simulator.wait_for_odom(ros_context)
    assert simulator.process is not None
    simulator.process.send_signal(signal.SIGHUP)
    assert simulator.process.wait(timeout=20) == 0
    assert "bag closed" in simulator.output()
    assert (bag / "metadata.yaml").is_file()
    assert len(read_run(bag).series["time"]) > 0


def wait_for_stop_handlers(pid: int, timeout: float = 30.0) -> None:
    """Until process ``pid`` catches SIGTERM and SIGHUP (its SigCgt mask in /proc).

    Python catches SIGINT from its start, our entry point adds SIGTERM and SIGHUP as its first
    act: from then on a Ctrl-C is ours to handle.  Before that the interpreter is starting
    (and the ROS wheels re-exec it), before any line of skidsteer_sim can catch a signal; a
    fixed delay from the spawn may fall either side of it on a loaded machine.
    """
    wanted = (1 << (signal.SIGTERM - 1)) | (1 << (signal.SIGHUP - 1))
    status = Path(f"/proc/{pid}/status")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        caught = next(line.split()[1] for line in status.read_text().splitlines()
                      if line.startswith("SigCgt:"))  # fmt: skip
        if int(caught, 16) & wanted == wanted:
            return
        time.sleep(0.001)
    raise AssertionError(f"process {pid} did not catch SIGTERM and SIGHUP in {timeout} s")


# Right after the handlers are set up, then during the imports of rclpy, numpy and scipy.
@pytest.mark.skipif(not Path("/proc/self/status").is_file(), reason="needs Linux's /proc")
@pytest.mark.parametrize("delay", [0.0, 0.1, 0.3])
def test_ctrl_c_during_start_is_quiet(ros_domain_id: int, delay: float) -> None:
    process = subprocess.Popen([executable_path()], stderr=subprocess.PIPE, text=True,
                               env=ros_environment(ros_domain_id))  # fmt: skip
    wait_for_stop_handlers(process.pid)
    time.sleep(delay)
    process.send_signal(signal.SIGINT)
    _, errors = process.communicate(timeout=30)
    assert process.returncode == 0, errors
    assert "Traceback" not in errors and "KeyboardInterrupt" not in errors


def test_the_process_group_signal_of_a_closed_terminal_is_handled(ros_domain_id: int) -> None:
    process = subprocess.Popen([executable_path()], stderr=subprocess.PIPE, text=True,
                               env=ros_environment(ros_domain_id),
                               start_new_session=True)  # fmt: skip
    wait_for_stop_handlers(process.pid)  # before them a SIGHUP kills the interpreter outright
    time.sleep(1.5)
    os.killpg(process.pid, signal.SIGHUP)
    _, errors = process.communicate(timeout=30)
    assert process.returncode == 0, errors
