"""Broken tree files give a TreeError, never a traceback: seeded mutations of real trees
(tags and brackets deleted, duplicated, swapped; random bytes; truncation; deep nesting),
read, loaded into the engine with the table mock, and ticked."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from bt_runtime.mocks.table import TableWorld
from bt_runtime.spec import TreeError, from_tree_text, from_xml
from bt_runtime.world import start

ROOT = Path(__file__).resolve().parents[3]
SOURCES = [ROOT / "docs" / "gobot.xml", ROOT / "domains" / "gobot_manual.xml"]
STATE = [("(infant-activity moving-away)", "(infant-robot-distance social-interaction)")]


def mutate(text: str, rng: random.Random) -> str:
    pieces = [p for p in text.replace(">", ">\0").replace("<", "\0<").split("\0") if p]
    kind = rng.randrange(6)
    i, j = rng.randrange(len(pieces)), rng.randrange(len(pieces))
    if kind == 0:
        del pieces[i]
    elif kind == 1:
        pieces.insert(i, pieces[j])
    elif kind == 2:
        pieces[i], pieces[j] = pieces[j], pieces[i]
    elif kind == 3:
        position = rng.randrange(len(text))
        return text[:position] + chr(rng.randrange(32, 0x2FF)) + text[position + 1:]
    elif kind == 4:
        return text[:rng.randrange(len(text))]
    else:
        piece = pieces[i]
        pieces[i] = piece.replace('"', "", 1) if rng.random() < 0.5 else piece[::-1]
    return "".join(pieces)


def run(text: str, tree_format: str) -> None:
    try:
        tree = from_xml(text, "m.xml") if tree_format == "xml" else from_tree_text(text, "m.tree")
        start(tree, TableWorld(list(STATE)), path=f"m.{tree_format}").tick()
    except TreeError as error:
        assert str(error).startswith(("m.xml", "m.tree", "<tree>"))


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: p.name)
def test_mutated_xml_trees(source: Path) -> None:
    rng = random.Random(source.name)
    text = source.read_text()
    for _ in range(600):
        run(mutate(text, rng), "xml")


def test_mutated_dot_tree_files() -> None:
    rng = random.Random(6)
    text = ("?\n\t->\n\t\t(a)\n\t\t[b]\n\t->\n\t\t<!>\n\t\t\t(c)\n\t\t[d]\n"
            "\t|| 2\n\t\t[e]\n\t\t[f]\n")
    for _ in range(600):
        lines = text.split("\n")
        k = rng.randrange(len(lines))
        choice = rng.randrange(4)
        if choice == 0:
            del lines[k]
        elif choice == 1:
            lines.insert(k, "\t" * rng.randrange(4) + rng.choice(["?", "->", "<!>", "|| x",
                                                                 "(z)", "[y]", "??"]))
        elif choice == 2:
            lines[k] = "\t" + lines[k]
        else:
            lines[k] = lines[k].lstrip("\t")
        run("\n".join(lines), "tree")


def test_deep_nesting_is_refused_with_a_location() -> None:
    deep = ('<root BTCPP_format="4"><BehaviorTree ID="T">' + "<Inverter>" * 5000 +
            "<AlwaysSuccess/>" + "</Inverter>" * 5000 + "</BehaviorTree></root>")
    with pytest.raises(TreeError, match="m.xml:1: error: the tree nests more than 200"):
        from_xml(deep, "m.xml")
    text = "?\n" + "".join("\t" * i + "<!>\n" for i in range(1, 300)) + "\t" * 300 + "(a)\n"
    with pytest.raises(TreeError, match="m.tree:202: error: the tree nests more than 200"):
        from_tree_text(text, "m.tree")
