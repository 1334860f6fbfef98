"""A pinhole camera for 3D skeletons (docs/models.md, "Camera and world space").

World space has +x right, +y up and +z away from the default camera (which stands at
z = -10 looking toward +z), as the scene files' examples; the screen has +y down. Effects build their
skeletons (banks, tracks, centres) in world space, project them here, and skin the
projection in 2D — the source's "hybrid" approach, with no hidden-surface work.

Points behind the camera (depth below `near`) are never divided by: they are clamped to
the near plane and flagged invisible, so projection never yields NaN or infinity.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .control import Track, ease
from .params import ParamError, ParamSpec, validate_value

NEAR = 1e-3


@dataclass(frozen=True)
class Camera:
    position: tuple[float, float, float] = (0.0, 2.0, -10.0)
    look_at: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = 40.0                      # vertical field of view, degrees

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(right, up, forward) unit vectors (read-only); `up` is re-orthogonalised."""
        return self._basis

    # Computed once per camera: a 3D frame projects through the same camera hundreds of
    # times (props: ~300 calls a frame, a fifth of its model time before this was kept).
    @functools.cached_property
    def _basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        forward = np.subtract(self.look_at, self.position).astype(np.float64)
        norm = np.linalg.norm(forward)
        if norm < 1e-12:
            raise ValueError("camera: look_at must differ from position")
        forward /= norm
        right = np.cross(np.asarray(self.up, dtype=np.float64), forward)
        if np.linalg.norm(right) < 1e-9:   # looking straight along `up`: pick any sideways axis
            right = np.cross([0.0, 0.0, 1.0] if abs(forward[2]) < 0.9 else [1.0, 0.0, 0.0], forward)
        right /= np.linalg.norm(right)
        axes = (right, np.cross(forward, right), forward)
        for axis in axes:
            axis.setflags(write=False)
        return axes

    def __getstate__(self) -> dict:
        # The cached axes are read-only; pickle would bring them back writeable.
        state = dict(self.__dict__)
        state.pop("_basis", None)
        return state

    def focal(self, height: int) -> float:
        """Focal length in pixels for a frame `height` pixels tall."""
        return 0.5 * height / math.tan(math.radians(self.fov) / 2.0)

    def to_camera(self, points) -> np.ndarray:
        """(..., 3) world points → (..., 3) camera coordinates (x right, y up, z depth)."""
        right, up, forward = self.basis()
        relative = np.asarray(points, dtype=np.float64) - np.asarray(self.position, dtype=np.float64)
        return np.stack([relative @ right, relative @ up, relative @ forward], axis=-1)

    def project(self, points, width: int, height: int, near: float = NEAR):
        """(screen (..., 2), depth (...), visible (...)) for world points (..., 3)."""
        local = self.to_camera(points)
        depth = local[..., 2]
        return self.screen(local, width, height, near), depth, depth > near

    def screen(self, local, width: int, height: int, near: float = NEAR) -> np.ndarray:
        """(..., 2) screen points of camera-space points (..., 3), depth held at `near`."""
        safe = np.maximum(local[..., 2], near)
        focal = self.focal(height)
        return np.stack([0.5 * width + focal * local[..., 0] / safe,
                         0.5 * height - focal * local[..., 1] / safe], axis=-1)

    def scale_at(self, depth, height: int) -> np.ndarray:
        """Pixels per world unit at `depth` (sizes and line widths shrink with distance)."""
        return self.focal(height) / np.maximum(np.asarray(depth, dtype=np.float64), NEAR)

    def facing(self, direction) -> float:
        """|cos| of the angle between a world direction and the view axis (1 = straight at it)."""
        direction = np.asarray(direction, dtype=np.float64)
        return float(abs(direction @ self.basis()[2]) / max(np.linalg.norm(direction), 1e-12))


def clip_segments(a, b, camera: Camera, near: float = 0.05):
    """Clip world segments a→b (N, 3) to the part in front of the camera's near plane.

    Returns (a', b', keep): endpoints moved onto the plane where needed, and which
    segments have any visible part.
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    depth_a, depth_b = camera.to_camera(a)[..., 2], camera.to_camera(b)[..., 2]
    keep = (depth_a > near) | (depth_b > near)
    span = np.where(np.abs(depth_b - depth_a) < 1e-12, 1e-12, depth_b - depth_a)
    t = np.clip((near - depth_a) / span, 0.0, 1.0)[..., None]
    crossing = a + t * (b - a)
    return (np.where((depth_a <= near)[..., None], crossing, a), np.where((depth_b <= near)[..., None], crossing, b),
            keep)


# --- camera keyframes from a scene's [camera] table --------------------------------------

_VECTOR_KEYS = ("position", "look_at", "up")
_SPECS = {key: ParamSpec("point", f"camera {key}", dimension=3) for key in _VECTOR_KEYS}
_SPECS["fov"] = ParamSpec("number", "vertical field of view", 1.0, 170.0, units="degrees")


@dataclass(frozen=True)
class CameraRig:
    """A camera whose position, look_at, up and fov may each be keyframed."""

    position: object = (0.0, 2.0, -10.0)
    look_at: object = (0.0, 0.0, 0.0)
    up: object = (0.0, 1.0, 0.0)
    fov: object = 40.0

    @staticmethod
    def from_table(table: dict, prefix: str = "camera") -> CameraRig:
        unknown = set(table) - {*_VECTOR_KEYS, "fov"}
        if unknown:
            name = sorted(unknown)[0]
            raise ParamError(f"{prefix}.{name}", "unknown key (known: fov, look_at, position, up)")
        rig = CameraRig(**{key: validate_value(spec, f"{prefix}.{key}", table[key])
                           for key, spec in _SPECS.items() if key in table})
        rig.check([0], prefix)
        return rig

    def tracks(self) -> list[Track]:
        return [value for value in (self.position, self.look_at, self.up, self.fov) if isinstance(value, Track)]

    def check(self, frames, prefix: str = "camera") -> None:
        """ParamError unless the camera has a view direction at each of `frames` (its
        look_at keyframes may not pass through its position)."""
        for frame in frames:
            try:
                self.at(frame).basis()
            except ValueError as error:
                raise ParamError(f"{prefix}.look_at", f"{str(error).partition(': ')[2]} (at frame {frame})") from None

    def at(self, frame: float) -> Camera:
        def value(v):
            return v.value_at(frame) if isinstance(v, Track) else v
        def point(v) -> tuple[float, float, float]:
            x, y, z = map(float, np.ravel(value(v)))
            return x, y, z
        return Camera(point(self.position), point(self.look_at), point(self.up), float(value(self.fov)))


def orbit(center, radius: float, height: float, start_degrees: float, end_degrees: float,
          start_frame: float, end_frame: float, steps: int = 16, fov: float = 40.0) -> CameraRig:
    """A rig circling `center` at `radius` and `height` between two frames.

    The angle eases in and out (smoothstep over the move) and `steps` keys on the circle
    are joined by a "spline" track, so the camera starts and stops gently and its speed
    has no hitch at the keys.
    """
    frames = np.linspace(start_frame, end_frame, steps)
    progress = ease("smooth", np.linspace(0.0, 1.0, steps))
    angles = np.radians(start_degrees + (end_degrees - start_degrees) * progress)
    center = np.asarray(center, dtype=np.float64)
    keys = tuple((float(f), center + np.array([radius * math.sin(a), height, -radius * math.cos(a)]))
                 for f, a in zip(frames, angles))
    return CameraRig(Track(keys, "spline"), tuple(center), (0.0, 1.0, 0.0), fov)


def zoom(rig: CameraRig, start_fov: float, end_fov: float, start_frame: float, end_frame: float) -> CameraRig:
    """The same rig with its field of view eased from `start_fov` to `end_fov`."""
    return CameraRig(rig.position, rig.look_at, rig.up,
                     Track(((start_frame, start_fov), (end_frame, end_fov)), "smooth"))
