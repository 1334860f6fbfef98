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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .control import Track
from .effects.base import ParamError, ParamSpec, validate_value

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


def _lean(vector) -> float:
    return float(np.clip(math.atan(float(vector[0]) / _WIND_AT_45_DEGREES), -WIND_LIMIT, WIND_LIMIT))


@dataclass(frozen=True)
class EnvironmentTracks:
    """Validated `[environment]` values, constants or keyframe tracks."""

    values: tuple[tuple[str, Any], ...] = ()

    @staticmethod
    def from_table(table: dict, prefix: str = "environment") -> "EnvironmentTracks":
        unknown = set(table) - {"wind", *_SPECS}
        if unknown:
            raise ParamError(f"{prefix}.{sorted(unknown)[0]}", "unknown key (known: ground, light, water, wind)")
        values = []
        for key, value in table.items():
            if key == "wind":
                sample = value["keys"][0][1] if isinstance(value, dict) and value.get("keys") else value
                spec = _WIND_VECTOR if isinstance(sample, (list, tuple)) else _WIND_ANGLE
                values.append((key, validate_value(spec, f"{prefix}.wind", value)))
            else:
                values.append((key, validate_value(_SPECS[key], f"{prefix}.{key}", value)))
        light = dict(values).get("light")
        if isinstance(light, tuple) and not any(light):
            raise ParamError(f"{prefix}.light", "must not be [0, 0, 0]")
        return EnvironmentTracks(tuple(values))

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
        return Environment(**resolved)
