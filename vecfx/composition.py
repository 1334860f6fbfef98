"""Depth-correct composition of a frame's layers: nearer props hide the effect marks
behind them.

World-space `props` layers paint opaque solids; every other world-space layer's leaves
carry the camera depth of their marks (`Path.depth`, `Dots.depth`). The scene composes
the world-space layers props first (in file order among themselves, each sorted by
depth inside), then the world-space effect layers (in file order), each cut where a
nearer solid covers it: a mark whose ray from the camera meets a solid before the mark
is behind that solid. A mark wholly inside such a solid's silhouette is left out; one
the silhouette only partly covers is moved into a holdout group whose clip path is the
frame with the silhouettes as holes — vector clipping, no raster mask, so what a
compositor receives stays editable. Screen-space layers keep their slots in file order.

A mark is one dot, one subpath of a leaf with a depth per subpath, or a whole leaf with
one depth. Each is compared with a solid whose silhouette touches its box at one probe:
its anchor (a dot's centre, the mean of its points) where the silhouette covers that,
else the silhouette's point nearest to the anchor; the solid hides the mark when the ray
through the probe meets the solid nearer than the mark's depth. A large surface that is
one leaf (a river body) gives the depth it has where solids stand on it (its farthest:
whatever stands on the ground and covers it on screen is in front of it). Planes are
ground, not occluders; props layers among themselves keep file order.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import shapely
from scipy.spatial import ConvexHull, QhullError

from .camera import Camera
from .display import CLOSE, LINE, MOVE, Dots, Group, Path

# A mark this close behind a solid's surface along its ray (world units, plus a share of
# its depth) still counts as in front: splashes at the foot of a wall, drops on a sill.
SURFACE_TOLERANCE, SURFACE_SHARE = 1e-3, 1e-3
NEAR = 0.1                 # world units: occluders are cut where props stop painting faces
# Holdout clip paths span the frame grown by this share on every side: marks drawn just
# outside the frame (a letterboxed view shows them) are clipped by the same rule.
CLIP_MARGIN = 1.0
_IDENTITY = np.eye(3)
_IDENTITY.setflags(write=False)


@dataclass(frozen=True, eq=False)
class Solid:
    """An occluder in one frame: its convex hull in camera space as planes n·x + c <= 0
    (F, 4) and its silhouette on screen (K, 2), with its edges as half-planes (K, 3),
    a·x + b·y + c <= 0 inside, and bounds."""

    name: str
    planes: np.ndarray
    outline: np.ndarray
    edges: np.ndarray
    low: np.ndarray
    high: np.ndarray


def solid_in_frame(name: str, points: np.ndarray, camera: Camera, width: int, height: int) -> Solid | None:
    """The occluder of a convex solid with world `points`, cut at the near plane; None if
    nothing of it is ahead of the camera or it is flat."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    hull = _world_hull(points.tobytes(), points.shape[0])
    if hull is None:
        return None
    corners, planes = hull
    if np.all(planes[:, :3] @ np.asarray(camera.position) + planes[:, 3] <= 0):
        return None                     # the camera is inside: props paint nothing of it
    local = camera.to_camera(corners)
    if local[:, 2].min() < NEAR:        # reaching behind the near plane: hull the cut
        local = _ahead(local)
        planes = _hull(local)
        if planes is None:
            return None
    else:                               # the world hull's planes, turned into camera space
        axes = np.stack(camera.basis())
        planes = np.column_stack([planes[:, :3] @ axes.T, planes[:, 3] + planes[:, :3] @ np.asarray(camera.position)])
    screen = camera.screen(local, width, height)
    try:
        outline = ConvexHull(screen)
    except QhullError:                  # seen edge on: hides nothing
        return None
    corners = screen[outline.vertices]
    return Solid(name, planes, corners, outline.equations, corners.min(axis=0), corners.max(axis=0))


def _hull(points: np.ndarray) -> np.ndarray | None:
    """The convex hull's planes (F, 4), n·x + c <= 0 inside; None without volume."""
    if len(points) < 4:
        return None
    try:
        return ConvexHull(points).equations
    except QhullError:
        return None


# A prop's hull is the same in every frame its solid stays put (3D hulls were a third of
# the composition's time): world corners and planes by the solid's points. Bounded.
@functools.lru_cache(maxsize=4096)
def _world_hull(data: bytes, count: int) -> tuple[np.ndarray, np.ndarray] | None:
    points = np.frombuffer(data, dtype=np.float64).reshape(count, 3)
    try:
        hull = ConvexHull(points)
    except QhullError:
        return None
    corners, planes = points[hull.vertices].copy(), hull.equations.copy()
    corners.setflags(write=False)
    planes.setflags(write=False)
    return corners, planes


def _ahead(local: np.ndarray) -> np.ndarray:
    """The points of a convex hull's cut at depth NEAR: the points ahead of it and where
    each pair across it crosses (every edge is among the pairs)."""
    ahead = local[:, 2] >= NEAR
    if ahead.all() or not ahead.any():
        return local[ahead]
    front, back = local[ahead], local[~ahead]
    a, b = np.repeat(front, len(back), axis=0), np.tile(back, (len(front), 1))
    t = ((a[:, 2] - NEAR) / (a[:, 2] - b[:, 2]))[:, None]
    return np.concatenate([front, a + t * (b - a)])


def compose(groups: Sequence[Group], spaces: Sequence[str], occluders: Sequence[Sequence[Solid] | None],
            camera: Camera, width: int, height: int) -> tuple[Group, ...]:
    """The layer groups in composition order, world-space effect layers held out behind
    the solids of the world-space props layers. `spaces[i]` is layer i's space and
    `occluders[i]` its solids (None for layers that paint none)."""
    world = [i for i, space in enumerate(spaces) if space == "world"]
    solids = [solid for i in world for solid in (occluders[i] or ())]
    order = list(range(len(groups)))
    painted_first = sorted(world, key=lambda i: occluders[i] is None)
    for slot, layer in zip(world, painted_first):
        order[slot] = layer
    holdouts = _Holdouts(solids, camera, width, height)
    return tuple(groups[i] if spaces[i] != "world" or occluders[i] is not None or not solids
                 else _held_out(groups[i], holdouts) for i in order)


class _Holdouts:
    """What holding out a frame's marks needs, built once a frame: the solids and their
    silhouette bounds (S, 2) each, the solids stacked in batches of like size, where rays
    leave the camera (the frame's centre and the focal length, px), and one clip path per
    set of hiding solids."""

    def __init__(self, solids: Sequence[Solid], camera: Camera, width: int, height: int):
        self.solids = solids
        self.lows, self.highs = np.array([s.low for s in solids]), np.array([s.high for s in solids])
        self.batches = _batches(solids)
        # Each solid's batch and its place in it.
        self.batch_of, self.member_of = np.zeros(len(solids), dtype=np.intp), np.zeros(len(solids), dtype=np.intp)
        for index, batch in enumerate(self.batches):
            self.batch_of[batch.solids] = index
            self.member_of[batch.solids] = np.arange(len(batch.solids))
        self.center = np.array([0.5 * width, 0.5 * height])
        self.focal = camera.focal(height)
        margin = CLIP_MARGIN * max(width, height)
        self.frame = np.array([[-margin, -margin], [width + margin, -margin], [width + margin, height + margin],
                               [-margin, height + margin]])
        self.paths: dict[tuple, Path] = {}

    def around(self, hiding: Sequence[Solid], to_local: np.ndarray) -> Path:
        """The frame with the solids' silhouettes as holes, in the coordinates `to_local`
        maps frame pixels to."""
        key = (tuple(solid.name for solid in hiding), to_local.tobytes())
        if key not in self.paths:
            vertices, codes = _holes_in_frame(self.frame.tobytes(), tuple(solid.outline.tobytes() for solid in hiding))
            vertices = vertices @ to_local[:2, :2].T + to_local[:2, 2]
            self.paths[key] = Path("holdout", vertices, codes, fill=None)
        return self.paths[key]


# The union of silhouettes is the same in every frame they stay put (a still camera):
# (vertices, codes) of the frame's rectangle with them as holes, by the outlines. Bounded.
@functools.lru_cache(maxsize=1024)
def _holes_in_frame(frame: bytes, outlines: tuple[bytes, ...]) -> tuple[np.ndarray, np.ndarray]:
    silhouettes = [np.frombuffer(outline).reshape(-1, 2) for outline in outlines]
    rings = [np.frombuffer(frame).reshape(-1, 2)]
    if len(silhouettes) == 1:          # a convex outline is its own union
        rings += silhouettes
    else:
        union = shapely.union_all([shapely.Polygon(silhouette) for silhouette in silhouettes])
        rings += [np.asarray(ring.coords)[:-1] for polygon in getattr(union, "geoms", [union])
                  for ring in (polygon.exterior, *polygon.interiors)]
    vertices = np.concatenate([np.vstack([ring, ring[:1]]) for ring in rings])
    codes = np.full(len(vertices), LINE, dtype=np.uint8)
    ends = np.cumsum([len(ring) + 1 for ring in rings])
    codes[ends - 1], codes[np.r_[0, ends[:-1]]] = CLOSE, MOVE
    vertices.setflags(write=False)
    codes.setflags(write=False)
    return vertices, codes


def _held_out(layer: Group, holdouts: _Holdouts) -> Group:
    """The layer with its marks behind solids held out (itself when none are). All its
    leaves' marks are tested in one pass: a layer has many small leaves (a puff's parts,
    snow's depth levels) and each pass costs far more than its marks."""
    leaves = list(_leaves_with_depth(layer, _IDENTITY))
    marks = [_Marks.of(leaf, to_frame) for leaf, to_frame in leaves]
    counted = [m for m in marks if m is not None]
    if not counted:
        return layer
    hidden, covered = _hiding(_Marks.joined(counted), holdouts)
    replacements: list[list | None] = []
    start = 0
    for (leaf, to_frame), leaf_marks in zip(leaves, marks):
        if leaf_marks is None:
            replacements.append(None)
            continue
        stop = start + len(leaf_marks.depth)
        replacements.append(_leaf_parts(leaf, leaf_marks, hidden[start:stop], covered[start:stop], holdouts,
                                        to_frame))
        start = stop
    if not any(parts is not None for parts in replacements):
        return layer
    return _replaced(layer, iter(replacements))[0]


def _leaves_with_depth(node, to_frame: np.ndarray):
    """(leaf, its transform to frame pixels) for every leaf with a depth, drawing order."""
    if isinstance(node, Group):
        if node.transform is not None:
            a, b, c, d, e, f = node.transform
            to_frame = to_frame @ np.array([[a, c, e], [b, d, f], [0.0, 0.0, 1.0]])
        for child in node.children:
            yield from _leaves_with_depth(child, to_frame)
    elif node.depth is not None:
        yield node, to_frame


def _replaced(node, replacements) -> list:
    """The node with each leaf that has a depth swapped for the next of `replacements`
    (a list of nodes, or None to keep it): the same walk as _leaves_with_depth, so a leaf
    drawn twice is replaced at each place on its own."""
    if not isinstance(node, Group):
        parts = next(replacements) if node.depth is not None else None
        return [node] if parts is None else parts
    children = [part for child in node.children for part in _replaced(child, replacements)]
    if len(children) == len(node.children) and all(a is b for a, b in zip(children, node.children)):
        return [node]
    return [replace(node, children=tuple(children))]


def _hiding(marks: _Marks, holdouts: _Holdouts) -> tuple[np.ndarray, np.ndarray]:
    """(hidden (N, S): which solids hide each mark, covered (N,): hidden wholly by one)."""
    hidden = np.zeros((len(marks.depth), len(holdouts.solids)), dtype=bool)
    covered = np.zeros(len(marks.depth), dtype=bool)
    # Every (mark, solid) pair whose boxes touch is tested at once, a batch of like solids
    # at a time: a frame has tens of solids and a pass per solid cost more than its tests.
    pair_mark, pair_solid = _touching_boxes(marks.low, marks.high, holdouts.lows, holdouts.highs)
    pair_batch = holdouts.batch_of[pair_solid]
    for index, batch in enumerate(holdouts.batches):
        chosen = pair_batch == index
        mark, member = pair_mark[chosen], holdouts.member_of[pair_solid[chosen]]
        if len(mark) == 0:
            continue
        # Each silhouette edge against the corner of each mark's box farthest inside it
        # and the one farthest outside (> 0: outside the edge).
        low, high = marks.low[mark], marks.high[mark]
        edges = batch.edges[member]
        least, most = _box_sides(low, high, edges), _box_sides(high, low, edges)
        touching = ~np.any(least > 0, axis=1)     # no edge has the whole box outside
        mark, member, most = mark[touching], member[touching], most[touching]
        behind = _behind(_probe(marks.anchor[mark], batch, member), marks.depth[mark], batch, member, holdouts)
        mark, member, most = mark[behind], member[behind], most[behind]
        hidden[mark, batch.solids[member]] = True
        covered[mark[most.max(axis=1, initial=-np.inf) <= 0]] = True
    return hidden, covered


def _touching_boxes(low: np.ndarray, high: np.ndarray, lows: np.ndarray,
                    highs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mark, solid) of every pair whose boxes (low, high (N, 2)) and (lows, highs (S, 2))
    touch. Marks sorted by their left side give each solid one run of candidates, those
    starting less than the widest mark left of it and not right of it (testing all N x S
    pairs cost more than the rest of the holding out)."""
    order = np.argsort(low[:, 0], kind="stable")
    left = low[order, 0]
    widest = np.max(high[:, 0] - low[:, 0], initial=0.0) + 1.0     # a pixel more: never a pair too few
    first = np.searchsorted(left, lows[:, 0] - widest, "left")
    counts = np.maximum(np.searchsorted(left, highs[:, 0], "right") - first, 0)
    solid = np.repeat(np.arange(len(lows)), counts)
    mark = order[np.arange(counts.sum()) + np.repeat(first - (np.cumsum(counts) - counts), counts)]
    touching = ((high[mark, 0] >= lows[solid, 0]) & (low[mark, 0] <= highs[solid, 0])
                & (high[mark, 1] >= lows[solid, 1]) & (low[mark, 1] <= highs[solid, 1]))
    return mark[touching], solid[touching]


def _box_sides(inner: np.ndarray, outer: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(P, K): each box's corner that lies farthest inside each half-plane (P, K, 3) of
    its pair, taken from `inner` where the edge's normal is positive and `outer` where
    it is not, against that half-plane (the box (low, high) gives its least side; the box
    (high, low) its greatest)."""
    x = np.where(edges[..., 0] > 0, inner[:, None, 0], outer[:, None, 0])
    y = np.where(edges[..., 1] > 0, inner[:, None, 1], outer[:, None, 1])
    return x * edges[..., 0] + y * edges[..., 1] + edges[..., 2]


def _leaf_parts(leaf, marks: _Marks, hidden: np.ndarray, covered: np.ndarray, holdouts: _Holdouts,
                to_frame: np.ndarray) -> list | None:
    """The leaf's marks in front of every solid (as the leaf) and one holdout group per
    set of solids that partly hide marks; marks wholly hidden are left out. None: the
    leaf stays as it is. A leaf of one paint draws its marks in any order alike, so each
    set is one node; dots of many colours keep their order, one node per run."""
    behind_any = np.any(hidden, axis=1)
    if not behind_any.any():
        return None
    held = np.flatnonzero(behind_any & ~covered)
    rows, labels = _unique_rows(hidden[held])                               # a few sets of solids
    status = np.full(len(marks.depth), -2)                                 # -2 left out, -1 in front
    status[~behind_any] = -1
    status[held] = labels
    if isinstance(leaf, Dots) and isinstance(leaf.fill, np.ndarray):
        shown = np.flatnonzero(status != -2)
        chosen = [(value, shown[span]) for value, span in _runs(status[shown])]
    else:
        values = np.unique(status[status != -2])
        chosen = list(zip(values.tolist(), _partition(status, values)))
    to_local = _IDENTITY if to_frame is _IDENTITY else np.linalg.inv(to_frame)
    parts = []
    for (value, _), part in zip(chosen, marks.pieces(leaf, status, chosen)):
        if value == -1:
            parts.append(part)
            continue
        hiding = [solid for solid, hides in zip(holdouts.solids, rows[value]) if hides]
        parts.append(Group(_holdout_name(leaf.name, hiding), (part,), clip=holdouts.around(hiding, to_local)))
    return parts


def _unique_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the distinct rows of a boolean (N, S) array in lexical order, each row's index
    among them) as np.unique(rows, axis=0, return_inverse=True) gives, through one
    integer a row when S <= 64 (sorting rows as records costs far more)."""
    if rows.shape[1] > 64:
        distinct, inverse = np.unique(rows, axis=0, return_inverse=True)
        return distinct, inverse.reshape(-1)
    packed = np.zeros((len(rows), 8), dtype=np.uint8)
    packed[:, :(rows.shape[1] + 7) // 8] = np.packbits(rows, axis=1)    # first column most significant
    keys = packed.view(">u8").reshape(-1)
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return rows[first], inverse.reshape(-1)


def _partition(status: np.ndarray, values: np.ndarray) -> list[np.ndarray]:
    """The indices (ascending) where `status` equals each of `values`, by one stable sort."""
    order = np.argsort(status, kind="stable")
    ranked = status[order]
    return [order[a:b] for a, b in zip(np.searchsorted(ranked, values, "left"),
                                      np.searchsorted(ranked, values, "right"))]


def _runs(values: np.ndarray) -> list[tuple[int, slice]]:
    """(value, slice) of each run of equal neighbouring values (none for no values)."""
    if len(values) == 0:
        return []
    edges = np.flatnonzero(np.diff(values)) + 1
    starts, stops = np.r_[0, edges], np.r_[edges, len(values)]
    return [(int(values[a]), slice(a, b)) for a, b in zip(starts, stops)]


_SPELLED_SOLIDS = 3          # holdouts behind more solids are named by the first and a digest


def _holdout_name(leaf: str, hiding: Sequence[Solid]) -> str:
    """`drops-behind-street-solid-3`: the same set of solids gives the same name in every
    frame; behind many, `water-behind-camp-solid-0-and-27-more-<digest of all names>`."""
    names = [solid.name for solid in hiding]
    if len(names) <= _SPELLED_SOLIDS:
        return f"{leaf}-behind-" + "-".join(names)
    digest = hashlib.blake2s("\n".join(names).encode(), digest_size=4).hexdigest()
    return f"{leaf}-behind-{names[0]}-and-{len(names) - 1}-more-{digest}"


def _behind(anchor: np.ndarray, depth: np.ndarray, batch: _SolidBatch, member: np.ndarray,
            holdouts: _Holdouts) -> np.ndarray:
    """Which marks (screen anchors (P, 2), camera depths (P,)) the solid of their pair
    (`member` of the batch) hides: the ray from the camera to the mark enters the solid's
    hull before reaching the mark."""
    across = (anchor - holdouts.center) / holdouts.focal
    along = (across[:, 0, None] * batch.normals[0][member] - across[:, 1, None] * batch.normals[1][member]
             + batch.normals[2][member])                    # (P, F): n·ray, the ray (x, y, 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        limit = batch.reach[member] / along                 # depth where the ray crosses each face
    enter = np.max(limit, axis=1, where=along < 0, initial=0.0)
    leave = np.min(limit, axis=1, where=along > 0, initial=np.inf)
    parallel = along == 0
    if parallel.any():
        enter[np.any(parallel & (batch.reach[member] < 0), axis=1)] = np.inf    # beside the slab, never in it
    reach = depth - (SURFACE_TOLERANCE + SURFACE_SHARE * depth)
    return enter <= np.minimum(leave, reach)


# Probes on a silhouette's edge are moved this far inside (px), so their rays enter the hull.
_PROBE_INSET = 0.5


def _probe(anchor: np.ndarray, batch: _SolidBatch, member: np.ndarray) -> np.ndarray:
    """Where to ask how near the solid of its pair is to a mark: its anchor when the
    silhouette covers it, else the silhouette's point nearest to it (a streak whose middle
    is beside a wall but whose end crosses it is compared with the wall's edge)."""
    # On or just inside an edge counts as outside: the ray through it would graze the hull.
    edges = batch.edges[member]
    sides = anchor[:, None, 0] * edges[..., 0] + anchor[:, None, 1] * edges[..., 1] + edges[..., 2]
    outside = np.any(sides > -_PROBE_INSET, axis=1)
    if not outside.any():
        return anchor
    member = member[outside]
    start, step = batch.outline[member], batch.steps[member]
    points = anchor[outside][:, None, :]
    share = np.clip(np.einsum("nkd,nkd->nk", points - start, step) / np.maximum(batch.lengths[member], 1e-12),
                    0.0, 1.0)
    nearest = start + share[..., None] * step                               # (N, K, 2)
    distance = np.where(batch.real[member], np.linalg.norm(nearest - points, axis=-1), np.inf)
    closest = nearest[np.arange(len(points)), np.argmin(distance, axis=1)]
    inward = batch.middle[member] - closest
    inward /= np.maximum(np.linalg.norm(inward, axis=1, keepdims=True), 1e-12)
    probes = anchor.copy()
    probes[outside] = closest + _PROBE_INSET * inward
    return probes


# Solids are batched by their count of hull faces rounded up to this: few batches a frame,
# little padding (a box has 12 faces, a cylinder 68, a ball 528).
_FACES_STEP = 16


@dataclass(frozen=True, eq=False)
class _SolidBatch:
    """Solids of like size stacked for tests on many (mark, solid) pairs at once: their
    indices among the frame's solids (B,); their hull planes n·x + c <= 0 as the normals'
    components (3 of (B, F)) and -c (B, F); their silhouettes' corners, edge vectors,
    squared edge lengths and edges as half-planes ((B, K, 2), (B, K, 2), (B, K), (B, K, 3)),
    which corners are real (B, K) and each silhouette's mean corner (B, 2). Padding never
    counts: padded planes face nowhere and hold everything in, padded edges hold
    everything in."""

    solids: np.ndarray
    normals: tuple[np.ndarray, np.ndarray, np.ndarray]
    reach: np.ndarray
    outline: np.ndarray
    steps: np.ndarray
    lengths: np.ndarray
    edges: np.ndarray
    real: np.ndarray
    middle: np.ndarray


def _batches(solids: Sequence[Solid]) -> list[_SolidBatch]:
    groups: dict[int, list[int]] = {}
    for index, solid in enumerate(solids):
        groups.setdefault(-(-len(solid.planes) // _FACES_STEP), []).append(index)
    return [_batch([solids[i] for i in members], np.array(members)) for _, members in sorted(groups.items())]


def _batch(solids: Sequence[Solid], indices: np.ndarray) -> _SolidBatch:
    planes, planes_at = _padded([solid.planes for solid in solids], 0.0)
    corners = np.array([len(solid.outline) for solid in solids])
    outline, at = _padded([solid.outline for solid in solids], 0.0)
    edges, _ = _padded([solid.edges for solid in solids], 0.0)
    edges[..., 2][~at] = -np.inf
    planes[..., 3][~planes_at] = -1.0
    # Each corner's successor along its silhouette, wrapping to the first.
    rows, columns = np.nonzero(at)
    following = np.where(columns + 1 < corners[rows], columns + 1, 0)
    steps = np.zeros_like(outline)
    steps[rows, columns] = outline[rows, following] - outline[rows, columns]
    lengths = np.ones(at.shape)
    lengths[rows, columns] = np.einsum("kd,kd->k", steps[rows, columns], steps[rows, columns])
    middle = np.add.reduce(outline, axis=1) / corners[:, None]
    return _SolidBatch(indices, (planes[..., 0], planes[..., 1], planes[..., 2]), -planes[..., 3], outline, steps,
                       lengths, edges, at, middle)


def _padded(arrays: Sequence[np.ndarray], fill: float) -> tuple[np.ndarray, np.ndarray]:
    """Arrays (n_i, D) stacked as (B, max n_i, D) padded with `fill`, and which rows are real (B, max n_i)."""
    counts = np.array([len(array) for array in arrays])
    real = np.arange(counts.max())[None, :] < counts[:, None]
    stacked = np.full((*real.shape, arrays[0].shape[1]), fill)
    stacked[real] = np.concatenate(arrays)
    return stacked, real


@dataclass(frozen=True, eq=False)
class _Marks:
    """A leaf's marks in frame pixels: anchors (N, 2), depths (N,), bounds (N, 2) each
    (grown by half the stroke or by the dot radii), and how to keep some of them."""

    anchor: np.ndarray
    depth: np.ndarray
    low: np.ndarray
    high: np.ndarray
    starts: np.ndarray | None       # a Path's subpath starts, when its marks are subpaths

    @staticmethod
    def of(leaf, to_frame: np.ndarray) -> _Marks | None:
        if isinstance(leaf, Dots):
            points, reach = leaf.centers, np.asarray(leaf.radii)[:, None]
        else:
            points = leaf.vertices
            reach = 0.5 * leaf.stroke.width if leaf.stroke is not None else 0.0
        if len(points) == 0:
            return None
        if to_frame is not _IDENTITY:      # most leaves are drawn in frame pixels
            points = points @ to_frame[:2, :2].T + to_frame[:2, 2]
            reach = reach * np.sqrt(abs(np.linalg.det(to_frame[:2, :2])))
        if np.ndim(leaf.depth) == 0:           # one thing: one mark
            low, high = (points - reach).min(axis=0), (points + reach).max(axis=0)
            return _Marks(points.mean(axis=0)[None], np.array([leaf.depth]), low[None], high[None], None)
        depth = np.asarray(leaf.depth)
        if isinstance(leaf, Dots):
            return _Marks(points, depth, points - reach, points + reach, None)
        starts = np.flatnonzero(leaf.codes == MOVE)
        counts = np.diff(np.append(starts, len(points)))
        anchor = np.add.reduceat(points, starts) / counts[:, None]
        low = np.minimum.reduceat(points, starts) - reach
        high = np.maximum.reduceat(points, starts) + reach
        return _Marks(anchor, depth, low, high, starts)

    @staticmethod
    def joined(parts: Sequence[_Marks]) -> _Marks:
        """Several leaves' marks as one set (no subsets taken from it)."""
        return _Marks(np.concatenate([p.anchor for p in parts]), np.concatenate([p.depth for p in parts]),
                      np.concatenate([p.low for p in parts]), np.concatenate([p.high for p in parts]), None)

    def pieces(self, leaf, status: np.ndarray, chosen: list[tuple[int, np.ndarray]]) -> list:
        """The leaf cut into pieces, one for each (status value, indices of its marks
        (ascending)) of `chosen`; a piece of all the leaf's marks is the leaf itself."""
        if isinstance(leaf, Dots):
            radii = np.asarray(leaf.radii)
            return [leaf if len(marks) == len(self.depth) else
                    Dots(leaf.name, leaf.centers[marks], radii[marks],
                         leaf.fill[marks] if isinstance(leaf.fill, np.ndarray) else leaf.fill, self.depth[marks])
                    for _, marks in chosen]
        if len(chosen) == 1 and len(chosen[0][1]) == len(self.depth):
            return [leaf]
        assert self.starts is not None      # a leaf of one mark is kept or left out whole
        # A mark's vertices follow its status: one sort gives every piece's vertices in order.
        counts = np.diff(np.append(self.starts, len(leaf.vertices)))
        vertices = _partition(np.repeat(status, counts), np.array([value for value, _ in chosen]))
        return [Path(leaf.name, leaf.vertices[kept], leaf.codes[kept], leaf.fill, leaf.stroke, self.depth[marks])
                for (_, marks), kept in zip(chosen, vertices)]
