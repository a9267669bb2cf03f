"""Command-line tools: analysis of a bag, the track table, the demo, the generated docs.

Each module has a ``main(argv) -> int``; bad input is one line on stderr and exit code 2.
matplotlib is imported only where a figure is drawn.
"""

__all__ = ["analyze", "demo", "parameter_docs", "track_table"]
