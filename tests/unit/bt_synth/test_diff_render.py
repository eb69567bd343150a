"""`btsynth diff`, `render` and `convert`: edit distance, behaviour, pictures."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cli
from bt_runtime.spec import FAILURE, RUNNING, Node, Tree, control, from_xml, leaf
from bt_synth.diff import edit_distance, label
from bt_runtime.dot import to_dot
from bt_runtime.draw import tree_svg
from compiled import REFERENCE_CASES, ROOT, gobot, reference_case

GOBOT = str(ROOT / "domains" / "gobot.ppddl")
MANUAL = str(ROOT / "domains" / "gobot_manual.xml")


# ---------------------------------------------------------------- edit distance


def forest_distance(a: tuple[Node, ...], b: tuple[Node, ...]) -> int:
    """The textbook recursion on forests (exponential, for small trees): remove the
    rightmost root of either forest, or match the two rightmost roots."""

    @cache
    def d(x: tuple[Node, ...], y: tuple[Node, ...]) -> int:
        if not x and not y:
            return 0
        if not x:
            return d(x, y[:-1] + y[-1].children) + 1
        if not y:
            return d(x[:-1] + x[-1].children, y) + 1
        u, v = x[-1], y[-1]
        return min(d(x[:-1] + u.children, y) + 1, d(x, y[:-1] + v.children) + 1,
                   d(u.children, v.children) + d(x[:-1], y[:-1]) + (label(u) != label(v)))

    return d(a, b)


trees = st.recursive(
    st.sampled_from([leaf("Condition", "C", "(c)"), leaf("Condition", "D", "(d)"),
                     leaf("Action", "A", "(a)")]),
    lambda children: st.builds(lambda tag, kids: control(tag, *kids),
                               st.sampled_from(["Sequence", "Fallback"]),
                               st.lists(children, min_size=1, max_size=3)),
    max_leaves=6)


@settings(max_examples=120, deadline=None)
@given(trees, trees)
def test_zhang_shasha_equals_the_forest_recursion(a: Node, b: Node) -> None:
    distance, edits = edit_distance(a, b)
    assert distance == forest_distance((a,), (b,))
    assert distance == sum(e.kind != "match" for e in edits)
    nodes_a, nodes_b = list(a.walk()), list(b.walk())
    assert sorted(e.a for e in edits if e.a is not None) == list(range(len(nodes_a)))
    assert sorted(e.b for e in edits if e.b is not None) == list(range(len(nodes_b)))
    for e in edits:
        if e.kind in ("match", "relabel"):
            assert e.a is not None and e.b is not None
            assert (label(nodes_a[e.a]) == label(nodes_b[e.b])) == (e.kind == "match")


def test_a_tree_against_itself() -> None:
    tree = gobot().synthesis.tree
    distance, edits = edit_distance(tree.root, tree.root)
    assert distance == 0 and all(e.kind == "match" for e in edits)


# ---------------------------------------------------------------- behaviour


def test_gobot_manual_against_synthesized(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    synthesized = tmp_path / "gobot.xml"
    assert cli.main(["compile", GOBOT, "-o", str(synthesized)]) == 0
    capsys.readouterr()
    report = tmp_path / "diff.json"
    assert cli.main(["diff", MANUAL, str(synthesized), "--domain", GOBOT,
                     "--json", str(report)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("structure: A 37 nodes, B 14 nodes; tree edit distance ")
    rows = {line.split(")  ", 1)[0] + ")": line for line in out.splitlines()
            if line.startswith("(infant-activity")}
    si = "(infant-robot-distance social-interaction)"
    away = rows[f"(infant-activity moving-away) {si}"]
    assert away.count("(follow-sounds)") == 2 and " = " in away
    toward = rows[f"(infant-activity moving-toward) {si}"]
    assert "(bubbles-lights-sounds) (not optimal)" in toward and "(keep-away-bubbles)" in toward
    assert "% of optimal), B " in out and "(100.0 % of optimal)" in out
    data = json.loads(report.read_text())
    behaviour = data["behaviour"]
    assert {"states", "value_a", "value_b", "value_optimal", "percent_a", "percent_b"} <= \
        set(behaviour)
    assert data["structure"]["nodes"] == [37, 14]
    state = next(s for s in behaviour["states"]
                 if s["true_atoms"] == ["(infant-activity moving-toward)", si])
    assert (state["a"], state["b"]) == ("(bubbles-lights-sounds)", "(keep-away-bubbles)")
    assert state["a_optimal"] is False and state["b_optimal"] is True
    assert state["a_loss"] > 0 and state["b_loss"] == 0
    assert 0 < behaviour["percent_a"] < 100 and behaviour["percent_b"] == pytest.approx(100)


def test_diff_json_is_stable_and_self_diff_agrees(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    outputs = []
    for k in range(2):
        report = tmp_path / f"d{k}.json"
        assert cli.main(["diff", MANUAL, MANUAL, "--domain", GOBOT, "--json",
                         str(report)]) == 0
        outputs.append(report.read_bytes())
    capsys.readouterr()
    assert outputs[0] == outputs[1]
    data = json.loads(outputs[0])
    assert data["structure"]["distance"] == 0 and data["structure"]["edits"] == []
    assert all(s["a"] == s["b"] for s in data["behaviour"]["states"])


def test_reference_trees_with_a_label_map(corpus: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    shared = corpus.parent
    folder = corpus / "REFERENCE__scheidere__policy_to_behavior_tree" / "pypddl_parser" / \
        "src" / "pypddl_parser" / "pddl" / "NRI_infant"
    status = cli.main(["diff", str(shared / "reference" / "gobot" / "mbt.tree"),
                       str(shared / "reference" / "gobot" / "sbt.tree"),
                       "--domain", str(folder / "domain6.ppddl"),
                       "--problem", str(folder / "problem.ppddl"),
                       "--labels", str(ROOT / "domains" / "labels" / "nri_domain6.txt")])
    out = capsys.readouterr().out
    assert status == 0
    assert "note: tree A has leaves the model lacks: Follow" in out
    si_mt = next(line for line in out.splitlines() if line.startswith(
        "(infant-activity moving-toward) (infant-robot-distance social-interaction)"))
    assert "(bubbles-lights-sounds x) (not available)" in si_mt
    assert "B 32." in out and "(100.0 % of optimal)" in out


def test_diff_without_a_domain_is_structure_only(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["diff", MANUAL, MANUAL]) == 0
    out = capsys.readouterr().out
    assert "tree edit distance 0" in out and "value" not in out


# ---------------------------------------------------------------- pictures


def test_dot_text_follows_bt_conventions() -> None:
    dot = to_dot(gobot().synthesis.tree, {"(sounds)": "Sounds"}, {0: RUNNING, 1: FAILURE})
    assert 'label="?"' in dot and 'label="→"' in dot and 'label="!"' in dot
    assert 'shape="ellipse", label="(infant-activity moving-away)"' in dot
    assert 'label="Sounds"' in dot
    assert dot.count("fillcolor=\"#9cc3f5\"") == 1 and dot.count("fillcolor=\"#f4a3a3\"") == 1


def big_tree(n: int) -> Tree:
    children = [control("Sequence", leaf("Condition", f"C{i}", f"(c{i})"),
                        control("Inverter", leaf("Condition", f"D{i}", f"(d{i})")),
                        leaf("Action", f"A{i}", f"(a{i})")) for i in range(n)]
    return Tree((("Big", control("Fallback", *children)),), "Big")


def leaf_labels_drawn(svg: str, tree: Tree) -> None:
    """The SVG is XML, and every leaf's name is in it as text (long ones wrap at spaces)."""
    root = ET.fromstring(svg)
    text = " ".join(" ".join(t.itertext()) for t in root.iter("{http://www.w3.org/2000/svg}text"))
    words = set(text.split())
    for node in tree.root.walk():
        if node.is_leaf:
            assert set(node.label.split()) <= words, node.label


def test_render_every_compiled_tree(corpus: Path) -> None:
    for compiled in [gobot()] + [reference_case(corpus.parent, c, "reference")
                                 for c in REFERENCE_CASES]:
        tree = compiled.synthesis.tree
        leaf_labels_drawn(tree_svg(tree), tree)


def test_render_a_thousand_node_tree() -> None:
    tree = big_tree(200)
    assert tree.counts()["total"] == 1001
    leaf_labels_drawn(tree_svg(tree), tree)


def test_render_and_convert_commands_need_no_graphviz(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str],
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))  # no `dot`, nor anything else, to run
    labels = str(ROOT / "domains" / "labels" / "gobot.txt")
    synthesized = str(ROOT / "docs" / "gobot.xml")
    svg, png, dot = tmp_path / "t.svg", tmp_path / "t.png", tmp_path / "t.dot"
    assert cli.main(["render", synthesized, "-o", str(svg)]) == 0
    leaf_labels_drawn(svg.read_text(), from_xml(Path(synthesized).read_text()))
    assert cli.main(["render", synthesized, "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and len(png.read_bytes()) > 5000
    assert cli.main(["render", MANUAL, "-o", str(svg), "--labels", labels, "--state",
                     "SI,MA"]) == 0
    assert svg.read_text().count("#9be89b") > 0
    assert cli.main(["render", MANUAL, "-o", str(dot)]) == 0
    assert dot.read_text().startswith("digraph")
    tree_file, back = tmp_path / "m.tree", tmp_path / "m.xml"
    assert cli.main(["convert", MANUAL, str(tree_file)]) == 0
    assert cli.main(["convert", str(tree_file), str(back)]) == 0
    assert cli.main(["convert", MANUAL, str(tmp_path / "m.png")]) == 0
    capsys.readouterr()
    assert from_xml(back.read_text()).counts() == from_xml(Path(MANUAL).read_text()).counts()


def test_bad_tree_files_are_located_errors(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text("<root>\n<BehaviorTree ID='x'>\n</root>")
    assert cli.main(["diff", str(bad), MANUAL]) == 1
    assert capsys.readouterr().err.startswith(f"{bad}:3: error: not well-formed XML")


def strip_names(xml: str) -> str:
    """The tree as someone writes it by hand: btsynth's model IDs, no `name`, no model."""
    xml = re.sub(r' name="[^"]*"', "", xml)
    return re.sub(r"<TreeNodesModel>.*</TreeNodesModel>\s*", "", xml, flags=re.S)


def test_diff_matches_leaves_by_model_id_and_infers_their_kinds(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bare = tmp_path / "bare.xml"
    bare.write_text(strip_names((ROOT / "docs" / "gobot.xml").read_text()))
    assert "name=" not in bare.read_text() and "TreeNodesModel" not in bare.read_text()
    out = tmp_path / "d.json"
    assert cli.main(["diff", str(bare), str(ROOT / "docs" / "gobot.xml"), "--domain", GOBOT,
                     "--json", str(out)]) == 0
    text = capsys.readouterr().out
    behaviour = json.loads(out.read_text())["behaviour"]
    assert behaviour["unknown_leaves"] == {} and "leaves the model lacks" not in text
    assert behaviour["percent_a"] == pytest.approx(100.0)
    assert all(row["a"] == row["b"] and row["a_optimal"] for row in behaviour["states"])


def test_diff_knows_where_the_task_is_over(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    model = str(ROOT / "tests" / "fixtures" / "prompting.ppddl")
    safe, loose = tmp_path / "safe.xml", tmp_path / "loose.xml"
    assert cli.main(["compile", model, "-o", str(safe)]) == 0
    assert cli.main(["compile", model, "-o", str(loose), "--terminal", "dont-care"]) == 0
    capsys.readouterr()
    assert cli.main(["diff", str(safe), str(safe), "--domain", model,
                     "--only-differences"]) == 0
    assert "the two trees do the same in every state" in capsys.readouterr().out
    assert cli.main(["diff", str(safe), str(loose), "--domain", model,
                     "--only-differences"]) == 0
    out = capsys.readouterr().out
    differing = [line for line in out.splitlines() if "≠" in line]
    over = [line for line in differing if "[over]" in line]
    assert over and all("(acts where the task is over)" in line for line in over)
    for line in differing:  # elsewhere they differ only among optimal actions (ties)
        if line not in over:
            assert line.split()[-2:] == ["0", "0"], line


@pytest.mark.parametrize("options", [["--max-states", "300"], ["--goal", "ignore"],
                                     ["--solver", "vi"], ["--epsilon", "1e-3"],
                                     ["--discount", "1"], ["--states", "reachable"]])
def test_diff_analyses_the_model_compile_built(options: list[str], tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    model = str(ROOT / "tests" / "fixtures" / "prompting.ppddl")
    if options == ["--goal", "ignore"]:
        options = options + ["--discount", "0.9"]  # the task never ends then
    tree, report, found = tmp_path / "t.xml", tmp_path / "r.json", tmp_path / "d.json"
    assert cli.main(["compile", model, "-o", str(tree), "--report", str(report),
                     *options]) == 0
    assert cli.main(["diff", str(tree), str(tree), "--domain", model, "--json", str(found),
                     *options]) == 0
    capsys.readouterr()
    compiled, behaviour = json.loads(report.read_text()), json.loads(found.read_text())
    assert len(behaviour["behaviour"]["states"]) == len(compiled["states"])
    for row, state in zip(behaviour["behaviour"]["states"], compiled["states"], strict=True):
        assert row["true_atoms"] == state["true_atoms"]
        assert row["optimal_actions"] == state["optimal_actions"]
        assert (row["a"] in state["optimal_actions"]) if state["action"] else row["a"] is None
    values = [state["value"] for state in compiled["states"]]
    assert behaviour["behaviour"]["value_a"] == pytest.approx(sum(values) / len(values))
