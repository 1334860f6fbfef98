"""The smoke skeleton shared by smoke-skein and smoke-puffs (docs/models.md, "smoke-skein").

x(u, t) = x0 + SmkAM(u, t) sin(phase(u, t)), u = height above the source (px, up).
- Amplitude SmkAM grows linearly with height: A(u) = A0 + (A1 - A0) u / H.
- Spatial frequency grows linearly with height: k(u) = 2 pi (f0 + (f1 - f0) u / H) / H
  (f0, f1 in waves per column height), so phase(u, t) = integral of k from 0 to u,
  minus omega t. Phase *decreases* with t at a fixed height, so a crest (phase =
  pi/2 + 2 pi n) moves to larger u: the pattern travels upward (tested). omega is set
  from the crest speed at the source: omega = speed k(0).
- No repeating cycles (beyond the source, which is periodic in t): the amplitude is
  modulated by slow value noise carried up with the wave (its argument is the base
  phase omega t - k(0) u), so no two periods are alike. The modulation is a positive
  factor, so the axis crossings (phase = n pi) stay exactly where the formula puts them.
- Wind (`wind` = Δθ, radians, + toward +x): the whole column bends downwind with height by
  fire's bend formula, x += H tan(Δθ) (1 - cos(pi u / 2H)): rising straight from
  the source, leaning over higher up. The axis bends with it, so break points (crossings
  of the column's own axis) are unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..control import Seeds
from .fire import bend_offset


class _SkeletonStream(IntEnum):
    """The skeleton node's one draw."""

    AMPLITUDE = 1    # slow noise on the wave's amplitude, carried up with the crests


@dataclass(frozen=True)
class SmokeSkeleton:
    x0: float                 # screen x of the column's axis
    y0: float                 # screen y of the source
    height: float             # H, px
    amplitude: tuple          # (A at u = 0, A at u = H), px
    frequency: tuple          # (waves per H at the bottom, at the top)
    speed: float              # crest speed at the source, px per frame
    variation: float          # amplitude noise, share of A
    seeds: Seeds
    wind: float = 0.0         # bend Δθ, radians, + toward screen +x

    @property
    def k0(self) -> float:
        return 2 * np.pi * self.frequency[0] / self.height

    @property
    def k1(self) -> float:
        """dk/du."""
        return 2 * np.pi * (self.frequency[1] - self.frequency[0]) / self.height ** 2

    @property
    def omega(self) -> float:
        return self.speed * self.k0

    def phase(self, u, t) -> np.ndarray:
        u = np.asarray(u, dtype=np.float64)
        return self.k0 * u + 0.5 * self.k1 * u * u - self.omega * t

    def amplitude_at(self, u, t) -> np.ndarray:
        u = np.asarray(u, dtype=np.float64)
        base = self.amplitude[0] + (self.amplitude[1] - self.amplitude[0]) * u / self.height
        carried = (self.omega * t - self.k0 * u) / (2 * np.pi)
        noise = self.seeds.noise(np.zeros_like(u, dtype=np.int64), 0.6 * carried, _SkeletonStream.AMPLITUDE)
        return base * (1 + self.variation * noise)

    def offset(self, u, t) -> np.ndarray:
        """x(u, t) - x0."""
        return self.amplitude_at(u, t) * np.sin(self.phase(u, t))

    def bend(self, u) -> np.ndarray:
        """The wind's sideways displacement of the axis at heights u."""
        return bend_offset(u, self.wind, self.height)

    def lateral(self, u, t) -> np.ndarray:
        """x(u, t) - x0 including the wind's bend."""
        return self.offset(u, t) + self.bend(u)

    def points(self, u, t) -> np.ndarray:
        """Screen points (..., 2) of the skeleton at heights u."""
        u = np.asarray(u, dtype=np.float64)
        return np.stack([self.x0 + self.lateral(u, t), self.y0 - u], axis=-1)

    def crossings(self, t, low: float, high: float) -> tuple[np.ndarray, np.ndarray]:
        """(n, u_n): heights in (low, high) where the skeleton crosses its axis (phase = n pi)."""
        phases = self.phase(np.array([low, high]), t)
        first, last = int(np.floor(phases[0] / np.pi)) + 1, int(np.ceil(phases[1] / np.pi)) - 1
        n = np.arange(first, last + 1)
        target = n * np.pi + self.omega * t
        if abs(self.k1) < 1e-15:
            u = target / self.k0
        else:
            u = (-self.k0 + np.sqrt(self.k0 ** 2 + 2 * self.k1 * target)) / self.k1
        inside = (u > low) & (u < high)
        return n[inside], u[inside]


def smoke_skeleton(source, height, amplitude_share, frequency, speed, variation, seeds,
                   wind: float = 0.0) -> SmokeSkeleton:
    """A skeleton with amplitudes given as shares of the column height."""
    return SmokeSkeleton(float(source[0]), float(source[1]), float(height),
                         (amplitude_share[0] * height, amplitude_share[1] * height), tuple(frequency),
                         float(speed), float(variation), seeds, float(wind))


def validate_frequency(frequency) -> None:
    if frequency[0] <= 0:
        raise ValueError(f"frequency: waves per column height must be > 0, got {list(frequency)}")
