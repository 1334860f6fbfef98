"""Reference for tests: the SVG of record written as one svgwrite element per node, as
vecfx wrote it before the layer tree became text. vecfx.render's writer must give the
same bytes; both share the document shell, ids, paints and number formatting."""

from __future__ import annotations

from vecfx.display import Dots, Frame, Group, Path
from vecfx.render.base import dot_color_groups
from vecfx.render.svg_backend import SvgRenderer, circles_d, path_d


class ElementWriter(SvgRenderer):
    def path_element(self, node: Path, parent_id: str):
        attributes = {name.replace("-", "_"): value for name, value in self.path_attributes(node, parent_id).items()}
        return self.drawing.path(d=path_d(node.vertices, node.codes), **attributes)

    def dot_elements(self, node: Dots, parent_id: str):
        elements = []
        for paint, mask in dot_color_groups(node):
            fill, opacity = self.paint(paint)
            attributes = {"id": self.unique_id(f"{parent_id}-{node.name}"),
                          "d": circles_d(node.centers[mask], node.radii[mask]), "fill": fill}
            if opacity < 1.0:
                attributes["fill_opacity"] = f"{opacity:.4g}"
            elements.append(self.drawing.path(**attributes))
        return elements

    def group_element(self, node: Group, element_id: str, layer: bool):
        attributes = {"id": element_id}
        if node.opacity < 1.0:
            attributes["opacity"] = f"{node.opacity:.4g}"
        if node.transform is not None:
            attributes["transform"] = f"matrix({' '.join(f'{v:.6g}' for v in node.transform)})"
        element = self.drawing.g(**attributes)
        element.attribs["inkscape:label"] = node.name
        if layer:
            element.attribs["inkscape:groupmode"] = "layer"
        for child in node.children:
            self.add_element(element, child, element_id)
        return element

    def add_element(self, parent, node, parent_id: str):
        if isinstance(node, Group):
            parent.add(self.group_element(node, self.unique_id(f"{parent_id}-{node.name}"), layer=False))
        elif isinstance(node, Path):
            if len(node.codes):
                parent.add(self.path_element(node, parent_id))
        else:
            for element in self.dot_elements(node, parent_id):
                parent.add(element)

    def element_document(self) -> str:
        self.add_background()
        root, container = self.frame.root, self.drawing
        if root.transform is not None or root.opacity < 1.0:
            container = self.group_element(Group(root.name, (), root.transform, root.opacity),
                                           self.unique_id(root.name), layer=False)
            self.drawing.add(container)
        for child in root.children:
            if isinstance(child, Group):
                container.add(self.group_element(child, self.unique_id(child.name), layer=True))
            else:
                self.add_element(container, child, root.name)
        return self.drawing.tostring()


def svg_bytes(frame: Frame) -> bytes:
    document = ElementWriter(frame).element_document()
    return ('<?xml version="1.0" encoding="utf-8" ?>\n' + document + "\n").encode("utf-8")
