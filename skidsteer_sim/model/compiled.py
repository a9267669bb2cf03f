"""One source of the equations that numba compiles, or that runs as plain Python.

:func:`compiled` is numba's ``njit`` with its on-disk cache, so that every process after the
first loads machine code instead of compiling it; under ``NUMBA_DISABLE_JIT=1`` (numba's own
switch) the same functions run as plain Python, which is how the tests compare the two paths.

The cache lives in a folder named after a digest of this folder's sources
(:func:`cache_folder`): numba checks only a function's own file before it loads machine code,
so a change to a function it calls (the friction curve, under the integrator) would otherwise
run stale code.

A variant (a tyre law, a vehicle body, a powertrain) is a NamedTuple of its numbers whose
class carries its equations as compiled static methods.  :func:`variant_method` makes the
function that calls the method of whichever variant it is given: compiled code resolves it
once, by the variant's type, when it is compiled (as a Python method call is resolved by the
instance's class), plain Python at the call.  So a new variant is one class, and the code that
uses variants never names them.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numba
from numba.core import caching
from numba.extending import overload

Function = TypeVar("Function", bound=Callable[..., Any])
JIT_OPTIONS: Any = {"cache": True, "nogil": True, "error_model": "numpy"}


def cache_folder() -> Path:
    """Where the compiled functions are cached: one folder per version of the model's sources.

    Under ``NUMBA_CACHE_DIR`` if set, else the user's cache folder (``XDG_CACHE_HOME`` or
    ~/.cache), in ``skidsteer_sim/model-<digest>``.
    """
    sources = sorted(Path(__file__).parent.glob("*.py"))
    digest = hashlib.sha256(b"".join(path.read_bytes() for path in sources)).hexdigest()[:16]
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "skidsteer_sim")
    return Path(base) / f"model-{digest}"


numba.config.CACHE_DIR = str(cache_folder())  # type: ignore[attr-defined]  # before any compile


def _tolerant(load_index: Callable[[Any], dict[Any, Any]]) -> Callable[[Any], dict[Any, Any]]:
    """Numba's cache index loader, reading an index it cannot unpickle as an empty one.

    An index lists every signature a function was compiled for, in any process; one with a
    variant defined outside this package (a test's, a user's tyre law) names a type that
    another process cannot import.  numba would fail there; the function is compiled again
    instead, and its index written anew.
    """

    def load(self: Any) -> dict[Any, Any]:
        try:
            return load_index(self)
        except (ImportError, AttributeError, pickle.UnpicklingError, EOFError):
            return {}

    return load


if hasattr(caching, "IndexDataCacheFile"):  # numba's own class; its loader is wrapped once
    caching.IndexDataCacheFile._load_index = _tolerant(  # type: ignore[method-assign]
        caching.IndexDataCacheFile._load_index)  # fmt: skip


def compiled(function: Function) -> Function:
    """``function`` compiled to machine code on first use (and cached on disk)."""
    result: Function = numba.njit(**JIT_OPTIONS)(function)
    return result


def variant_method(name: str) -> Callable[..., Any]:
    """``f(variant, *args)`` = ``type(variant).<name>(variant, *args)``, compiled or not."""

    def generic(variant: Any, *args: Any) -> Any:
        return getattr(type(variant), name)(variant, *args)

    @overload(generic, jit_options=JIT_OPTIONS)
    def _typed(variant: Any, *args: Any) -> Callable[..., Any]:
        kernel = getattr(variant.instance_class, name)

        def call(variant: Any, *args: Any) -> Any:
            return kernel(variant, *args)

        return call

    generic.__name__ = generic.__qualname__ = name
    generic.__doc__ = f"The ``{name}`` of ``variant``'s class, applied to it."
    return generic
