"""The README renders as meant (CommonMark), and its demo table is what the demo prints."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from markdown_it import MarkdownIt

from skidsteer_sim.cli import demo

README = Path(__file__).resolve().parent.parent / "README.md"
BARE_FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})\s*$")


def _fences() -> list[tuple[int, int, str]]:
    """Each fenced block's first and last line (0-based) and its content, as CommonMark reads it."""
    tokens = MarkdownIt("commonmark").parse(README.read_text())
    return [
        (token.map[0], token.map[1] - 1, token.content)
        for token in tokens
        if token.type == "fence" and token.map is not None
    ]


def test_every_fence_opens_or_closes_a_block_and_no_prose_is_read_as_code() -> None:
    """A closing fence cannot carry text: one that does leaves the block open, swallowing prose.

    So every line that starts with a fence is where a block CommonMark parses starts or ends,
    and every block ends at a bare fence (not at the end of the file).
    """
    lines = README.read_text().splitlines()
    blocks = _fences()
    for first, last, _content in blocks:
        assert BARE_FENCE.match(lines[last]), (
            f"README.md:{first + 1}: the block opened here is not closed by a bare fence"
        )
    bounds = {line for first, last, _ in blocks for line in (first, last)}
    for index, line in enumerate(lines):
        if re.match(r"^ {0,3}(```|~~~)", line):
            assert index in bounds, (
                f"README.md:{index + 1}: {line!r} is inside a code block, not a fence"
            )


def _demo_table(text: str) -> list[str]:
    lines = text.splitlines()
    start = next(index for index, line in enumerate(lines) if line.startswith("quantity "))
    end = next(
        (index for index in range(start, len(lines)) if not lines[index].strip()
         or lines[index].startswith("track multiplier:")),
        len(lines),
    )  # fmt: skip
    return [line.rstrip() for line in lines[start:end]]


@pytest.mark.process
def test_the_readme_demo_table_is_what_make_demo_prints(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    ros_domain_id: int,
) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", str(ros_domain_id))
    assert demo.main(["--output", str(tmp_path)]) == 0
    printed = _demo_table(capsys.readouterr().out)
    in_readme = next(
        _demo_table(content) for _first, _last, content in _fences() if "quantity " in content
    )
    assert in_readme == printed, "README.md's demo table is stale: paste what `make demo` prints"
