"""The JSON display list (DESIGN.md §3): the public interchange for design pipelines."""

from __future__ import annotations

import json

from ..display import Frame, frame_to_json


def json_bytes(frame: Frame) -> bytes:
    return (json.dumps(frame_to_json(frame), separators=(",", ":"), allow_nan=False) + "\n").encode("utf-8")
