"""The water jet's rules (docs/models.md, section jet) measured on the display list."""

import numpy as np
import pytest

import vecfx
from vecfx.display import CLOSE, MOVE
from vecfx.effects import ParamError

from helpers import assert_deterministic

WIDTH, HEIGHT = 500, 400


def jet_scene(seed=7, width=WIDTH, height=HEIGHT, frames=60, debug=True, **params):
    scene = vecfx.Scene(width=width, height=height, frames=frames, seed=seed, background="#8fbfe0")
    scene.add("jet", debug=debug, **params)
    return scene


def part(frame, name):
    return frame.root.find(f"jet/{name}")


def skeleton(frame):
    return np.asarray(part(frame, "debug").find("skeleton-samples").centers)


def arc_position(points, line):
    """Arc-length position (in samples) of each point's projection onto the polyline."""
    a, b = line[:-1], line[1:]
    d = b - a
    u = np.clip(np.einsum("pkd,kd->pk", points[:, None] - a[None], d) / np.einsum("kd,kd->k", d, d), 0, 1)
    nearest = a[None] + u[..., None] * d[None]
    k = np.argmin(np.linalg.norm(nearest - points[:, None], axis=-1), axis=1)
    return k + u[np.arange(len(points)), k]


def subpath_ends(path):
    """(S, 2, 2) first and last vertex of each subpath."""
    starts = np.flatnonzero(path.codes == MOVE)
    ends = np.r_[starts[1:], len(path.codes)] - 1
    return np.stack([path.vertices[starts], path.vertices[ends]], axis=1)


def wave_ends(frame):
    return np.concatenate([subpath_ends(p) for p in part(frame, "waves").children if p.name.startswith("wave-lines")])


def drop_heads(frame):
    return np.concatenate([p.vertices[p.codes == MOVE] for p in part(frame, "drops").children])


def test_width_grows_from_nozzle_to_end():
    # The boundaries, on a jet that never tears: its waves span them all the way.
    frame = jet_scene(breakup_start=1.0, breakup_end=1.0).frame(10)
    ends = wave_ends(frame)
    where = arc_position(ends.mean(axis=1), skeleton(frame))
    width = np.linalg.norm(ends[:, 0] - ends[:, 1], axis=-1)
    order = np.argsort(where)
    inner = order[(where[order] > 14) & (where[order] < 145)]
    assert len(inner) >= 8
    assert np.all(np.diff(width[inner]) > 0)
    assert width[inner[-1]] > 2 * width[inner[0]]


def subpaths(path):
    """(vertices, closed) of each subpath: its start, then three vertices per cubic."""
    starts = np.flatnonzero(path.codes == MOVE)
    ends = np.r_[starts[1:], len(path.codes)]
    return [(path.vertices[a:b - 1], True) if path.codes[b - 1] == CLOSE else (path.vertices[a:b], False)
            for a, b in zip(starts, ends)]


def curve_points(vertices, per_segment=12):
    """Points along a chain of cubics."""
    t = np.linspace(0.0, 1.0, per_segment, endpoint=False)[:, None, None]
    p0, p1, p2, p3 = vertices[3 * np.arange((len(vertices) - 1) // 3)[:, None] + np.arange(4)].transpose(1, 0, 2)
    points = (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t * t * p2 + t ** 3 * p3
    return np.concatenate([points.transpose(1, 0, 2).reshape(-1, 2), vertices[-1:]])


def across_offsets(points, line):
    """(skeleton position in samples, signed distance left of the skeleton) of each point."""
    where = arc_position(points, line)
    low = np.clip(np.floor(where).astype(int), 0, len(line) - 2)
    tangent = line[low + 1] - line[low]
    tangent /= np.linalg.norm(tangent, axis=-1, keepdims=True)
    on_line = line[low] + tangent * (where - low)[:, None]
    normal = np.stack([tangent[:, 1], -tangent[:, 0]], axis=-1)
    return where, np.einsum("pd,pd->p", points - on_line, normal)


def body_pieces(frame):
    """(points along the outline, skeleton positions, offsets across) of each body piece."""
    line = skeleton(frame)
    pieces = []
    for vertices, closed in subpaths(part(frame, "body").find("body-fill")):
        assert closed
        points = curve_points(vertices)
        pieces.append((points, *across_offsets(points, line)))
    return pieces


def closed_drops(frame):
    """Outline points of every filled drop, loose or riding a wave."""
    leaves = [leaf for group in ("waves", "drops") for leaf in part(frame, group).children
              if leaf.name in ("wave-drops", "drop-shapes")]
    return [curve_points(vertices) for leaf in leaves for vertices, closed in subpaths(leaf) if closed]


def aspect(points):
    """Length over width of a shape: its extents along and across its principal axis."""
    centred = points - points.mean(axis=0)
    _, _, axes = np.linalg.svd(centred, full_matrices=False)
    extent = np.ptp(centred @ axes.T, axis=0)
    return extent[0] / extent[1]


def test_body_tears_into_more_and_smaller_pieces_toward_the_end():
    scene = jet_scene()
    thirds = np.zeros((3, 2))             # per third of the skeleton: pieces, summed length
    frames = range(0, 40, 3)
    for t in frames:
        pieces = body_pieces(scene.frame(t))
        near = [where for _, where, _ in pieces if where.min() < 0.3 * 159]
        assert len(near) == 1 and near[0].min() < 1 and near[0].max() > 0.3 * 159   # whole by the nozzle
        for _, where, _ in pieces:
            third = min(int(3 * where.mean() / 159), 2)     # by the piece's middle
            thirds[third] += 1, np.ptp(where)
    per_frame = thirds[:, 0] / len(frames)
    mean_length = thirds[:, 1] / np.maximum(thirds[:, 0], 1)
    assert per_frame[2] >= 3 and per_frame[2] > 1.5 * per_frame[1]
    assert mean_length[2] < 0.6 * mean_length[1] and mean_length[2] < 14     # shorter than a wavelength


def bite_centres(frame):
    """Skeleton positions (samples) where the whole body's thickness dips below 75% of its
    largest within a wavelength: bites that have not torn through."""
    _, where, offset = min(body_pieces(frame), key=lambda piece: piece[1].min())     # the nozzle piece
    bins = np.arange(2, int(where.max()) - 2)
    thickness = np.array([np.ptp(offset[np.abs(where - b) < 0.6]) for b in bins])
    local = np.array([thickness[max(0, k - 14):k + 15].max() for k in range(len(bins))])
    dips = thickness < 0.75 * local
    edges = np.flatnonzero(np.diff(np.r_[0, dips.astype(int), 0]))
    return np.array([bins[a:b][np.argmin(thickness[a:b])] for a, b in zip(edges[::2], edges[1::2])])


def test_partial_breaks_bite_part_way_across_and_travel_with_the_water():
    scene = jet_scene(gaps=1.0, breakup_start=0.2, breakup_end=0.9)
    before, after = bite_centres(scene.frame(6)), bite_centres(scene.frame(7))
    assert len(before) >= 3 and np.all(before > 0.2 * 159)
    # A frame later each bite sits `speed` samples on (the last may have torn through).
    steps = [after[np.argmin(np.abs(after - b - 2.0))] - b for b in before[:-1]]
    np.testing.assert_allclose(steps, 2.0, atol=1.0)


def test_every_break_is_outlined():
    for t in (4, 17, 30):
        frame = jet_scene().frame(t)
        fills = subpaths(part(frame, "body").find("body-fill"))
        lines = subpaths(part(frame, "body").find("body-outline"))
        assert len(fills) == len(lines) >= 3
        cut = 0
        for (fill, _), (line, _) in zip(fills, lines, strict=True):
            if len(line) == len(fill):          # a torn piece: outlined all round, as it is filled
                np.testing.assert_allclose(line, fill, atol=1e-9)
            else:                               # the nozzle piece: all but the cut across the nozzle
                np.testing.assert_allclose(line, fill[:-3], atol=1e-9)
                cut += 1
        assert cut == 1


def test_drops_are_teardrops_not_needles():
    ratios = [aspect(points) for t in (5, 20) for points in closed_drops(jet_scene().frame(t))]
    assert len(ratios) > 40
    assert 2.0 < np.median(ratios) < 3.5 and max(ratios) < 4.0


def test_the_jet_ends_in_drops_not_a_rounded_end():
    scene = jet_scene()
    for t in (3, 14, 27):
        frame = scene.frame(t)
        width = jet_scene(breakup_start=1.0, breakup_end=1.0).frame(t)
        # Near the end no piece of the body is more than a third of the jet's width thick.
        end_width = np.ptp(np.concatenate([offset[where > 150] for _, where, offset in body_pieces(width)]))
        tail = [np.ptp(offset[where > 144]) for _, where, offset in body_pieces(frame) if np.any(where > 144)]
        assert max(tail, default=0.0) < 0.4 * end_width
        where = arc_position(drop_heads(frame), skeleton(frame))
        assert np.sum(where > 144) >= 5                # drops go on to the end


def test_more_drops_in_the_far_half():
    scene = jet_scene()
    near = far = 0
    for t in (0, 7, 19, 33):
        frame = scene.frame(t)
        line = skeleton(frame)
        where = arc_position(drop_heads(frame), line) / (len(line) - 1)
        near += int(np.sum(where < 0.5))
        far += int(np.sum(where >= 0.5))
    assert far > 2.5 * near > 0


@pytest.mark.parametrize("speed", [1.0, 2.0, 5.0])
def test_waves_advance_speed_per_frame(speed):
    scene = jet_scene(speed=speed)
    steps = []
    for t in (5, 21):
        before, after = scene.frame(t), scene.frame(t + 1)
        line = skeleton(before)
        p0 = np.sort(arc_position(wave_ends(before).mean(axis=1), line))
        p1 = np.sort(arc_position(wave_ends(after).mean(axis=1), line))
        for p in p0[(p0 > 3) & (p0 < len(line) - 20)]:
            steps.append(p1[np.argmin(np.abs(p1 - p - speed))] - p)
    assert len(steps) > 10
    np.testing.assert_allclose(steps, speed, atol=0.05)


def test_sweeping_points_blend_toward_skeleton_end():
    start = [[40, 330], [200, 120], [420, 200]]
    end = [[40, 330], [260, 80], [470, 120]]
    scene = jet_scene(points=start, skeleton_end=end, frames=11)
    first, last = skeleton(scene.frame(0)), skeleton(scene.frame(10))
    np.testing.assert_allclose(first[-1], start[-1], atol=1e-6)
    np.testing.assert_allclose(last[-1], end[-1], atol=1e-6)


def test_deterministic_with_random_access_and_seeds_differ():
    assert_deterministic(lambda **seed: jet_scene(direction={"keys": [[0, 30.0], [20, 60.0]]}, **seed), 11,
                         others=range(11), seeds=(4, 5))


@pytest.mark.parametrize("bad", [dict(speed=8.0), dict(wavelength=1), dict(drop_width=0.0),
                                 dict(breakup_start=0.6, breakup_end=0.5),
                                 dict(skeleton_end=[[0, 0], [1, 1]]), dict(direction="up"),
                                 dict(points=[[0, 0], [1, 1]], skeleton_end=[[0, 0], [1, 1], [2, 2]])])
def test_invalid_parameters_are_rejected(bad):
    with pytest.raises(ParamError):
        jet_scene(**bad)

