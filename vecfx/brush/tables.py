"""Validators for structured scene inputs: lists of tables (strokes, polygons, lines).

Effects declare such inputs with `effects.base.table(default, doc, validator)`; the
validator built here checks every item against a small field schema and raises
ValueError naming the item and field (`strokes[2].width: must be a number > 0, got -1`),
which the scene reports with the layer's key path. Items come back as frozen records
(`Item`, attribute access, hashable values) in the given order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..display import Color, ColorError
from .profiles import check_profile


@dataclass(frozen=True)
class Field:
    """One key of an item: kind is number, integer, flag, choice, color, colors, points,
    vector, numbers or profile."""

    kind: str
    doc: str = ""
    required: bool = False
    default: Any = None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    min_items: int = 1
    dimension: int = 2


class Item:
    """A validated table: fields as attributes (absent optional fields are None)."""

    __slots__ = ("_values",)

    def __init__(self, values: dict):
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, name):
        if name.startswith("__") or name == "_values":
            raise AttributeError(name)
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __reduce__(self):
        return (Item, (self._values,))

    def __setattr__(self, name, value):
        raise AttributeError("items are read-only")

    def get(self, name, default=None):
        value = self._values.get(name)
        return default if value is None else value

    def as_dict(self) -> dict:
        return dict(self._values)

    def __eq__(self, other):
        return isinstance(other, Item) and self._values == other._values

    def __hash__(self):
        return hash(tuple(sorted((k, repr(v)) for k, v in self._values.items())))

    def __repr__(self):
        return f"Item({self._values!r})"


def _is_number(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating)) \
        and math.isfinite(float(value))


def _bounds(spec: Field) -> str:
    parts = []
    if spec.low is not None:
        parts.append(f"{'>' if spec.low_open else '>='} {spec.low:g}")
    if spec.high is not None:
        parts.append(f"<= {spec.high:g}")
    return " and ".join(parts)


def _number(spec: Field, where: str, value, integer: bool = False):
    what = "an integer" if integer else "a number"
    bounds = _bounds(spec)
    allowed = f"{what}{' ' + bounds if bounds else ''}"
    if not _is_number(value) or (integer and float(value) != int(value)):
        raise ValueError(f"{where}: must be {allowed}, got {value!r}")
    number = int(value) if integer else float(value)
    if (spec.low is not None and (number <= spec.low if spec.low_open else number < spec.low)) or \
            (spec.high is not None and number > spec.high):
        raise ValueError(f"{where}: must be {allowed}, got {value!r}")
    return number


def _point(where: str, value, dimension: int) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != dimension:
        raise ValueError(f"{where}: must be a point [{', '.join('xyz'[:dimension])}], got {value!r}")
    for index, coordinate in enumerate(value):
        if not _is_number(coordinate):
            raise ValueError(f"{where}[{index}]: must be a finite number, got {coordinate!r}")
    return tuple(float(c) for c in value)


def _color(where: str, value) -> Color:
    try:
        return Color.parse(value)
    except ColorError as error:
        raise ValueError(f"{where}: {error}") from None


def check_field(spec: Field, where: str, value):
    """The normalised value of one field, or ValueError starting with `where`."""
    kind = spec.kind
    if kind == "number":
        return _number(spec, where, value)
    if kind == "integer":
        return _number(spec, where, value, integer=True)
    if kind == "flag":
        if not isinstance(value, bool):
            raise ValueError(f"{where}: must be true or false, got {value!r}")
        return value
    if kind == "choice":
        if value not in spec.choices:
            raise ValueError(f"{where}: must be one of {', '.join(map(repr, spec.choices))}, got {value!r}")
        return value
    if kind == "color":
        return _color(where, value)
    if kind == "colors":
        values = value if isinstance(value, (list, tuple)) else [value]
        if not values:
            raise ValueError(f"{where}: must be a colour or a non-empty list of colours")
        return tuple(_color(f"{where}[{i}]" if isinstance(value, (list, tuple)) else where, v)
                     for i, v in enumerate(values))
    if kind in ("points", "vector"):
        if kind == "vector":
            return _point(where, value, spec.dimension)
        if not isinstance(value, (list, tuple, np.ndarray)) or len(value) < spec.min_items:
            raise ValueError(f"{where}: must be a list of at least {spec.min_items} [x, y] points, got {value!r}")
        return tuple(_point(f"{where}[{i}]", p, spec.dimension) for i, p in enumerate(value))
    if kind == "numbers":
        if not isinstance(value, (list, tuple, np.ndarray)) or len(value) < spec.min_items:
            raise ValueError(f"{where}: must be a list of at least {spec.min_items} numbers, got {value!r}")
        return tuple(_number(spec, f"{where}[{i}]", v) for i, v in enumerate(value))
    if kind == "profile":
        try:
            return check_profile(value)
        except ValueError as error:
            message = str(error)
            joiner = "" if message.startswith("[") else ": "
            raise ValueError(f"{where}{joiner}{message}") from None
    raise AssertionError(f"unknown field kind {kind}")


def item_list(label: str, fields: dict[str, Field], check: Callable[[Item, str], None] | None = None,
              min_items: int = 1) -> Callable[[Any], tuple[Item, ...]]:
    """A `table` validator for a list of tables with the given fields. `check(item, where)`
    may add cross-field rules (raise ValueError naming `where`)."""

    def validate(value) -> tuple[Item, ...]:
        if isinstance(value, tuple) and all(isinstance(v, Item) for v in value):
            return value
        if not isinstance(value, (list, tuple)) or len(value) < min_items:
            raise ValueError(f"{label}: must be a list of at least {min_items} tables "
                             f"(keys: {', '.join(fields)}), got {value!r}")
        items = []
        for index, entry in enumerate(value):
            where = f"{label}[{index}]"
            if isinstance(entry, Item):
                entry = entry.as_dict()
            if not isinstance(entry, dict):
                raise ValueError(f"{where}: must be a table with keys {', '.join(fields)}, got {entry!r}")
            unknown = sorted(set(entry) - set(fields))
            if unknown:
                raise ValueError(f"{where}.{unknown[0]}: unknown key (known: {', '.join(sorted(fields))})")
            values = {}
            for name, spec in fields.items():
                if entry.get(name) is None:
                    if spec.required:
                        detail = f" ({spec.doc})" if spec.doc else ""
                        raise ValueError(f"{where}.{name}: missing{detail}")
                    values[name] = spec.default
                else:
                    values[name] = check_field(spec, f"{where}.{name}", entry[name])
            item = Item(values)
            if check is not None:
                check(item, where)
            items.append(item)
        return tuple(items)

    return validate


def describe(label: str, fields: dict[str, Field]) -> str:
    """One line listing an item's keys, for parameter docs."""
    keys = [f"{name}{'' if spec.required else '?'}" for name, spec in fields.items()]
    return f"list of {label} tables {{{', '.join(keys)}}}"
