"""Synthesized trees: small, verified, deterministic; the GoBot tree agrees with the paper."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from compiled import REFERENCE_CASES, ROOT, compile_text, gobot, reference_case
from hypothesis import given, settings
from hypothesis import strategies as st
from test_mdp_properties import effect, literal

import cli
from bt_runtime.spec import Node, Tree, from_tree_text, from_xml, select, select_all
from bt_synth import build as build_module
from bt_synth.build import VerificationError, verify

# The reference's figures (shared/reference/README.md): nodes of its `final` tree, and of
# its `reorder` tree where one was made.
REFERENCE_NODES = {"auro_infant": 69, "auro_marine": 27, "nri_cdrc_domain4": 20,
                   "nri_domain1": 9, "nri_domain2": 9, "nri_domain3": 9, "nri_domain4": 16,
                   "nri_domain5": 16, "nri_domain6": 16}
REORDER_NODES = {"auro_marine": 28, "nri_cdrc_domain4": 18, "nri_domain6": 14}
ISSUE_BOUNDS = {"nri_domain6": 14, "nri_cdrc_domain4": 18, "auro_marine": 27,
                "auro_infant": 69}

# The paper's abbreviations, in the vocabulary of domains/gobot.ppddl.
PAPER = {"MT": "(infant-activity moving-toward)", "MA": "(infant-activity moving-away)",
         "S": "(infant-activity stationary)",
         "DSI": "(infant-robot-distance direct-social-interaction)",
         "SI": "(infant-robot-distance social-interaction)",
         "SP": "(infant-robot-distance solitary-play)",
         "B+L+S": "(bubbles-lights-sounds)", "Sounds": "(sounds)",
         "KA+B": "(keep-away-bubbles)", "F+S": "(follow-sounds)"}


def selected(node: Node, true_atoms: set[str]) -> tuple[str, str | None]:
    """Tick a tree of conditions and actions; actions report RUNNING."""
    if node.kind == "Condition":
        return ("SUCCESS" if node.name in true_atoms else "FAILURE"), None
    if node.kind == "Action":
        return "RUNNING", node.name
    if node.tag == "Inverter":
        status, name = selected(node.children[0], true_atoms)
        return {"SUCCESS": "FAILURE", "FAILURE": "SUCCESS"}.get(status, status), name
    stop = "FAILURE" if node.tag == "Sequence" else "SUCCESS"
    for child in node.children:
        status, name = selected(child, true_atoms)
        if status in (stop, "RUNNING"):
            return status, name
    return ("SUCCESS" if node.tag == "Sequence" else "FAILURE"), None


def relabel(node: Node, labels: dict[str, str]) -> Node:
    return Node(node.tag, node.kind, labels.get(node.name, node.name),
                tuple(relabel(c, labels) for c in node.children))


def test_gobot_tree_is_small_and_agrees_with_the_papers_s_bt() -> None:
    compiled = gobot()
    assert compiled.synthesis.nodes <= 16
    sbt = from_tree_text((ROOT.parent / "shared" / "reference" / "gobot" / "sbt.tree")
                         .read_text()) if (ROOT.parent / "shared").is_dir() else None
    mdp = compiled.mdp
    assert mdp.n_states == 9
    for s in range(mdp.n_states):
        atoms = set(mdp.true_atoms(s))
        _, ours = selected(compiled.synthesis.tree.root, atoms)
        if sbt is not None:
            _, paper = selected(relabel(sbt.root, PAPER), atoms)
            assert ours == paper, atoms


def test_gobot_manual_tree_has_37_nodes() -> None:
    manual = from_xml((ROOT / "domains" / "gobot_manual.xml").read_text(), "gobot_manual.xml")
    assert manual.counts()["total"] == 37


@pytest.mark.parametrize("case", REFERENCE_CASES)
def test_reference_cases_are_no_larger_than_the_reference(case: str, corpus: Path) -> None:
    compiled = reference_case(corpus.parent, case, "reference")
    nodes = compiled.synthesis.nodes
    assert nodes <= REFERENCE_NODES[case]
    assert nodes <= REORDER_NODES.get(case, nodes)
    assert nodes <= ISSUE_BOUNDS.get(case, nodes)
    default = reference_case(corpus.parent, case, "default")
    assert default.synthesis.nodes <= REFERENCE_NODES[case]


def test_verification_catches_a_wrong_tree() -> None:
    compiled = gobot()
    root = compiled.synthesis.tree.root
    swapped = Node(root.tag, root.kind, root.name, tuple(reversed(root.children)))
    wrong = Tree(((compiled.synthesis.tree.main, swapped),), compiled.synthesis.tree.main)
    with pytest.raises(VerificationError, match="is not optimal there|selects no action"):
        verify(wrong, compiled.mdp, compiled.solution)


@st.composite
def random_domain(draw: st.DrawFn) -> str:
    atoms = [f"a{i}" for i in range(draw(st.integers(3, 10)))]
    actions = []
    for i in range(draw(st.integers(2, 6))):
        pre = draw(st.lists(literal(atoms), max_size=2))
        precondition = f":precondition (and {' '.join(pre)})" if pre else ""
        actions.append(f"(:action act{i} {precondition} :effect {draw(effect(atoms))})")
    predicates = " ".join(f"({a})" for a in atoms)
    return f"(define (domain random) (:predicates {predicates}) {' '.join(actions)})"


@settings(max_examples=40, deadline=None)
@given(random_domain(), st.booleans())
def test_random_domains_compile_to_verified_trees(text: str, ties: bool) -> None:
    compiled = compile_text("random", text, ties=ties)
    chosen = verify(compiled.synthesis.tree, compiled.mdp, compiled.solution)
    mdp = compiled.mdp
    for s in range(mdp.n_states):
        if not mdp.dead_end[s]:
            assert chosen[s] in compiled.solution.optimal[s]
            if not ties:
                assert chosen[s] == compiled.solution.policy[s]


def test_compile_writes_the_same_bytes_twice(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    outputs = []
    for k in range(2):
        xml, report = tmp_path / f"t{k}.xml", tmp_path / f"r{k}.json"
        assert cli.main(["compile", str(ROOT / "domains" / "gobot.ppddl"), "-o", str(xml),
                         "--report", str(report)]) == 0
        outputs.append((xml.read_bytes(), report.read_bytes()))
    capsys.readouterr()
    assert outputs[0] == outputs[1]
    data = json.loads(outputs[0][1])
    assert data["nodes"] == from_xml(outputs[0][0].decode()).counts()["total"]
    assert data["verified"] is True


def test_a_failed_compile_leaves_no_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    def broken(*args: object, **kwargs: object) -> None:
        raise VerificationError("the tree selects (lights) in state …")

    monkeypatch.setattr(build_module, "verify", broken)
    out = tmp_path / "tree.xml"
    assert cli.main(["compile", str(ROOT / "domains" / "gobot.ppddl"), "-o", str(out)]) == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []
    assert "the tree selects (lights)" in capsys.readouterr().err


@pytest.mark.parametrize("suffix, first", [(".tree", "?"), (".dot", "digraph"),
                                           (".xml", "<?xml")])
def test_formats_follow_the_suffix(suffix: str, first: str, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / f"tree{suffix}"
    assert cli.main(["compile", str(ROOT / "domains" / "gobot.ppddl"), "-o", str(out)]) == 0
    capsys.readouterr()
    assert out.read_text().startswith(first)


def test_no_ties_and_no_reorder(capsys: pytest.CaptureFixture[str]) -> None:
    for flags in (["--no-ties"], ["--no-reorder"]):
        assert cli.main(["compile", str(ROOT / "domains" / "gobot.ppddl"),
                         "--stop-after", "simplify", *flags]) == 0
        assert "(follow-sounds)" in capsys.readouterr().out


one_tick_shapes = st.recursive(
    st.sampled_from(["C0", "C1", "C2", "A0", "A1", "AlwaysSuccess", "AlwaysFailure"]),
    lambda inner: st.one_of(
        st.tuples(st.sampled_from(["Sequence", "Fallback", "ReactiveSequence",
                                   "ReactiveFallback", "SequenceWithMemory"]),
                  st.lists(inner, min_size=1, max_size=4)),
        st.tuples(st.sampled_from(["Inverter", "ForceSuccess", "ForceFailure"]),
                  inner.map(lambda child: [child]))),
    max_leaves=12)


def one_tick_tree(shape: object) -> Node:
    if isinstance(shape, str):
        if shape.startswith("Always"):
            return Node(shape, "Action")
        return Node(shape, "Condition" if shape[0] == "C" else "Action", shape)
    tag, kids = shape  # type: ignore[misc]
    kind = "Control" if tag in ("Sequence", "Fallback") or "Sequence" in tag or \
        "Fallback" in tag else "Decorator"
    return Node(tag, kind, "", tuple(one_tick_tree(k) for k in kids))


@settings(max_examples=300, deadline=None)
@given(one_tick_shapes)
def test_select_all_ticks_as_select_does(shape: object) -> None:
    # The verifier ticks every state at once; it must agree with spec.select state by state.
    root = one_tick_tree(shape)
    states = [{c for c in ("C0", "C1", "C2") if k >> int(c[1]) & 1} for k in range(8)]
    status, action = select_all(
        root, lambda node: np.array([node.name in state for state in states]),
        lambda node: int(node.name[1]), len(states))
    for k, state in enumerate(states):
        expected_status, running, _ = select(root, lambda node: node.name in state)
        assert status[k] == expected_status.code
        assert action[k] == (int(running.name[1]) if running is not None else -1)


MANY_TIES = "(define (domain ties) (:predicates (a) (b) (c) (d))\n" + "\n".join(
    f"(:action act{i} :precondition ({'abcd'[i % 4]}) :effect (and (not ({'abcd'[i % 4]})) "
    f"({'abcd'[(i + 1) % 4]}) (increase (reward) {1 + i % 2})))" for i in range(8)) + ")"


def test_the_tree_does_not_depend_on_the_clock(monkeypatch: pytest.MonkeyPatch) -> None:
    # Eight actions with ties: the search over subsets, then the local search over orders.
    # A slow machine (here: a clock that jumps an hour per reading) gets the same tree.
    import time

    first = compile_text("ties", MANY_TIES).synthesis
    clock = iter(range(0, 10**9, 3600))
    monkeypatch.setattr(time, "monotonic", lambda: float(next(clock)))
    again = compile_text("ties", MANY_TIES).synthesis
    assert first.work > 8  # more covers than one order's
    assert again.tree == first.tree and again.work == first.work
