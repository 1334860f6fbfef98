"""Control: the seed tree and addressable random draws, easing and keyframe tracks."""

from .identity import combine_ids as combine_ids
from .random import NOISE_MAX_SLOPE, Seeds
from .timing import EASINGS, TRACK_EASINGS, Track, ease

__all__ = ["EASINGS", "NOISE_MAX_SLOPE", "TRACK_EASINGS", "Seeds", "Track", "ease"]
