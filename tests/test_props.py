"""Painterly 3D props: projection, painter's order, back-face culling, lighting, still and
moving cameras, ellipsoid value regions, bad input."""

from functools import partial

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import vecfx
from vecfx.camera import Camera
from vecfx.display import Dots, Path
from vecfx.effects import ParamError
from vecfx.effects.props import build, cap_region, face_colors, front_faces, validate_solids
from vecfx.render import to_bytes

from helpers import nodes

BOX = {"shape": "box", "center": [0.0, 0.0, 0.0], "size": [2.0, 2.0, 2.0], "color": "#c09060"}
STRAIGHT = {"position": [0.0, 0.0, -10.0], "look_at": [0.0, 0.0, 0.0], "fov": 90.0}


@pytest.fixture(scope="module")
def props_scene(effect_scene):
    """Props seen straight on from 10 m, in a small square frame."""
    return partial(effect_scene, "props", frame_size=(180, 180), seed=3, frames=8, camera=STRAIGHT)


def props_group(frame):
    return frame.root.children[0].children[0]


def all_vertices(group):
    arrays = [node.vertices for node in nodes(group, Path)] + [node.centers for node in nodes(group, Dots)]
    return np.concatenate(arrays) if arrays else np.empty((0, 2))     # nothing in view draws nothing


def test_box_corners_project_to_hand_computed_points(props_scene):
    # fov 90 at 180 px: focal 90 px; the front face z = -1 stands 9 m from the camera.
    camera = Camera(**{k: tuple(v) if isinstance(v, list) else v for k, v in STRAIGHT.items()})
    solid = build(validate_solids([BOX])[0])
    front = solid.faces[front_faces(solid, camera.position)[0]]
    screen, depth, visible = camera.project(front, 180, 180)
    assert visible.all() and np.allclose(depth, 9.0)
    assert np.allclose(np.sort(np.unique(np.round(screen[:, 0], 6))), [90 - 10, 90 + 10])
    assert np.allclose(np.sort(np.unique(np.round(screen[:, 1], 6))), [90 - 10, 90 + 10])
    # The painted face sits on those corners (wobble and bleed stay within a few px).
    wash = props_group(props_scene(solids=[BOX]).frame(0)).children[0].children[0]
    vertices = np.concatenate([p.vertices for p in wash.children])
    assert np.allclose(vertices.min(axis=0), [80, 80], atol=3.0)
    assert np.allclose(vertices.max(axis=0), [100, 100], atol=3.0)


def test_back_faces_are_culled():
    solid = build(validate_solids([BOX])[0])
    assert len(front_faces(solid, (0.0, 0.0, -10.0))) == 1          # straight on: the front only
    assert len(front_faces(solid, (0.0, 3.0, -10.0))) == 2          # from above: front and top
    assert len(front_faces(solid, (6.0, 5.0, -10.0))) == 3          # a corner view
    faces = front_faces(solid, (6.0, 5.0, -10.0))
    assert set(faces) == {1, 3, 4}                                  # +x, +y, -z
    roof = build(validate_solids([{"shape": "roof", "base": [0, 0, 0], "size": [3, 1, 2]}])[0])
    assert front_faces(roof, (0.0, 5.0, -10.0)) == [0]               # the front slope
    assert sorted(front_faces(roof, (0.0, 30.0, -1.0))) == [0, 1]    # both slopes from high above
    assert front_faces(roof, (-10.0, 0.5, 0.0)) == [2]               # the gable end at eave height


def test_near_solid_is_painted_after_far_one(props_scene):
    near = dict(BOX, center=[1.0, 0.0, -2.0])
    far = dict(BOX, center=[-1.0, 0.0, 6.0], color="#6080a0")
    names = [g.name for g in props_group(props_scene(solids=[near, far]).frame(0)).children]
    assert names == ["solid-1", "solid-0"]
    names = [g.name for g in props_group(props_scene(solids=[far, near]).frame(0)).children]
    assert names == ["solid-0", "solid-1"]


def test_plane_is_painted_first_and_solids_behind_the_camera_are_left_out(props_scene):
    ground = {"shape": "plane", "center": [0, -1, 0], "size": [40, 0, 40], "outline": False}
    behind = dict(BOX, center=[0.0, 0.0, -14.0])
    names = [g.name for g in props_group(props_scene(solids=[BOX, ground, behind]).frame(0)).children]
    assert names == ["solid-1", "solid-0"]
    assert np.isfinite(all_vertices(props_group(props_scene(solids=[BOX, ground]).frame(0)))).all()


def test_lit_face_is_brighter_than_the_face_turned_away():
    camera = Camera((0.0, 0.0, -10.0), (0.0, 0.0, 0.0))
    item = validate_solids([dict(BOX, rotation=45.0)])[0]
    colors = face_colors(item, camera, light=(1.0, 0.2, 0.0))
    assert set(colors) == {0, 4}            # -x and -z faces turned toward the camera
    lit, away = colors[4], colors[0]        # -z now faces +x (toward the light), -x faces away
    assert lit[:3].sum() > away[:3].sum() + 0.3


def test_scene_light_is_followed_unless_the_layer_sets_its_own(props_scene):
    def face_fills(environment=None, **params):
        s = props_scene(frame_size=(160, 128), seed=1, environment=environment, solids=[dict(BOX, rotation=45.0)],
                        **params)
        return [p.fill.rgba for p in nodes(props_group(s.frame(0)).children[0].children[0], Path)][:2]
    from_right, from_left = face_fills({"light": [1, 0.2, 0]}), face_fills({"light": [-1, 0.2, 0]})
    assert from_right != from_left
    assert face_fills({"light": [1, 0.2, 0]}, light=(-1, 0.2, 0)) == from_left


def test_still_camera_gives_identical_frames(props_scene):
    solids = [BOX, {"shape": "cylinder", "base": [2, -1, 1], "radius": 0.5, "height": 2},
              {"shape": "ellipsoid", "center": [-2.5, 0, 0], "radius": 0.8}]
    s = props_scene(solids=solids, camera={"position": [1, 2, -9], "look_at": [0, 0, 0]})
    assert to_bytes(s.frame(0), "png") == to_bytes(s.frame(5), "png")
    assert to_bytes(s.frame(2), "svg") == to_bytes(props_scene(solids=solids, camera={"position": [1, 2, -9],
                                                                         "look_at": [0, 0, 0]}).frame(2), "svg")


def test_moving_camera_renders_without_nan_and_keeps_the_strokes(props_scene):
    solids = [BOX, {"shape": "cone", "base": [2, -1, 1], "radius": 0.7, "height": 2.5},
              {"shape": "ellipsoid", "center": [-2.5, 0, 0], "size": [1.2, 1.6, 1.0]},
              {"shape": "plane", "center": [0, -1, 0], "size": [30, 0, 30], "outline": False},
              {"shape": "roof", "base": [0, 1, 0], "size": [2.4, 1, 2.4], "rotation": 30}]
    camera = {"position": {"keys": [[0, [-6, 3, -9]], [7, [6, 1, -4]]], "easing": "smooth"},
              "look_at": [0, 0, 0], "fov": {"keys": [[0, 50], [7, 30]]}}
    s = props_scene(solids=solids, camera=camera, frame_size=(200, 150))
    counts = []
    for t in range(0, 8, 2):
        group = props_group(s.frame(t))
        assert np.isfinite(all_vertices(group)).all()
        counts.append(len(group.children))
    assert min(counts) >= 4


def test_a_camera_move_reprojects_the_same_strokes(props_scene):
    # Face edges are cut into pieces in world space and every resampling count is pinned
    # to them, so a pan changes where the strokes land, not how many there are.
    solids = [dict(BOX, rotation=30.0), {"shape": "roof", "base": [0, 1, 0], "size": [2.4, 1, 2.4], "rotation": 30}]
    camera = {"position": {"keys": [[0, [-1.5, 2.5, -9]], [7, [1.5, 2.0, -8]]]}, "look_at": [0, 0.5, 0]}
    s = props_scene(solids=solids, camera=camera, frame_size=(240, 180))

    def strokes(t):
        group = props_group(s.frame(t))
        return {(solid.name, part.name): [len(p.vertices) for p in nodes(part, Path)]
                for solid in group.children for part in solid.children if part.name in ("wash", "boundaries")}
    first = strokes(0)
    counts = {key: sum(value) for key, value in first.items()}
    for t in range(1, 8):
        assert {key: sum(value) for key, value in strokes(t).items()} == counts


def test_boil_redraws_on_its_beat_only(props_scene):
    s = props_scene(solids=[BOX, {"shape": "ellipsoid", "center": [-2.5, 0, 0], "radius": 0.8}],
                    boil={"on": 2, "amplitude": 1.0})
    assert to_bytes(s.frame(0), "svg") == to_bytes(s.frame(1), "svg")
    assert to_bytes(s.frame(1), "svg") != to_bytes(s.frame(2), "svg")


SOLID = st.fixed_dictionaries({
    "shape": st.sampled_from(["box", "roof", "plane", "cylinder", "cone", "ellipsoid"]),
    "x": st.floats(-6, 6), "z": st.floats(-8, 12), "a": st.floats(0.05, 3), "b": st.floats(0.05, 3),
    "rotation": st.floats(-180, 180)})


def _solid(spec):
    base = [spec["x"], 0.0, spec["z"]]
    if spec["shape"] in ("cylinder", "cone"):
        return {"shape": spec["shape"], "base": base, "radius": spec["a"], "height": spec["b"],
                "rotation": spec["rotation"]}
    return {"shape": spec["shape"], "base": base, "size": [spec["a"], spec["b"], spec["a"] * 0.7],
            "rotation": spec["rotation"]}


@settings(max_examples=15, deadline=None)
@given(st.lists(SOLID, min_size=1, max_size=4), st.floats(-8, 8), st.floats(0.3, 6))
def test_any_solids_from_any_camera_render_finite(props_scene, specs, camera_x, camera_y):
    camera = {"position": [camera_x, camera_y, -9.0], "look_at": [0.0, 0.5, 0.0], "fov": 50.0}
    solids = [_solid(spec) for spec in specs]
    group = props_group(props_scene(solids=solids, camera=camera, frame_size=(120, 90)).frame(0))
    drawn = [g for g in group.children]
    assert len({g.name for g in drawn}) == len(drawn)
    assert np.isfinite(all_vertices(group)).all()          # vacuously true only when nothing is in view


def test_ellipsoid_regions_lie_on_the_sphere_inside_both_caps():
    axis = np.array([0.3, 0.9, -0.3]) / np.linalg.norm([0.3, 0.9, -0.3])
    eye = np.array([0.0, 0.2, -1.0]) / np.linalg.norm([0.0, 0.2, -1.0])
    region = cap_region(axis, 0.0, eye, 0.1)
    assert np.allclose(np.linalg.norm(region, axis=1), 1.0)
    assert (region @ axis > -1e-9).all() and (region @ eye > 0.1 - 1e-9).all()
    assert cap_region(axis, 0.0, -axis, 0.2) is None                 # lit side wholly hidden
    assert len(cap_region(eye, 0.5, eye, 0.1)) == 18                  # lit spot wholly in view
    # A slightly moved eye moves the boundary slightly, with the same points.
    nudged = eye + np.array([0.01, 0.0, 0.0])
    moved = cap_region(axis, 0.0, nudged / np.linalg.norm(nudged), 0.1)
    assert moved.shape == region.shape and np.abs(moved - region).max() < 0.05


def test_the_default_yard_has_many_solids(effect_scene):
    assert len(props_group(effect_scene("props", frame_size=(160, 128), seed=5).frame(0)).children) >= 10


@pytest.mark.parametrize("solids, key", [
    ([BOX, {"shape": "pyramid", "center": [0, 0, 0]}], "solids[1].shape"),
    ([BOX, {"shape": "box", "center": [0, 0, 0]}], "solids[1].size"),
    ([{"shape": "box", "center": [0, 0, 0], "base": [0, 0, 0], "size": [1, 1, 1]}], "solids[0].center"),
    ([{"shape": "cone", "base": [0, 0, 0], "radius": 1}], "solids[0].height"),
    ([{"shape": "cylinder", "base": [0, 0, 0], "radius": -1, "height": 1}], "solids[0].radius"),
    ([{"shape": "box", "center": [0, 0], "size": [1, 1, 1]}], "solids[0].center"),
    ([{"shape": "box", "center": [0, 0, 0], "size": [1, 0, 1]}], "solids[0].size"),
    ([{"shape": "ellipsoid", "center": [0, 0, 0]}], "solids[0].size"),
    ([{"shape": "box", "center": [0, 0, 0], "size": [1, 1, 1], "colour": "red"}], "solids[0].colour"),
])
def test_bad_solids_name_the_item(solids, key, props_scene):
    with pytest.raises(ParamError) as error:
        props_scene(solids=solids)
    assert key in str(error.value) and "params.solids" in error.value.key


@pytest.mark.parametrize("name", ["harbour-night", "storm-3d", "winter-village", "campfire-river"])
def test_composed_samples_load(name):
    from pathlib import Path as FilePath
    loaded = vecfx.load(FilePath(__file__).parent.parent / "samples" / f"{name}.toml")
    assert loaded.frames >= 96 and (loaded.width, loaded.height) == (1280, 720)
    assert any(layer.effect == "props" and layer.space == "world" for layer in loaded.layers)


def test_props_is_world_only():
    s = vecfx.Scene(width=160, height=128, frames=2)
    with pytest.raises(ParamError, match="space"):
        s.add("props", solids=[BOX])
