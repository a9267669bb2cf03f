#!/usr/bin/env python3
"""constraints.txt, the versions the checks run with: written from a venv, filtered for one.

``lock.py write VENV`` prints VENV's packages at their versions (``pip freeze``), without the
project itself and the interface packages tools/build_interfaces.sh builds (they come from
no index).  ``make lock`` runs it on a fresh, unlocked venv.

``lock.py filter CONSTRAINTS`` prints the lines of every package but those this Python sees
from outside its own prefix (a ROS install's system site packages): tools/bootstrap_venv.sh
installs the rest at the locked versions (again, in a venv made before the lock moved), and
leaves the system's, so that no pinned second copy shadows the one its ROS packages were
built against.

Standard library only: it runs before the project is installed.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEADER = ("# The versions `make test` runs with: tools/bootstrap_venv.sh installs these.",
          "# Written by `make lock` (tools/lock.py) from a fresh venv of the extras test and",
          "# ros, and the interface build, on {python}.")  # fmt: skip


def canonical(name: str) -> str:
    """A distribution's name as pip compares it (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def built_here() -> set[str]:
    """The project and the interface packages its build makes: from no index."""
    path = ROOT / "skidsteer_sim" / "cli" / "build_interfaces.py"  # standard library only
    spec = importlib.util.spec_from_file_location("build_interfaces", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return {canonical(name) for name in ("skidsteer_sim", *module.PACKAGES)}


def package_of(line: str) -> str:
    """The package a constraints line pins ('' for a comment or a blank line)."""
    return "" if line.lstrip().startswith("#") else canonical(line.split("==", 1)[0].strip())


def write(venv: Path) -> int:
    python = venv / "bin" / "python"
    if not python.exists():
        print(f"lock.py: '{venv}' has no bin/python: give a venv", file=sys.stderr)
        return 2
    frozen = subprocess.run([str(python), "-m", "pip", "freeze", "--exclude-editable"],
                            capture_output=True, text=True, check=True).stdout  # fmt: skip
    version = subprocess.run([str(python), "-V"], capture_output=True, text=True,
                             check=True).stdout.strip()  # fmt: skip
    skipped = built_here()
    print("\n".join(HEADER).format(python=version))
    for line in frozen.splitlines():
        name = package_of(line)
        if name and name not in skipped:
            print(line)
    return 0


def lent_packages(prefix: Path) -> set[str]:
    """The packages this Python sees from outside ``prefix`` (a venv's system site packages)."""
    own = prefix.resolve()
    return {canonical(dist.metadata["Name"]) for dist in importlib.metadata.distributions()
            if not Path(str(dist.locate_file(""))).resolve().is_relative_to(own)}  # fmt: skip


def without(lines: list[str], lent: set[str]) -> list[str]:
    """The constraints ``lines`` without those of the ``lent`` packages (comments stay)."""
    return [line for line in lines if package_of(line) not in lent]


def filtered(constraints: Path) -> int:
    if not constraints.is_file():
        print(f"lock.py: '{constraints}' not found (`make lock` writes it)", file=sys.stderr)
        return 2
    lines = constraints.read_text().splitlines()
    print("\n".join(without(lines, lent_packages(Path(sys.prefix)))))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="lock.py", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("write", help="print a venv's lock").add_argument("venv", type=Path)
    filtering = commands.add_parser("filter", help="print the lines but the system's packages")
    filtering.add_argument("constraints", type=Path)
    arguments = parser.parse_args(argv)
    if arguments.command == "write":
        return write(arguments.venv)
    return filtered(arguments.constraints)


if __name__ == "__main__":
    sys.exit(main())
