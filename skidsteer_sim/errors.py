"""The project's exception type for bad input: a user's value, file or path.

Every refusal that a user can cause derives from :class:`InputError`; its message names the
parameter, file or path, the value, and what is allowed.  The executables print it as one
line and exit with code 2.  Standard library only.
"""


class InputError(Exception):
    """A value, file or path given by the user that cannot be used (exit code 2)."""
