"""Scenes: size, timing, seed, camera and layers of effects; TOML loading and validation.

A frame is a pure function of (scene, t): `Scene.frame(t)` builds it from nothing but
the scene's own values, so frames can be made alone, in any order, in any process.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from . import effects as effect_registry
from .camera import Camera, CameraRig
from .composition import Solid, compose, solid_in_frame
from .control import Seeds, Track
from .display import Color, Frame, Group, element_id
from .environment import Environment, EnvironmentTracks
from .errors import InputError
from .params import ELEMENTS_PER_FRAME, MAX_PIXELS, MAX_SIDE, ParamError, ParamSpec, Reach, check_text, validate_value

_BACKGROUND = ParamSpec("color", "frame background colour")
# Background values that mean "no background": the frame is left transparent.
NO_BACKGROUND = ("none", "transparent")
FITS = ("letterbox", "crop")     # how an output of another aspect ratio shows the drawing
MAX_LAYERS = 64          # layers per scene (docs/limits.md)
MAX_DEPTH = 32           # nesting of tables and lists in a scene document


class SceneError(InputError):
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


def _cross_field_error(prefix: str, message: str, known, frame: int) -> ParamError:
    """A parameter class's own check ("speed: must ...") at `frame` as an error on that key path."""
    field_name, _, reason = message.partition(": ")
    first = field_name.split(",")[0].strip()
    if reason and first in known:
        return ParamError(f"{prefix}.{first}", f"{reason} (at frame {frame})")
    return ParamError(prefix, f"{message} (at frame {frame})")


def _check_size(width: int, height: int) -> None:
    if width * height > MAX_PIXELS:
        side = math.isqrt(MAX_PIXELS)
        raise ParamError("scene.width" if width >= height else "scene.height",
                         f"width x height must be at most {side} x {side} = {MAX_PIXELS:,} pixels (a PNG frame "
                         f"needs about 10 MB per megapixel), got {width} x {height} = {width * height:,}")


def _track_span(tracks) -> tuple[float, float] | None:
    """(first, last) key frame over `tracks`, or None if there are none."""
    ends = [frame for track in tracks for frame in (track.keys[0][0], track.keys[-1][0])]
    return (min(ends), max(ends)) if ends else None


def checked_frames(start: int, stop: int, span: tuple[float, float] | None) -> list[int]:
    """The frames in [start, stop) at which values from tracks spanning `span` can differ:
    every frame between the first and last key, and one before and after them (tracks
    hold their first value before it and their last after it)."""
    last = max(start, stop - 1)
    if span is None:
        return [start]
    inside = range(max(start, math.floor(span[0])), min(last, math.ceil(span[1])) + 1)
    return sorted({start, last, *inside})


class Scene:
    """A shot: frame size, frame rate, length, seed, background, camera and layers."""

    def __init__(self, width: int = 500, height: int = 400, fps: float = 24, frames: int = 48,
                 seed: int = 0, background="#ffffff", name: str = "scene", camera: Mapping | None = None,
                 environment: Mapping | None = None):
        self.width = _check_int("scene.width", width, 16, MAX_SIDE)
        self.height = _check_int("scene.height", height, 16, MAX_SIDE)
        _check_size(self.width, self.height)
        self.fps = _check_positive("scene.fps", fps, 240)
        self.frames = _check_int("scene.frames", frames, 1, 1_000_000)
        self.seed = _check_int("scene.seed", seed, 0, 2**63 - 1)
        self.background = _background(background)
        if isinstance(self.background, Track):
            self.background = Track(tuple((f, tuple(v.rgba)) for f, v in self.background.keys),
                                    self.background.easing)
        self.name = check_text("scene.name", name)
        self.camera = dict(camera or {})
        self.camera_rig = CameraRig.from_table(self.camera) if self.camera else None
        self.environment = dict(environment or {})
        self.environment_tracks = EnvironmentTracks.from_table(self.environment) if self.environment else None
        scene_frames = checked_frames(0, self.frames, _track_span(self._camera_tracks()
                                                                   + self._environment_tracks()))
        if self.camera_rig is not None:
            self.camera_rig.check(scene_frames)
        if self.environment_tracks is not None:
            self.environment_tracks.check(scene_frames)
        self.layers: list[Layer] = []
        self._elements: dict[str, float] = {}     # layer name → its estimated elements at its worst frame
        # The frames' pixel size and the rectangle of the drawing they show (None: all of it,
        # one pixel per unit); see set_output_size.
        self.output: tuple[int, int, tuple[float, float, float, float] | None] = (self.width, self.height, None)

    def _camera_tracks(self) -> list[Track]:
        return [] if self.camera_rig is None else self.camera_rig.tracks()

    def _environment_tracks(self) -> list[Track]:
        return [] if self.environment_tracks is None else self.environment_tracks.tracks()

    def add(self, effect: str, name: str | None = None, *, start: int = 0, end: int | None = None,
            debug: bool = False, space: str = "screen", **params) -> Layer:
        """Add a layer on top; parameters are validated now, so a bad one writes nothing later."""
        return self.add_layer(effect, name, start=start, end=end, debug=debug, space=space, params=params)

    def add_layer(self, effect: str, name: str | None = None, *, start: int = 0, end: int | None = None,
                  debug: bool = False, space: str = "screen", params: Mapping[str, Any] | None = None) -> Layer:
        """`add` with the parameters as one mapping (any names, as a scene file gives them).

        Every cross-field limit and the frame's element budget are checked at every frame
        the layer draws where a value can change (see `checked_frames`)."""
        index = len(self.layers)
        prefix = f"layer[{index}]"
        if index >= MAX_LAYERS:
            raise ParamError("layer", f"a scene holds at most {MAX_LAYERS} layers (each costs its own pass over "
                                      f"every frame); this is layer {index + 1}")
        if not isinstance(effect, str):
            raise ParamError(f"{prefix}.effect", f"must be an effect name (a string), got {effect!r}")
        try:
            model = effect_registry.get(effect)
        except ParamError as error:
            raise ParamError(f"{prefix}.effect", error.reason) from None
        name = check_text(f"{prefix}.name", effect if name is None else name)
        if any(layer.name == name for layer in self.layers):
            raise ParamError(f"{prefix}.name", f"{name!r} is already the name of another layer")
        self._check_layer_id(prefix, name)
        start = _check_int(f"{prefix}.start", start, 0)
        if end is not None:
            end = _check_int(f"{prefix}.end", end, start + 1)
        if not isinstance(debug, bool):
            raise ParamError(f"{prefix}.debug", f"must be true or false, got {debug!r}")
        if not isinstance(space, str) or space not in model.spaces:
            raise ParamError(f"{prefix}.space", f"must be one of {', '.join(map(repr, model.spaces))} for "
                                                f"{effect}, got {space!r}")
        validated = model.validate(dict(params or {}), prefix=f"{prefix}.params", space=space,
                                   reach=Reach.of_frame(self.width, self.height, space))
        layer = Layer(effect, name, validated, start, end, debug, space)
        elements = self._check_layer(model, layer, f"{prefix}.params")
        self.layers.append(layer)
        self._elements[name] = elements
        return layer

    def _check_layer_id(self, prefix: str, name: str) -> None:
        """Layer names become ids and pass folders (element_id): two names giving one id
        would share both (ids differing only in case share a folder on macOS and Windows)."""
        for position, layer in enumerate(self.layers):
            if element_id(layer.name).casefold() == element_id(name).casefold():
                raise ParamError(f"{prefix}.name", f"{name!r} and layer[{position}].name {layer.name!r} both give "
                                                   f"the id {element_id(name)!r}; rename one of them")

    def _feeding_tracks(self, model, layer: Layer) -> list[Track]:
        """Keyframe tracks whose values reach the layer's parameters or its drawing."""
        tracks = [value for value in layer.params.values() if isinstance(value, Track)]
        if model.environment or layer.space == "world":
            tracks += self._environment_tracks()
        if layer.space == "world":
            tracks += self._camera_tracks()
        return tracks

    def _check_layer(self, model, layer: Layer, prefix: str) -> float:
        """Instantiate the layer at every frame where a value can change, so cross-field
        limits hold on the whole keyframed range; return its largest element estimate,
        refusing it if that frame would go past ELEMENTS_PER_FRAME with the layers below."""
        stop = self.frames if layer.end is None else min(layer.end, self.frames)
        frames = checked_frames(layer.start, stop, _track_span(self._feeding_tracks(model, layer)))
        worst, worst_frame = 0.0, frames[0]
        with warnings.catch_warnings():
            for position, frame in enumerate(frames):
                if position == 1:      # warn about the first frame only, as rendering would
                    warnings.simplefilter("ignore")
                try:
                    params = model.instantiate(layer.params, frame, self.environment_at(frame))
                except ValueError as error:
                    raise _cross_field_error(prefix, str(error), model.spec(), frame) from None
                if model.cost is not None:
                    elements = float(model.cost(params, self.context(layer, frame)))
                    if elements > worst:
                        worst, worst_frame = elements, frame
        below = sum(self._elements.values())
        if below + worst > ELEMENTS_PER_FRAME:
            raise self._budget_error(model, layer, prefix, worst, worst_frame, below)
        return worst

    def _budget_error(self, model, layer: Layer, prefix: str, elements: float, frame: int,
                      below: float) -> ParamError:
        # The key names the first driving parameter the layer sets (none: the layer's params).
        given = [key for key in model.cost_drivers if key in layer.params]
        key = f"{prefix}.{given[0]}" if given else prefix
        others = f" on top of {below:,.0f} from the layers below" if below else ""
        drivers = ", ".join(given or model.cost_drivers) or "its parameters"
        return ParamError(key, f"frame {frame} would draw about {elements:,.0f} elements{others}, past the limit of "
                               f"{ELEMENTS_PER_FRAME:,} a frame (docs/limits.md); lower {drivers} or the frame size")

    def set_output_size(self, width: int, height: int, fit: str | None = None) -> None:
        """Write frames `width` x `height` pixels showing the same shot, scaled uniformly:
        the drawing keeps the scene's size and the frames get a `view` of it. An output of
        another aspect ratio needs `fit`: "letterbox" (the whole drawing, centred, the
        background beyond it) or "crop" (the centre of the drawing fills the output)."""
        width = _check_int("output width", width, 16, MAX_SIDE)
        height = _check_int("output height", height, 16, MAX_SIDE)
        _check_size(width, height)
        if fit is not None and fit not in FITS:
            raise ParamError("fit", f"must be one of {', '.join(FITS)}, got {fit!r}")
        self.output = (width, height, fitted_view((self.width, self.height), (width, height), fit))

    @property
    def output_size(self) -> tuple[int, int]:
        """The frames' width and height in pixels (the scene's own size unless set)."""
        return self.output[0], self.output[1]

    def background_at(self, index: int) -> Color | None:
        if isinstance(self.background, Track):
            return Color(*(min(1.0, max(0.0, float(c))) for c in self.background.value_at(index)))
        return self.background

    def environment_at(self, index: int) -> Environment | None:
        return None if self.environment_tracks is None else self.environment_tracks.at(index)

    def camera_at(self, index: int) -> Camera:
        return Camera() if self.camera_rig is None else self.camera_rig.at(index)

    def context(self, layer: Layer, index: int) -> effect_registry.FrameContext:
        return effect_registry.FrameContext(index=index, fps=self.fps, width=self.width, height=self.height,
                            seeds=Seeds(self.seed).child("layer", layer.name), frames=self.frames,
                            debug=layer.debug, camera=self.camera_at(index),
                            environment=self.environment_at(index) or Environment(),
                            background=self.background_at(index), space=layer.space,
                            keyframes={key: value for key, value in layer.params.items() if isinstance(value, Track)})

    def layer_group(self, layer: Layer, index: int) -> Group:
        model = effect_registry.get(layer.effect)
        params = model.instantiate(layer.params, index, self.environment_at(index))
        context = self.context(layer, index)
        if model.frame_key is None:
            return Group(layer.name, tuple(model.draw(params, context)))
        return self._still(layer, "drawing", _still_key(model, params, context),
                           lambda: Group(layer.name, tuple(model.draw(params, context))))

    def occluders(self, layer: Layer, index: int) -> list[Solid] | None:
        """The opaque solids a world-space layer paints at frame `index`, on screen (None
        for a layer that paints none); named `<layer id>-<group>`."""
        model = effect_registry.get(layer.effect)
        occluders = model.occluders
        if occluders is None or layer.space != "world":
            return None
        params = model.instantiate(layer.params, index, self.environment_at(index))
        context = self.context(layer, index)

        def solids() -> list[Solid]:
            prefix = element_id(layer.name)
            found = (solid_in_frame(f"{prefix}-{occluder.name}", occluder.points, context.camera, self.width,
                                    self.height) for occluder in occluders(params, context))
            return [solid for solid in found if solid is not None]

        if model.frame_key is None:
            return solids()
        return list(self._still(layer, "occluders", _still_key(model, params, context), solids))

    def _still(self, layer: Layer, what: str, key: tuple, build):
        """The layer's last `what` (its drawing or its occluders) while `key` is unchanged,
        else a new one from `build()`: one entry per layer and kind, so the cache stays as
        small as the scene. A still camera over a still layer rebuilds nothing."""
        cached = self._drawings.get((layer.name, what))
        if cached is None or cached[0] != key:
            cached = (key, build())
            self._drawings[(layer.name, what)] = cached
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
        active = [layer for layer in self.layers if layer.active(index)]
        camera = self.camera_at(index)
        layers = compose([self.layer_group(layer, index) for layer in active], [layer.space for layer in active],
                         [self.occluders(layer, index) for layer in active], camera, self.width, self.height)
        width, height, view = self.output
        return Frame(width, height, Group("scene", layers), self.background_at(index), index, index / self.fps, view)

    def passes(self, index: int) -> list[tuple[str, Frame]]:
        """Frame `index` split into its composed layers, bottom to top: (layer id, a
        transparent Frame of that layer alone). Laid over the background in this order,
        they give the frame."""
        return frame_passes(self.frame(index))

    def render(self, out, formats=("png", "svg"), frames: range | None = None, workers: int = 1,
               resume: bool = False, pattern: str = "frame_{frame:04d}", shard: tuple[int, int] | None = None,
               scheduler: str | None = None, start_number: int = 0, passes: bool = False) -> Iterator[Any]:
        """Write frame files to `out`, yielding one result per frame in frame order.

        `pattern` names the files ({frame:04d}, %04d or ####), numbered frame +
        `start_number`; `shard=(i, n)` renders every n-th frame starting with the i-th
        (1-based); `scheduler` sends frames to a Dask distributed cluster at that address;
        `passes` also writes each layer as a transparent sequence in `out/<layer id>/`.
        """
        from .output.frames import render_frames

        yield from render_frames(self, out, formats, frames, workers, resume, pattern, shard=shard,
                                 scheduler=scheduler, start_number=start_number, passes=passes)

    def __repr__(self) -> str:
        return (f"Scene({self.name!r}, {self.width}x{self.height}, {self.fps:g} fps, {self.frames} frames, "
                f"seed {self.seed}, {len(self.layers)} layers)")


def _still_key(model, params, context: effect_registry.FrameContext) -> tuple:
    """Everything a still layer's drawing and occluders depend on (Effect.frame_key): the
    parameters, the model's frame key and the context but for the frame's index and the
    environment, which reaches such a layer only through the parameters that follow it
    (a rising wind does not redraw a house)."""
    return (repr(params), model.frame_key(params, context),
            repr(dataclasses.replace(context, index=0, environment=Environment())))


def frame_passes(frame: Frame) -> list[tuple[str, Frame]]:
    """(element_id of the group's name, Frame of that group alone without background) for
    each child group of `frame.root`, in drawing order."""
    return [(element_id(group.name), dataclasses.replace(frame, root=Group(frame.root.name, (group,)),
                                                         background=None))
            for group in frame.root.children]


def _background(value):
    """The scene background: a colour, a keyframe track of colours, or None (none)."""
    if value is None or (isinstance(value, str) and value.strip().lower() in NO_BACKGROUND):
        return None
    return validate_value(_BACKGROUND, "scene.background", value)


def _ratio(width: int, height: int) -> str:
    divisor = math.gcd(width, height)
    return f"{width // divisor}:{height // divisor} ({width / height:.3f})"


def fitted_view(drawing: tuple[int, int], output: tuple[int, int],
                fit: str | None = None) -> tuple[float, float, float, float] | None:
    """The rectangle of a `drawing` (width, height) shown across `output` pixels, scaled
    uniformly; None when the output is the drawing's own size. An output whose aspect
    ratio differs from the drawing's by more than rounding to whole pixels needs `fit`
    ("letterbox" grows the rectangle to the output's ratio, "crop" shrinks it; centred),
    else ParamError naming both ratios."""
    (width, height), (out_width, out_height) = drawing, output
    if (width, height) == (out_width, out_height):
        return None
    if width * out_height == height * out_width:
        return (0.0, 0.0, float(width), float(height))
    # A size rounded to whole pixels (1280x720 at 854x480) is the same ratio.
    rounded = abs(out_width * height / width - out_height) <= 0.5 or abs(out_height * width / height - out_width) <= 0.5
    if fit is None and not rounded:
        raise ParamError("output size", f"{out_width}x{out_height} has aspect ratio {_ratio(out_width, out_height)}, "
                                        f"the scene's {width}x{height} has {_ratio(width, height)}: keep the "
                                        f"ratio (e.g. {out_width}x{round(out_width * height / width)}) or fit the "
                                        f"shot ({' or '.join(FITS)})")
    aspect = out_width / out_height
    # Letterbox (and a rounded size) shows the whole drawing; crop fills the output with it.
    wider = (aspect > width / height) == (fit != "crop")
    view_width, view_height = (height * aspect, float(height)) if wider else (float(width), width / aspect)
    return ((width - view_width) / 2, (height - view_height) / 2, view_width, view_height)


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


def _too_deep(data) -> str | None:
    """The key path of the first value nested deeper than MAX_DEPTH, or None (walked
    without recursion: the document may be nested thousands deep)."""
    pending = [(data, "", 0)]
    while pending:
        value, path, depth = pending.pop()
        if depth > MAX_DEPTH:
            return path or "(top level)"
        if isinstance(value, dict):
            pending += [(item, f"{path}.{key}" if path else str(key), depth + 1) for key, item in value.items()]
        elif isinstance(value, list):
            pending += [(item, f"{path}[{index}]", depth + 1) for index, item in enumerate(value)]
    return None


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
            if not isinstance(layers, list) or not all(isinstance(layer, dict) for layer in layers):
                problems.append((f"--set {path}", "the scene's layer must be an array of tables ([[layer]])"))
                continue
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
        if not isinstance(target, dict):
            problems.append((f"--set {path}", f"{head} is not a table"))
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
    deep = _too_deep(data)
    if deep is not None:
        raise SceneError([(deep, f"nested more than {MAX_DEPTH} tables or arrays deep")], source)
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
            scene.add_layer(layer["effect"], layer.get("name"), start=layer.get("start", 0), end=layer.get("end"),
                            debug=layer.get("debug", False), space=layer.get("space", "screen"), params=params)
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
    except OSError as error:
        raise SceneError([("(file)", error.strerror or str(error))], source) from None
    except UnicodeDecodeError as error:
        raise SceneError([("(file)", f"not UTF-8 text (byte {error.start}: {error.reason}); TOML files are UTF-8")],
                         source) from None
    except tomllib.TOMLDecodeError as error:
        raise SceneError([("(syntax)", str(error))], source) from None
    except RecursionError:
        raise SceneError([("(syntax)", f"tables and arrays nested too deeply (at most {MAX_DEPTH} levels)")],
                         source) from None
    return scene_from_dict(data, source, overrides, settings)
