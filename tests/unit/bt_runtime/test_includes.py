"""`<include path="…"/>` (BT.CPP 4): a tree file's SubTrees may live in the files it
includes, read from the including file's folder.  btsynth reads them to run and draw the
tree, writes the `<include>` back as written, and refuses what BT.CPP could not load."""

from __future__ import annotations

from pathlib import Path

import pytest

import cli
from bt_runtime.engine import Engine, Registry
from bt_runtime.leaves import Leaf
from bt_runtime.spec import FAILURE, SUCCESS, Status, TreeError, expanded, from_xml, to_xml
from btsynth.cli.files import read_tree


def tree_file(path: Path, main: str, body: str, *, includes: tuple[str, ...] = (),
              models: str = "") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f'<root BTCPP_format="4" main_tree_to_execute="{main}">']
    lines += [f'  <include path="{p}"/>' for p in includes]
    lines += [f'  <BehaviorTree ID="{main}">', f"    {body}", "  </BehaviorTree>"]
    if models:
        lines += ["  <TreeNodesModel>", f"    {models}", "  </TreeNodesModel>"]
    path.write_text("\n".join(lines + ["</root>", ""]))
    return path


def family(folder: Path) -> Path:
    """parent.xml → child/child.xml → ../sibling.xml (each relative to its own file)."""
    tree_file(folder / "sibling.xml", "Sibling", '<Action ID="Wave" name="wave"/>',
              models='<Action ID="Wave"/>')
    tree_file(folder / "child" / "child.xml", "Child",
              '<Sequence><Blink/><SubTree ID="Sibling"/></Sequence>',
              includes=("../sibling.xml",))
    return tree_file(folder / "parent.xml", "Parent",
                     '<Fallback><Condition ID="Done"/><SubTree ID="Child"/></Fallback>',
                     includes=("child/child.xml",),
                     models='<Condition ID="Done"/><Action ID="Blink"/>')


def run_once(path: Path) -> list[str]:
    tree = read_tree(path)
    done: list[str] = []
    registry = Registry()
    registry.condition("Done", lambda leaf: FAILURE)

    def act(leaf: Leaf) -> Status:
        done.append(leaf.model_id)
        return SUCCESS

    for ident in ("Blink", "Wave"):
        registry.action(ident, act)
    Engine(tree, registry, path=str(path)).tick()
    return done


def test_included_trees_run_from_each_files_own_folder(tmp_path: Path) -> None:
    parent = family(tmp_path)
    tree = read_tree(parent)
    assert [ident for ident, _ in tree.trees] == ["Parent", "Child", "Sibling"]
    assert tree.main == "Parent"
    assert ("Wave", "Action") in tree.models and tree.guessed == ()  # kinds from any file
    assert run_once(parent) == ["Blink", "Wave"]
    # read alone, as BT.CPP's loadFromText would, the SubTree has nowhere to come from
    alone = from_xml(parent.read_text(), str(parent))
    assert [ident for ident, _ in alone.trees] == ["Parent"]


def test_writing_back_keeps_the_include_and_not_the_trees_it_brings(tmp_path: Path) -> None:
    parent = family(tmp_path)
    out = tmp_path / "again.xml"
    assert cli.main(["convert", str(parent), str(out)]) == 0
    written = out.read_text()
    assert '<include path="child/child.xml" />' in written
    assert 'ID="Child"' not in written.replace('SubTree ID="Child"', "")
    assert to_xml(read_tree(out)) == written  # byte-stable, includes read again from there


def test_a_file_included_twice_is_read_once(tmp_path: Path) -> None:
    tree_file(tmp_path / "common.xml", "Common", "<AlwaysSuccess/>")
    for side in ("a", "b"):
        tree_file(tmp_path / f"{side}.xml", side.upper(), '<SubTree ID="Common"/>',
                  includes=("common.xml",))
    top = tree_file(tmp_path / "top.xml", "Top",
                    '<Sequence><SubTree ID="A"/><SubTree ID="B"/></Sequence>',
                    includes=("a.xml", "./b.xml"))
    assert [ident for ident, _ in read_tree(top).trees] == ["Top", "A", "Common", "B"]


@pytest.mark.parametrize(("case", "message"), [
    ("missing", 'top.xml:2: error: <include path="gone.xml">: no such file '),
    ("loop", 'b.xml:2: error: <include path="top.xml">: the file includes itself '
             "(top.xml → b.xml → top.xml)"),
    ("self", 'top.xml:2: error: <include path="top.xml">: the file includes itself '
             "(top.xml → top.xml)"),
    ("twice", "top.xml: error: BehaviorTree 'Top' is defined twice: in "),
    ("ros", 'top.xml:2: error: <include ros_pkg="nav">: a path inside a ROS package'),
    ("nameless", "top.xml:2: error: <include> names no file"),
    ("broken", "b.xml:1: error: not well-formed XML"),
    ("folder", "sub: is a folder, not a tree file"),
    ("device", '<include path="/dev/null">: /dev/null: is not a regular file'),
])
def test_what_btsynth_cannot_include_is_one_located_line(
        case: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    include = {"missing": ("gone.xml",), "loop": ("b.xml",), "self": ("top.xml",),
               "twice": ("b.xml",), "broken": ("b.xml",), "folder": ("sub",),
               "device": ("/dev/null",)}.get(case, ())
    (tmp_path / "sub").mkdir()
    top = tree_file(tmp_path / "top.xml", "Top", "<AlwaysSuccess/>", includes=include)
    if case == "loop":
        tree_file(tmp_path / "b.xml", "B", "<AlwaysSuccess/>", includes=("top.xml",))
    if case == "twice":
        tree_file(tmp_path / "b.xml", "Top", "<AlwaysFailure/>")
    if case == "broken":
        (tmp_path / "b.xml").write_text("<root><BehaviorTree")
    if case in ("ros", "nameless"):
        text = top.read_text().replace(
            "<BehaviorTree", '<include ros_pkg="nav" path="x.xml"/>\n  <BehaviorTree'
            if case == "ros" else '<include/>\n  <BehaviorTree', 1)
        top.write_text(text)
    status = cli.main(["render", str(top), "-o", str(tmp_path / "t.svg")])
    err = capsys.readouterr().err
    assert status == 1 and message in err and "Traceback" not in err, err
    assert err.count("\n") == 1
    assert not (tmp_path / "t.svg").exists()


def test_an_included_file_is_never_an_output(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    parent = family(tmp_path)
    child = tmp_path / "child" / "child.xml"
    before = child.read_bytes()
    assert cli.main(["convert", str(parent), str(child)]) == 1
    assert "is an output of this run; btsynth never overwrites what it reads" in \
        capsys.readouterr().err
    assert child.read_bytes() == before


def test_btsynth_cpps_own_include_trees_load_whole(corpus: Path) -> None:
    """BT.CPP's tests of includes (tests/trees): every SubTree a parent names is found."""
    folder = corpus / "trees" / "BehaviorTree__BehaviorTree.CPP" / "tests" / "trees"
    parents = sorted(folder.glob("parent_include_*.xml"))
    assert len(parents) >= 4
    for path in parents:
        tree = read_tree(path)
        defined = {ident for ident, _ in tree.trees}
        named = {n.name for _, root in tree.trees for n in root.walk() if n.kind == "SubTree"}
        assert named <= defined and len(defined) >= 2, path.name
        Engine(tree, Registry(), path=str(path)).tick()


def test_a_tree_that_wraps_another_behaves_as_it(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """`diff --domain` ticks SubTrees as BT.CPP builds them: inlined."""
    root = Path(__file__).resolve().parents[3]
    (tmp_path / "gobot.xml").write_text((root / "docs" / "gobot.xml").read_text())
    ident = from_xml((root / "docs" / "gobot.xml").read_text()).main
    wrap = tree_file(tmp_path / "wrap.xml", "Wrap", f'<SubTree ID="{ident}"/>',
                     includes=("gobot.xml",))
    assert cli.main(["diff", str(wrap), str(tmp_path / "gobot.xml"), "--domain",
                     str(root / "domains" / "gobot.ppddl")]) == 0
    out = capsys.readouterr().out
    assert "A 12.0990 (100.0 % of optimal), B 12.0990 (100.0 % of optimal)" in out, out
    assert "≠" not in out  # the same action in every state


def test_expanding_subtrees_refuses_what_bt_cpp_cannot_build(tmp_path: Path) -> None:
    loop = from_xml('<root BTCPP_format="4" main_tree_to_execute="A">'
                    '<BehaviorTree ID="A"><SubTree ID="B"/></BehaviorTree>'
                    '<BehaviorTree ID="B"><Sequence><SubTree ID="A"/></Sequence>'
                    "</BehaviorTree></root>", "loop.xml")
    with pytest.raises(TreeError, match=r"loop.xml:1: error: SubTree 'A' contains itself "
                                        r"\(A → B → A\)"):
        expanded(loop, "loop.xml")
    # a SubTree used twice at each of 12 levels: 4,096 copies of the last tree
    levels = "".join(f'<BehaviorTree ID="T{i}"><Sequence><SubTree ID="T{i + 1}"/>'
                     f'<SubTree ID="T{i + 1}"/></Sequence></BehaviorTree>' for i in range(12))
    doubling = from_xml(f'<root BTCPP_format="4" main_tree_to_execute="T0">{levels}'
                        '<BehaviorTree ID="T12"><AlwaysSuccess/></BehaviorTree></root>')
    assert sum(1 for _ in expanded(doubling).walk()) == 4095 + 4096
    with pytest.raises(TreeError, match="more than 1,000 nodes with its SubTrees expanded"):
        expanded(doubling, "d.xml", max_nodes=1000)
    missing = from_xml('<root BTCPP_format="4"><BehaviorTree ID="A"><SubTree ID="Z"/>'
                       "</BehaviorTree></root>")
    with pytest.raises(TreeError, match="SubTree 'Z' is not defined"):
        expanded(missing)


def test_a_copy_in_another_folder_includes_the_same_files(tmp_path: Path) -> None:
    parent = family(tmp_path / "trees")
    for out, written in ((tmp_path / "elsewhere" / "deep" / "copy.xml",
                          "../../trees/child/child.xml"),
                         (tmp_path / "trees" / "child" / "copy.xml", "child.xml"),
                         (tmp_path / "trees" / "copy.xml", "child/child.xml")):
        out.parent.mkdir(parents=True, exist_ok=True)
        assert cli.main(["convert", str(parent), str(out)]) == 0
        assert f'<include path="{written}" />' in out.read_text()
        assert run_once(out) == ["Blink", "Wave"]  # the SubTrees are found from the copy


def test_an_absolute_include_path_is_kept(tmp_path: Path) -> None:
    family(tmp_path / "trees")
    child = tmp_path / "trees" / "child" / "child.xml"
    top = tree_file(tmp_path / "top.xml", "Top", '<SubTree ID="Child"/>',
                    includes=(str(child),), models='<Action ID="Blink"/>')
    out = tmp_path / "other" / "copy.xml"
    out.parent.mkdir()
    assert cli.main(["convert", str(top), str(out)]) == 0
    assert f'<include path="{child}" />' in out.read_text()
