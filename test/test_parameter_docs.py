"""The params file and the README table are generated from the parameter tables, and current."""

from __future__ import annotations

from pathlib import Path

import yaml

from skidsteer_sim.cli.parameter_docs import all_parameters, markdown_table, params_file, with_table

REPOSITORY = Path(__file__).resolve().parent.parent


def test_params_file_is_current() -> None:
    assert (REPOSITORY / "config/skidsteer_sim.yaml").read_text() == params_file(), (
        "config/skidsteer_sim.yaml is stale: run `make docs`"
    )


def test_params_file_holds_every_default_in_ros_form() -> None:
    loaded = yaml.safe_load(params_file())["/**"]["ros__parameters"]
    for item in all_parameters():
        value = loaded[item.name]
        expected = list(item.default) if isinstance(item.default, tuple) else item.default
        assert value == expected and type(value) is type(expected), item.name


def test_readme_table_is_current() -> None:
    readme = (REPOSITORY / "README.md").read_text()
    assert with_table(readme) == readme, "README.md's parameter table is stale: run `make docs`"
    for item in all_parameters():
        assert f"| `{item.name}` |" in markdown_table()
