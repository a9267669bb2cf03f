"""DDS domains for tests: the plugin honours ROS_DOMAIN_ID; otherwise 1-101, never shared."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from skidsteer_sim.testing.process import DOMAIN_IDS, next_domain_id

# Claims per process: 3 x 10 leave room for another suite's 32 held domains on the same
# machine (a second checkout testing at the same time), out of 101.
CLAIMS = 10
HOLD_AND_PRINT = (
    f"CLAIMS = {CLAIMS}\n"
    "import sys, time\n"
    "from skidsteer_sim.testing.process import next_domain_id\n"
    "print(' '.join(str(next_domain_id()) for _ in range(CLAIMS)), flush=True)\n"
    "sys.stdin.read()\n"  # hold the claims until the test closes stdin
)


def test_domains_are_in_the_safe_range_distinct_and_avoid_ros_domain_id(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "57")
    domains = [next_domain_id() for _ in range(30)]
    assert all(domain in DOMAIN_IDS for domain in domains)
    assert len(set(domains)) == 30 and 57 not in domains and 0 not in domains


@pytest.mark.process
def test_parallel_processes_never_share_a_domain() -> None:
    command = [sys.executable, "-c", HOLD_AND_PRINT]
    processes = [
        subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        for _ in range(3)
    ]
    try:
        claimed = [set(map(int, process.stdout.readline().split())) for process in processes
                   if process.stdout is not None]  # fmt: skip
    finally:
        for process in processes:
            process.communicate("", timeout=30)
    assert [len(domains) for domains in claimed] == [CLAIMS] * 3
    assert len(claimed[0] | claimed[1] | claimed[2]) == 3 * CLAIMS


EXAMPLE = """
def test_domain(ros_domain_id):
    print("DOMAIN", ros_domain_id)
"""


@pytest.mark.parametrize("configured", ["42", None])
def test_plugin_fixture_honours_ros_domain_id_when_set(
    pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch, configured: str | None
) -> None:
    if configured is None:
        monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    else:
        monkeypatch.setenv("ROS_DOMAIN_ID", configured)
    pytester.makepyfile(EXAMPLE)
    result = pytester.runpytest_subprocess("-s", "-p", "no:cacheprovider")
    result.assert_outcomes(passed=1)
    (domain,) = [int(line.split("DOMAIN ")[1].split()[0]) for line in result.outlines
                 if "DOMAIN " in line]  # fmt: skip
    assert domain == 42 if configured else domain in DOMAIN_IDS
    assert os.environ.get("ROS_DOMAIN_ID") == configured
