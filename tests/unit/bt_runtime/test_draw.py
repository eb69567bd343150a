"""Pictures of trees without Graphviz: SVG conventions, no overlaps, determinism, PNG."""

from __future__ import annotations

import os
import random
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_runtime import draw
from bt_runtime.draw import (
    COLOURS,
    COUSIN_GAP,
    Arrangement,
    Box,
    layout,
    png,
    side_by_side_svg,
    text_width,
    tree_svg,
)
from bt_runtime.engine import Status
from bt_runtime.labels import parse_labels, shown
from bt_runtime.spec import Node, Tree, TreeError, control, from_xml, leaf

ROOT = Path(__file__).resolve().parents[3]
SVG = "{http://www.w3.org/2000/svg}"
SYNTHESIZED = from_xml((ROOT / "docs" / "gobot.xml").read_text(encoding="utf-8"))
MANUAL = from_xml((ROOT / "domains" / "gobot_manual.xml").read_text(encoding="utf-8"))


def gobot_labels() -> dict[str, str]:
    """domains/labels/gobot.txt as form → abbreviation."""
    text = (ROOT / "domains" / "labels" / "gobot.txt").read_text(encoding="utf-8")
    return shown(parse_labels(text))


def one(root: Node) -> Tree:
    return Tree((("Main", root),), "Main")


def node_texts(svg: str, prefix: str = "n") -> dict[int, str]:
    """Each node's text lines joined by spaces, by depth-first number."""
    found: dict[int, str] = {}
    for group in ET.fromstring(svg).iter(f"{SVG}g"):
        ident = group.get("id", "")
        if ident.startswith(prefix) and ident[len(prefix):].isdigit():
            found[int(ident[len(prefix):])] = " ".join(
                "".join(t.itertext()) for t in group.iter(f"{SVG}text"))
    return found


def random_tree(rng: random.Random, n: int) -> Tree:
    """A tree of about n nodes with every kind of node and awkward labels."""
    words = ["a", "go", "near", "infant-robot-distance", "social-interaction", "<&>", '"q"',
             "ü", "→", "x" * 40]
    budget = [n]

    def grow(depth: int) -> Node:
        budget[0] -= 1
        roll = rng.random()
        if budget[0] <= 0 or depth > 12 or roll < 0.35:
            name = "(" + " ".join(rng.choice(words) for _ in range(rng.randint(1, 4))) + ")"
            if rng.random() < 0.1:
                return Node("SubTree", "SubTree", "Sub" + str(rng.randint(0, 9)))
            return leaf(rng.choice(("Condition", "Action")), "Leaf", name)
        if roll < 0.45:
            return control(rng.choice(("Inverter", "ForceSuccess", "Repeat")), grow(depth + 1))
        tag = rng.choice(("Sequence", "Fallback", "ReactiveSequence", "Parallel",
                          "SequenceWithMemory", "IfThenElse"))
        return control(tag, *(grow(depth + 1) for _ in range(rng.randint(1, 5))))

    return one(grow(0))


def assert_no_overlap(tree: Tree, labels: dict[str, str] | None = None) -> None:
    """In both arrangements: no two boxes overlap, no edge crosses a box; tidy, each box
    is inside its row."""
    for arrangement in (Arrangement.TIDY, Arrangement.INDENTED):
        assert_arranged(tree, labels, arrangement)


def assert_arranged(tree: Tree, labels: dict[str, str] | None,
                    arrangement: Arrangement) -> None:
    drawn = layout(tree, labels, arrangement)
    boxes = drawn.boxes
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b), (a, b)
        if arrangement is Arrangement.TIDY:
            top, bottom = drawn.rows[drawn.level[i]]
            assert top - 1e-9 <= a.y - a.height / 2 and a.y + a.height / 2 <= bottom + 1e-9
    for v, w in drawn.edges:
        points = drawn.edge_path(v, w)
        for k, box in enumerate(boxes):
            if k not in (v, w):
                for p, q in zip(points, points[1:]):
                    assert not crosses(p, q, box), (v, w, k)


def crosses(p: tuple[float, float], q: tuple[float, float], box: Box) -> bool:
    """Whether the segment pq passes through the inside of the box (Liang–Barsky)."""
    low, high = 0.0, 1.0
    dx, dy = q[0] - p[0], q[1] - p[1]
    for delta, distance in ((-dx, p[0] - (box.x - box.width / 2)),
                            (dx, box.x + box.width / 2 - p[0]),
                            (-dy, p[1] - (box.y - box.height / 2)),
                            (dy, box.y + box.height / 2 - p[1])):
        if delta == 0:
            if distance <= 0:
                return False
        elif delta < 0:
            low = max(low, distance / delta)
        else:
            high = min(high, distance / delta)
    return high - low > 1e-9


# ---------------------------------------------------------------- conventions


def test_the_synthesized_gobot_tree_follows_bt_conventions() -> None:
    svg = tree_svg(SYNTHESIZED, gobot_labels(), title="GoBot")
    root = ET.fromstring(svg)
    assert root.tag == f"{SVG}svg"
    texts = node_texts(svg)
    nodes = list(SYNTHESIZED.root.walk())
    assert len(texts) == len(nodes) == 14
    assert texts[0] == "?" and texts[1] == "→" and texts[2] == "!"
    assert [texts[k] for k, n in enumerate(nodes) if n.is_leaf] == [
        "MA", "SP", "KA+B", "DSI", "Sounds", "MT", "B+L+S", "F+S"]
    shapes = {g.get("id"): [c.tag.removeprefix(SVG) for c in g] for g in root.iter(f"{SVG}g")}
    for k, node in enumerate(nodes):
        outline = shapes[f"n{k}"][1]  # after the tooltip
        assert outline == {"Condition": "ellipse", "Action": "rect"}.get(node.kind, "rect")
    assert len(root.findall(f".//{SVG}rect[@rx]")) == 4  # actions are rounded
    assert "".join(root.find(f"{SVG}title").itertext()) == "GoBot"  # type: ignore[union-attr]


def test_every_leaf_label_is_text_without_a_label_map() -> None:
    for tree in (SYNTHESIZED, MANUAL):
        svg = tree_svg(tree)
        texts = node_texts(svg)
        for k, node in enumerate(tree.root.walk()):
            if node.is_leaf:  # long PPDDL forms wrap at spaces, the words all there
                assert texts[k] == node.name
        tooltips = {"".join(t.itertext()) for t in ET.fromstring(svg).iter(f"{SVG}title")}
        assert all(any(n.name in t for t in tooltips) for n in tree.root.walk() if n.is_leaf)


def test_status_colours_and_legend() -> None:
    status = {0: Status.RUNNING, 1: Status.FAILURE, 2: Status.SUCCESS, 3: Status.IDLE}
    svg = tree_svg(SYNTHESIZED, status=status)
    fills = {g.get("id"): g[1].get("fill") for g in ET.fromstring(svg).iter(f"{SVG}g")
             if g.get("id")}
    assert fills["n0"] == COLOURS[Status.RUNNING] and fills["n1"] == COLOURS[Status.FAILURE]
    assert fills["n2"] == COLOURS[Status.SUCCESS] and fills["n3"] == fills["n4"] == "white"
    assert "not ticked" in svg and "running" in svg
    assert "not ticked" not in tree_svg(SYNTHESIZED)
    with pytest.raises(TreeError, match="unknown status 'DONE'"):
        tree_svg(SYNTHESIZED, status={0: "DONE"})  # type: ignore[dict-item]
    with pytest.raises(TreeError, match="node 14, but the tree has nodes 0..13"):
        tree_svg(SYNTHESIZED, status={14: Status.SUCCESS})


def test_variants_subtrees_and_counts_are_spelled_out() -> None:
    tree = one(control(
        "ReactiveFallback",
        control("SequenceWithMemory", leaf("Condition", "C", "(c)")),
        Node("Repeat", "Decorator", "", (leaf("Action", "A", "(a)"),), (("num_cycles", "3"),)),
        control("ForceFailure", leaf("Action", "B", "(b)")),
        Node("SubTree", "SubTree", "Approach"),
        control("Parallel", leaf("Action", "D", "(d)"))))
    svg = tree_svg(tree)
    texts = node_texts(svg)
    assert texts[0] == "? reactive" and texts[1] == "→ memory" and texts[3] == "repeat 3"
    assert texts[5] == "force ✗" and texts[7] == "Approach" and texts[8] == "⇉"
    folder = [g for g in ET.fromstring(svg).iter(f"{SVG}g") if g.get("id") == "n7"][0]
    assert folder[1].tag == f"{SVG}path" and folder.get("class") == "subtree"
    repeat = [g for g in ET.fromstring(svg).iter(f"{SVG}g") if g.get("id") == "n3"][0]
    assert "".join(repeat[0].itertext()) == 'Repeat num_cycles="3"'  # ports in the tooltip


def test_labels_are_escaped() -> None:
    tree = one(control("Sequence", leaf("Condition", "C", '(a<b & "c")'),
                       leaf("Action", "A", "(x)")))
    svg = tree_svg(tree, {"(x)": "<go & 'run'>"}, title='T & "U"')
    texts = node_texts(svg)
    assert texts[1] == '(a<b & "c")' and texts[2] == "<go & 'run'>"
    odd = one(leaf("Action", "A", "(bell\x07 \ud800)"))
    assert node_texts(tree_svg(odd, title="\x0b"))[0] == "(bell\ufffd \ufffd)"


# ---------------------------------------------------------------- layout


def test_gobot_trees_are_compact_and_tidy() -> None:
    labels = gobot_labels()
    small, big = layout(SYNTHESIZED, labels), layout(MANUAL, labels, Arrangement.TIDY)
    assert small.width < 620 and small.height < 260  # dot drew 638 × 352 px
    assert big.width < 1700 and big.height < 360  # dot drew 1731 × 424 px
    for drawn in (small, big):
        children: dict[int, list[int]] = {}
        for v, w in drawn.edges:
            children.setdefault(v, []).append(w)
        for v, kids in children.items():
            xs = [drawn.boxes[w].x for w in kids]
            assert xs == sorted(xs)  # tick order, left to right
            assert abs(drawn.boxes[v].x - (xs[0] + xs[-1]) / 2) < 1e-6
    assert_no_overlap(SYNTHESIZED, labels)
    assert_no_overlap(MANUAL, labels)
    assert_no_overlap(MANUAL)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 60))
def test_no_two_nodes_overlap_in_random_trees(seed: int, n: int) -> None:
    tree = random_tree(random.Random(seed), n)
    assert_no_overlap(tree)
    svg = tree_svg(tree, title="random")
    texts = node_texts(svg)  # parses, and shows every leaf's label
    for k, node in enumerate(tree.root.walk()):
        if node.is_leaf:
            assert texts[k] == node.name


def test_a_300_node_tree_is_still_sane() -> None:
    tree = random_tree(random.Random(300), 300)
    nodes = list(tree.root.walk())
    assert len(nodes) >= 250
    assert_no_overlap(tree)
    drawn = layout(tree, arrangement=Arrangement.TIDY)
    # no wider than every node side by side, no taller than its levels
    assert drawn.width <= sum(b.width + COUSIN_GAP for b in drawn.boxes)
    assert drawn.height <= 14 * (max(b.height for b in drawn.boxes) + draw.LEVEL_GAP)
    assert layout(tree).width <= draw.MAX_WIDTH  # by default, indented past a page
    ET.fromstring(tree_svg(tree))


def test_text_widths_come_from_dejavu_sans() -> None:
    fonts = draw.font_files()
    assert fonts, "matplotlib (a dependency) ships DejaVu Sans"
    from fontTools.ttLib import TTFont  # installed with matplotlib

    font = TTFont(fonts[0])
    cmap, metrics, em = font.getBestCmap(), font["hmtx"], font["head"].unitsPerEm
    for char in [chr(c) for c in range(32, 127)] + list(draw._OTHER):
        expected = round(1000 * metrics[cmap[ord(char)]][0] / em) * 12 / 1000
        assert text_width(char) == pytest.approx(expected), char
    assert text_width("日本") == 24.0 and text_width("é") == pytest.approx(7.44)


# ---------------------------------------------------------------- side by side


def test_side_by_side_colours_each_tree_by_its_own_numbers() -> None:
    svg = side_by_side_svg(MANUAL, SYNTHESIZED, {1: "#f4a3a3"}, {0: "#9be89b", 3: "#f7e08c"},
                           ("A: manual", "B: synthesized"), gobot_labels(),
                           "green: inserted in B   red: deleted from A")
    root = ET.fromstring(svg)
    fills = {g.get("id"): g[1].get("fill") for g in root.iter(f"{SVG}g") if g.get("id")}
    assert fills["a1"] == "#f4a3a3" and fills["a0"] == "white"
    assert fills["b0"] == "#9be89b" and fills["b3"] == "#f7e08c" and fills["b1"] == "white"
    assert len([k for k in fills if k.startswith("a")]) == 37
    assert len([k for k in fills if k.startswith("b")]) == 14
    assert "A: manual" in svg and "B: synthesized" in svg and "inserted in B" in svg
    a_right = max(float(e.get("cx") or float(e.get("x", 0)) + float(e.get("width", 0)))
                  for g in root.iter(f"{SVG}g") if g.get("id", "").startswith("a")
                  for e in g if e.tag != f"{SVG}title" and e.tag != f"{SVG}text")
    b_left = min(float(e.get("cx") or e.get("x", 1e9)) for g in root.iter(f"{SVG}g")
                 if g.get("id", "").startswith("b") for e in g if e.tag != f"{SVG}title")
    assert a_right < b_left
    assert node_texts(svg, "b") == node_texts(tree_svg(SYNTHESIZED, gobot_labels()))
    with pytest.raises(TreeError, match="colours_b names node 99"):
        side_by_side_svg(MANUAL, SYNTHESIZED, {}, {99: "red"}, ("a", "b"))


# ---------------------------------------------------------------- determinism


def test_the_same_tree_gives_byte_identical_svg_in_another_process() -> None:
    code = ("import sys; sys.path.insert(0, sys.argv[1]); from pathlib import Path; "
            "from bt_runtime.spec import from_xml; from bt_runtime.draw import tree_svg; "
            "t = from_xml(Path(sys.argv[1], 'domains/gobot_manual.xml').read_text()); "
            "from bt_runtime.spec import RUNNING; "
            "sys.stdout.write(tree_svg(t, {'(sounds)': 'S'}, {0: RUNNING}, 'M'))")
    outputs = {subprocess.run([sys.executable, "-c", code, str(ROOT)], capture_output=True,
                              text=True, check=True, env={**os.environ, "PYTHONHASHSEED": seed}
                              ).stdout for seed in ("1", "2")}
    assert outputs == {tree_svg(MANUAL, {"(sounds)": "S"}, {0: Status.RUNNING}, "M")}



# ---------------------------------------------------------------- PNG


def decode_png(data: bytes) -> tuple[int, int, list[bytes]]:
    """Width, height and RGBA rows of an 8-bit RGBA, non-interlaced PNG."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    position, idat, header = 8, b"", b""
    while position < len(data):
        (length,), kind = struct.unpack(">I", data[position:position + 4]), \
            data[position + 4:position + 8]
        body = data[position + 8:position + 8 + length]
        header = body if kind == b"IHDR" else header
        idat += body if kind == b"IDAT" else b""
        position += 12 + length
    width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", header)
    assert (depth, colour, interlace) == (8, 6, 0)
    raw, stride, rows = zlib.decompress(idat), width * 4, []
    previous = bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) *
                                                         (stride + 1)])
        for i in range(stride):
            a = line[i - 4] if i >= 4 else 0
            b, c = previous[i], previous[i - 4] if i >= 4 else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) \
                    & 255
        rows.append(bytes(line))
        previous = line
    return width, height, rows


def dark_pixels(rows: list[bytes]) -> int:
    return sum(1 for row in rows for i in range(0, len(row), 4) if row[i] < 128)


def test_png_of_a_tree_has_the_right_size_and_is_deterministic() -> None:
    svg = tree_svg(SYNTHESIZED, gobot_labels(), title="GoBot")
    root = ET.fromstring(svg)
    first, second = png(svg, 2), png(svg, 2)
    assert first == second
    width, height, rows = decode_png(first)
    assert (width, height) == (2 * int(root.get("width", "")), 2 * int(root.get("height", "")))
    assert 0.005 < dark_pixels(rows) / (width * height) < 0.2  # lines and text on white


def test_png_text_renders_without_system_fonts() -> None:
    # png() loads only the font from matplotlib's wheel (skip_system_fonts), so text that
    # shows here shows on a machine with no fonts installed
    assert draw.font_files()
    blank = '<svg xmlns="http://www.w3.org/2000/svg" width="80" height="30"></svg>'
    text = ('<svg xmlns="http://www.w3.org/2000/svg" width="80" height="30" font-family='
            f'"{draw.FONT}"><text x="4" y="20" font-size="16">Hi → ⇉</text></svg>')
    assert dark_pixels(decode_png(png(blank, 1))[2]) == 0
    assert dark_pixels(decode_png(png(text, 1))[2]) > 40


def test_png_refuses_bad_input() -> None:
    with pytest.raises(TreeError, match="cannot render this SVG"):
        png("<svg", 1)
    with pytest.raises(TreeError, match="scale"):
        png(tree_svg(SYNTHESIZED), 0)
    huge = '<svg xmlns="http://www.w3.org/2000/svg" width="100000" height="1000"></svg>'
    with pytest.raises(TreeError, match=r"would be 200,000 × 2,000 pixels"):
        png(huge, 2)
