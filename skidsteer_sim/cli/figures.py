"""matplotlib for the tools that draw: optional (the ``analysis`` extra), files only."""

from __future__ import annotations

from skidsteer_sim.errors import import_optional

__all__ = ["require_matplotlib"]


def require_matplotlib(needed_for: str) -> None:
    """Matplotlib on the Agg backend (figures to files, no display), else the one-line refusal.

    Call it before drawing, and before the work whose figures it is, so that a missing extra
    is said first; ``import matplotlib.pyplot`` after it.
    """
    import_optional("matplotlib", extra="analysis", needed_for=needed_for).use("Agg")
