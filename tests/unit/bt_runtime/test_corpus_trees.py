"""BehaviorTree.CPP's own trees (../shared/corpus/trees: its tutorials, tests and fuzzing
corpus), read, drawn, converted and compared as a user would: every file renders (SVG,
PNG, PDF), converts XML → XML byte-stable and loses nothing, and diffs against itself as
identical; thousands of mutants of them give a located message or nothing, never a
traceback.  And pictures fit a page: the ABA trial's tree and a 600-node tree."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from test_robustness import mutate as robustness_mutate

import cli
from bt_runtime.draw import MAX_WIDTH, layout, png, tree_svg
from bt_runtime.engine import Engine, Registry
from bt_runtime.pdf import pdf
from bt_runtime.spec import SUCCESS, Node, Tree, TreeError, control, from_xml, leaf, to_xml
from bt_synth.diff import edit_distance

ROOT = Path(__file__).resolve().parents[3]


def corpus_files(corpus: Path) -> list[Path]:
    files = sorted((corpus / "trees").rglob("*.xml"))
    assert len(files) >= 40
    return files


def test_every_corpus_tree_renders_converts_and_diffs(corpus: Path, tmp_path: Path) -> None:
    for path in corpus_files(corpus):
        tree = from_xml(path.read_text(encoding="utf-8"), str(path))
        svg = tree_svg(tree, title=path.name)
        assert png(svg, 1.0)[:8] == b"\x89PNG\r\n\x1a\n"
        assert pdf(svg)[:5] == b"%PDF-"
        once = to_xml(tree)
        again = from_xml(once)
        assert again == tree and again.document == tree.document  # nothing lost
        assert to_xml(again) == once  # byte-stable
        assert edit_distance(tree.root, again.root)[0] == 0
    # the command line, on one file: every format, and the diff
    t11 = corpus / "trees" / "BehaviorTree__BehaviorTree.CPP" / "examples" / \
        "t11_groot_howto__0.xml"
    for suffix in ("svg", "png", "pdf", "dot", "xml"):
        assert cli.main(["render" if suffix != "xml" else "convert", str(t11),
                         *(["-o"] if suffix != "xml" else []),
                         str(tmp_path / f"t11.{suffix}")]) == 0
    assert cli.main(["convert", str(tmp_path / "t11.xml"), str(tmp_path / "again.xml")]) == 0
    assert (tmp_path / "again.xml").read_bytes() == (tmp_path / "t11.xml").read_bytes()
    assert cli.main(["diff", str(t11), str(tmp_path / "t11.xml")]) == 0


def mutate(text: str, rng: random.Random) -> str:
    """`test_robustness`'s mutations (tags and brackets deleted, duplicated, swapped;
    bytes changed; the file cut short), or a port's or a script's value damaged."""
    at = text.find('="', rng.randrange(len(text)))
    if at < 0 or rng.random() < 0.6:
        return robustness_mutate(text, rng)
    junk = rng.choice(["{", "}", "{x}", ":=", "&&", "'", ";", "(", "-1", "99999999999", "@"])
    return text[:at + 2] + junk + text[at + 2:]


def exercise(text: str) -> None:
    """Everything a user does with a tree file; a refusal must be a located TreeError."""
    try:
        tree = from_xml(text, "m.xml")
        tree_svg(tree)
        assert to_xml(from_xml(to_xml(tree))) == to_xml(tree)
        edit_distance(tree.root, tree.root)
        registry = Registry()
        for ident in {n.tag for _, root in tree.trees for n in root.walk() if n.is_leaf}:
            registry.stateful_action(ident, lambda leaf: SUCCESS, lambda leaf: SUCCESS)
        engine = Engine(tree, registry, path="m.xml")
        for _ in range(3):
            engine.tick()
        engine.halt()
    except TreeError as error:
        assert str(error).startswith(("m.xml", "<tree>")), str(error)


def test_mutants_of_the_corpus_give_a_message_never_a_traceback(corpus: Path) -> None:
    files = corpus_files(corpus)
    rng = random.Random(22)
    texts = [p.read_text(encoding="utf-8") for p in files]
    count = 0
    while count < 2000:
        for text in texts:
            exercise(mutate(text, rng))
            count += 1


def tree_of(size: int, rng: random.Random) -> Tree:
    """A decision list of `size` nodes or so: guarded actions under a Fallback."""
    rows: list[Node] = []
    total = 1
    while total < size:
        guards = [leaf("Condition", f"C{k}", f"(holds c{k} {len(rows)})")
                  for k in range(rng.randint(1, 4))]
        rows.append(control("Sequence", *guards,
                            leaf("Action", f"A{len(rows)}", f"(act a{len(rows)})")))
        total += len(guards) + 2
    return Tree((("T", control("Fallback", *rows)),), "T")


def test_the_aba_tree_and_a_600_node_tree_fit_a_page() -> None:
    aba = from_xml((ROOT / "domains" / "aba_trial.xml").read_text(encoding="utf-8"))
    big = tree_of(600, random.Random(600))
    assert sum(1 for _ in big.root.walk()) >= 600
    for tree in (aba, big):
        svg = tree_svg(tree)
        width = float(svg.split('width="', 1)[1].split('"', 1)[0])
        assert width <= MAX_WIDTH
        assert layout(tree).width + 24 <= MAX_WIDTH


def test_a_custom_node_is_drawn_with_its_ports() -> None:
    tree = from_xml("""<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
      <Script code="prompts := 0"/>
      <Prompt level="{prompts}" _skipIf="prompts > 3"/>
      <ManualSelector><Wave/></ManualSelector></Sequence></BehaviorTree></root>""")
    svg = tree_svg(tree)
    for text in ("code = prompts := 0", "level = {prompts}", "_skipIf = prompts &gt; 3",
                 "ManualSelector", "dashed: a leaf whose kind"):
        assert text in svg
    assert svg.count('stroke-dasharray="5,3"') == 2  # Prompt and Wave: kinds not declared


@pytest.mark.parametrize("name", ["unknown_kind.xml"])
def test_a_tree_of_undeclared_leaves_is_never_converted_to_actions(name: str,
                                                                   tmp_path: Path) -> None:
    path = tmp_path / name
    path.write_text('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><IsNear/>'
                    '<Wave/></Sequence></BehaviorTree></root>')
    assert cli.main(["convert", str(path), str(tmp_path / "out.xml")]) == 0
    assert "TreeNodesModel" not in (tmp_path / "out.xml").read_text()
    assert cli.main(["convert", str(path), str(tmp_path / "out.tree")]) == 1


def test_custom_nodes_are_compared_by_their_ports_and_undeclared_kinds_match_either() -> None:
    def tree(body: str) -> Tree:
        return from_xml(f'<root BTCPP_format="4"><BehaviorTree ID="T">{body}</BehaviorTree>'
                        "</root>")

    a = tree('<Sequence><IsNear/><Prompt name="(prompt)" level="1"/></Sequence>')
    declared = from_xml('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><IsNear/>'
                        '<Prompt name="(prompt)" level="1"/></Sequence></BehaviorTree>'
                        '<TreeNodesModel><Condition ID="IsNear"/><Action ID="Prompt"/>'
                        "</TreeNodesModel></root>")
    other = tree('<Sequence><IsNear/><Prompt name="(prompt)" level="2"/></Sequence>')
    sub = tree('<Sequence><IsNear/><SubTree ID="A" x="{x}"/></Sequence>')
    sub_b = tree('<Sequence><IsNear/><SubTree ID="B" x="{x}"/></Sequence>')
    assert edit_distance(a.root, declared.root)[0] == 0  # a kind not said matches either
    distance, edits = edit_distance(a.root, other.root)
    assert distance == 1 and [e.kind for e in edits if e.kind != "match"] == ["relabel"]
    assert edit_distance(sub.root, sub_b.root)[0] == 1  # another SubTree
