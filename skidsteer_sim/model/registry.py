"""Named variants: the classes a parameter's value chooses (``tyre_force_law``, ``model``)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, ClassVar, Generic, TypeVar

Variant = TypeVar("Variant")


class Registry(Generic[Variant]):
    """Name -> class of one kind of variant; a subclass registers itself when it is defined."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._classes: dict[str, type[Variant]] = {}

    def add(self, name: str, variant: type[Variant]) -> None:
        """Register ``variant`` as ``name`` (a second class of the same name is an error)."""
        if name in self._classes:
            message = f"{self.kind} {name!r} is registered already ({self._classes[name]})"
            raise ValueError(message)
        self._classes[name] = variant

    def named(self, name: str) -> type[Variant]:
        """The class registered as ``name`` (KeyError names the registered ones)."""
        try:
            return self._classes[name]
        except KeyError:
            known = ", ".join(sorted(self._classes))
            raise KeyError(f"no {self.kind} {name!r}; registered are: {known}") from None

    @contextmanager
    def registered(self, name: str, variant: type[Variant]) -> Iterator[type[Variant]]:
        """``variant`` registered as ``name`` for the block only (a test's own variant)."""
        self.add(name, variant)
        try:
            yield variant
        finally:
            del self._classes[name]

    def names(self) -> tuple[str, ...]:
        """Every registered name, in registration order."""
        return tuple(self._classes)


class Registered:
    """Base of a kind of variant: ``class Law(Base, name="x")`` registers Law as "x".

    The kind's base class sets ``registry``; a subclass without ``name`` (an intermediate
    base) is not registered, but can still be built and passed in directly.
    """

    registry: ClassVar[Registry[Any]]
    name: ClassVar[str]

    def __init_subclass__(cls, *, name: str | None = None, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if name is not None:
            cls.name = name
            cls.registry.add(name, cls)
