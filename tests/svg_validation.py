"""SVG validation for tests: every SVG vecfx writes must be valid SVG 1.1.

Preferred: lxml against the SVG 1.1 DTD from Debian's w3c-sgml-lib (`apt-get install
w3c-sgml-lib`; where it is: system_tools.py). SVG 1.1 allows attributes and elements from
foreign namespaces (§5.13), which a DTD cannot express: the Inkscape layer attributes are
removed before the DTD check.

Fallback when lxml or the DTD is missing: the checks the DTD makes, from svgwrite's SVG 1.1
Full tables — every element known, every parent/child pair and attribute allowed, text only
where the content model allows it, required attributes present, enumerated values among
their constants, ids unique XML names. The DTD declares every other attribute CDATA, so the
fallback leaves their values alone as the DTD does (svgwrite's datatype checks go further:
they reject the empty `d` that Cairo writes for a space glyph, which the DTD, and SVG's path
grammar, allow). `test_svg_validation.py` holds the two verdicts to agree where the DTD is
installed.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ElementTree

import system_tools

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"
XML_NS = "http://www.w3.org/XML/1998/namespace"
_DTD = None

# From the DTD, which svgwrite's tables leave out: the elements whose content model is mixed
# (may hold character data), and the #REQUIRED attributes of each element.
TEXT_CONTENT = frozenset({"a", "altGlyph", "desc", "foreignObject", "metadata", "script", "style", "text",
                          "textPath", "title", "tspan"})
REQUIRED = {element: tuple(names.split()) for element, names in {
    "a": "xlink:href", "animate": "attributeName", "animateColor": "attributeName",
    "animateTransform": "attributeName", "circle": "r", "color-profile": "name", "cursor": "xlink:href",
    "ellipse": "rx ry", "feBlend": "in2", "feComposite": "in2", "feConvolveMatrix": "kernelMatrix",
    "feDisplacementMap": "in2", "feFuncA": "type", "feFuncB": "type", "feFuncG": "type", "feFuncR": "type",
    "feImage": "xlink:href", "font": "horiz-adv-x", "font-face-uri": "xlink:href",
    "foreignObject": "width height", "hkern": "k", "image": "width height xlink:href", "mpath": "xlink:href",
    "path": "d", "polygon": "points", "polyline": "points", "rect": "width height", "script": "type",
    "set": "attributeName", "stop": "offset", "style": "type", "textPath": "xlink:href", "tref": "xlink:href",
    "use": "xlink:href", "vkern": "k"}.items()}
# XML's Name production (ID values), close enough for the ids documents carry.
_XML_NAME = re.compile(r"(?:[^\W\d]|:)[\w.:\-\u00b7\u0300-\u036f\u203f\u2040]*")


def _dtd():
    global _DTD
    if _DTD is None:
        from lxml import etree

        _DTD = etree.DTD(system_tools.find("svg11_dtd"))
    return _DTD


def validation_method() -> str:
    try:
        import lxml  # noqa: F401
    except ImportError:
        return "svgwrite"
    return "svgwrite" if system_tools.find("svg11_dtd") is None else "dtd"


def _foreign(name: str) -> bool:
    return name.startswith("{") and not name.startswith(("{" + XLINK_NS, "{" + SVG_NS, "{" + XML_NS))


def _validate_dtd(data: bytes) -> None:
    from lxml import etree

    root = etree.fromstring(data, etree.XMLParser(resolve_entities=False, no_network=True))
    for element in root.iter():
        for name in [n for n in element.attrib if _foreign(n)]:
            del element.attrib[name]
    etree.cleanup_namespaces(root)
    dtd = _dtd()
    if not dtd.validate(root):
        errors = "; ".join(str(e) for e in list(dtd.error_log.filter_from_errors())[:5])
        raise AssertionError(f"SVG is not valid SVG 1.1: {errors}")


def _svgwrite_name(name: str) -> str:
    return name.replace("{" + XLINK_NS + "}", "xlink:").replace("{" + XML_NS + "}", "xml:")


def _validate_svgwrite(data: bytes) -> None:
    from svgwrite.validator2 import get_validator

    validator = get_validator("full", debug=True)
    root = ElementTree.fromstring(data)
    ids = set()

    def check(condition: bool, message: str) -> None:
        if not condition:
            raise AssertionError(f"SVG is not valid SVG 1.1: {message}")

    def visit(element, parent):
        check(element.tag.startswith("{" + SVG_NS + "}"), f"foreign element {element.tag}")
        tag = element.tag.split("}", 1)[1]
        check(validator.is_valid_elementname(tag), f"unknown element <{tag}>")
        if parent is not None:
            check(validator.is_valid_children(parent, tag), f"<{tag}> may not be a child of <{parent}>")
        attributes = {_svgwrite_name(name): value for name, value in element.attrib.items() if not _foreign(name)}
        for name, value in attributes.items():
            check(validator.is_valid_svg_attribute(tag, name), f"attribute {name} not allowed on <{tag}>")
            declared = validator.attributes[name]
            if not declared.get_types(tag):     # an enumeration in the DTD; the rest is CDATA
                check(value in declared.get_const(tag), f"{name}={value!r} on <{tag}> is not one of its values")
        missing = [name for name in REQUIRED.get(tag, ()) if name not in attributes]
        check(not missing, f"<{tag}> lacks required {', '.join(missing)}")
        if "id" in attributes:
            check(_XML_NAME.fullmatch(attributes["id"]) is not None, f"id {attributes['id']!r} is not an XML name")
            check(attributes["id"] not in ids, f"id {attributes['id']!r} used twice")
            ids.add(attributes["id"])
        texts = [element.text] + [child.tail for child in element]
        check(tag in TEXT_CONTENT or not "".join(t or "" for t in texts).strip(), f"text inside <{tag}>")
        for child in element:
            visit(child, tag)

    visit(root, None)


def assert_valid_svg(data: bytes | str, method: str | None = None) -> None:
    """Raise AssertionError unless `data` is valid SVG 1.1 (`method`: "dtd" or "svgwrite",
    default the best one installed)."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    if (method or validation_method()) == "dtd":
        _validate_dtd(data)
    else:
        _validate_svgwrite(data)
