"""Groups of values written the shorter way: "any of seven values" as "NOT (either of the
other two)", "neither a nor b" as "c" (`bt_synth.build.Complements` and `_child`)."""

from __future__ import annotations

import pytest
from compiled import ROOT, compile_text
from hypothesis import given, settings
from hypothesis import strategies as st
from test_build import random_domain

from bt_runtime.spec import Node
from bt_synth import pipeline
from bt_synth.build import Complements, _child, synthesize, verify
from bt_synth.options import Options
from bt_synth.simplify import Cube
from ppddl.ast import Domain, Problem
from ppddl.parser import parse

# Three atoms of one exactly-one group (0, 1, 2) and a free one (3).
GROUP = [1 << v for v in range(3)]
STATES = [g | free for g in GROUP for free in (0, 1 << 3)]


def test_the_complement_of_values_is_the_other_values() -> None:
    c = Complements(STATES, 4)
    assert c.of(frozenset({0, 1})) == (2,)
    assert c.of(frozenset({0})) == (1, 2)
    assert c.of(frozenset({3})) is None  # the free atom has no complement
    assert c.of(frozenset({0, 1, 2})) is None  # always some: nothing to write instead


def test_a_state_outside_the_group_leaves_no_complement() -> None:
    c = Complements(STATES + [1 << 3], 4)  # a state where no value of the group holds
    assert c.of(frozenset({0, 1})) is None


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 63), min_size=1, max_size=40, unique=True),
       st.sets(st.integers(0, 5), min_size=1, max_size=5))
def test_some_of_the_atoms_exactly_where_none_of_the_complement(states: list[int],
                                                                atoms: set[int]) -> None:
    found = Complements(states, 6).of(frozenset(atoms))
    if found is None:
        return
    assert found and not set(found) & atoms
    for s in states:
        assert any(s >> v & 1 for v in atoms) == (not any(s >> v & 1 for v in found))


def leaf(v: int) -> Node:
    return Node(f"a{v}", "Condition", f"(a{v})")


def count(node: Node) -> int:
    return sum(1 for _ in node.walk())


def test_a_fallback_of_values_becomes_not_the_others() -> None:
    # 5 values (0..4) of which one holds; the cover asks for "any of 0, 1, 2, 3".
    states = [1 << v for v in range(5)]
    cover = tuple(Cube(1 << v, 1 << v) for v in range(4))
    plain = _child(cover, None, leaf)
    short = _child(cover, None, leaf, complements=Complements(states, 5))
    assert count(plain) == 5 and count(short) == 2
    assert short.tag == "Inverter" and short.children[0].name == "(a4)"


def test_negatives_of_one_group_become_the_remaining_value() -> None:
    states = [g | free for g in (1, 2, 4) for free in (0, 8)]
    cover = (Cube(0b1011, 0b1000),)  # (a3) and not (a0) and not (a1)
    action = Node("go", "Action", "(go)")
    plain = _child(cover, action, leaf)
    short = _child(cover, action, leaf, complements=Complements(states, 4))
    assert count(plain) == 7
    assert [n.name for n in short.children] == ["(a2)", "(a3)", "(go)"]


@settings(max_examples=40, deadline=None)
@given(random_domain())
def test_random_domains_compile_to_verified_trees_with_groups(text: str) -> None:
    compiled = compile_text("random", text)
    grouped = synthesize(compiled.mdp, compiled.solution, groups=True)
    assert grouped.nodes <= compiled.synthesis.nodes
    chosen = verify(grouped.tree, compiled.mdp, compiled.solution)
    for s in range(compiled.mdp.n_states):
        if not compiled.mdp.dead_end[s] and compiled.solution.policy[s] >= 0:
            assert chosen[s] in compiled.solution.optimal[s]


@pytest.mark.slow
def test_the_aba_tree_reads_the_behaviour_group_as_two_values() -> None:
    """The bundled ABA trial's `(last …)`/`(prompted …)` group: the SD comes after "the
    start or praise", two of its nine values, with or without `groups` (the search merges
    the values no optimal action tells apart; before it did, the tree wrote the other seven
    and took 94 nodes, 63 with `groups`)."""
    definitions = parse((ROOT / "domains" / "aba_trial.ppddl").read_text(encoding="utf-8"))
    domain = next(d for d in definitions if isinstance(d, Domain))
    problem = next((d for d in definitions if isinstance(d, Problem)), None)
    plain = pipeline.run(domain, problem, Options(discount=1.0))
    grouped = pipeline.run(domain, problem, Options(discount=1.0, groups=True))
    assert plain.synthesis is not None and grouped.synthesis is not None
    assert grouped.synthesis.nodes <= plain.synthesis.nodes <= 36
    assert plain.mdp is not None and plain.solution is not None
    picks = verify(grouped.synthesis.tree, plain.mdp, plain.solution)
    assert picks == verify(plain.synthesis.tree, plain.mdp, plain.solution)
    for run in (plain, grouped):
        assert run.synthesis is not None
        names = [n.name for n in run.synthesis.tree.root.walk() if n.kind == "Condition"]
        assert {"(last start)", "(last praise)"} <= set(names)
        assert not any(name.startswith("(prompted") for name in names)
    # DESIGN §6's shape by default: negative literals under an Inverter, nothing more
    assert not any(n.tag == "Inverter" and n.children[0].tag == "Fallback"
                   for n in plain.synthesis.tree.root.walk())
