"""The project's exception type for bad input: a user's value, file or path.

Every refusal that a user can cause derives from :class:`InputError`; its message names the
parameter, file or path, the value, and what is allowed.  The executables print it as one
line and exit with code 2.  Standard library only.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["InputError", "MissingDependencyError", "import_optional"]


class InputError(Exception):
    """A value, file or path given by the user that cannot be used (exit code 2)."""


class MissingDependencyError(InputError):
    """An optional dependency this feature needs is not installed (exit code 2)."""


def import_optional(module: str, *, extra: str, needed_for: str) -> ModuleType:
    """Import ``module``, or refuse in one line naming the extra that brings it.

    For the features whose dependencies are optional extras of the wheel (figures, bags),
    so that a pip-only user learns what to install instead of reading a traceback.
    """
    try:
        return importlib.import_module(module)
    except ImportError as error:
        raise MissingDependencyError(
            f"{needed_for} needs the Python package '{module}', which is not installed; "
            f"install it with: pip install 'skidsteer_sim[{extra}]'"
        ) from error
