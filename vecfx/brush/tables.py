"""Validators for structured scene inputs: lists of tables (strokes, polygons, lines).

Effects declare such inputs with `effects.base.table(default, doc, validator)`; the
validator built here checks every item against a small field schema and raises
ValueError naming the item and field (`strokes[2].width: must be a number > 0, got -1`),
which the scene reports with the layer's key path. Items come back as frozen records
(`Item`, attribute access, hashable values) in the given order.

Validators take the layer's reach (`effects.base.Reach`, whose `bound(units)` gives a
magnitude bound and its words): points of two coordinates and fields in "px" stay within
its pixel bound, three-coordinate points and fields in "units" within its world bound,
so no coordinate of a table can make a frame's geometry overflow. Lists hold at most
MAX_ITEMS entries.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..display import Color, ColorError
from .boil import validate_boil
from .profiles import check_profile

MAX_ITEMS = 10_000   # entries in any list a scene gives: tables, points, numbers (every parameter kind)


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
    units: str = ""               # "px": within the reach's pixels; "units": within its world bound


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


def _number(spec: Field, where: str, value, reach, integer: bool = False):
    what = "an integer" if integer else "a number"
    bounds = _bounds(spec)
    allowed = f"{what}{' ' + bounds if bounds else ''}"
    if not _is_number(value) or (integer and float(value) != int(value)):
        raise ValueError(f"{where}: must be {allowed}, got {value!r}")
    number = int(value) if integer else float(value)
    if (spec.low is not None and (number <= spec.low if spec.low_open else number < spec.low)) or \
            (spec.high is not None and number > spec.high):
        raise ValueError(f"{where}: must be {allowed}, got {value!r}")
    limit = _bound(reach, spec.units)
    if limit is not None and abs(number) > limit[0]:
        raise ValueError(f"{where}: must be {limit[1]}, got {value!r}")
    return number


def _point(where: str, value, dimension: int, reach) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != dimension:
        raise ValueError(f"{where}: must be a point [{', '.join('xyz'[:dimension])}], got {_short(value)}")
    limit = _bound(reach, "px" if dimension == 2 else "units")
    for index, coordinate in enumerate(value):
        if not _is_number(coordinate):
            raise ValueError(f"{where}[{index}]: must be a finite number, got {coordinate!r}")
        if limit is not None and abs(float(coordinate)) > limit[0]:
            raise ValueError(f"{where}[{index}]: must be {limit[1]}, got {coordinate!r}")
    return tuple(float(c) for c in value)


def _bound(reach, units: str) -> tuple[float, str] | None:
    """The reach's (bound, words) for `units`; none without a reach (built-in items)."""
    return None if reach is None else reach.bound(units)


def _short(value) -> str:
    """repr(value), cut short: a hostile value may be megabytes long."""
    text = repr(value)
    return text if len(text) <= 200 else text[:200] + "..."


def _entries(where: str, value, low: int, what: str) -> list:
    if not isinstance(value, (list, tuple, np.ndarray)) or not low <= len(value) <= MAX_ITEMS:
        raise ValueError(f"{where}: must be a list of {low} to {MAX_ITEMS} {what}, got {_short(value)}")
    return list(value)


def _color(where: str, value) -> Color:
    try:
        return Color.parse(value)
    except ColorError as error:
        raise ValueError(f"{where}: {error}") from None


def check_field(spec: Field, where: str, value, reach):
    """The normalised value of one field, or ValueError starting with `where`."""
    kind = spec.kind
    if kind == "number":
        return _number(spec, where, value, reach)
    if kind == "integer":
        return _number(spec, where, value, reach, integer=True)
    if kind == "flag":
        if not isinstance(value, bool):
            raise ValueError(f"{where}: must be true or false, got {value!r}")
        return value
    if kind == "choice":
        if not isinstance(value, str) or value not in spec.choices:
            raise ValueError(f"{where}: must be one of {', '.join(map(repr, spec.choices))}, got {value!r}")
        return value
    if kind == "color":
        return _color(where, value)
    if kind == "colors":
        values = value if isinstance(value, (list, tuple)) else [value]
        if not 1 <= len(values) <= MAX_ITEMS:
            raise ValueError(f"{where}: must be a colour or a list of 1 to {MAX_ITEMS} colours")
        return tuple(_color(f"{where}[{i}]" if isinstance(value, (list, tuple)) else where, v)
                     for i, v in enumerate(values))
    if kind in ("points", "vector"):
        if kind == "vector":
            return _point(where, value, spec.dimension, reach)
        points = _entries(where, value, spec.min_items, f"[{', '.join('xyz'[:spec.dimension])}] points")
        return tuple(_point(f"{where}[{i}]", p, spec.dimension, reach) for i, p in enumerate(points))
    if kind == "numbers":
        numbers = _entries(where, value, spec.min_items, "numbers")
        return tuple(_number(spec, f"{where}[{i}]", v, reach) for i, v in enumerate(numbers))
    if kind == "profile":
        if isinstance(value, (list, tuple, np.ndarray)):
            # A profile is a shape in [0, 1] (the stroke's width or density scales it).
            for index, sample in enumerate(_entries(where, value, 2, "profile samples")):
                if _is_number(sample) and float(sample) > 1:
                    raise ValueError(f"{where}[{index}]: a profile sample must lie in [0, 1], got {sample!r}")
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

    def validate(value, reach=None) -> tuple[Item, ...]:
        if isinstance(value, tuple) and all(isinstance(v, Item) for v in value):
            return value
        if not isinstance(value, (list, tuple)) or not min_items <= len(value) <= MAX_ITEMS:
            raise ValueError(f"{label}: must be a list of {min_items} to {MAX_ITEMS} tables "
                             f"(keys: {', '.join(fields)}), got {_short(value)}")
        items = []
        for index, entry in enumerate(value):
            where = f"{label}[{index}]"
            if isinstance(entry, Item):
                entry = entry.as_dict()
            if not isinstance(entry, dict):
                raise ValueError(f"{where}: must be a table with keys {', '.join(fields)}, got {_short(entry)}")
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
                    values[name] = check_field(spec, f"{where}.{name}", entry[name], reach)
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


def boil_table(value, reach):
    """The `boil` table validator: `validate_boil`, its amplitude within the reach's pixels."""
    boil = validate_boil(value)
    bound, words = reach.bound("px")
    if boil is not None and boil.amplitude > bound:
        raise ValueError(f"boil.amplitude: must be {words}, got {boil.amplitude!r}")
    return boil
