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
    silhouette bounds (S, 2) each, where rays leave the camera (the frame's centre and
    the focal length, px), and one clip path per set of hiding solids."""

    def __init__(self, solids: Sequence[Solid], camera: Camera, width: int, height: int):
        self.solids = solids
        self.lows, self.highs = np.array([s.low for s in solids]), np.array([s.high for s in solids])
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
            union = shapely.union_all([shapely.Polygon(solid.outline) for solid in hiding])
            rings = [self.frame] + [np.asarray(ring.coords)[:-1] for polygon in getattr(union, "geoms", [union])
                                    for ring in (polygon.exterior, *polygon.interiors)]
            vertices = np.concatenate([np.vstack([ring, ring[:1]]) for ring in rings])
            vertices = vertices @ to_local[:2, :2].T + to_local[:2, 2]
            codes = np.concatenate([[MOVE] + [LINE] * (len(ring) - 1) + [CLOSE] for ring in rings])
            self.paths[key] = Path("holdout", vertices, codes.astype(np.uint8), fill=None)
        return self.paths[key]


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
    solids = holdouts.solids
    hidden = np.zeros((len(marks.depth), len(solids)), dtype=bool)
    covered = np.zeros(len(marks.depth), dtype=bool)
    # (N, S): axis by axis, as reductions over an axis of two cost more than the tests.
    touching_box = ((marks.high[:, 0, None] >= holdouts.lows[:, 0]) & (marks.low[:, 0, None] <= holdouts.highs[:, 0])
                    & (marks.high[:, 1, None] >= holdouts.lows[:, 1]) & (marks.low[:, 1, None] <= holdouts.highs[:, 1]))
    for k in np.flatnonzero(touching_box.any(axis=0)):
        solid, near = solids[int(k)], np.flatnonzero(touching_box[:, k])
        # Each corner of each mark's box against each silhouette edge (> 0: outside it).
        sides = _corners(marks.low[near], marks.high[near]) @ solid.edges[:, :2].T + solid.edges[:, 2]
        touching = ~np.any(sides.min(axis=1) > 0, axis=1)     # no edge has the whole box outside
        near, sides = near[touching], sides[touching]
        behind = _behind(_probe(marks.anchor[near], solid), marks.depth[near], solid, holdouts)
        hidden[near[behind], k] = True
        covered[near[behind]] |= sides[behind].max(axis=(1, 2), initial=-np.inf) <= 0
    return hidden, covered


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
    rows, labels = np.unique(hidden[held], axis=0, return_inverse=True)    # a few sets of solids
    status = np.full(len(marks.depth), -2)                                 # -2 left out, -1 in front
    status[~behind_any] = -1
    status[held] = labels.reshape(-1)
    shown = np.flatnonzero(status != -2)
    ordered = isinstance(leaf, Dots) and isinstance(leaf.fill, np.ndarray)
    runs = _runs(status[shown]) if ordered else [(value, None) for value in np.unique(status[shown])]
    parts = []
    for value, span in runs:
        chosen = np.zeros(len(marks.depth), dtype=bool)
        chosen[shown[span] if span is not None else shown[status[shown] == value]] = True
        part = marks.subset(leaf, chosen)
        if value == -1:
            parts.append(part)
            continue
        hiding = [solid for solid, hides in zip(holdouts.solids, rows[value]) if hides]
        parts.append(Group(_holdout_name(leaf.name, hiding), (part,),
                           clip=holdouts.around(hiding, np.linalg.inv(to_frame))))
    return parts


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


def _behind(anchor: np.ndarray, depth: np.ndarray, solid: Solid, holdouts: _Holdouts) -> np.ndarray:
    """Which marks (screen anchors (N, 2), camera depths (N,)) the solid hides: the ray
    from the camera to the mark enters the solid's hull before reaching the mark."""
    across = (anchor - holdouts.center) / holdouts.focal
    rays = np.stack([across[:, 0], -across[:, 1], np.ones(len(anchor))], axis=-1)
    normals, offsets = solid.planes[:, :3], solid.planes[:, 3]
    along = rays @ normals.T                                   # (N, F): n·ray
    with np.errstate(divide="ignore", invalid="ignore"):
        limit = -offsets / along                               # depth where the ray crosses each face
    enter = np.max(np.where(along < 0, limit, 0.0), axis=1, initial=0.0)
    leave = np.min(np.where(along > 0, limit, np.inf), axis=1, initial=np.inf)
    outside = np.any((along == 0) & (offsets > 0), axis=1)
    reach = depth - (SURFACE_TOLERANCE + SURFACE_SHARE * depth)
    return (enter <= np.minimum(leave, reach)) & ~outside


def _corners(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The four corners (N, 4, 2) of boxes (low, high (N, 2))."""
    return np.stack([low, np.stack([high[:, 0], low[:, 1]], -1), high, np.stack([low[:, 0], high[:, 1]], -1)], 1)


# Probes on a silhouette's edge are moved this far inside (px), so their rays enter the hull.
_PROBE_INSET = 0.5


def _probe(anchor: np.ndarray, solid: Solid) -> np.ndarray:
    """Where to ask how near the solid is to a mark: its anchor when the silhouette covers
    it, else the silhouette's point nearest to it (a streak whose middle is beside a wall
    but whose end crosses it is compared with the wall's edge)."""
    outline, edges = solid.outline, solid.edges
    # On or just inside an edge counts as outside: the ray through it would graze the hull.
    outside = np.any(anchor @ edges[:, :2].T + edges[:, 2] > -_PROBE_INSET, axis=1)
    if not outside.any():
        return anchor
    start, step = outline, np.roll(outline, -1, axis=0) - outline
    points = anchor[outside][:, None, :]
    share = np.clip(np.einsum("nkd,kd->nk", points - start, step) / np.maximum(np.einsum("kd,kd->k", step, step),
                                                                                1e-12), 0.0, 1.0)
    nearest = start + share[..., None] * step                               # (N, K, 2)
    closest = nearest[np.arange(len(points)), np.argmin(np.linalg.norm(nearest - points, axis=-1), axis=1)]
    inward = outline.mean(axis=0) - closest
    inward /= np.maximum(np.linalg.norm(inward, axis=1, keepdims=True), 1e-12)
    probes = anchor.copy()
    probes[outside] = closest + _PROBE_INSET * inward
    return probes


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

    def subset(self, leaf, chosen: np.ndarray):
        if chosen.all():
            return leaf
        if isinstance(leaf, Dots):
            fill = leaf.fill if not isinstance(leaf.fill, np.ndarray) else leaf.fill[chosen]
            return Dots(leaf.name, leaf.centers[chosen], np.asarray(leaf.radii)[chosen], fill, self.depth[chosen])
        assert self.starts is not None      # a leaf of one mark is kept or left out whole
        counts = np.diff(np.append(self.starts, len(leaf.vertices)))
        keep = np.repeat(chosen, counts)
        return Path(leaf.name, leaf.vertices[keep], leaf.codes[keep], leaf.fill, leaf.stroke, self.depth[chosen])
