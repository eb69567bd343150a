"""Pictures of behavior trees: SVG text in pure Python, and PNG through resvg.

The drawing follows the notation of Colledanchise & Ögren (2018, *Behavior Trees in Robotics
and AI*, §1.3) that BehaviorTree.CPP and Groot users read: Fallback `?`, Sequence `→`,
Parallel `⇉`, Inverter `!` in squares, memory and reactive variants spelled out, conditions
as ellipses, actions as rounded boxes, a SubTree as a folder, a leaf whose kind the file
does not declare as a dashed box; a node's ports and pre/post-conditions in small type
below its name.  Children go left to right in tick order, each level on one row, laid out
as a tidy tree (`bt_runtime.layout`); a tree wider than the page (`MAX_WIDTH`) is drawn
indented instead: a node too wide to draw whole has its children listed below it, each a
tidy subtree, so that a decision list reads as a column of guarded actions.

Text widths come from a fixed table of DejaVu Sans advance widths, not from the fonts
installed, so the same tree gives byte-identical SVG on every machine.  PNG output renders
with DejaVu Sans from matplotlib's wheel and no system font, so it is byte-identical too.
"""

from __future__ import annotations

import importlib.util
import math
import re
import unicodedata
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from bt_runtime.layout import depths, tidy
from bt_runtime.spec import (
    FAILURE,
    IDLE,
    LEAF,
    RUNNING,
    SKIPPED,
    SUCCESS,
    Node,
    Status,
    Tree,
    TreeError,
)

SYMBOLS = {
    "Fallback": "?", "Sequence": "→", "Parallel": "⇉", "ParallelAll": "⇉ all",
    "Inverter": "!", "ReactiveFallback": "? reactive", "ReactiveSequence": "→ reactive",
    "SequenceWithMemory": "→ memory", "ForceSuccess": "force ✓", "ForceFailure": "force ✗",
    "Repeat": "repeat", "RetryUntilSuccessful": "retry",
}
# A decorator's count is part of what it does: "repeat 3", "timeout 500 ms".
_COUNTS = {"Repeat": ("num_cycles", ""), "RetryUntilSuccessful": ("num_attempts", ""),
           "Timeout": ("msec", " ms"), "Delay": ("delay_msec", " ms")}
COLOURS = {SUCCESS: "#9be89b", FAILURE: "#f4a3a3", RUNNING: "#9cc3f5", SKIPPED: "#d9d9d9"}
EDIT_COLOURS = {"insert": "#9be89b", "delete": "#f4a3a3", "relabel": "#f7e08c"}
"""Fills of a diff's edits (`btsynth diff --svg`): inserted in B, deleted from A, relabelled."""
FONT = "DejaVu Sans, Verdana, Helvetica, Arial, sans-serif"

# DejaVu Sans advance widths in thousandths of an em, for U+0020..U+007E (from the font's
# hmtx table, 2048 units per em); other characters: the table below, else 0.62 em, or a
# whole em for East Asian wide ones.
_ASCII = (
    318, 401, 460, 838, 636, 950, 780, 275, 390, 390, 500, 838, 318, 361, 318, 337, 636, 636,
    636, 636, 636, 636, 636, 636, 636, 636, 337, 337, 838, 838, 838, 531, 1000, 684, 686, 698,
    770, 632, 575, 775, 752, 295, 295, 656, 557, 863, 748, 787, 603, 787, 695, 635, 611, 732,
    684, 989, 685, 611, 685, 390, 337, 390, 838, 500, 500, 613, 635, 550, 635, 615, 352, 635,
    634, 278, 278, 579, 278, 974, 634, 612, 635, 635, 411, 521, 392, 634, 592, 818, 592, 592,
    525, 636, 337, 636, 838)
_OTHER = {"→": 838, "⇉": 838, "✓": 838, "✗": 838, "×": 838, "…": 1000, "–": 500, "—": 1000}

TEXT, SYMBOL, TITLE = 12.0, 17.0, 14.0  # font sizes (px)
LINE = 15.0  # line height of wrapped labels
WRAP = 168.0  # labels wider than this wrap at spaces
SQUARE = 28.0  # side of a one-symbol control node
PAD = 8.0  # text to box edge
LEVEL_GAP, SIBLING_GAP, COUSIN_GAP, MARGIN = 34.0, 10.0, 18.0, 12.0
TAB = 5.0  # height of a folder's tab
LEGEND, SWATCH = 24.0, 36.0  # legend line height; a swatch, its gaps and its text's start
MAX_PIXELS = 200_000_000  # a PNG's RGBA canvas: 800 MB
MAX_WIDTH = 2000.0  # px: wider trees are drawn indented (`Arrangement.AUTO`)
NOTE, NOTE_LINE, NOTE_CHARS = 10.0, 13.0, 34  # ports: font size, line height, longest value
INDENT, STACK_GAP = 28.0, 12.0  # the indented arrangement: a level's step, a child's gap


class Arrangement(Enum):
    """How a tree is laid out: tidy (levels in rows), indented (children below their
    parent), or tidy unless wider than the page."""

    AUTO = "auto"
    TIDY = "tidy"
    INDENTED = "indented"

Legend = str | Sequence[tuple[str, str]] | None  # a line of text, or (text, colour) swatches


def text_width(text: str, size: float = TEXT) -> float:
    """The width of `text` in DejaVu Sans at `size` px, from the fixed table."""
    total = 0
    for char in text:
        code = ord(char)
        if 32 <= code <= 126:
            total += _ASCII[code - 32]
        elif char in _OTHER:
            total += _OTHER[char]
        else:
            total += 1000 if unicodedata.east_asian_width(char) in ("W", "F") else 620
    return total * size / 1000


@dataclass(frozen=True)
class Box:
    """Where one node is drawn: its centre, size, shape and text lines."""

    x: float
    y: float
    width: float
    height: float
    shape: str  # square | box | ellipse | rounded | folder | unknown (a dashed box)
    lines: tuple[str, ...]
    size: float  # font size
    notes: tuple[str, ...] = ()  # ports and conditions, in small type below the lines

    @property
    def notch(self) -> float:
        """How far below the box's top an edge meets its outline (a folder's tab)."""
        return TAB if self.shape == "folder" else 0.0

    def overlaps(self, other: Box) -> bool:
        return (abs(self.x - other.x) * 2 < self.width + other.width
                and abs(self.y - other.y) * 2 < self.height + other.height)


@dataclass(frozen=True)
class Layout:
    """A tree laid out: a box for each node by depth-first number, its edges, its size."""

    boxes: tuple[Box, ...]
    nodes: tuple[Node, ...]
    edges: tuple[tuple[int, int], ...]
    rows: tuple[tuple[float, float], ...]  # top and bottom of each level's band
    level: tuple[int, ...]  # each node's level
    width: float
    height: float
    paths: Mapping[tuple[int, int], tuple[tuple[float, float], ...]] | None = None

    def edge_path(self, v: int, w: int) -> tuple[tuple[float, float], ...]:
        """The points of the edge from node v down to its child w: straight down out of v
        to the bottom of v's row, across the gap to the top of w's row, down into w; so
        edges cross no node even where rows hold nodes of different heights.  (An
        indented layout says its own paths.)"""
        if self.paths is not None:
            return self.paths[(v, w)]
        p, c = self.boxes[v], self.boxes[w]
        start, end = (p.x, p.y + p.height / 2), (c.x, c.y - c.height / 2 + c.notch)
        points = [start, (p.x, self.rows[self.level[v]][1]),
                  (c.x, self.rows[self.level[w]][0]), end]
        return tuple(q for k, q in enumerate(points) if k == 0 or q != points[k - 1])


def layout(tree: Tree, labels: Mapping[str, str] | None = None,
           arrangement: Arrangement = Arrangement.AUTO, max_width: float = MAX_WIDTH
           ) -> Layout:
    """Lay out the main tree; `labels` maps leaf names (PPDDL forms) to what is shown.
    `Arrangement.AUTO` is tidy unless that is wider than `max_width` (margins included)."""
    labels = labels or {}
    nodes = tuple(tree.root.walk())
    number = {id(node): k for k, node in enumerate(nodes)}
    children = [[number[id(c)] for c in node.children] for node in nodes]
    shapes = [_shape(node, labels) for node in nodes]
    drawn = _tidy(nodes, children, shapes)
    if arrangement is Arrangement.TIDY or (arrangement is Arrangement.AUTO and
                                           drawn.width + 2 * MARGIN <= max_width):
        return drawn
    return _indented(nodes, children, shapes, max_width - 2 * MARGIN)


_Shape = tuple[float, float, str, tuple[str, ...], float, tuple[str, ...]]


def _tidy(nodes: tuple[Node, ...], children: list[list[int]], shapes: Sequence[_Shape]
          ) -> Layout:
    parent = [-1] * len(nodes)
    for v, kids in enumerate(children):
        for w in kids:
            parent[w] = v

    def separation(a: int, b: int) -> float:
        gap = SIBLING_GAP if parent[a] == parent[b] else COUSIN_GAP
        return (shapes[a][0] + shapes[b][0]) / 2 + gap

    xs = tidy(children, separation)
    level = depths(children)
    rows = [0.0] * (max(level) + 1)
    for k, shape in enumerate(shapes):
        rows[level[k]] = max(rows[level[k]], shape[1])
    tops = [0.0]
    for row in rows:
        tops.append(tops[-1] + row + LEVEL_GAP)
    least = min(xs[k] - shapes[k][0] / 2 for k in range(len(nodes)))
    # boxes hang from the top of their row, so that every edge ends on one line
    boxes = tuple(Box(xs[k] - least, tops[level[k]] + shapes[k][1] / 2, *shapes[k])
                  for k in range(len(nodes)))
    right = max(box.x + box.width / 2 for box in boxes)
    edges = tuple((v, w) for v in range(len(nodes)) for w in children[v])
    bands = tuple((tops[d], tops[d] + rows[d]) for d in range(len(rows)))
    return Layout(boxes, nodes, edges, bands, tuple(level), right, tops[-1] - LEVEL_GAP)


def _indented(nodes: tuple[Node, ...], children: list[list[int]], shapes: Sequence[_Shape],
              limit: float) -> Layout:
    """Children below their parent, indented, where a subtree drawn tidy would pass
    `limit`; every subtree that fits is drawn tidy, as a block."""
    n = len(nodes)
    wide = [0.0] * n  # an upper bound of each subtree's tidy width
    for v in reversed(range(n)):  # depth-first numbers: children come after their parent
        kids = children[v]
        below = sum(wide[w] for w in kids) + SIBLING_GAP * max(len(kids) - 1, 0)
        wide[v] = max(shapes[v][0], below)
    boxes: list[Box | None] = [None] * n
    level = depths(children)
    paths: dict[tuple[int, int], tuple[tuple[float, float], ...]] = {}

    def block(v: int, left: float, top: float) -> float:
        """Draw v's subtree tidy with its left edge at `left`; return its bottom."""
        order = [v]
        for k in order:
            order.extend(children[k])
        ids = sorted(order)
        local = {k: i for i, k in enumerate(ids)}
        sub = _tidy(tuple(nodes[k] for k in ids), [[local[w] for w in children[k]]
                                                   for k in ids], [shapes[k] for k in ids])
        for k in ids:
            box = sub.boxes[local[k]]
            boxes[k] = Box(box.x + left, box.y + top, *box_fields(box))
        for a, b in sub.edges:
            paths[(ids[a], ids[b])] = tuple((x + left, y + top) for x, y in
                                            sub.edge_path(a, b))
        return top + sub.height

    def place(v: int, left: float, top: float) -> float:
        if wide[v] <= limit - left or not children[v]:
            return block(v, left, top)
        width, height = shapes[v][0], shapes[v][1]
        boxes[v] = Box(left + width / 2, top + height / 2, *shapes[v])
        spine = left + min(INDENT / 2, width / 2)
        y = top + height + STACK_GAP
        for w in children[v]:
            bottom = place(w, left + INDENT, y)
            child = boxes[w]
            assert child is not None
            middle = child.y - child.height / 2 + min(child.height / 2, 14.0)
            paths[(v, w)] = ((spine, top + height), (spine, middle),
                             (child.x - child.width / 2, middle))
            y = bottom + STACK_GAP
        return y - STACK_GAP

    height = place(0, 0.0, 0.0)
    placed = tuple(b for b in boxes if b is not None)
    right = max(box.x + box.width / 2 for box in placed)
    edges = tuple((v, w) for v in range(n) for w in children[v])
    return Layout(placed, nodes, edges, (), tuple(level), right, height, paths)


def box_fields(box: Box) -> tuple[float, float, str, tuple[str, ...], float, tuple[str, ...]]:
    """A box's size, shape, lines, font size and notes (all but its place)."""
    return box.width, box.height, box.shape, box.lines, box.size, box.notes


def _shape(node: Node, labels: Mapping[str, str]) -> _Shape:
    """(width, height, shape, text lines, font size, notes) of one node."""
    notes = _notes(node)
    extra = len(notes) * NOTE_LINE + (4 if notes else 0)
    widest = max((text_width(note, NOTE) for note in notes), default=0.0) + 2 * PAD
    if node.kind in ("Control", "Decorator"):
        symbol = SYMBOLS.get(node.tag, node.tag)
        port = _COUNTS.get(node.tag)
        value = dict(node.attributes).get(port[0]) if port else None
        if port and value:
            symbol = f"{symbol} {value}{port[1]}"
        if len(symbol) == 1 and not notes:
            return SQUARE, SQUARE, "square", (symbol,), SYMBOL, ()
        size = SYMBOL if len(symbol) == 1 else TEXT
        width = max(SQUARE, text_width(symbol, size) + 2 * PAD, widest)
        return width, SQUARE + extra, "box", (symbol,), size, notes
    if node.kind == "SubTree":
        lines = _wrap(node.name or node.tag)
        width = max(max(text_width(line) for line in lines) + 2 * PAD, widest)
        return max(width, 44.0), len(lines) * LINE + 13 + TAB + extra, "folder", lines, TEXT, \
            notes
    lines = _wrap(labels.get(node.name) or labels.get(node.tag) or node.label)
    if node.name and node.tag not in (node.name, labels.get(node.name)) and notes:
        lines += (node.tag,)  # a named leaf with ports: which node type it is
    width = max(text_width(line) for line in lines)
    if node.kind == "Condition":  # an ellipse around the text block, with some air
        height = len(lines) * (LINE + 3) + 10 + extra * 1.2
        return max(width * 1.18 + 20, widest * 1.18, 40.0), height, "ellipse", lines, TEXT, \
            notes
    shape = "unknown" if node.kind == LEAF else "rounded"
    return max(width + 2 * PAD, 36.0, widest), len(lines) * LINE + 13 + extra, shape, lines, \
        TEXT, notes


def _notes(node: Node) -> tuple[str, ...]:
    """What a node's attributes say, one line each: `port = value`, `_skipIf = …`."""
    shown = _COUNTS.get(node.tag, ("", ""))[0]
    found = []
    for key, value in node.attributes:
        if key == shown:
            continue
        text = value if len(value) <= NOTE_CHARS else value[:NOTE_CHARS - 1] + "…"
        found.append(f"{key} = {text}")
    return tuple(found)


def _wrap(text: str) -> tuple[str, ...]:
    """Break a long label at spaces into lines of at most WRAP px, where it can be."""
    if text_width(text) <= WRAP:
        return (text,)
    lines: list[str] = []
    for word in text.split(" "):
        if lines and text_width(lines[-1] + " " + word) <= WRAP:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return tuple(lines)


# ---------------------------------------------------------------- SVG


UNKNOWN_NOTE = "dashed: a leaf whose kind (condition or action) the file does not declare"


def tree_svg(tree: Tree, labels: Mapping[str, str] | None = None,
             status: Mapping[int, Status] | None = None, title: str | None = None,
             arrangement: Arrangement = Arrangement.AUTO, max_width: float = MAX_WIDTH) -> str:
    """SVG text of the main tree.  `labels` maps leaf names (PPDDL forms) to shorter labels;
    `status` maps node numbers (depth first, root 0) to what they returned, drawn green,
    red, blue (IDLE: white), with a legend; a dashed leaf is explained below the tree."""
    drawn = layout(tree, labels, arrangement, max_width)
    fills = _status_fills(status or {}, len(drawn.boxes))
    legend = [("succeeded", COLOURS[SUCCESS]), ("failed", COLOURS[FAILURE]),
              ("running", COLOURS[RUNNING]), ("not ticked", "white")] if status else None
    note = UNKNOWN_NOTE if any(b.shape == "unknown" for b in drawn.boxes) else None
    top = MARGIN + (TITLE + 16 if title else 0)
    width = math.ceil(max(drawn.width, text_width(title or "", TITLE), _legend_width(legend),
                          _legend_width(note)) + 2 * MARGIN)
    height = math.ceil(top + drawn.height + MARGIN + (LEGEND if legend else 0)
                       + (LEGEND if note else 0))
    out = _open(width, height, title)
    if title:
        out.append(f'<text x="{_f(width / 2)}" y="{_f(MARGIN + TITLE)}" font-size="{_f(TITLE)}" '
                   f'text-anchor="middle">{_xml(title)}</text>')
    out += _drawing(drawn, (width - drawn.width) / 2, top, fills, "n")
    out += _legend(legend, width, top + drawn.height + MARGIN)
    out += _legend(note, width, top + drawn.height + MARGIN + (LEGEND if legend else 0))
    out.append("</svg>")
    return "\n".join(out) + "\n"


def side_by_side_svg(a: Tree, b: Tree, colours_a: Mapping[int, str],
                     colours_b: Mapping[int, str], titles: tuple[str, str],
                     labels: Mapping[str, str] | None = None, legend: Legend = None,
                     arrangement: Arrangement = Arrangement.AUTO,
                     max_width: float = MAX_WIDTH) -> str:
    """SVG of two trees left and right, each in a frame under its title, nodes filled with
    the colours given by depth-first number (others white).  `legend` goes below: a line
    of text, or (text, colour) pairs drawn as swatches.  Each tree gets half the width."""
    panels = [layout(t, labels, arrangement, max_width / 2 - 2 * MARGIN) for t in (a, b)]
    fills = [_fills(colours_a, len(panels[0].boxes), "colours_a"),
             _fills(colours_b, len(panels[1].boxes), "colours_b")]
    inner = [max(p.width, text_width(t, TITLE)) + 2 * MARGIN for p, t in zip(panels, titles)]
    frame = max(p.height for p in panels) + TITLE + 14 + 2 * MARGIN
    width = math.ceil(max(sum(inner) + 3 * MARGIN, _legend_width(legend)))
    height = math.ceil(MARGIN + frame + MARGIN + (LEGEND if legend else 0))
    out = _open(width, height, None)
    x = MARGIN
    for side, panel, fill, title, size in zip("ab", panels, fills, titles, inner):
        out.append(f'<rect x="{_f(x)}" y="{_f(MARGIN)}" width="{_f(size)}" height="{_f(frame)}" '
                   f'fill="none" stroke="#bbbbbb"/>')
        out.append(f'<text x="{_f(x + size / 2)}" y="{_f(2 * MARGIN + TITLE - 4)}" '
                   f'font-size="{_f(TITLE)}" text-anchor="middle">{_xml(title)}</text>')
        out += _drawing(panel, x + (size - panel.width) / 2, 2 * MARGIN + TITLE + 10, fill,
                        side)
        x += size + MARGIN
    out += _legend(legend, width, MARGIN + frame + MARGIN)
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _legend_width(legend: Legend) -> float:
    if isinstance(legend, str):
        return text_width(legend) + 2 * MARGIN
    return sum(SWATCH + text_width(text) for text, _ in legend or ()) + 2 * MARGIN


def _legend(legend: Legend, width: float, top: float) -> list[str]:
    """A legend line, centred: plain text (spaces kept), or swatches with their texts."""
    if not legend:
        return []
    if isinstance(legend, str):
        return [(f'<text x="{_f(width / 2)}" y="{_f(top + TEXT)}" text-anchor="middle" '
                 f'xml:space="preserve">{_xml(legend)}</text>')]
    out = []
    x = (width - _legend_width(legend)) / 2 + MARGIN
    for text, colour in legend:
        out.append(f'<rect x="{_f(x)}" y="{_f(top + 2)}" width="12" height="12" '
                   f'fill="{_xml(colour)}" stroke="black" stroke-width="0.8"/>')
        out.append(f'<text x="{_f(x + 17)}" y="{_f(top + 12.5)}">{_xml(text)}</text>')
        x += SWATCH + text_width(text)
    return out


def _open(width: int, height: int, title: str | None) -> list[str]:
    out = [(f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
            f'viewBox="0 0 {width} {height}" font-family="{_xml(FONT)}" '
            f'font-size="{_f(TEXT)}">')]
    if title:
        out.append(f"<title>{_xml(title)}</title>")
    out.append(f'<rect width="{_f(width)}" height="{_f(height)}" fill="white"/>')
    return out


def _drawing(drawn: Layout, left: float, top: float, fills: Sequence[str], prefix: str
             ) -> list[str]:
    """The edges, then the nodes (each a <g> with a tooltip), moved to (left, top)."""
    out = ['<g stroke="black" stroke-width="1">']
    for v, w in drawn.edges:
        points = [(left + x, top + y) for x, y in drawn.edge_path(v, w)]
        if len(points) == 2:
            (x1, y1), (x2, y2) = points
            out.append(f'<line x1="{_f(x1)}" y1="{_f(y1)}" x2="{_f(x2)}" y2="{_f(y2)}"/>')
        else:
            path = " L".join(f"{_f(x)},{_f(y)}" for x, y in points)
            out.append(f'<path d="M{path}" fill="none"/>')
    out.append("</g>")
    for k, (box, node) in enumerate(zip(drawn.boxes, drawn.nodes)):
        x, y = left + box.x, top + box.y
        out.append(f'<g id="{prefix}{k}" class="{node.kind.lower()}">'
                   f"<title>{_xml(_tooltip(node))}</title>")
        out.append(_outline(box, x, y, fills[k]))
        # baselines: the block of lines centred, each line's capitals (0.73 em) centred;
        # with notes, the lines at the top and the notes below them
        first = y + box.notch / 2 - (len(box.lines) - 1) * LINE / 2 + box.size * 0.36
        if box.notes:
            first = y - box.height / 2 + box.notch + 6 + box.size * 0.8
        size = "" if box.size == TEXT else f' font-size="{_f(box.size)}"'
        for i, line in enumerate(box.lines):
            out.append(f'<text x="{_f(x)}" y="{_f(first + i * LINE)}" text-anchor="middle"'
                       f"{size}>{_xml(line)}</text>")
        below = first + (len(box.lines) - 1) * LINE + 3
        for i, note in enumerate(box.notes):
            out.append(f'<text x="{_f(x)}" y="{_f(below + (i + 1) * NOTE_LINE)}" '
                       f'text-anchor="middle" font-size="{_f(NOTE)}" fill="#444444" '
                       f'xml:space="preserve">{_xml(note)}</text>')
        out.append("</g>")
    return out


def _outline(box: Box, x: float, y: float, fill: str) -> str:
    w, h = box.width, box.height
    paint = f'fill="{_xml(fill)}" stroke="black"'
    if box.shape == "ellipse":
        return f'<ellipse cx="{_f(x)}" cy="{_f(y)}" rx="{_f(w / 2)}" ry="{_f(h / 2)}" {paint}/>'
    if box.shape == "folder":  # a tab on the top left, as Graphviz's folder shape
        l, t, r, b = x - w / 2, y - h / 2 + TAB, x + w / 2, y + h / 2
        tab = min(28.0, w / 3)
        return (f'<path d="M{_f(l)},{_f(b)} V{_f(t - TAB)} H{_f(l + tab)} L{_f(l + tab + TAB)},'
                f'{_f(t)} H{_f(r)} V{_f(b)} Z" {paint}/>')
    if box.shape == "unknown":  # a leaf of undeclared kind: neither condition nor action
        paint += ' stroke-dasharray="5,3"'
    corner = ' rx="7"' if box.shape in ("rounded", "unknown") else ""
    return (f'<rect x="{_f(x - w / 2)}" y="{_f(y - h / 2)}" width="{_f(w)}" height="{_f(h)}"'
            f'{corner} {paint}/>')


def _tooltip(node: Node) -> str:
    """What a hover shows: the node type, its full name, and its ports."""
    parts = [node.tag] + ([node.name] if node.name else [])
    parts += [f'{key}="{value}"' for key, value in node.attributes]
    return " ".join(parts)


def _status_fills(status: Mapping[int, Status], n: int) -> list[str]:
    colours: dict[int, str] = {}
    for number, value in status.items():
        if value not in COLOURS and value is not IDLE:
            raise TreeError(f"node {number}: unknown status {value!r} (expected SUCCESS, "
                            "FAILURE, RUNNING or IDLE)")
        if value in COLOURS:
            colours[number] = COLOURS[value]
    return _fills(colours, n, "status")


def _fills(colours: Mapping[int, str], n: int, what: str) -> list[str]:
    wrong = sorted(k for k in colours if not 0 <= k < n)
    if wrong:
        raise TreeError(f"{what} names node {wrong[0]}, but the tree has nodes 0..{n - 1}")
    return [colours.get(k, "white") for k in range(n)]


def _xml(text: str) -> str:
    """Text escaped for XML character data and double-quoted attributes; characters XML
    1.0 cannot hold at all (control characters, lone surrogates) become U+FFFD."""
    text = _NOT_XML.sub("\ufffd", text)
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def _f(value: float) -> str:
    """A coordinate as SVG text: one decimal, no trailing zeros, never "-0"."""
    text = f"{value:.1f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


# ---------------------------------------------------------------- PNG


def png(svg: str, scale: float = 2.0) -> bytes:
    """Render SVG text to PNG bytes with resvg, `scale` device pixels per SVG pixel.

    Text is drawn with DejaVu Sans from matplotlib's wheel and no system font, so the
    result does not depend on the machine; without matplotlib, system fonts are used."""
    if not 0 < scale <= 16:
        raise TreeError(f"PNG scale must be in (0, 16], not {scale}")
    size = re.search(r'<svg\b[^>]*?\swidth="([\d.]+)"[^>]*?\sheight="([\d.]+)"', svg)
    if size:
        width, height = (math.ceil(float(v) * scale) for v in size.groups())
        if width * height > MAX_PIXELS:
            raise TreeError(f"the PNG would be {width:,} × {height:,} pixels, over "
                            f"{MAX_PIXELS:,}: write SVG, or a smaller scale")
    try:
        import resvg_py  # a wheel with resvg inside: no cairo, no system library
    except ImportError:
        raise TreeError("PNG output needs the resvg-py package (pip install resvg-py)") from None
    fonts = font_files()
    try:
        return bytes(resvg_py.svg_to_bytes(
            svg_string=svg, zoom=scale, background="white", skip_system_fonts=bool(fonts),
            font_files=fonts or None, font_family="DejaVu Sans",
            sans_serif_family="DejaVu Sans"))
    except ValueError as error:
        raise TreeError(f"cannot render this SVG: {error}") from None


def font_files() -> list[str]:
    """DejaVu Sans as matplotlib ships it (found without importing matplotlib), or []."""
    spec = importlib.util.find_spec("matplotlib")
    for folder in (spec.submodule_search_locations or []) if spec else []:
        path = Path(folder) / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"
        if path.is_file():
            return [str(path)]
    return []
