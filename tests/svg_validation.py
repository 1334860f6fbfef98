"""SVG validation for tests: every SVG vecfx writes must be valid SVG 1.1.

Preferred: lxml against the SVG 1.1 DTD from Debian's w3c-sgml-lib
(/usr/share/xml/w3c-sgml-lib/schema/dtd/REC-SVG11-20110816/svg11.dtd; `apt-get install
w3c-sgml-lib`, `pip install lxml`). SVG 1.1 allows attributes and elements from foreign
namespaces (§5.13), which a DTD cannot express: the Inkscape layer attributes are removed
before the DTD check. Fallback when lxml or the DTD is missing: svgwrite's own SVG 1.1
Full validator over every element, attribute and parent/child pair.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ElementTree

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"
DTD_PATH = "/usr/share/xml/w3c-sgml-lib/schema/dtd/REC-SVG11-20110816/svg11.dtd"
_DTD = None


def _dtd():
    global _DTD
    if _DTD is None:
        from lxml import etree

        _DTD = etree.DTD(DTD_PATH)
    return _DTD


def validation_method() -> str:
    try:
        import lxml  # noqa: F401
    except ImportError:
        return "svgwrite"
    return "dtd" if os.path.exists(DTD_PATH) else "svgwrite"


def _foreign(name: str) -> bool:
    return name.startswith("{") and not name.startswith("{" + XLINK_NS) and not name.startswith("{" + SVG_NS)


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


def _validate_svgwrite(data: bytes) -> None:
    from svgwrite.validator2 import get_validator

    validator = get_validator("full", debug=True)
    root = ElementTree.fromstring(data)

    def local(name: str) -> str:
        return name.split("}", 1)[1] if name.startswith("{" + SVG_NS) else name

    def visit(element, parent):
        tag = local(element.tag)
        assert not tag.startswith("{"), f"foreign element {tag} in SVG"
        if parent is not None:
            assert validator.is_valid_children(parent, tag), f"<{tag}> may not be a child of <{parent}>"
        for name, value in element.attrib.items():
            if _foreign(name):
                continue
            name = name.replace("{" + XLINK_NS + "}", "xlink:")
            validator.check_svg_attribute_value(tag, name, value)
        for child in element:
            visit(child, tag)

    visit(root, None)


def assert_valid_svg(data: bytes | str) -> None:
    """Raise AssertionError (or svgwrite's TypeError/ValueError) unless `data` is valid SVG 1.1."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    if validation_method() == "dtd":
        _validate_dtd(data)
    else:
        _validate_svgwrite(data)
