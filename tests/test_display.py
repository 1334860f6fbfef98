import json
import re

import numpy as np
import pytest

from vecfx.display import (
    CLOSE,
    CUBIC,
    LINE,
    MOVE,
    Color,
    ColorError,
    Dots,
    Frame,
    Group,
    LinearGradient,
    Path,
    RadialGradient,
    Stroke,
    cubic_subpaths,
    frame_from_json,
)
from vecfx.geometry import ellipse_beziers
from vecfx.render import frame_to_json, json_bytes


def sample_frame() -> Frame:
    vertices, codes = cubic_subpaths(ellipse_beziers([[20, 20], [44, 26]], [14, 10], [9, 12]), closed=True)
    gradient = LinearGradient((0, 0), (10, 0), ((0.0, Color.parse("#ff0000")), (1.0, Color.parse("#0000ff80"))))
    radial = RadialGradient((5, 5), 4.0, ((0.0, Color(1, 1, 1)), (1.0, Color(0, 0, 0, 0))))
    return Frame(64, 48, Group("scene", (
        Group("layer", (
            Path("curves", vertices, codes, gradient, Stroke(Color.parse("#123456"), 2.5, "butt", "miter", (4, 2))),
            Path("line", [[0, 0], [5, 5]], [MOVE, LINE], None, Stroke(radial, 1.0)),
            Dots("spray", [[1, 2], [3, 4]], [0.5, 1.5], np.array([[1, 0, 0, 1], [0, 1, 0, 0.5]])),
            Dots("uniform", [[1, 2]], 2.0, Color.parse("white")),
        ), transform=(1, 0, 0, 1, 5, 6), opacity=0.5),
    )), Color.parse("#0b1a2b"), 12, 0.5)


def test_json_round_trip_keeps_points_to_the_precision():
    frame = sample_frame()
    data = json.loads(json_bytes(frame))
    assert data["vecfx"] == 2 and data["precision"] == 0.01 and data["frame"] == 12
    assert data["background"] == "#0b1a2bff"
    again = frame_from_json(data)
    assert json_bytes(again) == json_bytes(frame)
    path = again.root.find("layer/curves")
    np.testing.assert_allclose(path.vertices, frame.root.find("layer/curves").vertices, rtol=0, atol=0.005 + 1e-12)


def test_json_schema_matches_the_contract():
    data = frame_to_json(sample_frame())
    layer = data["root"]["children"][0]
    assert layer["type"] == "group" and layer["transform"] == [1, 0, 0, 1, 5, 6]
    path = layer["children"][0]
    assert path["fill"]["type"] == "linear" and path["stroke"]["dash"] == [4.0, 2.0]
    assert set(path["codes"]) <= {str(MOVE), str(CUBIC), str(CLOSE)}
    assert len(path["vertices"]) == 2 * len(path["codes"]) and all(type(v) is int for v in path["vertices"])
    assert layer["children"][2]["fill"] == ["#ff0000ff", "#00ff0080"]
    assert layer["children"][1]["stroke"]["paint"]["type"] == "radial"


def test_nodes_are_immutable():
    path = sample_frame().root.find("layer/curves")
    with pytest.raises(ValueError):
        path.vertices[0, 0] = 1.0
    with pytest.raises(AttributeError):
        path.name = "other"


def test_cubic_codes_come_in_threes():
    vertices, codes = cubic_subpaths(np.zeros((3, 2, 4, 2)))
    assert list(codes[:7]) == [MOVE] + [CUBIC] * 6
    assert len(vertices) == len(codes) == 21


@pytest.mark.parametrize("text, rgba", [("#fff", (1, 1, 1, 1)), ("#00000080", (0, 0, 0, 128 / 255)),
                                        ("navy", (0, 0, 128 / 255, 1))])
def test_color_parsing(text, rgba):
    assert Color.parse(text).rgba == pytest.approx(rgba)


@pytest.mark.parametrize("bad", ["#12", "rgb(1,2,3)", "blurple", "#ggg", (1, 2, 3), 5])
def test_bad_colors_are_rejected(bad):
    with pytest.raises(ColorError):
        Color.parse(bad)


def test_mismatched_codes_rejected():
    with pytest.raises(ValueError):
        Path("p", [[0, 0], [1, 1]], [MOVE])


@pytest.mark.parametrize("text, wanted", [("shot 010/rain", "shot-010-rain"), ("1st-layer", "_1st-layer"),
                                          ("café", "cafe"), ("", "_"), ("雨", "u96e8"), ("雨 雪", "u96e8-u96ea"),
                                          ('a "b" <c> & d', "a-b-c-d"), ("rain", "rain")])
def test_element_ids_are_xml_names_from_any_text(text, wanted):
    from vecfx.display import element_id
    assert element_id(text) == wanted
    assert re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.-]*", wanted)
