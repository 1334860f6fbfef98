"""Depth-correct composition: nearer props hide the world-space marks behind them, by
clip paths and by leaving out what they wholly cover; props stand in the water."""

import numpy as np
import pytest
import shapely

from vecfx import Scene
from vecfx.camera import Camera
from vecfx.composition import compose, solid_in_frame
from vecfx.display import Color, Dots, Group, Path, polyline
from vecfx.effects import props
from vecfx.params import Reach

WIDTH, HEIGHT = 400, 300
CAMERA = Camera(position=(0.0, 1.0, -10.0), look_at=(0.0, 1.0, 0.0), fov=40.0)


def _box(center, size):
    corners = np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5) for sz in (-0.5, 0.5)])
    return np.asarray(center, dtype=np.float64) + corners * size


def _screen(points):
    return CAMERA.project(np.asarray(points, dtype=np.float64), WIDTH, HEIGHT)


def _wall():
    """A 2 x 2 x 0.4 m box 10 m before the camera, centred on the view axis."""
    return solid_in_frame("street-solid-0", _box([0.0, 1.0, 0.0], [2.0, 2.0, 0.4]), CAMERA, WIDTH, HEIGHT)


def _dots(world, radius=2.0):
    screen, depth, _ = _screen(world)
    return Dots("drops", screen, radius, Color(1, 1, 1, 1), depth=depth)


def _compose(*leaves, solids=None):
    effect = Group("rain", leaves)
    layers = compose([Group("street"), effect], ["world", "world"], [solids or [_wall()], None], CAMERA, WIDTH,
                     HEIGHT)
    return layers[1]


def test_marks_behind_a_prop_are_left_out_and_those_in_front_stay():
    behind, front, aside = [0.0, 1.0, 3.0], [0.0, 1.0, -3.0], [3.0, 1.0, 3.0]
    layer = _compose(_dots([behind, front, aside]))
    (kept,) = layer.children
    assert isinstance(kept, Dots)
    np.testing.assert_allclose(kept.centers, _screen([front, aside])[0])
    np.testing.assert_allclose(kept.depth, _screen([front, aside])[1])


def test_a_mark_across_the_silhouette_is_clipped_by_it():
    wall = _wall()
    edge = wall.outline[:, 0].max()                      # the wall's right edge on screen
    _, depth, _ = _screen([[0.0, 1.0, 3.0]])
    straddling = Dots("drops", [[edge - 2.0, HEIGHT / 2]], 6.0, Color(1, 1, 1, 1), depth=depth)
    layer = _compose(straddling)
    (holdout,) = layer.children
    assert isinstance(holdout, Group) and holdout.name == "drops-behind-street-solid-0"
    assert holdout.children == (straddling,)
    rings = _rings(holdout.clip)
    assert len(rings) == 2                               # the frame, and the wall as a hole
    hole = shapely.Polygon(rings[1])
    assert hole.equals_exact(shapely.Polygon(wall.outline), 1e-9) or hole.symmetric_difference(
        shapely.Polygon(wall.outline)).area < 1e-6
    frame = shapely.Polygon(rings[0])
    assert frame.contains(shapely.box(0, 0, WIDTH, HEIGHT))


@pytest.mark.parametrize("depth, held", [(13.0, True), (7.0, False)])
def test_a_streak_beside_a_prop_that_crosses_it_is_compared_with_its_edge(depth, held):
    """The streak's middle is beside the wall, its end crosses the wall's silhouette."""
    edge = _wall().outline[:, 0].max()
    streak = Path("streaks", [[edge - 10.0, 150.0], [edge + 30.0, 150.0]], [0, 1], depth=[depth])
    (part,) = _compose(streak).children
    assert isinstance(part, Group) == held


def _rings(path: Path):
    starts = list(np.flatnonzero(path.codes == 0)) + [len(path.codes)]
    return [path.vertices[a:b - 1] for a, b in zip(starts, starts[1:])]


def test_one_thing_is_held_out_as_a_whole_and_marks_of_a_path_one_by_one():
    """A ring around a pole (one depth, the pole's) is clipped by the pole; of a path of
    separate streaks, each goes where its own depth says."""
    wall = _wall()
    center_x = wall.outline[:, 0].mean()
    angle = np.linspace(0, 2 * np.pi, 24)
    ring = Path("ring", *polyline(np.stack([center_x + 60 * np.cos(angle), 150 + 20 * np.sin(angle)], -1), True),
                stroke=None, fill=Color(0, 0, 1, 1), depth=10.0)
    (held,) = _compose(ring).children
    assert held.name == "ring-behind-street-solid-0" and held.children == (ring,)

    near, far = [[0.0, 1.0, -2.0], [0.0, 1.5, -2.0]], [[0.5, 1.0, 4.0], [0.5, 1.5, 4.0]]
    (a, b), (c, d) = _screen(near)[0], _screen(far)[0]
    vertices, codes = np.array([a, b, c, d]), np.array([0, 1, 0, 1], dtype=np.uint8)
    streaks = Path("streaks", vertices, codes, depth=[_screen(near)[1][0], _screen(far)[1][0]])
    (kept,) = _compose(streaks).children
    np.testing.assert_allclose(kept.vertices, [a, b])
    assert list(kept.codes) == [0, 1]


def test_only_world_layers_are_reordered_props_first():
    groups = [Group(name) for name in ("sky", "rain", "house", "title", "mist")]
    spaces = ["screen", "world", "world", "screen", "world"]
    solids = [None, None, [_wall()], None, None]
    names = [g.name for g in compose(groups, spaces, solids, CAMERA, WIDTH, HEIGHT)]
    assert names == ["sky", "house", "rain", "title", "mist"]     # world slots 1, 2, 4: props first


def test_screen_space_layers_and_marks_without_depth_are_not_touched():
    wall = _wall()
    center = wall.outline.mean(axis=0)
    plain = Dots("drops", [center], 2.0)
    layers = compose([Group("street"), Group("title", (plain,)), Group("rain", (plain,))],
                     ["world", "screen", "world"], [[wall], None, None], CAMERA, WIDTH, HEIGHT)
    assert layers[1].children == (plain,) and layers[2].children == (plain,)


def _prism(center, radius, sides):
    """A vertical prism of `sides` faces round it, 2 m tall."""
    angle = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = np.stack([radius * np.cos(angle), np.zeros(sides), radius * np.sin(angle)], -1)
    return np.asarray(center, dtype=np.float64) + np.concatenate([ring + [0, -1, 0], ring + [0, 1, 0]])


def _ball(center, radius):
    """Points on a sphere: a hull of hundreds of faces."""
    a, b = np.meshgrid(np.linspace(0, np.pi, 12)[1:-1], np.linspace(0, 2 * np.pi, 24, endpoint=False))
    points = np.stack([np.sin(a) * np.cos(b), np.cos(a), np.sin(a) * np.sin(b)], -1).reshape(-1, 3)
    return np.asarray(center, dtype=np.float64) + radius * np.concatenate([points, [[0, 1, 0], [0, -1, 0]]])


def test_solids_of_every_size_hide_what_is_behind_each_of_them():
    """A box, prisms and a ball side by side (hulls of 12 to 480 triangles; solids of
    unlike size are tested together): each hides the dots on rays through its middle
    behind it and no other; dots before them and behind the gaps between them stay."""
    xs = [-4.0, -2.0, 0.0, 2.0, 4.0]
    shapes = [_box([xs[0], 1.0, 0.0], [1.0, 2.0, 1.0]), _prism([xs[1], 1.0, 0.0], 0.5, 5),
              _prism([xs[2], 1.0, 0.0], 0.5, 18), _prism([xs[3], 1.0, 0.0], 0.5, 20), _ball([xs[4], 1.0, 0.0], 0.5)]
    solids = [solid_in_frame(f"street-solid-{i}", points, CAMERA, WIDTH, HEIGHT) for i, points in enumerate(shapes)]
    assert len({len(solid.planes) for solid in solids}) == 5
    behind = [[1.3 * x, 1.0, 3.0] for x in xs]                      # 13 m away, on the ray through x at 10 m
    shown = [[x, 1.0, -3.0] for x in xs] + [[1.3 * (x + 1.0), 1.0, 3.0] for x in xs[:-1]]
    (kept,) = _compose(_dots(behind + shown, radius=1.0), solids=solids).children
    np.testing.assert_allclose(kept.centers, _screen(shown)[0])


def test_a_solid_reaching_behind_the_camera_is_cut_at_the_near_plane():
    """A wall from 1 m behind the camera to 3 m before it hides what is beyond it, not
    what is between the lens and its cut."""
    wall = solid_in_frame("wall", _box([4.5, 1.0, -9.0], [8.0, 8.0, 4.0]), CAMERA, WIDTH, HEIGHT)
    assert wall is not None and np.all(np.isfinite(wall.outline))
    beyond, between = [2.0, 1.0, -5.0], [0.6, 1.0, -9.95]      # its ray enters the wall 0.04 m from the lens
    layer = _compose(_dots([beyond, between]), solids=[wall])
    (kept,) = layer.children
    np.testing.assert_allclose(kept.depth, [_screen([between])[1][0]])
    assert solid_in_frame("behind", _box([0.0, 1.0, -20.0], [1.0, 1.0, 1.0]), CAMERA, WIDTH, HEIGHT) is None


def test_a_camera_inside_a_solid_is_not_blinded_by_it():
    """props paint nothing of a solid around the lens, so it hides nothing either."""
    assert solid_in_frame("room", _box([0.0, 1.0, -10.0], [2.0, 2.0, 2.0]), CAMERA, WIDTH, HEIGHT) is None


def test_dots_of_many_colours_keep_their_order_when_some_are_held_out():
    """A far dot half behind the wall and a near dot over it: the near one stays on top."""
    edge = _wall().outline[:, 0].max()
    far, near = Color(0, 0, 1, 1).rgba, Color(1, 1, 0, 1).rgba
    _, depth, _ = _screen([[0.0, 1.0, 3.0], [0.0, 1.0, -5.0]])
    dots = Dots("flakes", [[edge - 3.0, 150.0], [edge + 3.0, 150.0]], 6.0, np.array([far, near]), depth=depth)
    parts = _compose(dots).children
    assert [type(p).__name__ for p in parts] == ["Group", "Dots"]        # the far dot first, held out
    np.testing.assert_allclose(parts[1].fill, [near])


def test_dots_of_many_colours_all_behind_the_wall_are_left_out():
    """Every dot wholly hidden: the leaf is left out (winter-village's puff arcs did this)."""
    center = _wall().outline.mean(axis=0)
    colors = np.array([Color(0, 0, 1, 1).rgba, Color(1, 1, 0, 1).rgba])
    dots = Dots("arcs", [center, center + 4.0], 1.0, colors, depth=[13.0, 13.0])
    assert _compose(dots).children == ()


def test_a_leaf_drawn_twice_is_held_out_at_each_place():
    wall = _wall()
    center = wall.outline.mean(axis=0)
    dot = Dots("drops", [center], 2.0, depth=[13.0])
    aside = Group("aside", (dot,), transform=(1.0, 0.0, 0.0, 1.0, 180.0, 0.0))
    layer = _compose(Group("here", (dot,)), aside)
    here, moved = layer.children
    assert here.children == () and moved.children == (dot,)


def test_depths_must_be_finite_and_subpaths_start_with_move():
    with pytest.raises(ValueError, match="finite"):
        Dots("drops", [[0.0, 0.0]], 1.0, depth=[float("nan")])
    with pytest.raises(ValueError, match="MOVE"):
        Path("streaks", [[0, 0], [1, 1], [2, 2], [3, 3]], [1, 1, 0, 1], depth=[5.0])


# --- props in the water ---------------------------------------------------------------

def _solid(**fields):
    return props.validate_solids([fields], Reach())[0]


@pytest.mark.parametrize("shape, extra", [("cylinder", {"radius": 0.2, "height": 3.0}),
                                          ("cone", {"radius": 0.5, "height": 3.0}),
                                          ("box", {"size": [1.0, 3.0, 1.0]})])
def test_a_solid_standing_in_water_ends_at_its_surface(shape, extra):
    item = _solid(shape=shape, base=[0.0, -0.5, 5.0], **extra)
    solid = props.above_water(item, 0.0)
    points = props._points(solid)
    assert points[:, 1].min() == pytest.approx(0.0, abs=1e-12)
    assert points[:, 1].max() == pytest.approx(2.5)
    assert props.above_water(item, 2.6) is None
    if shape == "cone":        # the part above the water is the same cone's tip
        reach = np.linalg.norm(solid.bottom[:, [0, 2]] - [0.0, 5.0], axis=1)
        np.testing.assert_allclose(reach, 0.5 * 2.5 / 3.0, rtol=1e-9)


def test_harbour_poles_sit_in_the_water():
    """harbour-night's poles start half a metre under the water: none of their paint
    lies below the water line's image on screen."""
    from vecfx.scene import load
    scene = load("samples/harbour-night.toml")
    frame = scene.frame(40)
    poles = next(layer for layer in frame.root.children if layer.name == "poles")
    camera, env = scene.camera_at(40), scene.environment_at(40)
    items = next(layer for layer in scene.layers if layer.name == "poles").params["solids"]
    for index, item in enumerate(items[:5]):
        group = next((g for g in poles.find("props").children if g.name == f"solid-{index}"), None)
        assert group is not None
        base = np.array(item.base, dtype=np.float64)
        rim = base + np.stack([item.radius * np.cos(np.linspace(0, 2 * np.pi, 90)), np.full(90, -base[1] + env.water),
                               item.radius * np.sin(np.linspace(0, 2 * np.pi, 90))], -1)
        water_line = camera.project(rim, scene.width, scene.height)[0][:, 1].max()
        lowest = max(float(node.vertices[:, 1].max()) for node in group.walk()
                     if isinstance(node, Path) and node.fill is not None and "wash" in _parents(group, node))
        assert lowest <= water_line + 2.0, (index, lowest, water_line)


def _parents(group, target, trail=()):
    for child in getattr(group, "children", ()):
        if child is target:
            return trail + (group.name,)
        found = _parents(child, target, trail + (group.name,))
        if found:
            return found
    return ()


def _lowest_paint(scene) -> float:
    return max(float(n.vertices[:, 1].max()) for n in scene.frame(0).root.walk()
               if isinstance(n, Path) and len(n.vertices))


@pytest.mark.parametrize("environment, params, cut", [
    ({"water": 0.0}, {}, True),                        # the scene has water: the pole stands in it
    ({"water": 0.0}, {"submerged": True}, False),
    ({}, {}, False),                                   # no water in the scene: nothing is cut
    ({}, {"waterline": 0.0}, True),
])
def test_solids_are_cut_where_the_scene_has_water(environment, params, cut):
    pole = {"shape": "cylinder", "base": [0.0, -1.0, 5.0], "radius": 0.3, "height": 3.0}
    whole = Scene(width=WIDTH, height=HEIGHT, frames=1)
    whole.add_layer("props", space="world", params={"solids": [pole], "submerged": True})
    scene = Scene(width=WIDTH, height=HEIGHT, frames=1, environment=environment)
    scene.add_layer("props", space="world", params={"solids": [pole], **params})
    assert (_lowest_paint(scene) < _lowest_paint(whole) - 10) == cut


# --- a shot: storm-3d's zoom, splashes behind the nearer houses -------------------------

def _storm_frames(index: int):
    """storm-3d at `index` as (props only, props and the street splashes), composed."""
    from vecfx.display import Frame
    from vecfx.scene import load

    scene = load("samples/storm-3d.toml")
    frame = scene.frame(index)
    layers = {layer.name: layer for layer in frame.root.children}
    splashes = Group("street-splashes", (layers["street-splashes"].find("splashes"),))   # not its falling drops
    return scene, *(Frame(frame.width, frame.height, Group("scene", shown), frame.background)
                    for shown in ((layers["street"],), (layers["street"], splashes)))


def _wall_masks(scene, index: int, above: float = 1.0, inset: float = 3.0) -> np.ndarray:
    """Pixels inside the houses' walls from `above` metres up (a splash in front of a
    wall reaches less high), shrunk by `inset` px for the painted edge."""
    camera = scene.camera_at(index)
    street = next(layer for layer in scene.layers if layer.name == "street")
    mask = shapely.Polygon()
    for item in street.params["solids"]:
        if item.shape != "box" or item.size[1] < 2.0:          # the houses' walls
            continue
        raised = props.validate_solids([{"shape": "box", "base": [item.base[0], above, item.base[2]],
                                         "size": [item.size[0], item.size[1] - above, item.size[2]]}], Reach())[0]
        screen, depth, _ = camera.project(props._points(props.build(raised)), scene.width, scene.height)
        if depth.min() > 0.5:
            mask = mask.union(shapely.MultiPoint(screen).convex_hull.buffer(-inset))
    ys, xs = np.mgrid[0:scene.height, 0:scene.width]
    return shapely.contains_xy(mask, xs.ravel() + 0.5, ys.ravel() + 0.5).reshape(scene.height, scene.width)


def _pixels(frame, renderer: str, tool=None):
    from vecfx import render

    from helpers import png_pixels, resvg_pixels
    if renderer == "png":
        return png_pixels(render.png_bytes(frame))
    if renderer == "svg":
        return resvg_pixels(frame)
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory() as folder:
        pdf = f"{folder}/frame.pdf"
        with open(pdf, "wb") as handle:
            handle.write(render.pdf_bytes(frame))
        subprocess.run([tool, "-png", "-r", "72", "-singlefile", pdf, f"{folder}/page"], check=True)
        with open(f"{folder}/page.png", "rb") as handle:
            return png_pixels(handle.read())


@pytest.mark.parametrize("renderer", ["png", "svg"])
def test_no_splash_shows_through_a_nearer_house(renderer):
    _no_splash_through_houses(renderer)


@pytest.mark.system_tools
def test_no_splash_shows_through_a_nearer_house_in_pdf(pdftoppm):
    _no_splash_through_houses("pdf", pdftoppm)


def _no_splash_through_houses(renderer, tool=None):
    index = 100
    scene, houses, with_splashes = _storm_frames(index)
    walls = _wall_masks(scene, index)
    assert walls.sum() > 20_000                                  # the zoom: walls fill much of the frame
    behind = [n for n in with_splashes.root.walk() if "-behind-" in n.name]
    assert behind, "splashes behind the walls are held out"
    plain, splashed = _pixels(houses, renderer, tool), _pixels(with_splashes, renderer, tool)
    changed = np.abs(splashed - plain).max(axis=-1) > 24
    assert changed.sum() > 1000                                  # splashes are drawn on the open street
    assert changed[walls].mean() < 0.002, changed[walls].sum()
