"""The tree model, BT.CPP v4 XML and the reference's `.tree` format."""

from __future__ import annotations

import re

import pytest

from bt_runtime.spec import (
    Node,
    Tree,
    TreeError,
    control,
    from_tree_text,
    from_xml,
    leaf,
    model_id,
    to_tree_text,
    to_xml,
)

TREE = Tree((("Main", control(
    "Fallback",
    control("Sequence", leaf("Condition", "InfantActivity_MovingToward",
                             "(infant-activity moving-toward)"),
            control("Inverter", leaf("Condition", "Raining", "(raining)")),
            leaf("Action", "KeepAwayBubbles", "(keep-away-bubbles)")),
    leaf("Action", "FollowSounds", "(follow-sounds)"))),), "Main",
    (("FollowSounds", "Action"), ("InfantActivity_MovingToward", "Condition"),
     ("KeepAwayBubbles", "Action"), ("Raining", "Condition")))


def test_xml_round_trip_and_layout() -> None:
    text = to_xml(TREE)
    assert text.splitlines()[:4] == [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<root BTCPP_format="4" main_tree_to_execute="Main">',
        '  <BehaviorTree ID="Main">',
        "    <Fallback>"]
    assert '<Action ID="KeepAwayBubbles" />' in text
    assert '<Condition ID="Raining" />' in text
    assert from_xml(text) == TREE


def test_tree_text_round_trip() -> None:
    text = to_tree_text(TREE)
    assert text == ("?\n\t->\n\t\t(infant-activity moving-toward)\n\t\t<!>\n\t\t\t(raining)\n"
                    "\t\t[keep-away-bubbles]\n\t[follow-sounds]\n")  # the reference's format
    exact = to_tree_text(TREE, exact=True)
    assert exact == ('# BehaviorTree ID="Main"\n'
                     "?\n\t->\n\t\t(infant-activity moving-toward)\n\t\t<!>\n"
                     '\t\t\t(raining) name="(raining)"\n'
                     '\t\t[keep-away-bubbles] name="(keep-away-bubbles)"\n'
                     '\t[follow-sounds] name="(follow-sounds)"\n')
    again = from_tree_text(exact)
    assert again == TREE  # names (PPDDL forms), model IDs and the tree's ID
    assert to_tree_text(again, exact=True) == exact
    assert again.counts() == TREE.counts() == {
        "total": 7, "Fallback": 1, "Sequence": 1, "Inverter": 1, "Condition": 2, "Action": 2}


def test_a_byte_order_mark_is_skipped() -> None:
    xml = to_xml(TREE)
    assert from_xml("\ufeff" + xml) == TREE  # before the XML declaration
    assert from_xml("\ufeff" + xml.split("\n", 1)[1]) == TREE  # and without one
    text = to_tree_text(TREE)
    assert from_tree_text("\ufeff" + text) == from_tree_text(text)
    with pytest.raises(TreeError, match="t.tree:2: error: unknown node '\\*'"):
        from_tree_text("\ufeff?\n\t*\n", "t.tree")  # the line numbers stay


def test_model_ids_are_clean_and_distinct() -> None:
    taken: dict[str, str] = {}
    assert model_id("(infant-activity moving-away)", taken) == "InfantActivity_MovingAway"
    assert model_id("(move-car l-1-1 l-1-2)", taken) == "MoveCar_L11_L12"
    assert model_id("(move-car l-11 l-12)", taken) == "MoveCar_L11_L12_2"
    assert model_id("(2nd)") == "N2nd"


def test_groot_style_files_are_read() -> None:
    text = """<?xml version="1.0"?>
    <root BTCPP_format="4">
      <BehaviorTree ID="Sub" _fullpath="x">
        <Sequence name="inner">
          <Action ID="Wave" port="1" _uid="3"/>
          <IsNear/>
        </Sequence>
      </BehaviorTree>
      <BehaviorTree ID="Top">
        <ReactiveFallback>
          <SubTree ID="Sub" _autoremap="true"/>
          <AlwaysSuccess/>
        </ReactiveFallback>
      </BehaviorTree>
      <TreeNodesModel>
        <Condition ID="IsNear"><input_port name="distance"/></Condition>
      </TreeNodesModel>
    </root>"""
    tree = from_xml(text, "groot.xml")
    assert tree.main == "Top"  # the tree no SubTree refers to
    sub = dict(tree.trees)["Sub"]
    wave, near = sub.children
    assert (wave.tag, wave.kind, wave.ports) == ("Wave", "Action", (("port", "1"),))
    assert wave.attributes == (("port", "1"), ("_uid", "3"))  # kept, and written back
    assert (near.tag, near.kind) == ("IsNear", "Condition")
    assert tree.root.children[0] == Node("SubTree", "SubTree", "Sub",
                                         attributes=(("_autoremap", "true"),))


@pytest.mark.parametrize("text, message", [
    ("<root><BehaviorTree ID='a'>\n<Sequence>\n</Fallback></BehaviorTree></root>",
     "x.xml:3: error: not well-formed XML: mismatched tag"),
    ("<root/>", "x.xml:1: error: no <BehaviorTree> in this file"),
    ("<root main_tree_to_execute='b'><BehaviorTree ID='a'><A/></BehaviorTree></root>",
     "x.xml:1: error: main_tree_to_execute names 'b', but the trees are a"),
    ("<tree/>", "x.xml:1: error: the document element is <tree>, not <root>"),
])
def test_xml_errors_are_located(text: str, message: str) -> None:
    with pytest.raises(TreeError) as caught:
        from_xml(text, "x.xml")
    assert str(caught.value) == message


@pytest.mark.parametrize("text, message", [
    ("?\n\t[a]\n\t\t[b]\n", "t.tree:3: error: expected indentation 1, found 2"),
    ("?\n\t*\n", "t.tree:2: error: unknown node '*' (expected ?, ->, <!>, || N, (c) or [a])"),
    ("->\n", "t.tree:1: error: '->' has no children"),
    ("[a]\n[b]\n", "t.tree:2: error: a second root node"),
])
def test_tree_text_errors_are_located(text: str, message: str) -> None:
    with pytest.raises(TreeError) as caught:
        from_tree_text(text, "t.tree")
    assert str(caught.value) == message


def test_reference_trees_are_read(corpus: object) -> None:
    from pathlib import Path
    shared = Path(str(corpus)).parent
    mbt = from_tree_text((shared / "reference" / "gobot" / "mbt.tree").read_text())
    sbt = from_tree_text((shared / "reference" / "gobot" / "sbt.tree").read_text())
    assert mbt.counts()["total"] == 37
    assert sbt.counts()["total"] == 16


COMMENTED = """<root BTCPP_format="4" main_tree_to_execute="T">
  <!-- between the root's children -->
  <BehaviorTree ID="T">
    <!-- before the tree's root node -->
    <Sequence>
      <!-- before a child --><!-- and another -->
      <AlwaysSuccess/>
      <Action ID="X"><!-- inside a leaf --></Action>
      <!-- after the last child -->
    </Sequence>
    <!-- after the root node -->
  </BehaviorTree>
  <TreeNodesModel><!-- in the model --><Action ID="X"/></TreeNodesModel>
</root>
"""


def test_comments_are_written_back_where_they_were() -> None:
    tree = from_xml(COMMENTED)
    written = to_xml(tree)
    texts = [" between the root's children ", " before the tree's root node ",
             " before a child ", " and another ", " inside a leaf ", " after the last child ",
             " after the root node ", " in the model "]
    at = [written.find(f"<!--{t}-->") for t in texts]
    assert -1 not in at and at == sorted(at), written
    assert to_xml(from_xml(written)) == written  # and stay put
    # they are not nodes: the tree is the one of the file without them
    bare = from_xml(re.sub(r"<!--.*?-->", "", COMMENTED))
    assert tree == bare and "<!--" not in to_xml(bare)
    assert [n.tag for n in tree.root.walk()] == ["Sequence", "AlwaysSuccess", "X"]
