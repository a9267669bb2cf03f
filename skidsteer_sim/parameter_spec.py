"""The parameter-spec engine: a parameter is declared once, with unit, description and range.

A parameter table is a frozen dataclass whose fields are made with :func:`declare`; each
field's :class:`ParameterSpec` drives the validation here, the ROS 2 ParameterDescriptors of
the node, the YAML params file and the README table.  The tables themselves live with the
part that owns them (``skidsteer_sim.model.parameters``, ``skidsteer_sim.runtime.parameters``).
Standard library only.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar

from skidsteer_sim.errors import InputError

ParameterValue = float | int | bool | str | tuple[float, ...] | tuple[str, ...]


class ParameterError(InputError, ValueError):
    """A parameter value outside its declared range (the message names all three)."""


class VariantSource(Protocol):
    """The registered variants of one kind: their names and a line about each."""

    def names(self) -> tuple[str, ...]:
        """The names, in registration order."""
        ...

    def summaries(self) -> dict[str, str]:
        """Name -> what the variant is, in a line."""
        ...


@dataclass(frozen=True, slots=True)
class ParameterSpec:
    """What a parameter is: unit, meaning, allowed values.

    Bounds are inclusive unless ``*_exclusive`` is set; ``choices`` restricts a string;
    ``non_empty`` refuses the empty string; ``length`` fixes the size of an array (every
    element of a number array is then range-checked).  ``allowed_text`` replaces the
    generated words of :meth:`allowed` where they would say nothing (paths, booleans).
    """

    unit: str
    description: str
    minimum: float | None = None
    maximum: float | None = None
    minimum_exclusive: bool = False
    maximum_exclusive: bool = False
    choices: tuple[str, ...] = ()
    variants: VariantSource | None = None  # the choices and their lines, from a registry
    length: int | None = None
    non_empty: bool = False
    allowed_text: str = ""
    read_only: bool = False  # set at start only (ROS refuses run-time changes)
    ros_name: str = ""  # the ROS name where it is not the field's (dotted, as linear.x.*)

    def choice_names(self) -> tuple[str, ...]:
        """The allowed strings: the registered variants' names, or ``choices``."""
        return self.variants.names() if self.variants is not None else self.choices

    def text(self) -> str:
        """The description, with a line per registered variant where there are variants."""
        if self.variants is None:
            return self.description
        lines = "; ".join(f"'{name}' = {line}" for name, line in self.variants.summaries().items())
        return f"{self.description} {lines}."

    def allowed(self) -> str:
        """The allowed values in words, e.g. ``0 < value <= 50``."""
        if choices := self.choice_names():
            return "one of " + ", ".join(repr(choice) for choice in choices)
        if self.allowed_text:
            return self.allowed_text
        parts = []
        if self.minimum is not None:
            parts.append(f"{self.minimum:g} {'<' if self.minimum_exclusive else '<='} ")
        parts.append("value")
        if self.maximum is not None:
            parts.append(f" {'<' if self.maximum_exclusive else '<='} {self.maximum:g}")
        text = "".join(parts)
        if self.length is not None:
            return f"{self.length} numbers, each {text}"
        return text if text != "value" else "any value"

    def in_range(self, number: float) -> bool:
        """Whether one number lies inside the declared bounds (NaN never does)."""
        if math.isnan(number):
            return False
        below = self.minimum is not None and (
            number < self.minimum or (self.minimum_exclusive and number == self.minimum)
        )
        above = self.maximum is not None and (
            number > self.maximum or (self.maximum_exclusive and number == self.maximum)
        )
        return not (below or above)


def declare(default: ParameterValue, spec: ParameterSpec) -> Any:
    """A dataclass field carrying its :class:`ParameterSpec` (the one declaration)."""
    return field(default=default, metadata={"spec": spec})


@dataclass(frozen=True, slots=True)
class DeclaredParameter:
    """A field of a parameter table joined with its spec, for generators and the node."""

    name: str  # as ROS, YAML and the README spell it
    default: ParameterValue
    spec: ParameterSpec
    field_name: str  # the table's attribute (``name`` but for dotted ROS names)

    @property
    def value_type(self) -> type:
        """Python type of the value: float, int, bool, str or tuple (float array)."""
        return type(self.default)

    def coerce(self, value: object) -> ParameterValue:
        """Check ``value`` against type and range; return it in the declared type."""
        kind = self.value_type
        if kind is bool:
            if not isinstance(value, bool):
                raise self._error(value, "a boolean")
            return value
        if kind is str:
            if not isinstance(value, str):
                raise self._error(value, "a string")
            if (choices := self.spec.choice_names()) and value not in choices:
                raise self._error(value, self.spec.allowed())
            if not value and self.spec.non_empty:
                raise self._error(value, self.spec.allowed())
            return value
        if kind is tuple:
            return self._coerce_array(value)
        number = self._coerce_number(value)
        if not self.spec.in_range(float(number)):
            raise self._error(value, self.spec.allowed())
        return number

    def _coerce_number(self, value: object) -> float | int:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self._error(value, f"a number, {self.spec.allowed()}")
        if self.value_type is int:
            if isinstance(value, float) and not value.is_integer():
                raise self._error(value, f"an integer, {self.spec.allowed()}")
            return int(value)
        return float(value)

    @property
    def is_string_array(self) -> bool:
        """A tuple default of strings (ROS STRING_ARRAY) rather than of numbers."""
        return (
            isinstance(self.default, tuple)
            and bool(self.default)
            and isinstance(self.default[0], str)
        )

    def _coerce_array(self, value: object) -> tuple[float, ...] | tuple[str, ...]:
        if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
            raise self._error(value, self.spec.allowed())
        items = list(value)
        if self.is_string_array:
            valid = all(isinstance(item, str) and item for item in items) and len(
                set(items)
            ) == len(items)
            if not valid or (self.spec.length is not None and len(items) != self.spec.length):
                raise self._error(value, self.spec.allowed())
            return tuple(items)
        numbers_only = all(
            isinstance(item, int | float) and not isinstance(item, bool) for item in items
        )
        if not numbers_only or (self.spec.length is not None and len(items) != self.spec.length):
            raise self._error(value, self.spec.allowed())
        numbers = tuple(float(item) for item in items)
        if not all(self.spec.in_range(number) for number in numbers):
            raise self._error(value, self.spec.allowed())
        return numbers

    def _error(self, value: object, allowed: str) -> ParameterError:
        has_unit = self.spec.unit not in ("", "1") and not isinstance(value, str)
        unit = f" {self.spec.unit}" if has_unit else ""
        message = f"parameter '{self.name}' = {value!r}{unit} is invalid: allowed is {allowed}"
        return ParameterError(message)


Table = TypeVar("Table")


def declared_parameters(table: type[Any]) -> tuple[DeclaredParameter, ...]:
    """Every declared parameter of a parameter-table dataclass, in declaration order."""
    return tuple(
        DeclaredParameter(
            item.metadata["spec"].ros_name or item.name, _default(item), item.metadata["spec"],
            item.name,
        )
        for item in dataclasses.fields(table)
    )  # fmt: skip


def spec_of(table: type[Any], name: str) -> ParameterSpec:
    """The spec of the parameter ``name`` of a table (KeyError if it has none)."""
    for declared in declared_parameters(table):
        if declared.name == name:
            return declared.spec
    raise KeyError(f"{table.__name__} has no parameter {name!r}")


def _default(item: dataclasses.Field[Any]) -> ParameterValue:
    if item.default is dataclasses.MISSING:
        raise TypeError(f"parameter '{item.name}' is declared without a default")
    return item.default  # type: ignore[no-any-return]


def validate_fields(instance: object) -> None:
    """Check every field of a parameter table against its spec (called from __post_init__)."""
    for declared in declared_parameters(type(instance)):
        value = getattr(instance, declared.field_name)
        coerced = declared.coerce(value)
        if coerced != value or type(coerced) is not type(value):
            object.__setattr__(instance, declared.field_name, coerced)


def from_mapping(
    table: type[Table], values: Mapping[str, object], *, base: Table | None = None
) -> Table:
    """Build a table from ``values`` (unknown names are an error), on top of ``base``."""
    known = {declared.name: declared.field_name for declared in declared_parameters(table)}
    unknown = sorted(set(values) - set(known))
    if unknown:
        message = (
            f"unknown parameter(s) {', '.join(unknown)}; known are: {', '.join(sorted(known))}"
        )
        raise ParameterError(message)
    start = base if base is not None else table()
    fields = {known[name]: value for name, value in values.items()}
    return dataclasses.replace(start, **fields)  # type: ignore[type-var]
