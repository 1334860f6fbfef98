"""The tests' SVG 1.1 check gives the same verdict with and without the DTD installed.

Without Debian's w3c-sgml-lib the check falls back to svgwrite's SVG 1.1 tables; it must
accept what the DTD accepts (Cairo's empty `d` for a space glyph) and still reject what the
DTD rejects. Where the DTD is installed the two are compared document by document.
"""

from __future__ import annotations

import pytest

from vecfx import bench, effects as effect_registry
from vecfx.params import ParamError
from vecfx.render import svg_bytes

import svg_validation
from helpers import effect_scene
from svg_validation import assert_valid_svg

VALID = {
    "empty path data": '<path d=""/>',
    "text and tspan": '<text x="1" y="9">a <tspan fill="red">b</tspan> c</text>',
    "enumerated value": '<g fill-rule="evenodd" stroke-linecap="round"><circle r="2"/></g>',
    "unique ids": '<g id="river"><path id="river-water" d="M0 0L1 1"/></g>',
    "xml space": '<text xml:space="preserve"> a </text>',
    "linked use": '<defs><path id="p" d="M0 0"/></defs><use xlink:href="#p"/>',
}
INVALID = {
    "unknown element": "<blob/>",
    "child not allowed": '<path d="M0 0"><rect width="1" height="1"/></path>',
    "attribute not allowed": '<rect width="1" height="1" colour="red"/>',
    "value not in the enumeration": '<path d="M0 0" fill-rule="odd"/>',
    "id used twice": '<g id="a"/><g id="a"/>',
    "id not an XML name": '<g id="1a"/>',
    "text where only elements go": "<g>loose</g>",
    "required attribute missing": "<path/>",
    "another required attribute missing": '<rect width="1"/>',
    "foreign element": '<x:thing xmlns:x="urn:x"/>',
}


def document(body: str) -> bytes:
    return ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
            f'version="1.1" width="10" height="10">{body}</svg>').encode()


def cairo_plot(tmp_path) -> bytes:
    """Cairo's SVG surface output with toy text: a space glyph is `<path d=""/>`."""
    rows = [{"effect": "a b", "elements": n, "model_ms": n / 100} for n in (10, 100, 1000)]
    bench.scaling_plot(rows, str(tmp_path / "plot.svg"))
    return (tmp_path / "plot.svg").read_bytes()


def effect_frames():
    for name in effect_registry.names():
        try:
            scene = effect_scene(name, frame_size=(120, 96), seed=1)
        except ParamError:      # needs a world-space camera set-up
            continue
        yield name, svg_bytes(scene.frame(2))


@pytest.mark.parametrize("body", VALID.values(), ids=VALID.keys())
def test_fallback_accepts_what_the_dtd_accepts(body):
    assert_valid_svg(document(body), method="svgwrite")


def test_fallback_accepts_cairos_empty_path_for_a_space(tmp_path):
    plot = cairo_plot(tmp_path)
    assert b'd=""' in plot
    assert_valid_svg(plot, method="svgwrite")


@pytest.mark.parametrize("body", INVALID.values(), ids=INVALID.keys())
def test_fallback_rejects_what_the_dtd_rejects(body):
    with pytest.raises(AssertionError, match="not valid SVG 1.1"):
        assert_valid_svg(document(body), method="svgwrite")


def test_fallback_and_dtd_agree(svg11_dtd, tmp_path):
    accepted = [document(body) for body in VALID.values()] + [cairo_plot(tmp_path)]
    accepted += [data for _, data in effect_frames()]
    for data in accepted:
        for method in ("dtd", "svgwrite"):
            assert_valid_svg(data, method=method)
    for body in INVALID.values():
        for method in ("dtd", "svgwrite"):
            with pytest.raises(AssertionError):
                assert_valid_svg(document(body), method=method)


def test_fallback_tables_are_the_dtds(svg11_dtd):
    from lxml import etree

    dtd = etree.DTD(svg11_dtd)
    assert svg_validation.TEXT_CONTENT == {element.name for element in dtd.elements() if element.type == "mixed"}
    required = {}
    for element in dtd.elements():
        for attribute in element.attributes():
            if attribute.default == "required":
                name = f"{attribute.prefix}:{attribute.name}" if attribute.prefix else attribute.name
                required.setdefault(element.name, set()).add(name)
    assert {element: set(names) for element, names in svg_validation.REQUIRED.items()} == required
