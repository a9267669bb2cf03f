"""constraints.txt: the checks run with the versions it pins, and it pins every requirement."""

from __future__ import annotations

import importlib.metadata
import sys
from pathlib import Path
from types import ModuleType

import pytest
from packaging.requirements import Requirement
from tool_module import load_tool

ROOT = Path(__file__).resolve().parent.parent
CONSTRAINTS = ROOT / "constraints.txt"
# pip freeze leaves out the installers a venv is made with; pip itself is upgraded first.
INSTALLERS = {"pip", "setuptools", "wheel"}


@pytest.fixture(scope="module")
def lock() -> ModuleType:
    return load_tool("lock")


def pinned(lock: ModuleType) -> dict[str, str]:
    """Each locked package's version, by its canonical name."""
    pins = {}
    for line in CONSTRAINTS.read_text().splitlines():
        if lock.package_of(line):
            assert line.count("==") == 1, f"constraints.txt: {line!r} is not NAME==VERSION"
            name, version = line.split("==")
            pins[lock.canonical(name)] = version.strip()
    return pins


def test_every_requirement_of_the_package_and_its_extras_is_pinned(lock: ModuleType) -> None:
    pins = pinned(lock)
    declared = importlib.metadata.requires("skidsteer_sim") or []
    requirements = [Requirement(text) for text in declared]
    assert {"numpy", "scipy", "ruff", "mypy", "rosbags"} <= {r.name for r in requirements}
    for requirement in requirements:
        name = lock.canonical(requirement.name)
        if name in INSTALLERS:
            continue
        assert name in pins, f"constraints.txt does not pin {requirement} (run make lock)"
        assert requirement.specifier.contains(pins[name]), (requirement, pins[name])


def test_this_venvs_own_packages_are_at_their_locked_versions(lock: ModuleType) -> None:
    """What the bootstrap installed into the venv itself; a ROS install's packages stay its own."""
    if sys.prefix == sys.base_prefix:
        pytest.skip("not in a venv: the lock is the venv's")
    pins = pinned(lock)
    venv = Path(sys.prefix).resolve()
    checked = []
    for dist in importlib.metadata.distributions():
        name = lock.canonical(dist.metadata["Name"])
        where = Path(str(dist.locate_file(""))).resolve()
        if name in pins and where.is_relative_to(venv):
            assert dist.version == pins[name], (
                f"{name} {dist.version} in {venv}, locked at {pins[name]}: remake the venv"
            )
            checked.append(name)
    assert {"pytest", "ruff", "mypy"} <= set(checked)


def test_filter_leaves_out_only_the_packages_lent_from_outside(lock: ModuleType) -> None:
    lines = ["# a comment", "PyTest==0.0.1", "numpy==1.0", "no_such.package-here==1.0"]
    assert lock.without(lines, {"pytest", "numpy"}) == ["# a comment", "no_such.package-here==1.0"]
    assert lock.without(lines, set()) == lines


def test_the_venvs_own_packages_are_not_lent(lock: ModuleType) -> None:
    """A venv made before the lock moved is brought to it: its own packages stay pinned."""
    if sys.prefix == sys.base_prefix:
        pytest.skip("not in a venv")
    assert "pytest" not in lock.lent_packages(Path(sys.prefix))
    assert "pytest" in lock.lent_packages(Path(sys.prefix) / "elsewhere")


def test_a_missing_constraints_file_is_one_line_and_exit_2(
    lock: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert lock.main(["filter", str(tmp_path / "none.txt")]) == 2
    error = capsys.readouterr().err.strip()
    assert error.count("\n") == 0 and "none.txt" in error and "make lock" in error


def test_write_leaves_out_the_project_and_the_interfaces_built_here(lock: ModuleType) -> None:
    built = lock.built_here()
    assert {"skidsteer-sim", "tf2-msgs", "robot-localization"} == built
    assert not built & set(pinned(lock))
