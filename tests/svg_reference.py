"""Reference for tests: the SVG of record written as one svgwrite element per node, as
vecfx wrote it before the layer tree became text. vecfx.render's writer must give the
same bytes; both share the document shell, ids, paints and number formatting, while the
elements, their attributes and the background are svgwrite's own here (keyword
attributes, which svgwrite turns into SVG's names: `fill_opacity` -> `fill-opacity`)."""

from __future__ import annotations

from vecfx.display import Dots, Frame, Group, Path, element_id
from vecfx.render.base import dot_color_groups, dot_color_name
from vecfx.render.svg_backend import SvgRenderer, _Parent, circles_d, path_d


def svgwrite_keywords(attributes: dict[str, str]) -> dict[str, str]:
    return {name.replace("-", "_"): value for name, value in attributes.items()}


class ElementWriter(SvgRenderer):
    def path_element(self, node: Path, parent: _Parent):
        return self.drawing.path(d=path_d(node.vertices, node.codes),
                                 **svgwrite_keywords(self.path_attributes(node, parent)))

    def dot_elements(self, node: Dots, parent: _Parent):
        return [self.drawing.path(d=circles_d(node.centers[mask], node.radii[mask]),
                                  **svgwrite_keywords(self.circles_attributes(dot_color_name(node, paint), paint,
                                                                              parent)))
                for paint, mask in dot_color_groups(node)]

    def group_element(self, node: Group, element_id: str, layer: bool):
        attributes = {"id": element_id}
        if node.opacity < 1.0:
            attributes["opacity"] = f"{node.opacity:.4g}"
        if node.transform is not None:
            attributes["transform"] = f"matrix({' '.join(f'{v:.6g}' for v in node.transform)})"
        if node.clip is not None:
            clip_id = self.clip_path(node.clip, element_id, path_d(node.clip.vertices, node.clip.codes))
            attributes["clip_path"] = f"url(#{clip_id})"
        element = self.drawing.g(**attributes)
        element.attribs["inkscape:label"] = node.name
        if layer:
            element.attribs["inkscape:groupmode"] = "layer"
        state = _Parent(element_id, False, None, {})
        for child in node.children:
            self.add_element(element, child, state)
        return element

    def add_element(self, parent, node, state: _Parent):
        if isinstance(node, Group):
            layer = state.top_level
            parent.add(self.group_element(node, self.node_id(state, node.name, layer=layer), layer=layer))
        elif isinstance(node, Path):
            if len(node.codes):
                parent.add(self.path_element(node, state))
        else:
            for element in self.dot_elements(node, state):
                parent.add(element)

    def element_document(self) -> str:
        """The layers first (they claim their ids before the background does), then the
        drawing in document order: background, then the root's group or the layers."""
        root = self.frame.root
        top = _Parent(element_id(root.name), True, None, {})
        wrapped = root.transform is not None or root.opacity < 1.0 or root.clip is not None
        container = _Collector()
        if wrapped:
            container = self.group_element(Group(root.name, (), root.transform, root.opacity, root.clip),
                                           self.unique_id(top.id), layer=False)
        for child in root.children:
            self.add_element(container, child, top)
        background = self.reference_background()
        if background is not None:
            self.drawing.add(background)
        for element in [container] if wrapped else container.elements:
            self.drawing.add(element)
        return self.drawing.tostring()

    def reference_background(self):
        color = self.frame.background
        if color is None or color.a == 0:
            return None
        x, y, width, height = self.view()
        keywords = {"fill_opacity": f"{color.a:.4g}"} if color.a < 1 else {}
        return self.drawing.rect(insert=(x, y), size=(width, height), fill=color.hex_rgb(),
                                 id=self.unique_id("background"), **keywords)


class _Collector:
    """Stands in for the drawing while the layers are built: the background goes in first."""

    def __init__(self):
        self.elements: list = []

    def add(self, element):
        self.elements.append(element)


def svg_bytes(frame: Frame) -> bytes:
    document = ElementWriter(frame).element_document()
    return ('<?xml version="1.0" encoding="utf-8" ?>\n' + document + "\n").encode("utf-8")
