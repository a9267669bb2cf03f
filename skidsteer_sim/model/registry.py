"""Named variants: the classes a parameter's value chooses (``tyre_force_law``, ``model``)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, ClassVar, Generic, TypeVar

Variant = TypeVar("Variant")


class Registry(Generic[Variant]):
    """Name -> class of one kind of variant; a subclass registers itself when it is defined.

    Every registry is also listed by its kind, so that a parameter table can name the kind
    before any variant of it exists (:class:`Variants`).
    """

    _kinds: ClassVar[dict[str, Registry[Any]]] = {}

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._classes: dict[str, type[Variant]] = {}
        Registry._kinds[kind] = self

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

    def summaries(self) -> dict[str, str]:
        """Name -> the line each registered class says about itself (its ``summary``)."""
        return {name: getattr(variant, "summary", "") for name, variant in self._classes.items()}


@dataclass(frozen=True)
class Variants:
    """The registered variants of ``kind``, looked up when asked: a parameter's choices.

    The parameter table is defined before the variants (they are built from it), so it
    holds this handle rather than a list typed by hand.
    """

    kind: str

    def names(self) -> tuple[str, ...]:
        """The registered names, in registration order."""
        return Registry._kinds[self.kind].names()

    def summaries(self) -> dict[str, str]:
        """Name -> what the variant is, in a line."""
        return Registry._kinds[self.kind].summaries()


class Registered:
    """Base of a kind of variant: ``class Law(Base, name="x")`` registers Law as "x".

    The kind's base class sets ``registry``; a subclass without ``name`` (an intermediate
    base) is not registered, but can still be built and passed in directly.
    """

    registry: ClassVar[Registry[Any]]
    name: ClassVar[str]
    summary: ClassVar[str] = ""  # what it is, in a line: the parameter's description lists it

    def __init_subclass__(cls, *, name: str | None = None, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if name is not None:
            cls.name = name
            cls.registry.add(name, cls)
