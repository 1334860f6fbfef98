import math

import numpy as np
import pytest

import vecfx
from vecfx.camera import Camera, CameraRig, clip_segments, orbit, zoom


def test_projection_hand_computed():
    camera = Camera(position=(0, 0, -10), look_at=(0, 0, 0), up=(0, 1, 0), fov=90)
    screen, depth, visible = camera.project([[0, 0, 0], [10, 0, 0], [0, 5, 0], [0, 0, -20]], 200, 100)
    focal = 50.0  # half height / tan(45°)
    np.testing.assert_allclose(screen[0], [100, 50])
    np.testing.assert_allclose(screen[1], [100 + focal * 10 / 10, 50])
    np.testing.assert_allclose(screen[2], [100, 50 - focal * 5 / 10])   # world up is screen up
    np.testing.assert_allclose(depth[:3], 10)
    assert list(visible) == [True, True, True, False]
    assert np.all(np.isfinite(screen))


def test_points_behind_or_on_the_camera_never_give_nan():
    camera = Camera(position=(0, 0, 0), look_at=(0, 0, 1))
    screen, depth, visible = camera.project(np.array([[0, 0, 0], [1, 1, -5], [0, 0, 1e-9]]), 64, 64)
    assert np.all(np.isfinite(screen)) and not visible.any()


def test_scale_falls_with_depth():
    camera = Camera(fov=60)
    assert camera.scale_at(2.0, 400) == pytest.approx(2 * camera.scale_at(4.0, 400))


def test_clip_segments_to_near_plane():
    camera = Camera(position=(0, 0, 0), look_at=(0, 0, 1))
    a, b, keep = clip_segments([[0, 0, -5], [0, 0, -5]], [[0, 0, 5], [0, 0, -1]], camera, near=0.5)
    assert list(keep) == [True, False]
    np.testing.assert_allclose(a[0], [0, 0, 0.5])
    np.testing.assert_allclose(b[0], [0, 0, 5])


def test_keyframed_rig_orbit_and_zoom():
    rig = CameraRig.from_table({"position": {"keys": [[0, [0, 2, -10]], [10, [10, 2, 0]]], "easing": "linear"},
                                "fov": {"keys": [[0, 40], [10, 20]], "easing": "smooth"}})
    assert rig.at(5).position == pytest.approx((5, 2, -5))
    assert rig.at(5).fov == pytest.approx(30)
    circling = orbit((0, 0, 0), 10, 3, 0, 90, 0, 30)
    assert circling.at(0).position == pytest.approx((0, 3, -10))
    assert circling.at(30).position == pytest.approx((10, 3, 0), abs=1e-9)
    distances = [math.dist(circling.at(f).position[::2], (0, 0)) for f in range(0, 31, 3)]
    assert max(distances) - min(distances) < 0.2
    assert zoom(circling, 40, 10, 0, 30).at(30).fov == 10


@pytest.mark.parametrize("table, key", [({"fov": 500}, "camera.fov"), ({"position": [1, 2]}, "camera.position"),
                                        ({"lens": 3}, "camera.lens"), ({"position": [0, 0, 0]}, "camera")])
def test_bad_camera_tables(table, key):
    with pytest.raises((vecfx.effects.ParamError, ValueError)) as caught:
        CameraRig.from_table(table)
    assert str(caught.value).startswith(key)


def test_scene_gives_effects_the_camera_of_the_frame(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[camera]\nposition = { keys = [[0, [0, 2, -10]], [10, [0, 4, -10]]] }\nfov = 35\n"
                    "[[layer]]\neffect = 'river'\n")
    scene = vecfx.load(path)
    context = scene.context(scene.layers[0], 5)
    assert context.camera.position == pytest.approx((0, 3, -10)) and context.camera.fov == 35
    bad = tmp_path / "bad.toml"
    bad.write_text("[camera]\nfov = 0\n")
    with pytest.raises(vecfx.SceneError) as caught:
        vecfx.load(bad)
    assert caught.value.problems[0][0] == "camera.fov"


def test_camera_axes_stay_read_only_through_pickle():
    import pickle

    camera = Camera(position=(1.0, 2.0, -6.0))
    axes = camera.basis()
    restored = pickle.loads(pickle.dumps(camera))
    assert restored == camera
    for before, after in zip(axes, restored.basis()):
        assert not after.flags.writeable and np.array_equal(before, after)


def test_a_rig_flying_through_its_target_is_refused_at_that_frame():
    table = {"position": {"keys": [[0, [0, 0, -10]], [20, [0, 0, 10]]]}, "look_at": [0, 0, 0]}
    rig = CameraRig.from_table(table)                 # frame 0 alone is fine
    assert len(rig.tracks()) == 1
    with pytest.raises(vecfx.effects.ParamError) as caught:
        rig.check(range(20))
    assert caught.value.key == "camera.look_at" and "at frame 10" in caught.value.reason
    with pytest.raises(vecfx.effects.ParamError):
        vecfx.Scene(width=64, height=64, frames=20, camera=table)
    vecfx.Scene(width=64, height=64, frames=10, camera=table)       # the shot ends before the camera gets there


def speeds(rig: CameraRig, frames) -> np.ndarray:
    """World distance the camera travels into each of `frames` from the frame before."""
    positions = np.array([rig.at(f).position for f in frames])
    return np.linalg.norm(np.diff(positions, axis=0), axis=1)


def test_orbit_eases_in_and_out_without_a_hitch_at_its_keys():
    circling = orbit((0, 0, 0), 10, 3, 0, 90, 0, 30, steps=6)       # a key every 6 frames
    quarter = np.arange(0.0, 30.01, 0.25)
    speed = speeds(circling, quarter)
    assert speed[0] < 0.02 * speed.max() and speed[-1] < 0.02 * speed.max()   # starts and stops gently
    # Continuous speed: no step between neighbouring quarter frames, keys included (a
    # linear track changes speed by a third of its peak at each key of this orbit).
    assert np.abs(np.diff(speed)).max() < 0.05 * speed.max()
    distances = [math.dist(circling.at(f).position[::2], (0, 0)) for f in quarter]
    assert max(distances) - min(distances) < 0.2


def test_storm_camera_moves_with_continuous_speed():
    scene = vecfx.load("samples/storm-3d.toml")
    rig = scene.camera_rig
    speed = speeds(rig, np.arange(0.0, 107.01, 0.5))
    assert speed[:60].max() == 0.0                                        # stands until frame 30
    moving = speed[60:156]                                                # frames 30-78
    assert moving[0] < 0.05 * moving.max() and moving[-1] < 0.05 * moving.max()
    assert np.abs(np.diff(moving)).max() < 0.06 * moving.max()

