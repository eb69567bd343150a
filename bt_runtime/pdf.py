"""PDF of btsynth's own pictures: the SVG that `draw` and `timeline` write, drawn again
with matplotlib's PDF backend (vector shapes, DejaVu Sans embedded, no system package).

Only what btsynth's SVG uses is read: `rect` (rounded, dashed), `ellipse`, `circle`,
`line`, `polyline`, `polygon`, `path` (M, L, H, V, Z), `text` (anchor, size, colour) and
`g` (stroke and fill inherited); titles (tooltips) are left out.  One SVG pixel is one
PDF point; the file carries no date, so the same picture gives the same bytes.
"""

from __future__ import annotations

import io
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from typing import Any

from bt_runtime.spec import TreeError

SVG = "{http://www.w3.org/2000/svg}"
_INHERITED = ("stroke", "stroke-width", "fill", "font-size", "stroke-dasharray")


def pdf(svg: str) -> bytes:
    """The picture `svg` (btsynth's SVG) as PDF bytes."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    root = ET.fromstring(svg)
    width, height = float(root.get("width", "100")), float(root.get("height", "100"))
    figure = plt.figure(figsize=(width / 72, height / 72), dpi=72)
    try:
        axes = figure.add_axes((0.0, 0.0, 1.0, 1.0))
        axes.set_xlim(0, width)
        axes.set_ylim(height, 0)
        axes.set_axis_off()
        style = {"stroke": "none", "fill": "black", "stroke-width": "1",
                 "font-size": root.get("font-size", "12")}
        _children(axes, root, style)
        out = io.BytesIO()
        figure.savefig(out, format="pdf", metadata={"CreationDate": None})
        return out.getvalue()
    finally:
        plt.close(figure)


def _children(axes: Any, parent: ET.Element, style: Mapping[str, str]) -> None:
    for element in parent:
        tag = element.tag.removeprefix(SVG)
        own = dict(style)
        own.update({k: v for k, v in element.attrib.items() if k in _INHERITED})
        if tag == "g":
            _children(axes, element, own)
        elif tag != "title":
            _shape(axes, tag, element, own)


def _colour(value: str | None) -> str:
    return "none" if value in (None, "none") else str(value)


def _line_style(style: Mapping[str, str]) -> dict[str, Any]:
    found: dict[str, Any] = {"linewidth": float(style.get("stroke-width", "1")),
                             "edgecolor": _colour(style.get("stroke"))}
    dashes = style.get("stroke-dasharray")
    if dashes:
        found["linestyle"] = (0, tuple(float(d) for d in re.split(r"[ ,]+", dashes.strip())))
    return found


def _shape(axes: Any, tag: str, e: ET.Element, style: Mapping[str, str]) -> None:
    from matplotlib import patches
    from matplotlib.path import Path

    def number(name: str) -> float:
        return float(e.get(name, "0"))

    fill = _colour(style.get("fill"))
    paint = {"facecolor": fill, **_line_style(style)}
    if tag == "rect":
        x, y, w, h = number("x"), number("y"), number("width"), number("height")
        corner = number("rx")
        box = f"round,pad=0,rounding_size={corner}" if corner else "square,pad=0"
        axes.add_patch(patches.FancyBboxPatch((x, y), w, h, boxstyle=box, **paint))
    elif tag in ("ellipse", "circle"):
        rx = number("r") if tag == "circle" else number("rx")
        ry = number("r") if tag == "circle" else number("ry")
        axes.add_patch(patches.Ellipse((number("cx"), number("cy")), 2 * rx, 2 * ry, **paint))
    elif tag == "line":
        line = _line_style(style)
        axes.plot([number("x1"), number("x2")], [number("y1"), number("y2")],
                  color=line["edgecolor"], linewidth=line["linewidth"],
                  linestyle=line.get("linestyle", "-"), solid_capstyle="butt")
    elif tag in ("polyline", "polygon", "path"):
        points, closed = (_points(e.get("points", "")), tag == "polygon") if tag != "path" \
            else _path(e.get("d", ""))
        if points:
            codes = [Path.MOVETO] + [Path.LINETO] * (len(points) - 1)
            if closed:
                points, codes = points + [points[0]], codes + [Path.CLOSEPOLY]
            axes.add_patch(patches.PathPatch(Path(points, codes), **paint))
    elif tag == "text":
        anchor = {"middle": "center", "end": "right"}.get(e.get("text-anchor", ""), "left")
        text = "".join(e.itertext())
        axes.text(number("x"), number("y"), text, ha=anchor, va="baseline",
                  fontsize=float(style.get("font-size", "12")), family="DejaVu Sans",
                  color=_colour(style.get("fill")) if style.get("fill") != "none" else "black")
    else:
        raise TreeError(f"cannot write <{tag}> to PDF")


def _points(text: str) -> list[tuple[float, float]]:
    numbers = [float(v) for v in re.split(r"[ ,]+", text.strip()) if v]
    return list(zip(numbers[::2], numbers[1::2]))


def _path(d: str) -> tuple[list[tuple[float, float]], bool]:
    """The points of a path of M, L, H, V and Z commands (absolute), and whether closed."""
    points: list[tuple[float, float]] = []
    closed = False
    for command, args in re.findall(r"([MLHVZmlhvz])([^MLHVZmlhvz]*)", d):
        values = [float(v) for v in re.split(r"[ ,]+", args.strip()) if v]
        if command in "ML":
            points += list(zip(values[::2], values[1::2]))
        elif command == "H":
            points += [(v, points[-1][1]) for v in values]
        elif command == "V":
            points += [(points[-1][0], v) for v in values]
        elif command in "Zz":
            closed = True
        else:
            raise TreeError(f"cannot write the path command {command} to PDF")
    return points, closed
