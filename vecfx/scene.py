"""Scenes: size, timing, seed, camera and layers of effects; TOML loading and validation.

A frame is a pure function of (scene, t): `Scene.frame(t)` builds it from nothing but
the scene's own values, so frames can be made alone, in any order, in any process.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from dataclasses import dataclass, field
from typing import Any, Iterator, Mapping

from . import effects as effect_registry
from .camera import Camera, CameraRig
from .environment import Environment, EnvironmentTracks
from .control import Seeds, Track
from .display import Color, Frame, Group
from .effects.base import FrameContext, ParamError, ParamSpec, validate_value

_BACKGROUND = ParamSpec("color", "frame background colour")


class SceneError(ValueError):
    """One or more problems in a scene; each names the file, key path and reason."""

    def __init__(self, problems: list[tuple[str, str]], source: str | None = None):
        self.problems = problems
        self.source = source
        prefix = f"{source}: " if source else ""
        super().__init__("\n".join(f"{prefix}{key}: {reason}" for key, reason in problems))


@dataclass(frozen=True)
class Layer:
    effect: str
    name: str
    params: Mapping[str, Any] = field(default_factory=dict)   # validated constants or Tracks
    start: int = 0
    end: int | None = None
    debug: bool = False
    space: str = "screen"       # "world": point parameters are [x, y, z], projected by the camera

    def active(self, index: int) -> bool:
        return index >= self.start and (self.end is None or index < self.end)


def _check_int(key: str, value, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
        allowed = f"an integer in [{low}, {high}]" if high is not None else f"an integer >= {low}"
        raise ParamError(key, f"must be {allowed}, got {value!r}")
    return value


def _check_positive(key: str, value, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (0 < value <= high) \
            or not math.isfinite(value):
        raise ParamError(key, f"must be a number in (0, {high}], got {value!r}")
    return float(value)


def _cross_field_error(prefix: str, message: str, known) -> ParamError:
    """A parameter class's own check ("speed: must ...") as an error on that key path."""
    field_name, _, reason = message.partition(": ")
    first = field_name.split(",")[0].strip()
    if reason and first in known:
        return ParamError(f"{prefix}.{first}", reason)
    return ParamError(prefix, message)


class Scene:
    """A shot: frame size, frame rate, length, seed, background, camera and layers."""

    def __init__(self, width: int = 500, height: int = 400, fps: float = 24, frames: int = 48,
                 seed: int = 0, background="#ffffff", name: str = "scene", camera: Mapping | None = None,
                 environment: Mapping | None = None):
        self.width = _check_int("scene.width", width, 16, 16384)
        self.height = _check_int("scene.height", height, 16, 16384)
        self.fps = _check_positive("scene.fps", fps, 240)
        self.frames = _check_int("scene.frames", frames, 1, 1_000_000)
        self.seed = _check_int("scene.seed", seed, 0, 2**63 - 1)
        self.background = validate_value(_BACKGROUND, "scene.background", background)
        if isinstance(self.background, Track):
            self.background = Track(tuple((f, tuple(v.rgba)) for f, v in self.background.keys),
                                    self.background.easing)
        if not isinstance(name, str) or not name:
            raise ParamError("scene.name", f"must be a non-empty string, got {name!r}")
        self.name = name
        self.camera = dict(camera or {})
        self.camera_rig = CameraRig.from_table(self.camera) if self.camera else None
        self.environment = dict(environment or {})
        self.environment_tracks = EnvironmentTracks.from_table(self.environment) if self.environment else None
        self.layers: list[Layer] = []

    def add(self, effect: str, name: str | None = None, *, start: int = 0, end: int | None = None,
            debug: bool = False, space: str = "screen", **params) -> Layer:
        """Add a layer on top; parameters are validated now, so a bad one writes nothing later."""
        index = len(self.layers)
        prefix = f"layer[{index}]"
        try:
            model = effect_registry.get(effect)
        except ParamError as error:
            raise ParamError(f"{prefix}.effect", error.reason) from None
        name = effect if name is None else name
        if not isinstance(name, str) or not name:
            raise ParamError(f"{prefix}.name", f"must be a non-empty string, got {name!r}")
        if any(layer.name == name for layer in self.layers):
            raise ParamError(f"{prefix}.name", f"{name!r} is already the name of another layer")
        start = _check_int(f"{prefix}.start", start, 0)
        if end is not None:
            end = _check_int(f"{prefix}.end", end, start + 1)
        if not isinstance(debug, bool):
            raise ParamError(f"{prefix}.debug", f"must be true or false, got {debug!r}")
        if space not in model.spaces:
            raise ParamError(f"{prefix}.space", f"must be one of {', '.join(map(repr, model.spaces))} for "
                                                f"{effect}, got {space!r}")
        validated = model.validate(params, prefix=f"{prefix}.params", space=space)
        # Build one frame's parameters now so cross-field problems surface before rendering.
        try:
            model.instantiate(validated, start, self.environment_at(start))
        except ValueError as error:
            raise _cross_field_error(f"{prefix}.params", str(error), model.spec()) from None
        layer = Layer(effect, name, validated, start, end, debug, space)
        self.layers.append(layer)
        return layer

    def background_at(self, index: int) -> Color:
        if isinstance(self.background, Track):
            return Color(*(min(1.0, max(0.0, float(c))) for c in self.background.value_at(index)))
        return self.background

    def environment_at(self, index: int) -> Environment | None:
        return None if self.environment_tracks is None else self.environment_tracks.at(index)

    def camera_at(self, index: int) -> Camera:
        return Camera() if self.camera_rig is None else self.camera_rig.at(index)

    def context(self, layer: Layer, index: int) -> FrameContext:
        return FrameContext(index=index, fps=self.fps, width=self.width, height=self.height,
                            seeds=Seeds(self.seed).child("layer", layer.name), frames=self.frames,
                            debug=layer.debug, camera=self.camera_at(index),
                            environment=self.environment_at(index) or Environment(),
                            background=self.background_at(index), space=layer.space)

    def layer_group(self, layer: Layer, index: int) -> Group:
        model = effect_registry.get(layer.effect)
        params = model.instantiate(layer.params, index, self.environment_at(index))
        context = self.context(layer, index)
        if model.frame_key is None:
            return Group(layer.name, tuple(model.draw(params, context)))
        # Still drawings are reused: the key holds everything the drawing depends on.
        key = (repr(params), model.frame_key(params, context), repr(dataclasses.replace(context, index=0)))
        cached = self._drawings.get(layer.name)
        if cached is None or cached[0] != key:
            cached = (key, Group(layer.name, tuple(model.draw(params, context))))
            self._drawings[layer.name] = cached
        return cached[1]

    @property
    def _drawings(self) -> dict:
        if "_drawing_cache" not in self.__dict__:
            self.__dict__["_drawing_cache"] = {}
        return self.__dict__["_drawing_cache"]

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state.pop("_drawing_cache", None)   # workers build their own; never ship drawings
        return state

    def frame(self, index: int) -> Frame:
        """Frame `index` as display-list data (pure: depends on nothing but the scene)."""
        index = _check_int("frame", index, 0)
        layers = tuple(self.layer_group(layer, index) for layer in self.layers if layer.active(index))
        return Frame(self.width, self.height, Group("scene", layers), self.background_at(index),
                     index, index / self.fps)

    def render(self, out, formats=("png", "svg"), frames: range | None = None, workers: int = 1,
               resume: bool = False, pattern: str = "frame_{frame:04d}", shard: tuple[int, int] | None = None,
               scheduler: str | None = None) -> Iterator[Any]:
        """Write frame files to `out`, yielding one result per frame in frame order.

        `shard=(i, n)` renders every n-th frame starting with the i-th (1-based);
        `scheduler` sends frames to a Dask distributed cluster at that address.
        """
        from .output.frames import render_frames

        yield from render_frames(self, out, formats, frames, workers, resume, pattern, shard=shard,
                                 scheduler=scheduler)

    def __repr__(self) -> str:
        return (f"Scene({self.name!r}, {self.width}x{self.height}, {self.fps:g} fps, {self.frames} frames, "
                f"seed {self.seed}, {len(self.layers)} layers)")


def demo_scene(width: int = 500, height: int = 400, frames: int = 48) -> Scene:
    """The built-in demo: a cartoon river, 48 frames at 500x400 (samples/river.toml)."""
    scene = Scene(width=width, height=height, fps=24, frames=frames, seed=7, background="#6f9a48", name="river")
    scene.add("river")
    return scene


# --- TOML scene files ------------------------------------------------------------------

_SCENE_KEYS = {"name", "width", "height", "fps", "frames", "duration", "seed", "background"}
_LAYER_KEYS = {"effect", "name", "start", "end", "debug", "space", "params"}


def _table(problems, key, value) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        problems.append((key, f"must be a table, got {value!r}"))
        return {}
    return value


def _unknown(problems, key, table: dict, known: set[str]) -> None:
    for name in sorted(set(table) - known):
        problems.append((f"{key}.{name}", f"unknown key (known: {', '.join(sorted(known))})"))


def apply_settings(data: dict, settings) -> tuple[dict, list[tuple[str, str]]]:
    """The document with `--set` values applied: (key path, value) pairs such as
    ("environment.wind", 0.3), ("layer.campfire.params.flames", 9) or ("layer[1].end", 40).

    Returns the new document and the problems found (a path naming nothing settable).
    """
    import copy

    data = copy.deepcopy(data)
    problems = []
    for path, value in settings:
        parts = path.split(".")
        head = parts[0]
        if head in ("scene", "camera", "environment") and len(parts) >= 2:
            target = data.setdefault(head, {})
            rest = parts[1:]
        elif head.startswith("layer"):
            layers = data.setdefault("layer", [])
            if head.startswith("layer[") and head.endswith("]") and head[6:-1].isdigit():
                index, rest = int(head[6:-1]), parts[1:]
            elif head == "layer" and len(parts) >= 3:
                names = [layer.get("name", layer.get("effect")) for layer in layers]
                if parts[1] not in names:
                    known = ", ".join(map(str, names))
                    problems.append((f"--set {path}", f"no layer named {parts[1]!r} (layers: {known})"))
                    continue
                index, rest = names.index(parts[1]), parts[2:]
            else:
                problems.append((f"--set {path}", "use layer.NAME.KEY or layer[I].KEY"))
                continue
            if index >= len(layers) or not rest:
                problems.append((f"--set {path}", f"the scene has {len(layers)} layers"))
                continue
            target = layers[index]
        else:
            problems.append((f"--set {path}", "must start with scene., camera., environment. or layer."))
            continue
        for key in rest[:-1]:
            target = target.setdefault(key, {})
            if not isinstance(target, dict):
                problems.append((f"--set {path}", f"{key} is not a table"))
                break
        else:
            target[rest[-1]] = value
    return data, problems


def scene_from_dict(data: dict, source: str | None = None, overrides: Mapping[str, Any] | None = None,
                    settings=()) -> Scene:
    """A validated Scene from a parsed TOML document, or SceneError listing every problem.

    `overrides` replace [scene] values; `settings` are `--set` (key path, value) pairs.
    """
    data, problems = apply_settings(data, settings)
    _unknown(problems, "(top level)", data, {"scene", "camera", "layer", "environment"})
    settings = _table(problems, "scene", data.get("scene"))
    _unknown(problems, "scene", settings, _SCENE_KEYS)
    settings = {**settings, **(overrides or {})}
    camera = _table(problems, "camera", data.get("camera"))
    environment = _table(problems, "environment", data.get("environment"))
    fps = settings.get("fps", 24)
    frames = settings.get("frames")
    if "duration" in settings:
        if frames is not None:
            problems.append(("scene.duration", "give frames or duration, not both"))
        else:
            try:
                duration = _check_positive("scene.duration", settings["duration"], 86400)
                frames = max(1, round(duration * _check_positive("scene.fps", fps, 240)))
            except ParamError as error:
                problems.append((error.key, error.reason))
    scene = None
    try:
        scene = Scene(width=settings.get("width", 500), height=settings.get("height", 400), fps=fps,
                      frames=48 if frames is None else frames, seed=settings.get("seed", 0),
                      background=settings.get("background", "#ffffff"),
                      name=settings.get("name", "scene"), camera=camera, environment=environment)
    except ParamError as error:
        problems.append((error.key, error.reason))
    layers = data.get("layer", [])
    if not isinstance(layers, list):
        problems.append(("layer", "must be an array of tables ([[layer]])"))
        layers = []
    for index, layer in enumerate(layers):
        key = f"layer[{index}]"
        if not isinstance(layer, dict):
            problems.append((key, "must be a table"))
            continue
        _unknown(problems, key, layer, _LAYER_KEYS)
        if "effect" not in layer:
            problems.append((f"{key}.effect", f"missing (one of {', '.join(effect_registry.names())})"))
            continue
        if scene is None:
            continue
        params = _table(problems, f"{key}.params", layer.get("params"))
        try:
            scene.add(layer["effect"], layer.get("name"), start=layer.get("start", 0), end=layer.get("end"),
                      debug=layer.get("debug", False), space=layer.get("space", "screen"), **params)
        except ParamError as error:
            problems.append((error.key, error.reason))
            # Keep later layers' indices aligned with the file; the scene is discarded anyway.
            scene.layers.append(Layer(str(layer["effect"]), f"\0invalid-{index}"))
    if problems or scene is None:     # no scene without a problem that says why
        raise SceneError(problems, source)
    return scene


def load(path: str | os.PathLike, overrides: Mapping[str, Any] | None = None, settings=()) -> Scene:
    """A Scene from a TOML file; SceneError names the file, key path and reason."""
    source = os.fspath(path)
    try:
        with open(source, "rb") as stream:
            data = tomllib.load(stream)
    except FileNotFoundError:
        raise SceneError([("(file)", "no such file")], source) from None
    except tomllib.TOMLDecodeError as error:
        raise SceneError([("(syntax)", str(error))], source) from None
    return scene_from_dict(data, source, overrides, settings)
