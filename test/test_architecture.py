"""The walls between the parts: what each subpackage may import (statements and at run time)."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

import skidsteer_sim

PACKAGE = Path(skidsteer_sim.__file__).parent
PARTS = ("model", "calibration", "runtime", "ros", "bag", "cli", "messages", "testing")
THIRD_PARTY_GUIS_AND_ROS = ("rclpy", "rosbags", "matplotlib")
# What each part must never import: third-party packages and other parts of skidsteer_sim.
FORBIDDEN: dict[str, tuple[str, ...]] = {
    "model": (*THIRD_PARTY_GUIS_AND_ROS, "yaml", "skidsteer_sim.runtime", "skidsteer_sim.ros",
              "skidsteer_sim.bag", "skidsteer_sim.cli", "skidsteer_sim.testing"),
    "calibration": (*THIRD_PARTY_GUIS_AND_ROS, "yaml", "skidsteer_sim.runtime",
                    "skidsteer_sim.ros", "skidsteer_sim.bag", "skidsteer_sim.cli",
                    "skidsteer_sim.testing"),
    "runtime": (*THIRD_PARTY_GUIS_AND_ROS, "skidsteer_sim.ros", "skidsteer_sim.bag",
                "skidsteer_sim.cli", "skidsteer_sim.testing"),
    "bag": ("rclpy", "matplotlib", "skidsteer_sim.ros", "skidsteer_sim.cli",
            "skidsteer_sim.testing"),
    "ros": ("matplotlib", "skidsteer_sim.cli", "skidsteer_sim.testing"),
    # the tools run from a plain wheel install: the process helpers, never the plugin
    "cli": ("pytest", "skidsteer_sim.testing.plugin"),
    "messages": (*THIRD_PARTY_GUIS_AND_ROS, "skidsteer_sim.ros", "skidsteer_sim.bag",
                 "skidsteer_sim.cli", "skidsteer_sim.testing"),
    "testing": ("matplotlib", "skidsteer_sim.cli"),
}  # fmt: skip


def imported_names(path: Path) -> set[str]:
    """Every module an ``import`` statement in ``path`` names (top level or in a function)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def is_under(name: str, forbidden: str) -> bool:
    return name == forbidden or name.startswith(forbidden + ".")


@pytest.mark.parametrize("part", sorted(FORBIDDEN))
def test_import_statements_respect_the_walls(part: str) -> None:
    offending = [
        f"{path.relative_to(PACKAGE)} imports {name}"
        for path in sorted((PACKAGE / part).rglob("*.py"))
        for name in imported_names(path)
        for forbidden in FORBIDDEN[part]
        if is_under(name, forbidden)
    ]
    assert not offending, offending


def loaded_modules(modules: list[str]) -> set[str]:
    """sys.modules after importing ``modules`` in a fresh interpreter."""
    code = (
        "import importlib, json, sys\n"
        f"for name in {modules!r}: importlib.import_module(name)\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    output = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    ).stdout
    return set(json.loads(output))


def modules_of(part: str) -> list[str]:
    return sorted(
        "skidsteer_sim." + ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
        for path in (PACKAGE / part).rglob("*.py")
        if path.name != "__init__.py"
    )


@pytest.mark.parametrize("part", ["model", "calibration", "runtime", "bag"])
@pytest.mark.process
def test_importing_a_part_loads_nothing_beyond_its_wall(part: str) -> None:
    # numba reads its own settings with yaml where yaml is installed: not the part's import.
    loaded = loaded_modules(modules_of(part)) - loaded_modules(["numba"])
    offending = sorted(
        name for name in loaded for forbidden in FORBIDDEN[part] if is_under(name, forbidden)
    )
    assert not offending, offending


@pytest.mark.process
def test_the_node_loads_rosbags_only_to_record_and_no_solver_at_start() -> None:
    loaded = loaded_modules(["skidsteer_sim.ros"])
    assert "rclpy" in loaded
    assert not [name for name in loaded if is_under(name, "rosbags")]
    # scipy.optimize (the steady-state solver) takes longer to import than the node to start.
    assert "scipy.optimize" not in loaded


@pytest.mark.parametrize("part", PARTS)
def test_each_part_names_its_public_surface(part: str) -> None:
    init = PACKAGE / part / "__init__.py"
    tree = ast.parse(init.read_text())
    assert ast.get_docstring(tree), f"{part}/__init__.py has no docstring"
    exported = [
        node
        for node in tree.body
        if isinstance(node, ast.Assign)
        and any(isinstance(target, ast.Name) and target.id == "__all__" for target in node.targets)
    ]
    assert exported, f"{part}/__init__.py has no __all__"


def test_the_package_ships_its_type_marker() -> None:
    assert (PACKAGE / "py.typed").exists()
    setup = (PACKAGE.parent / "setup.py").read_text()
    assert '"py.typed"' in setup


def test_no_file_points_outside_the_repository() -> None:
    repository = PACKAGE.parent
    sources = [
        *PACKAGE.rglob("*.py"),
        *(repository / "docs").glob("*.md"),
        repository / "README.md",
    ]
    mentions = [str(path) for path in sources if "DESIGN.md" in path.read_text()]
    assert not mentions, mentions


@pytest.mark.process
def test_readme_model_example_runs_without_ros() -> None:
    """The README's example of the model alone, in a fresh interpreter that has no rclpy."""
    readme = (PACKAGE.parent / "README.md").read_text()
    example = readme.split("need no ROS at all:", 1)[1].split("```python", 1)[1].split("```")[0]
    guard = "import sys\nsys.modules['rclpy'] = None  # importing rclpy now fails\n"
    result = subprocess.run(
        [sys.executable, "-c", guard + example],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    slip, yaw_rate = (float(value) for value in result.stdout.split())
    assert slip < 0.0 < yaw_rate  # a left turn: the inner (left) side brakes


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _package_imports(path: Path, name: str, modules: set[str]) -> set[str]:
    """The package's modules that ``path`` imports (statements anywhere, type-only included).

    ``from package import name`` counts as importing the submodule if there is one; a
    module's import of its own package's ``__init__`` (its re-exports) does not count.
    """
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            candidates = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            candidates = [node.module, *(f"{node.module}.{alias.name}" for alias in node.names)]
        else:
            continue
        found.update(candidate for candidate in candidates if candidate in modules)
    return {target for target in found if target != name and not name.startswith(target + ".")}


def test_no_module_of_the_package_imports_itself_through_others() -> None:
    paths = {_module_name(path): path for path in PACKAGE.rglob("*.py")}
    graph = {name: _package_imports(path, name, set(paths)) for name, path in paths.items()}
    circles = []
    for start in sorted(graph):
        stack, seen = [(start, [start])], set()
        while stack:
            name, trail = stack.pop()
            for target in sorted(graph[name]):
                if target == start:
                    circles.append(" -> ".join([*trail, start]))
                elif target not in seen:
                    seen.add(target)
                    stack.append((target, [*trail, target]))
    assert not circles, circles
