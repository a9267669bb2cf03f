"""``make demo``: the paper's left turn, recorded in fast mode and analysed.

Runs ``skidsteer_sim_node`` as a user would — the defaults' params file, the scenario
``config/scenarios/paper_left_turn.yaml`` (60/120 rpm from rest, 20 s), ``fast_mode`` and a
bag — then ``skidsteer_sim_analyze`` on the bag, and prints where the bag, the figures and
the table are.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

from skidsteer_sim.cli import analyze
from skidsteer_sim.errors import InputError
from skidsteer_sim.testing.process import executable_path, next_domain_id, ros_environment


def config_path(relative: str) -> Path:
    """A file of config/: the source tree's, else the installed one.

    Installed means ``<prefix>/share/skidsteer_sim/config`` of this Python (where a wheel's
    data files land), else the ament index (a colcon install space that is sourced).
    """
    candidates = [
        Path(__file__).resolve().parents[2] / "config" / relative,
        Path(sys.prefix) / "share" / "skidsteer_sim" / "config" / relative,
    ]
    for candidate in candidates:
        if candidate.exists():
            return candidate
    try:
        from ament_index_python.packages import get_package_share_directory

        installed = Path(get_package_share_directory("skidsteer_sim")) / "config" / relative
    except (ImportError, LookupError, OSError, ValueError):  # no ament index, or not in it
        pass
    else:
        if installed.exists():
            return installed
        candidates.append(installed)
    looked = ", ".join(str(candidate) for candidate in candidates)
    raise InputError(f"config/{relative} not found (looked in: {looked})")


def main(argv: list[str] | None = None) -> int:
    """Record the scenario, analyse it, print the table and the paths."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper_left_turn", help="a file of config/scenarios/")
    parser.add_argument("--output", type=Path, default=Path("out/demo"))
    arguments = parser.parse_args(argv)
    run_name = f"{arguments.scenario}-{time.strftime('%Y%m%d-%H%M%S')}"
    bag = arguments.output / run_name
    arguments.output.mkdir(parents=True, exist_ok=True)
    domain_id = int(os.environ.get("ROS_DOMAIN_ID") or next_domain_id())
    try:
        command = [
            executable_path(), "--ros-args",
            "--params-file", str(config_path("skidsteer_sim.yaml")),
            "-p", f"scenario_file:={config_path(f'scenarios/{arguments.scenario}.yaml')}",
            "-p", "fast_mode:=true", "-p", "shutdown_after_scenario:=true",
            "-p", f"bag_path:={bag}",
        ]  # fmt: skip
    except (InputError, FileNotFoundError) as error:
        print(f"skidsteer_sim demo: {error}", file=sys.stderr)
        return 2
    print(f"$ {' '.join(command)}")
    started = time.monotonic()
    result = subprocess.run(command, env=ros_environment(domain_id), check=False)
    if result.returncode != 0:
        print(f"skidsteer_sim_node failed (exit code {result.returncode})")
        return result.returncode
    print(f"recorded in {time.monotonic() - started:.1f} s wall time\n")
    figures = arguments.output / f"{run_name}_analysis"
    status = analyze.main([str(bag), "--output", str(figures)])
    if status == 0:
        print(f"\nbag:     {bag}\nfigures: {figures / 'run.png'}\ntable:   {figures / 'run.csv'}")
    return status


if __name__ == "__main__":
    raise SystemExit(main())
