"""Shape in-betweening and its assessment (docs/models.md, "In-betweening"): methods, criteria, key files,
the `vecfx assess` command (called through its own parser), the candle's key cycle and
the walk model."""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path as FilePath

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from vecfx.cli import assess
from vecfx.morph import (
    acceptable,
    area,
    area_error,
    assess_figure,
    ccli,
    chain,
    eased,
    inbetween,
    intrinsic,
    keyed,
    keyshape_cycle,
    length,
    overlap,
    pcli,
    segments,
    spacing,
    spring,
    timing,
    turn_conflicts,
    turning_angles,
    walk,
    wrap_angle,
)
from vecfx.morph.keys import KeysError, keys_from_json, keys_from_svg

SAMPLES = FilePath(__file__).resolve().parent.parent / "samples" / "assess"
SQUARE = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]])


def rotated(points, degrees, center):
    angle = np.radians(degrees)
    matrix = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return (np.asarray(points) - center) @ matrix.T + center


TURNED = rotated(SQUARE, 90, SQUARE.mean(axis=0))


# --- the methods ---------------------------------------------------------------------------

def test_square_turned_90_ccli_loses_half_its_area_pcli_none():
    t = 0.5
    assert area_error(SQUARE, TURNED, ccli(SQUARE, TURNED, t), t) == pytest.approx(-0.5)
    assert area_error(SQUARE, TURNED, pcli(SQUARE, TURNED, t), t) == pytest.approx(0.0, abs=1e-12)
    assert area_error(SQUARE, TURNED, intrinsic(SQUARE, TURNED, t), t) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("method", ["ccli", "pcli", "intrinsic"])
def test_methods_reproduce_the_keys_and_vectorise_over_t(method):
    t = np.linspace(0.0, 1.0, 9)
    shapes = inbetween(SQUARE, TURNED, t, method)
    assert shapes.shape == (9, 4, 2)
    np.testing.assert_allclose(shapes[0], SQUARE, atol=1e-9)
    np.testing.assert_allclose(shapes[-1], TURNED, atol=1e-9)
    one_at_a_time = np.stack([inbetween(SQUARE, TURNED, value, method) for value in t])
    np.testing.assert_allclose(shapes, one_at_a_time, atol=1e-12)
    assert inbetween(SQUARE, TURNED, np.zeros((2, 3)), method).shape == (2, 3, 4, 2)


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4), st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4),
       st.lists(st.floats(5.0, 50.0), min_size=4, max_size=4))
def test_pcli_keeps_segment_lengths(angles_a, angles_b, lengths):
    a = chain([10.0, 20.0], lengths, angles_a, relative=False)
    b = chain([60.0, -5.0], lengths, angles_b, relative=False)
    shapes = pcli(a, b, np.linspace(0.0, 1.0, 7))
    np.testing.assert_allclose(segments(shapes)[0], np.broadcast_to(lengths, (7, 4)), rtol=1e-9)


def test_pcli_turns_through_the_shorter_angle():
    a = np.array([[0.0, 0.0], [10.0, 0.0]])
    b = np.array([[0.0, 0.0], [0.0, -10.0]])          # 270 degrees one way = 90 the other
    halfway = pcli(a, b, 0.5)
    assert np.degrees(segments(halfway)[1][0]) == pytest.approx(-45.0)


def test_pcli_half_turn_is_deterministic():
    a = np.array([[0.0, 0.0], [10.0, 0.0]])
    for wobble in (1e-12, -1e-12, 0.0):
        b = np.array([[0.0, 0.0], [-10.0, wobble]])
        quarter = pcli(a, b, 0.5)
        # Every near-half turn goes the same, positive way (clockwise on screen: +y).
        np.testing.assert_allclose(quarter[1], [0.0, 10.0], atol=1e-9)
        np.testing.assert_array_equal(quarter, pcli(a, b, 0.5))
    assert wrap_angle(np.pi) == np.pi and wrap_angle(-np.pi) == np.pi
    assert wrap_angle(np.pi - 1e-3) > 0 > wrap_angle(-np.pi + 1e-3)


def test_pcli_anchor_travels_in_a_straight_line():
    shapes = pcli(SQUARE, TURNED, np.linspace(0, 1, 5), anchor=2)
    np.testing.assert_allclose(shapes[:, 2], ccli(SQUARE, TURNED, np.linspace(0, 1, 5))[:, 2], atol=1e-9)
    centred = pcli(SQUARE, TURNED, 0.5, anchor="centroid")
    np.testing.assert_allclose(centred.mean(axis=0), SQUARE.mean(axis=0), atol=1e-9)


def test_intrinsic_closes_polygons_with_interpolated_vertex_angles():
    a = np.array([[0.0, 0.0], [100.0, 0.0], [120.0, 80.0], [10.0, 90.0], [-20.0, 40.0]])
    b = np.array([[0.0, 0.0], [60.0, -10.0], [150.0, 100.0], [-20.0, 60.0], [-40.0, 20.0]])
    t = np.linspace(0.0, 1.0, 6)
    shapes = intrinsic(a, b, t)
    expected = turning_angles(a) + (turning_angles(b) - turning_angles(a)) * t[:, None]
    # All N vertex angles — including the two at the closing edge — are the keys' blend.
    np.testing.assert_allclose(turning_angles(shapes), expected, atol=1e-9)
    # Without the length correction the interpolated edges would not close.
    lengths_a, _ = segments(a, closed=True)
    lengths_b, _ = segments(b, closed=True)
    _, directions = segments(shapes[3], closed=True)
    naive = lengths_a + (lengths_b - lengths_a) * t[3]
    gap = np.sum(naive[:, None] * np.stack([np.cos(directions), np.sin(directions)], -1), axis=0)
    assert np.linalg.norm(gap) > 1.0
    assert np.all(segments(shapes, closed=True)[0] > 0)


def test_intrinsic_open_polyline_keeps_the_bend_of_a_long_curl():
    keys = keys_from_json((SAMPLES / "whip.json").read_bytes())
    a, b = keys.a["whip"], keys.b["whip"]
    shapes = intrinsic(a, b, np.linspace(0, 1, 5), closed=False)
    bends = turning_angles(shapes, closed=False)
    assert np.all(bends <= 1e-9)                       # every joint bends one way: no fold
    np.testing.assert_array_equal(turn_conflicts(a, b), [6, 7])   # PCLI folds the last two


def test_inbetween_rejects_bad_input():
    with pytest.raises(ValueError, match="unknown in-betweening method"):
        inbetween(SQUARE, TURNED, 0.5, "spline")
    with pytest.raises(ValueError, match="corresponding vertices"):
        ccli(SQUARE, TURNED[:3], 0.5)
    with pytest.raises(ValueError, match="anchor"):
        pcli(SQUARE, TURNED, 0.5, anchor=9)


# --- non-linear controls --------------------------------------------------------------------

def test_spring_scaling_decays_and_never_shortens():
    bounce = spring(amplitude=0.3, decay=3.0, bounces=4)
    t = np.linspace(0.0, 1.0, 801)
    factor = bounce(t)
    assert factor.min() >= 1.0 - 1e-12 and factor.max() <= 1.3
    peaks = [factor[(t >= k / 4) & (t <= (k + 1) / 4)].max() for k in range(4)]
    assert all(later < earlier for earlier, later in zip(peaks, peaks[1:]))
    np.testing.assert_allclose(bounce(np.arange(5) / 4), 1.0, atol=1e-12)


def test_pcli_composes_with_rotation_and_scaling_controls():
    a = chain([0.0, 0.0], [40.0, 30.0], [0.0, 0.0])
    b = chain([0.0, 0.0], [40.0, 30.0], [np.pi / 2, np.pi / 4])
    t = np.linspace(0.0, 1.0, 11)
    slow = pcli(a, b, t, rotation=eased("smooth"))
    turned = segments(slow)[1][:, 0]
    np.testing.assert_allclose(turned, np.pi / 2 * t * t * (3 - 2 * t), atol=1e-12)
    bouncing = pcli(a, b, t, scaling=spring(0.3, 2.0, 3))
    np.testing.assert_allclose(segments(bouncing)[0], np.array([40.0, 30.0]) * spring(0.3, 2.0, 3)(t)[:, None])
    # Overlapping action: the second bone starts later but still arrives.
    lagging = pcli(a, b, t, rotation=overlap(eased("linear"), [0.0, 0.4]))
    np.testing.assert_allclose(lagging[-1], b, atol=1e-9)
    assert segments(lagging)[1][3, 1] == pytest.approx(segments(a)[1][1])


def test_keyed_spline_drives_a_value_through_its_keys():
    control = keyed([(0.0, 0.0), (0.3, 1.2), (1.0, 0.5)], monotone=True)
    np.testing.assert_allclose(control([0.0, 0.3, 1.0, 1.5]), [0.0, 1.2, 0.5, 0.5])
    assert control(np.linspace(0, 1, 101)).max() <= 1.2 + 1e-12
    with pytest.raises(ValueError, match="increase"):
        keyed([(0.0, 1.0), (0.0, 2.0)])


# --- the criteria ----------------------------------------------------------------------------

def test_criterion_accepts_within_ten_percent_and_rejects_beyond():
    assert acceptable([0.0, 0.0999, -0.0999])
    assert not acceptable([0.0, 0.1])
    assert not acceptable([-0.25])
    assert not acceptable([0.0, np.nan])
    assert acceptable([0.14], tol=0.15)


def test_area_error_measures_against_the_linear_ideal():
    small = SQUARE * 0.5                     # area 2500; the ideal halfway is 6250
    halfway = ccli(SQUARE, small, 0.5)       # 75 x 75 = 5625
    assert area(halfway) == pytest.approx(5625.0)
    assert area_error(SQUARE, small, halfway, 0.5) == pytest.approx(5625.0 / 6250.0 - 1.0)
    line_a, line_b = np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([[0.0, 0.0], [0.0, 30.0]])
    middle = ccli(line_a, line_b, 0.5)
    assert area_error(line_a, line_b, middle, 0.5, closed=False) == pytest.approx(length(middle) / 20.0 - 1.0)
    assert length(SQUARE, closed=True) == pytest.approx(400.0)
    with pytest.raises(ValueError, match="opposite directions"):
        area_error(SQUARE, SQUARE[::-1], SQUARE, 0.5)


def test_area_error_counts_a_shape_turned_inside_out_as_failing():
    mirrored = SQUARE * [1.0, -1.0]          # same vertex order, opposite winding
    assert area(mirrored) == area(SQUARE)
    assert area_error(SQUARE, SQUARE, mirrored, 0.5) == pytest.approx(-2.0)


def _arm(angle_degrees):
    limb = np.array([[0.0, -6.0], [60.0, -5.0], [64.0, 0.0], [60.0, 5.0], [0.0, 6.0], [-4.0, 0.0]])
    return rotated(limb, angle_degrees, np.zeros(2)) + [100.0, 50.0]


def test_per_part_assessment_flags_a_limb_the_whole_figure_misses():
    body = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 200.0], [0.0, 200.0]])
    a = {"body": body, "arm": _arm(90.0)}
    b = {"body": body, "arm": _arm(-60.0)}
    result = assess_figure(a, b, np.linspace(0.0, 1.0, 21), "ccli")
    assert result.parts["body"].passed
    assert not result.parts["arm"].passed and result.parts["arm"].worst < -0.5
    assert result.whole.passed, result.whole.worst
    assert assess_figure(a, b, np.linspace(0.0, 1.0, 21), "pcli").passed


def test_the_whole_figure_row_holds_every_measured_part_in_between():
    body = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 200.0], [0.0, 200.0]])
    a, b = {"body": body, "arm": _arm(90.0)}, {"body": body, "arm": _arm(-60.0)}
    result = assess_figure(a, b, np.linspace(0.0, 1.0, 5), "ccli")
    parts = result.parts
    assert np.array_equal(result.whole.shapes, np.concatenate([parts["body"].shapes, parts["arm"].shapes], axis=1))


@pytest.mark.parametrize("progress, kind", [
    (lambda u: u, "uniform"),
    (lambda u: 1 - (1 - u) ** 2, "ease-in"),          # slows into the last key (cannonball at the top)
    (lambda u: u * u, "ease-out"),                   # leaves the first key slowly
    (lambda u: u * u * (3 - 2 * u), "ease-in-out"),
    (lambda u: 0.5 + 4 * (u - 0.5) ** 3, "slow-middle"),
    (lambda u: 0 * u, "still"),
])
def test_timing_classification(progress, kind):
    u = np.linspace(0.0, 1.0, 13)
    path = np.stack([200 * progress(u), 50 + 30 * progress(u)], axis=-1)
    assert timing(path) == kind
    np.testing.assert_allclose(spacing(path).sum(), np.hypot(200, 30) * abs(progress(1.0) - progress(0.0)))


# --- the candle's key cycle -------------------------------------------------------------------

def test_keyshape_cycle_visits_keys_with_slow_in_and_out():
    keys = np.stack([SQUARE, TURNED * [1.0, 1.3], SQUARE * 0.8 + 10])
    np.testing.assert_allclose(keyshape_cycle(keys, [0.0, 1.0, 2.0, 3.0]), keys[[0, 1, 2, 0]], atol=1e-9)
    t = np.linspace(1.0, 2.0, 13)
    assert timing(keyshape_cycle(keys, t, method="ccli")[:, 2]) == "ease-in-out"
    np.testing.assert_allclose(keyshape_cycle(keys, 7.25, order=(0, 2)), keyshape_cycle(keys, 1.25, order=(0, 2)))
    with pytest.raises(ValueError, match="order"):
        keyshape_cycle(keys, 0.5, order=(0, 5))


# --- key files ----------------------------------------------------------------------------------

def test_json_keys_schema():
    keys = keys_from_json(json.dumps({
        "method": ["pcli"], "closed": True,
        "a": {"parts": {"body": SQUARE.tolist() + [SQUARE[0].tolist()],
                        "tail": {"points": [[0, 0], [5, 5]], "closed": False}}},
        "b": {"parts": {"tail": {"points": [[0, 0], [7, 1]], "closed": False}, "body": TURNED.tolist()}}}))
    assert keys.names == ["body", "tail"] and keys.methods == ("pcli",)
    assert keys.closed == {"body": True, "tail": False}
    assert len(keys.a["body"]) == 4                      # the repeated first point is dropped
    single = keys_from_json(json.dumps({"a": SQUARE.tolist(), "b": TURNED.tolist()}))
    assert single.names == ["shape"]


@pytest.mark.parametrize("document, message", [
    ({"a": SQUARE.tolist()}, 'missing "b"'),
    ({"a": SQUARE.tolist(), "b": TURNED[:3].tolist()}, "4 vertices in a but 3 in b"),
    ({"a": SQUARE.tolist(), "b": SQUARE[::-1].tolist()}, "clockwise in one key"),
    ({"a": SQUARE.tolist(), "b": TURNED.tolist(), "colour": 1}, "unknown key 'colour'"),
    ({"a": {"parts": {"x": SQUARE.tolist()}}, "b": {"parts": {"y": SQUARE.tolist()}}}, "only in a: x"),
    ({"a": [[0, 0], [1, "2"]], "b": SQUARE.tolist()}, "number pairs"),
    ({"a": SQUARE.tolist(), "b": TURNED.tolist(), "method": "bezier"}, "unknown method 'bezier'"),
])
def test_json_keys_errors_name_the_problem(document, message):
    with pytest.raises(KeysError, match=message):
        keys_from_json(json.dumps(document))


SVG_KEYS = """<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
     viewBox="0 0 300 200">
  <g inkscape:label="a" transform="translate(10,0)">
    <polygon id="a-box" points="0,0 100,0 100,100 0,100"/>
    <path id="a-stick" d="M 0 150 h 50 v 20"/>
  </g>
  <g id="b">
    <g transform="scale(2)"><path id="b-box" d="m 5 0 l 50 0 l 0 50 L 5 50 z"/></g>
    <polyline data-part="stick" points="0,150 40,150 60,170"/>
  </g>
</svg>"""


def test_svg_keys_groups_transforms_and_straight_paths():
    keys = keys_from_svg(SVG_KEYS)
    assert keys.names == ["box", "stick"] and keys.closed == {"box": True, "stick": False}
    np.testing.assert_allclose(keys.a["box"], [[10, 0], [110, 0], [110, 100], [10, 100]])
    np.testing.assert_allclose(keys.b["box"], [[10, 0], [110, 0], [110, 100], [10, 100]])
    np.testing.assert_allclose(keys.a["stick"], [[10, 150], [60, 150], [60, 170]])
    assert keys.canvas == (0.0, 0.0, 300.0, 200.0)


def test_svg_keys_reject_curves_with_a_clear_message():
    curved = SVG_KEYS.replace("M 0 150 h 50 v 20", "M 0 150 C 10 10 20 20 50 170")
    with pytest.raises(KeysError, match="curve command 'C'.*Flatten"):
        keys_from_svg(curved)
    with pytest.raises(KeysError, match="no element with id or inkscape:label 'b'"):
        keys_from_svg(SVG_KEYS.replace('id="b"', 'id="c"'))


# --- the command ------------------------------------------------------------------------------

def run_assess(*argv) -> int:
    parser = argparse.ArgumentParser(prog="vecfx assess")
    assess.add_arguments(parser)
    return assess.run(parser.parse_args([str(a) for a in argv]))


def pdf_facts(path) -> tuple[int, int]:
    """(pages, raster images) of a PDF."""
    from pypdf import PdfReader

    reader = PdfReader(str(path))
    return len(reader.pages), sum(len(page.images) for page in reader.pages)


def test_assess_json_prints_the_table_and_writes_a_vector_report(tmp_path, capsys):
    report = tmp_path / "report.pdf"
    assert run_assess(SAMPLES / "arm.json", "--out", report) == 0
    out = capsys.readouterr().out
    assert "t=0.500" in out and "forearm" in out and "whole figure" in out
    forearm_ccli = next(line for line in out.splitlines() if line.startswith("forearm"))
    assert "ccli" in forearm_ccli and forearm_ccli.rstrip().endswith("FAIL")
    verdict = out.split("which method keeps the shape:")[1]
    assert "forearm (area)" in verdict and "pcli, intrinsic" in verdict
    assert pdf_facts(report) == (1, 0)
    first = report.read_bytes()
    assert run_assess(SAMPLES / "arm.json", "--out", report) == 0
    assert report.read_bytes() == first                 # byte-identical output


def test_assess_svg_keys_and_frames(tmp_path, capsys):
    frames = tmp_path / "frames"
    assert run_assess(SAMPLES / "arm.svg", "--method", "pcli", "--steps", "3", "--frames", frames,
                      "--format", "svg,json") == 0
    assert "pcli" in capsys.readouterr().out
    names = sorted(os.listdir(frames))
    assert names == [f"frame_{i:04d}.{ext}" for i in range(5) for ext in ("json", "svg")]
    frame = json.loads((frames / "frame_0002.json").read_text())
    assert frame["time"] == pytest.approx(0.5)
    assert [group["name"] for group in frame["root"]["children"][0]["children"]] == [
        "head", "torso", "upper-arm", "forearm"]


def test_assess_several_methods_write_one_folder_each(tmp_path):
    assert run_assess(SAMPLES / "square.json", "--steps", "1", "--frames", tmp_path / "f", "--format", "svg") == 0
    assert sorted(os.listdir(tmp_path / "f")) == ["ccli", "intrinsic", "pcli"]
    assert sorted(os.listdir(tmp_path / "f" / "pcli")) == [f"frame_{i:04d}.svg" for i in range(3)]


@pytest.mark.parametrize("argv, message", [
    (["missing.json"], "cannot read"),
    (["{samples}/arm.json", "--method", "spline"], "unknown 'spline'"),
    (["{samples}/arm.json", "--steps", "0"], "--steps"),
    (["{samples}/arm.json", "--out", "{tmp}/report.png"], "ending in .pdf"),
    (["{samples}/arm.json", "--frames", "{tmp}/f", "--format", "gif"], "--format"),
    (["{tmp}/bad.json", "--out", "{tmp}/report.pdf"], "4 vertices in a but 3 in b"),
    (["{tmp}/curve.svg", "--out", "{tmp}/report.pdf"], "curve command"),
    ([], "give a KEYS file"),
    (["--walk", "moonwalk"], "unknown 'moonwalk'"),
    (["--walk", "--steps", "5"], "--steps applies to assessing KEYS"),
    (["{samples}/arm.json", "--easing", "bounce"], "--easing"),
    (["{tmp}/huge.json", "--out", "{tmp}/report.pdf"], "coordinates must lie within"),
    (["{tmp}/scaled.svg", "--out", "{tmp}/report.pdf"], "coordinates must lie within"),
    (["{tmp}/canvas.json", "--frames", "{tmp}/f"], "at most 16384 a side"),
    (["{tmp}/deep.json", "--out", "{tmp}/report.pdf"], "deep.json: nested too deeply"),
])
def test_assess_user_errors_exit_2_with_a_message_and_write_nothing(tmp_path, capsys, argv, message):
    (tmp_path / "bad.json").write_text(json.dumps({"a": SQUARE.tolist(), "b": TURNED[:3].tolist()}))
    (tmp_path / "curve.svg").write_text(SVG_KEYS.replace("M 0 150 h 50 v 20", "M 0 150 Q 10 10 50 170"))
    (tmp_path / "huge.json").write_text(json.dumps({"a": SQUARE.tolist(), "b": (TURNED * 1e306).tolist()}))
    (tmp_path / "scaled.svg").write_text(SVG_KEYS.replace('transform="scale(2)"', 'transform="scale(1e308)"'))
    (tmp_path / "canvas.json").write_text(json.dumps({"a": SQUARE.tolist(), "b": TURNED.tolist(),
                                                      "canvas": [1e9, 1e9]}))
    (tmp_path / "deep.json").write_text('{"a": ' + "[" * 1000 + "]" * 1000 + ', "b": []}')
    before = sorted(os.listdir(tmp_path))
    argv = [a.format(samples=SAMPLES, tmp=tmp_path) for a in argv]
    assert run_assess(*argv) == 2
    error = capsys.readouterr().err
    assert message in error and "Traceback" not in error
    assert sorted(os.listdir(tmp_path)) == before


# --- the walk model -------------------------------------------------------------------------

def test_walk_angles_follow_the_constraints_with_the_amplitude_factor():
    table = walk.CONSTRAINTS
    reference = walk.WalkType("reference", 0.0, 12)
    np.testing.assert_allclose(np.degrees(walk.leg_angles(table[:, 0], reference)), table[:, 1:], atol=1e-9)
    bouncy = walk.WALK_TYPES["bouncy"]
    n = bouncy.frames_per_step
    factor = walk.amplitude_factor(np.arange(n + 1) / (2 * n), bouncy)
    np.testing.assert_allclose(factor, 1 + 0.3 * np.sin(np.arange(n + 1) * np.pi / n))
    with pytest.raises(ValueError, match="amplitude"):
        walk.WalkType("wild", 0.4, 12)


@pytest.mark.parametrize("name", sorted(walk.WALK_TYPES))
def test_walk_feet_do_not_slide_and_touch_the_ground(name):
    kind = walk.WALK_TYPES[name]
    frames = np.arange(0, 4 * kind.frames_per_step + 1) / 4.0       # quarter frames, two cycles
    joints = walk.poses(frames, kind)
    feet = np.stack([joints[k] for k in ("ankle_near", "toe_near", "ankle_far", "toe_far")], axis=1)
    np.testing.assert_allclose(feet[..., 1].max(axis=1), 0.0, atol=1e-12)       # on the ground
    # While one foot point stays the lowest (the contact), it stays put.
    lowest = np.argmax(feet[..., 1], axis=1)
    rows = np.nonzero(lowest[1:] == lowest[:-1])[0]
    slide = np.abs(feet[rows + 1, lowest[rows], 0] - feet[rows, lowest[rows], 0])
    assert len(rows) > 0.8 * len(frames) and slide.max() < 1e-3 * walk.stride(kind)
    assert np.all(np.diff(joints["hip"][:, 0]) > 0)                               # always forward


def test_walk_sheet_and_frames(tmp_path, capsys):
    sheet = tmp_path / "walk.pdf"
    assert run_assess("--walk", "--out", sheet, "--frames", tmp_path / "frames", "--format", "svg") == 0
    out = capsys.readouterr().out
    assert all(name in out for name in walk.WALK_TYPES)
    assert pdf_facts(sheet) == (1, 0)
    assert sorted(os.listdir(tmp_path / "frames")) == sorted(walk.WALK_TYPES)
    brisk = tmp_path / "frames" / "brisk"
    assert len(os.listdir(brisk)) == 4 * walk.WALK_TYPES["brisk"].frames_per_step


def test_written_frames_agree_across_renderers(tmp_path):
    from vecfx.display import frame_from_json

    from helpers import assert_renderers_agree

    assert run_assess(SAMPLES / "arm.json", "--method", "intrinsic", "--steps", "1", "--frames", tmp_path,
                      "--format", "json") == 0
    assert_renderers_agree(frame_from_json((tmp_path / "frame_0001.json").read_text()))
    assert_renderers_agree(walk.walk_frame(walk.WALK_TYPES["brisk"], 5))


def test_assess_takes_any_text_in_titles_and_part_names(tmp_path):
    """A title with NUL, a lone surrogate (JSON can spell one) and PDF syntax, and a part
    named with a control character: the report is set and the frames parse as XML."""
    from lxml import etree
    from pypdf import PdfReader

    keys = tmp_path / "odd.json"
    keys.write_text(json.dumps({"title": "t\x00i\ud800tle (x) \\", "a": {"parts": {"arm\x01": SQUARE.tolist()}},
                                "b": {"parts": {"arm\x01": TURNED.tolist()}}}))
    report = tmp_path / "report.pdf"
    assert run_assess(keys, "--method", "pcli", "--steps", "1", "--out", report, "--frames", tmp_path / "f",
                      "--format", "svg") == 0
    text = PdfReader(report).pages[0].extract_text()
    assert "t\ufffdi\ufffdtle (x) \\" in text and "arm\ufffd" in text
    for name in os.listdir(tmp_path / "f"):
        etree.parse(str(tmp_path / "f" / name), etree.XMLParser(recover=False))
