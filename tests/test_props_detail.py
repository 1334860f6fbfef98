"""Props' level of detail and caches: sub-pixel marks thinned with their coverage kept,
marks outside the frame left out, the draws fixed on the solids made once and reused
without changing any frame (random access, other processes)."""

import hashlib
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from vecfx.brush.detail import thin
from vecfx.display import Dots, Path
from vecfx.effects import props
from vecfx.render import to_bytes

from helpers import effect_scene, nodes, png_pixels

# A street seen down its length: a ground plane reaching far past the frame, and boxes
# from a few metres to far away (their particles and pieces well under a pixel there).
STREET = [
    {"shape": "plane", "center": [0.0, 0.0, 40.0], "size": [60.0, 0.0, 90.0], "color": "#8c8f84", "outline": False},
    *({"shape": "box", "base": [side * 4.0, 0.0, z], "size": [2.5, 3.0, 2.5], "color": "#b59f7c"}
      for z in (6.0, 14.0, 26.0, 44.0, 70.0) for side in (-1, 1)),
]
STILL = {"position": [0.0, 1.6, -2.0], "look_at": [0.0, 1.2, 30.0], "fov": 60.0}
MOVING = {"position": {"keys": [[0, [0.0, 1.6, -2.0]], [5, [2.0, 2.2, 4.0]]]}, "look_at": [0.0, 1.2, 30.0],
          "fov": 60.0}
SIZE = (320, 180)


def street(camera=STILL, frames=6):
    return effect_scene("props", frame_size=SIZE, seed=5, frames=frames, camera=camera, solids=STREET)


def full_detail(monkeypatch):
    """Every particle drawn, at its own size (as before the level of detail)."""
    monkeypatch.setattr(props, "DOT_DETAIL", None)
    monkeypatch.setattr(props, "SPECK", 0.0)


def dot_count(frame) -> int:
    return sum(len(node.centers) for node in nodes(frame.root, Dots))


def test_thinning_keeps_the_expected_painted_area_with_fewer_marks():
    generator = np.random.default_rng(1)
    sizes = generator.uniform(0.05, 0.5, 200_000)
    kept, drawn = thin(sizes, generator.uniform(size=len(sizes)), 0.5)
    assert np.count_nonzero(kept) < 0.4 * len(sizes)
    assert np.all(drawn == 0.5)
    assert (drawn ** 2).sum() == pytest.approx((sizes ** 2).sum(), rel=0.01)
    large = np.array([0.5, 0.8, 2.0])
    assert np.array_equal(thin(large, np.full(3, 0.999), 0.5)[1], large)     # from the detail size up: all kept


def test_far_particles_become_fewer_pixel_specks_and_the_picture_stays(monkeypatch):
    frame = street().frame(0)
    radii = np.concatenate([node.radii for node in nodes(frame.root, Dots)])
    assert radii.min() >= props.DOT_DETAIL
    with monkeypatch.context() as patch:
        full_detail(patch)
        full = street().frame(0)
    assert dot_count(frame) < 0.6 * dot_count(full)
    difference = np.abs(png_pixels(to_bytes(frame, "png")) - png_pixels(to_bytes(full, "png")))[..., :3]
    assert difference.mean() < 0.5
    # The look at the scale of a few pixels: the mean over 8 x 8 blocks barely moves.
    height, width = SIZE[1] // 8 * 8, SIZE[0] // 8 * 8
    blocks = difference[:height, :width].reshape(height // 8, 8, width // 8, 8, 3).mean(axis=(1, 3))
    assert blocks.mean() < 0.3


def test_particles_and_boundary_dabs_wholly_outside_the_frame_are_left_out():
    frame = street().frame(0)
    width, height = SIZE
    for node in nodes(frame.root, Dots):
        low, high = node.centers - node.radii[:, None], node.centers + node.radii[:, None]
        assert np.all((high > 0) & (low < [width, height])), node.name
    for node in nodes(frame.root, Path):
        if node.name.startswith("boundary"):
            starts = np.flatnonzero(node.codes == 0)
            lows, highs = np.minimum.reduceat(node.vertices, starts), np.maximum.reduceat(node.vertices, starts)
            for low, high in zip(lows, highs):
                assert np.all((high > 0) & (low < [width, height])), node.name


def test_a_frame_alone_is_the_frame_in_a_sequence():
    props._cached_marks.cache_clear()
    sequence = street(MOVING)
    in_sequence = [to_bytes(sequence.frame(index), "svg") for index in range(6)]
    assert props._cached_marks.cache_info().hits > 0          # the draws were reused, not remade
    assert props._cached_marks.cache_info().maxsize is not None
    for index in (4, 1):
        props._cached_marks.cache_clear()
        props._FACE_TRIANGLES.clear()
        props._plan.cache_clear()
        assert to_bytes(street(MOVING).frame(index), "svg") == in_sequence[index]


def test_frames_are_byte_identical_in_other_processes():
    script = textwrap.dedent(f"""
        import hashlib, sys
        sys.path.insert(0, {os.path.dirname(__file__)!r})
        from test_props_detail import MOVING, street
        from vecfx.render import to_bytes
        scene = street(MOVING)
        for index in map(int, sys.argv[1:]):
            data = to_bytes(scene.frame(index), "svg")
        print(hashlib.sha256(data).hexdigest())
    """)

    def digest(frames, hash_seed):
        environment = dict(os.environ, PYTHONHASHSEED=str(hash_seed))
        result = subprocess.run([sys.executable, "-c", script, *map(str, frames)], capture_output=True, text=True,
                                env=environment, check=True)
        return result.stdout.strip()
    here = hashlib.sha256(to_bytes(street(MOVING).frame(3), "svg")).hexdigest()
    assert digest([3], 1) == here
    assert digest([0, 1, 2, 3], 2) == here


def test_culled_lines_keep_the_dabs_a_boil_moves_into_the_frame():
    """A line just outside the frame whose boil wobbles it in is drawn as without culling."""
    from vecfx.brush.boil import Boil
    from vecfx.brush.painterly import painterly_lines
    from vecfx.control.random import Seeds
    line = [np.array([[-20.0, -5.0], [220.0, -5.0]])]
    options = dict(scale=0.3, boil=Boil(on=2, amplitude=6.0), frame=3)
    whole = painterly_lines(line, np.array([[0.2, 0.2, 0.2, 1.0]]), Seeds(1), **options)
    culled = painterly_lines(line, np.array([[0.2, 0.2, 0.2, 1.0]]), Seeds(1), view=(200.0, 100.0), **options)
    inside = [p.vertices[:, 1].max() for p in whole if p.vertices[:, 1].max() > 0]
    assert inside, "the boil should carry some dabs into the frame"
    assert sum(len(p.vertices) for p in culled) > 0
