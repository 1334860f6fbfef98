"""The shared environment of a scene (`[environment]`): wind, light, ground and water.

One environment change moves every effect consistently: fire leans, rain and snow
slant, smoke drifts, shimmer marks stretch along the wind. An effect declares which of
its parameters follow the environment (`register(..., environment={...})`); a layer that
sets such a parameter itself keeps its own value.

- `wind`: a lean angle in radians (positive toward screen +x, the fire's Δθ), or a world
  wind velocity [x, y, z] in m/s whose horizontal x component gives the lean
  `atan(x / 15)` (15 m/s, a near gale, leans things by 45°); animatable.
- `light`: direction toward the light, world [x, y, z] (normalised); animatable.
- `ground`, `water`: heights (world y) of the ground and water planes; animatable.
  A scene that sets `water` has water (`Environment.has_water`): props standing in it
  end at its surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .control import Track
from .params import ParamError, ParamSpec, validate_value

WIND_LIMIT = 0.6          # radians: the light-wind model's hard limit (fire's formula)
_WIND_AT_45_DEGREES = 15.0
_SPECS = {
    "light": ParamSpec("point", "direction toward the light", dimension=3),
    "ground": ParamSpec("number", "ground plane height (world y)", -1e6, 1e6),
    "water": ParamSpec("number", "water plane height (world y)", -1e6, 1e6),
}
_WIND_ANGLE = ParamSpec("number", "wind lean angle", -WIND_LIMIT, WIND_LIMIT, units="rad")
_WIND_VECTOR = ParamSpec("point", "wind velocity", dimension=3, units="m/s")


@dataclass(frozen=True)
class Environment:
    """The environment at one frame."""

    wind: float = 0.0                                   # lean angle, radians, + toward screen +x
    wind_vector: tuple[float, float, float] = (0.0, 0.0, 0.0)
    light: tuple[float, float, float] = (-0.45, 0.8, -0.4)
    ground: float = 0.0
    water: float = 0.0
    has_water: bool = False                             # the scene sets `water`


def _wind_spec(value) -> ParamSpec:
    """A wind vector's spec if the value (or its first key's value) is a list, else the angle's."""
    if isinstance(value, dict):
        keys = value.get("keys")
        first = keys[0] if isinstance(keys, list) and keys else None
        value = first[1] if isinstance(first, (list, tuple)) and len(first) == 2 else None
    return _WIND_VECTOR if isinstance(value, (list, tuple)) else _WIND_ANGLE


def _lean(vector) -> float:
    return float(np.clip(math.atan(float(vector[0]) / _WIND_AT_45_DEGREES), -WIND_LIMIT, WIND_LIMIT))


@dataclass(frozen=True)
class EnvironmentTracks:
    """Validated `[environment]` values, constants or keyframe tracks."""

    values: tuple[tuple[str, Any], ...] = ()

    @staticmethod
    def from_table(table: dict, prefix: str = "environment") -> EnvironmentTracks:
        unknown = set(table) - {"wind", *_SPECS}
        if unknown:
            raise ParamError(f"{prefix}.{sorted(unknown)[0]}", "unknown key (known: ground, light, water, wind)")
        values = []
        for key, value in table.items():
            spec = _wind_spec(value) if key == "wind" else _SPECS[key]
            values.append((key, validate_value(spec, f"{prefix}.{key}", value)))
        tracks = EnvironmentTracks(tuple(values))
        tracks.check([0], prefix)
        return tracks

    def tracks(self) -> list[Track]:
        return [value for _, value in self.values if isinstance(value, Track)]

    def check(self, frames, prefix: str = "environment") -> None:
        """ParamError unless the light has a direction at each of `frames` (neither a key
        nor a frame between keys may be [0, 0, 0])."""
        light = dict(self.values).get("light")
        for frame in frames if light is not None else ():
            current = light.value_at(frame) if isinstance(light, Track) else light
            if float(np.linalg.norm(np.asarray(current, dtype=np.float64))) < 1e-9:
                raise ParamError(f"{prefix}.light", f"must not be [0, 0, 0] (at frame {frame})")

    def at(self, frame: float) -> Environment:
        resolved: dict[str, Any] = {}
        for key, value in self.values:
            current = value.value_at(frame) if isinstance(value, Track) else value
            if key == "wind" and np.ndim(current) == 1:
                resolved["wind_vector"] = tuple(float(c) for c in current)
                resolved["wind"] = _lean(current)
            elif key == "wind":
                resolved["wind"] = float(current)
            elif key == "light":
                direction = np.asarray(current, dtype=np.float64)
                resolved["light"] = tuple(float(c) for c in direction / max(float(np.linalg.norm(direction)), 1e-12))
            else:
                resolved[key] = float(current)
        return Environment(**resolved, has_water="water" in resolved)
