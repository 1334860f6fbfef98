"""The contract every built-in effect keeps, checked over the registry from the effect's
own description (parts, spaces, background, parameter ranges): a new effect gets each
check without a test of its own, and the per-effect files keep only the model's rules.

Each effect is shot as `vecfx render --effect NAME` frames it (helpers.effect_scene):
its layer groups are its declared parts; frames are deterministic, random access and
follow the seed; Cairo's PNG agrees with resvg's rasterisation of the SVG; the default
shot is drawn, finite, on screen and scaled to the frame at 500x400, 1920x1080 and
3840x2160; a world-space layer renders under a moving camera; any parameter values
inside the declared ranges give a finite frame; the SVG is valid SVG 1.1; and a small
golden image pins the look.
"""

import math
import pkgutil
from functools import cache, partial

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from vecfx import effects
from vecfx.display import Dots, Path
from vecfx.effects import ParamError
from vecfx.render import svg_bytes

from helpers import assert_deterministic, assert_finite, assert_renderers_agree
from svg_validation import assert_valid_svg

BUILT_INS = [name for name in effects.names() if effects.get(name).origin == "vecfx"]
IN_WORLD = [name for name in BUILT_INS if "world" in effects.get(name).spaces]
SIZES = [(500, 400), (1920, 1080), (3840, 2160)]
SHOWN = 10                      # the frame the default shot is judged on
SMALL = (160, 128)              # golden images and property examples: small and quick
# Stand (0-8), orbit a quarter turn (8-16), zoom in (16-24).
ORBIT = {"position": {"keys": [[0, [0, 2, -10]], [8, [0, 2, -10]], [12, [7.07, 2.5, -7.07]], [16, [10, 3, 0]]],
                      "easing": "linear"},
         "look_at": [0, 1, 0], "fov": {"keys": [[0, 40], [16, 40], [24, 22]], "easing": "smooth"}}

built_in = pytest.mark.parametrize("name", BUILT_INS)


@pytest.fixture(scope="session")
def default_shot(effect_scene):
    """default_shot(name, frame_size): frame SHOWN of the effect's default shot, drawn
    once for all the checks that read it (display lists are immutable)."""
    return cache(lambda name, frame_size=SIZES[0]: effect_scene(name, frame_size=frame_size).frame(SHOWN))


def layer_of(frame, name):
    return frame.root.find(name)


def group_names(frame, name):
    return [group.name for group in layer_of(frame, name).children]


def drawn(group) -> bool:
    return any(isinstance(node, Path) and len(node.codes) or isinstance(node, Dots) and len(node.centers)
               for node in group.walk())


def points(group) -> np.ndarray:
    return np.concatenate([node.vertices for node in group.walk() if isinstance(node, Path)]
                          + [node.centers for node in group.walk() if isinstance(node, Dots)])


def scale_measures(group, frame_size) -> dict:
    """Lengths a frame-relative default sets, in shorter frame sides: the median stroke
    width, the median dot radius and the diagonal of what is drawn."""
    side = min(frame_size)
    widths = [node.stroke.width for node in group.walk()
              if isinstance(node, Path) and node.stroke is not None and len(node.codes)]
    radii = [radius for node in group.walk() if isinstance(node, Dots) for radius in node.radii]
    extent = np.ptp(points(group), axis=0)
    measures = {"extent": float(np.hypot(*extent)) / side}
    if widths:
        measures["stroke width"] = float(np.median(widths)) / side
    if radii:
        measures["dot radius"] = float(np.median(radii)) / side
    return measures


def test_every_built_in_module_has_its_effects_checked():
    """A module that fails to import drops out of the registry, and so out of this file."""
    modules = {module.name for module in pkgutil.iter_modules(effects.__path__)
               if not module.name.startswith("_") and module.name != "base"}
    assert {effects.get(name).params.__module__.rsplit(".", 1)[1] for name in BUILT_INS} == modules


@built_in
def test_layer_groups_are_the_declared_parts(name, effect_scene, default_shot):
    parts = list(effects.get(name).parts)
    assert group_names(default_shot(name), name) == parts
    # Debug drawing, where an effect has it, is one more group after the parts.
    debug = group_names(effect_scene(name, debug=True).frame(SHOWN), name)
    assert debug in (parts, parts + ["debug"])


@built_in
def test_frames_are_deterministic_random_access_and_follow_the_seed(name, effect_scene):
    # 150 first: a jump back; then 40 right before 41: the sequential case. The small
    # frame keeps the four writers quick; what a frame holds does not depend on its size.
    assert_deterministic(partial(effect_scene, name, frame_size=SMALL), 41, others=(150, 40))


@built_in
def test_cairo_and_resvg_agree(name, default_shot):
    assert_renderers_agree(default_shot(name))


@built_in
@pytest.mark.parametrize("frame_size", SIZES, ids=lambda size: "x".join(map(str, size)))
def test_default_shot_draws_every_part_finite_and_on_screen(name, frame_size, default_shot):
    layer = layer_of(default_shot(name, frame_size), name)
    assert [group.name for group in layer.children] == list(effects.get(name).parts)
    assert [group.name for group in layer.children if not drawn(group)] == []
    assert_finite(layer)
    width, height = frame_size
    margin = 0.1 * min(frame_size)
    x, y = points(layer).T
    on_screen = (x > -margin) & (x < width + margin) & (y > -margin) & (y < height + margin)
    assert on_screen.mean() > 0.85          # pavement's near blocks run past the edges by design


@built_in
@pytest.mark.parametrize("frame_size", SIZES[1:], ids=lambda size: "x".join(map(str, size)))
def test_default_sizes_follow_the_frame(name, frame_size, default_shot):
    """A default in pixels instead of frame units shrinks 2.7 times at 1920x1080."""
    small = scale_measures(layer_of(default_shot(name), name), SIZES[0])
    large = scale_measures(layer_of(default_shot(name, frame_size), name), frame_size)
    assert small.keys() == large.keys()
    for measure, value in small.items():
        assert 0.5 < large[measure] / value < 2, (measure, value, large[measure])


@pytest.mark.parametrize("name", IN_WORLD)
def test_world_layer_renders_under_a_moving_camera(name, effect_scene):
    scene = effect_scene(name, frame_size=SMALL, frames=24, seed=5, camera=ORBIT, space="world")
    for index in (0, 10, 15, 23):
        layer = layer_of(scene.frame(index), name)
        assert [group.name for group in layer.children] == list(effects.get(name).parts), index
        assert drawn(layer), index
        assert_finite(layer)


def _clear_of_underflow(value: float) -> float:
    """Values within a millionth of zero are drawn as a millionth: a frame-sized model
    squares and divides by its lengths, and 1e-308 squared is zero."""
    return value if value == 0 or abs(value) >= 1e-6 else math.copysign(1e-6, value)


def _span(spec, default):
    """The part of a number parameter's declared range the property test draws from:
    from the low bound up to four times the default above it, or twice the frame's
    longer side when the default is relative to the frame. Larger values are legal
    too; they only take longer to draw."""
    if spec.low is None and spec.high is None:
        return None
    reach = 4 * abs(default) if default else 2 * max(SMALL)
    low = spec.low if spec.low is not None else -reach
    high = max(low, 0) + reach
    return low, high if spec.high is None else min(high, spec.high)


def _floats(spec, default):
    span = _span(spec, default)
    if span is None:
        return None
    return st.floats(*span, exclude_min=spec.low_open, allow_nan=False, allow_subnormal=False).map(_clear_of_underflow)


def value_strategy(spec, default):
    """Values for one parameter from its declaration, or None to leave its default
    (points, colours, tables and text have no range to explore)."""
    if spec.kind == "flag":
        return st.booleans()
    if spec.kind == "choice":
        return st.sampled_from(spec.choices)
    if spec.kind == "integer":
        span = _span(spec, default)
        return None if span is None else st.integers(math.ceil(span[0]), math.floor(span[1]))
    if spec.kind == "number":
        return _floats(spec, default)
    if spec.kind == "interval":
        bound = _floats(spec, max(default))
        return st.tuples(bound, bound).map(sorted)
    if spec.kind == "numbers" and default is not None:
        items = [_floats(spec, item) for item in default]
        return None if None in items else st.tuples(*items).map(list)
    return None


@cache
def parameter_strategy(name):
    """Any subset of the effect's explorable parameters, each drawn from its range."""
    model = effects.get(name)
    defaults = model.params()
    explorable = {key: value_strategy(spec, getattr(defaults, key)) for key, spec in model.spec().items()}
    return st.fixed_dictionaries({}, optional={key: value for key, value in explorable.items() if value is not None})


@built_in
@pytest.mark.filterwarnings("ignore::UserWarning")       # advisories such as "light-wind" are fine here
@settings(max_examples=10, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), index=st.integers(0, 500))
def test_any_parameters_in_the_declared_ranges_give_a_finite_frame(name, effect_scene, data, index):
    params = data.draw(parameter_strategy(name), label="params")
    try:
        scene = effect_scene(name, frame_size=SMALL, frames=501, **params)
    except ParamError:                                      # a combination the model rejects
        assume(False)
    frame = scene.frame(index)
    names = group_names(frame, name)
    assert names == [part for part in effects.get(name).parts if part in names]   # parts may be left out, not added
    assert_finite(frame.root)


@built_in
def test_svg_is_valid_svg_11(name, default_shot):
    assert_valid_svg(svg_bytes(default_shot(name, SMALL)))


@built_in
def test_golden_image(name, default_shot, golden):
    golden(name.replace("-", "_") + "_default", default_shot(name, SMALL))
