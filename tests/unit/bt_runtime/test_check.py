"""`bt_runtime.engine.check`: what BT.CPP could not build whatever the leaves are is a
located `LoadError`; a user's own leaves and nodes, and every valid tree, pass."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest

from bt_runtime.engine import check
from bt_runtime.nodes import LoadError
from bt_runtime.spec import from_xml


def tree_of(body: str, extra: str = "", main: str = "A") -> str:
    return (f'<root BTCPP_format="4" main_tree_to_execute="{main}">\n'
            f'<BehaviorTree ID="A">\n{body}\n</BehaviorTree>\n{extra}</root>\n')


REFUSED = [
    ('<Sequence><AlwaysSuccess/><SubTree ID="A"/></Sequence>', "",
     "SubTree 'A' contains itself (A → A)"),
    ('<Sequence><SubTree ID="B"/></Sequence>',
     '<BehaviorTree ID="B"><Fallback><SubTree ID="A"/></Fallback></BehaviorTree>\n',
     "SubTree 'A' contains itself (A → B → A)"),
    ("<Inverter><Foo/><Bar/></Inverter>", "", "The node 'Inverter' must have exactly 1 child"),
    ("<Sequence/>", "", "The node 'Sequence' must have 1 or more children"),
    ('<Switch3 variable="{v}" case_1="a"><AlwaysSuccess/></Switch3>', "",
     "3 cases and the default need 4 children, not 1"),
    ('<Parallel success_count="5"><AlwaysSuccess/></Parallel>', "",
     'success_count="5" with 1 child: it can never succeed'),
    ('<ParallelAll max_failures="3"><Foo/><Bar/></ParallelAll>', "",
     'max_failures="3" with 2 children: it can never fail'),
    ('<Repeat num_cycles="abc"><AlwaysSuccess/></Repeat>', "",
     'The port with name "num_cycles" and value "abc" can not be converted to int'),
    ('<Sequence><Script code="x := ((((1+"/><Foo/></Sequence>', "",
     "the script 'x := ((((1+' does not parse"),
    ('<Sequence><Foo _skipIf="a == = b"/></Sequence>', "", "the script _skipIf="),
    ("<IfThenElse><Foo/></IfThenElse>", "", "must have either 2 or 3 children, not 1"),
    ("<WhileDoElse><Foo/><Foo/><Foo/><Foo/></WhileDoElse>", "",
     "must have either 2 or 3 children, not 4"),
    ('<Timeout timeout_ms="10"><Foo/></Timeout>', "",
     "a port with name [timeout_ms] is found in the XML"),
    ('<Sequence><SubTree ID="B"><Foo/></SubTree></Sequence>',
     '<BehaviorTree ID="B"><Foo/></BehaviorTree>\n', "<SubTree> should not have any child"),
    ("<Sequence><Foo/><MyDecorator><Foo/><Foo/></MyDecorator></Sequence>",
     '<TreeNodesModel><Decorator ID="MyDecorator"/></TreeNodesModel>\n',
     "The node 'MyDecorator' must have exactly 1 child"),
    # a tree the main one does not use is checked too
    ("<Foo/>", '<BehaviorTree ID="Unused"><ForceSuccess/></BehaviorTree>\n',
     "The node 'ForceSuccess' must have exactly 1 child"),
]


@pytest.mark.parametrize("body, extra, message", REFUSED)
def test_what_bt_cpp_could_not_build_is_refused_at_its_line(body: str, extra: str,
                                                             message: str) -> None:
    tree = from_xml(tree_of(body, extra), "t.xml")
    with pytest.raises(LoadError) as caught:
        check(tree, "t.xml")
    assert message in caught.value.message
    assert str(caught.value).startswith("t.xml:")
    assert caught.value.line in (3, 5)  # the main tree's node, or the second tree's


ACCEPTED = [
    # a user's own leaves, of undeclared kind, with ports of their own
    '<Sequence><DetectObject target="{obj}" retries="3"/><Grasp object="{obj}"/></Sequence>',
    # a user's own control and decorator
    "<MyControl><Foo/><Bar/><Baz/></MyControl>",
    '<Sequence><Foo/><MyRetry times="x"><Foo/></MyRetry></Sequence>',
    # thresholds in reach, relative, or on the blackboard
    '<Parallel success_count="-1" failure_count="-9"><Foo/></Parallel>',
    '<Parallel success_count="{n}"><Foo/></Parallel>',
    '<Parallel success_count="2" failure_count="2"><Foo/><Bar/></Parallel>',
    '<Switch2 variable="{v}" case_1="a" case_2="b"><Foo/><Foo/><Foo/></Switch2>',
    "<IfThenElse><Foo/><Bar/></IfThenElse>",
    '<Repeat num_cycles="-1"><Sequence><Script code="x := 1; y := x + 2"/><Foo/></Sequence>'
    "</Repeat>",
    '<Sequence><Foo _skipIf="a == b" _onSuccess="done := true"/></Sequence>',
]


@pytest.mark.parametrize("body", ACCEPTED)
def test_valid_trees_and_a_users_own_nodes_are_accepted(body: str) -> None:
    extra = '<TreeNodesModel><Decorator ID="MyRetry"/></TreeNodesModel>\n'
    assert check(from_xml(tree_of(body, extra), "t.xml"), "t.xml") == ()


def test_an_undefined_subtree_is_returned_not_refused() -> None:
    # BT.CPP's tutorial 7 registers a tree and its SubTrees from three texts.
    text = tree_of('<Sequence><SubTree ID="SubA"/><SubTree ID="SubB" x="{y}"/></Sequence>')
    assert check(from_xml(text, "t.xml"), "t.xml") == (("SubA", 3), ("SubB", 3))


def test_doubling_subtrees_are_checked_in_the_files_size() -> None:
    trees = "".join(f'<BehaviorTree ID="T{i}"><Sequence><SubTree ID="T{i + 1}"/>'
                    f'<SubTree ID="T{i + 1}"/></Sequence></BehaviorTree>' for i in range(40))
    text = (f'<root BTCPP_format="4" main_tree_to_execute="T0">{trees}'
            '<BehaviorTree ID="T40"><AlwaysSuccess/></BehaviorTree></root>')
    start = time.process_time()
    assert check(from_xml(text, "d.xml"), "d.xml") == ()
    assert time.process_time() - start < 5  # 2^40 nodes if each SubTree were copied


def test_a_loop_through_thousands_of_subtrees_is_found_without_recursing() -> None:
    trees = "".join(f'<BehaviorTree ID="C{i}"><SubTree ID="C{i + 1}"/></BehaviorTree>'
                    for i in range(5000))
    chain = f'<root BTCPP_format="4" main_tree_to_execute="C0">{trees}'
    assert check(from_xml(chain + '<BehaviorTree ID="C5000"><AlwaysSuccess/>'
                          "</BehaviorTree></root>", "c.xml"), "c.xml") == ()
    with pytest.raises(LoadError, match=r"C0 → C1 → C2 → … 4,997 more … → C5000 → C0"):
        check(from_xml(chain + '<BehaviorTree ID="C5000"><SubTree ID="C0"/></BehaviorTree>'
                       "</root>", "c.xml"), "c.xml")


def test_every_bt_cpp_corpus_tree_passes_but_the_invalid_fuzzing_seeds(corpus: Path) -> None:
    """BT.CPP's fuzzing seeds 2-4 are invalid for BT.CPP 4 on purpose: a Timeout's port is
    `msec`, not `timeout_ms`; SetBlackboard's are `value` and `output_key`, not `key`; a
    ForceSuccess needs its child."""
    invalid = {"corpus2.xml": "[timeout_ms]", "corpus3.xml": "[key]",
               "corpus4.xml": "'ForceSuccess' must have exactly 1 child"}
    files = sorted((corpus / "trees").rglob("*.xml"))
    assert len(files) >= 40
    for path in files:
        tree = from_xml(path.read_text(encoding="utf-8"), str(path))
        if path.name in invalid:
            with pytest.raises(LoadError, match=re.escape(invalid[path.name])):
                check(tree, str(path))
        else:
            check(tree, str(path))
