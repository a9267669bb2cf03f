"""The physics is bit-identical to what it was before the redesign (digests recorded then)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from physics_golden import CASES, record

GOLDEN = json.loads((Path(__file__).parent / "resources" / "physics_golden.json").read_text())


@pytest.fixture(scope="module")
def recorded() -> dict[str, object]:
    """The digests of today's code (computed once, when a test asks for them)."""
    return record()


@pytest.mark.parametrize("case", sorted(CASES))
def test_simulate_and_steady_state_are_bit_identical_to_the_recorded_values(
    case: str, recorded: dict[str, object]
) -> None:
    assert recorded[case] == GOLDEN[case]


def test_every_recorded_case_is_checked() -> None:
    assert set(GOLDEN) == set(CASES)
