"""The physics is what it was before the redesign (digests recorded then), compiled or not.

The plain-Python run (numba's ``NUMBA_DISABLE_JIT=1``: the compiled functions' own source) must
give the recorded digests bit for bit; the compiled run must agree with it to 1e-12 (a
compiler may round a library function, such as hypot, differently in the last bit).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from physics_golden import CASES, FIELDS, arrays

HERE = Path(__file__).parent
GOLDEN = json.loads((HERE / "resources" / "physics_golden.json").read_text())


@pytest.fixture(scope="module")
def plain(
    tmp_path_factory: pytest.TempPathFactory,
) -> tuple[dict[str, object], dict[str, np.ndarray]]:
    """The digests and trajectories of the plain-Python run (one process, once)."""
    path = tmp_path_factory.mktemp("golden") / "plain.npz"
    environment = dict(os.environ, NUMBA_DISABLE_JIT="1")
    done = subprocess.run([sys.executable, str(HERE / "physics_golden.py"), "--arrays", str(path)],
                          capture_output=True, text=True, env=environment, timeout=300,
                          check=True)  # fmt: skip
    with np.load(path) as saved:
        return json.loads(done.stdout), {key: saved[key] for key in saved.files}


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_plain_python_physics_is_bit_identical_to_the_recorded_values(
    case: str, plain: tuple[dict[str, object], dict[str, np.ndarray]]
) -> None:
    assert plain[0][case] == GOLDEN[case]


def test_the_compiled_physics_agrees_with_the_plain_python_to_1e_12(
    plain: tuple[dict[str, object], dict[str, np.ndarray]],
) -> None:
    compiled = arrays()
    for key, expected in plain[1].items():
        if key.endswith(".substeps"):
            assert np.array_equal(compiled[key], expected), key  # the same decisions
            continue
        scale = np.maximum(1.0, np.abs(expected))
        assert np.nanmax(np.abs(compiled[key] - expected) / scale) <= 1e-12, key


def test_every_recorded_case_is_checked() -> None:
    assert set(GOLDEN) == set(CASES)
    assert {key.split(".")[0] for key in arrays()} == set(CASES)
    assert all(f"paper.{field}" in arrays() for field in FIELDS)
