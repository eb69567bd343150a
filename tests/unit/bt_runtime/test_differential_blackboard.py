"""The engine against BehaviorTree.CPP with ports, scripts, the blackboard and every built-in.

Random trees over BT.CPP 4.8's built-in controls and decorators (Switch, RunOnce,
Precondition, the loops, SkipUnlessUpdated, WaitValueUpdate, SubTree with remapped ports,
literals and `_autoremap` among them), its built-in leaves (Script, ScriptCondition,
SetBlackboard, UnsetBlackboard, WasEntryUpdated) and scripted user leaves (RUNNING
included), with pre- and post-condition attributes on any node, are ticked several times
in both, halted, ticked again and halted again.  Every tick must give the same root
status, the same leaf calls in the same order (each with the blackboard that leaf sees),
the same halts, and the same root blackboard after it: every key, and each value as
BT.CPP's int, double, string and bool getters read it.  A tree one side refuses to build
(or fails to tick) must be refused (or fail at the same tick) by the other.

`BTSYNTH_DIFFERENTIAL_BLACKBOARD` trees per tick mode (1,000 by default: 2,000 in all).
"""

from __future__ import annotations

import os
import random
from collections import Counter
from dataclasses import replace
from pathlib import Path

import pytest
from btcpp_harness import Late, run_btcpp, run_engine

from bt_runtime.spec import DECORATORS, Element, Node, Tree, from_xml

bt = pytest.importorskip("behaviortreepy")

TREES = int(os.environ.get("BTSYNTH_DIFFERENTIAL_BLACKBOARD", "1000"))
SEED = "x := 0; y := 1; s := 'a'; @g := 0; f := true"
COMMON = ["x += 1", "x := x + 1", "x -= 1", "y := x", "y := x * 2", "x := 0", "s := 'a'",
          "s := 'b'", "s += 'c'", "@g += 1", "y := x > 2 ? 1 : 0", "f := !f", "y := @g"]
RARE = ["z := x", "x := v", "q := '4;5'", "w := s .. x", "_p := 1", "x := y / 2", "t := 3"]
STATEMENTS = COMMON * 4 + RARE  # the rare ones fail, or only where a node made the key
CONDITIONS = ["x > 1", "x < 3", "x == y", "y != 0", "s == 'a'", "s != 'b'", "@g > 2", "f",
              "x >= 2 && y < 2", "x == 1 || s == 'b'", "x < 2 ? 1 : 0"] * 3 + [
              "z == 1", "t == '5'"]
BROKEN = ["x := := 1", "x >", "(x", "1 + 2 & 3", "x := 1;", "'open"]  # BT.CPP refuses these
# BT.CPP halts a tree when it is destroyed, and a script that throws there aborts the
# process: `_onHalted` runs only scripts that cannot fail.
HALTED = ["h := 1", "h := 2", "@g := 0"]
PRE = ("_skipIf", "_successIf", "_failureIf", "_while")
POST = ("_onSuccess", "_onFailure", "_post", "_onHalted")
CONTROLS = ["Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback",
            "SequenceWithMemory", "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse",
            "Switch2", "Switch3"]
WRAPPERS = ["Inverter", "ForceSuccess", "ForceFailure", "Repeat", "RetryUntilSuccessful",
            "KeepRunningUntilFailure", "RunOnce", "Precondition", "LoopInt", "LoopString",
            "LoopDouble", "LoopBool", "SkipUnlessUpdated", "WaitValueUpdate", "SubTree"]
STATUSES = {"C": ["SUCCESS", "FAILURE"], "A": ["SUCCESS", "FAILURE"],
            "S": ["RUNNING", "SUCCESS", "FAILURE"]}


def statement(rng: random.Random) -> str:
    return "; ".join(rng.choice(STATEMENTS) for _ in range(rng.randint(1, 2)))


def conditions(rng: random.Random) -> tuple[tuple[str, str], ...]:
    """Pre- and post-condition attributes, now and then."""
    found: list[tuple[str, str]] = []
    if rng.random() < 0.25:
        for name in rng.sample(PRE, rng.randint(1, 2)):
            found.append((name, rng.choice(CONDITIONS)))
    if rng.random() < 0.25:
        for name in rng.sample(POST, rng.randint(1, 2)):
            found.append((name, rng.choice(HALTED) if name == "_onHalted" else statement(rng)))
    return tuple(found)


def leaf(rng: random.Random, scripts: dict[str, list[str]]) -> Node:
    if rng.random() < 0.01:
        return Node(rng.choice(["Script", "ScriptCondition"]), "Action", "", (),
                    (("code", rng.choice(BROKEN)),))
    k = rng.randrange(12)
    if k < 6:
        kind = rng.choice("CAS")
        name = f"{kind}{len(scripts)}"
        scripts[name] = rng.choices(STATUSES[kind], k=rng.randint(1, 5))
        return Node(kind, "Condition" if kind == "C" else "Action", name)
    if k == 6:
        return Node("Script", "Action", "", (), (("code", statement(rng)),))
    if k == 7:
        return Node("ScriptCondition", "Condition", "", (), (("code", rng.choice(CONDITIONS)),))
    if k == 8:
        copy = rng.random() < 0.7
        return Node("SetBlackboard", "Action", "", (), (
            ("output_key", rng.choice(["y", "z"] if copy else ["t", "t", "s"])),
            ("value", rng.choice(["{x}", "{s}", "{y}"] if copy else ["5", "b"]))))
    if k == 9:
        return Node("UnsetBlackboard", "Action", "", (), (("key", rng.choice("yzt")),))
    if k == 10:
        return Node("WasEntryUpdated", "Action", "", (),
                    (("entry", rng.choice(["x", "{y}", "s"])),))
    return Node(rng.choice(["AlwaysSuccess", "AlwaysFailure"]), "Action")


def wrapper(tag: str, child: Node, rng: random.Random, forever: bool) -> Node:
    ports: list[tuple[str, str]] = []
    if tag == "Repeat":
        ports = [("num_cycles", str(rng.randint(-1 if forever else 0, 3)))]
    elif tag == "RetryUntilSuccessful":
        ports = [("num_attempts", str(rng.randint(-1 if forever else 0, 3)))]
    elif tag == "RunOnce" and rng.random() < 0.7:
        ports = [("then_skip", rng.choice(["true", "false"]))]
    elif tag == "Precondition":
        ports = [("if", rng.choice(CONDITIONS))]
        if rng.random() < 0.7:
            ports.append(("else", rng.choice(["FAILURE", "SUCCESS", "RUNNING", "SKIPPED"])))
    elif tag.startswith("Loop"):
        queue, value = {"LoopInt": (rng.choice(["1;2;3", "{q}", "7"]), "{v}"),
                        "LoopString": ("a;b", "{w}"), "LoopDouble": ("0.5;2", "{d}"),
                        "LoopBool": ("true;false;1", "{b}")}[tag]
        ports = [("queue", queue), ("value", value)]
        if rng.random() < 0.4:
            ports.append(("if_empty", rng.choice(["FAILURE", "SUCCESS", "SKIPPED"])))
    elif tag in ("SkipUnlessUpdated", "WaitValueUpdate"):
        ports = [("entry", rng.choice(["x", "y", "{s}"]))]
    elif tag == "SubTree":
        for port, value in (("x", "{x}"), ("y", "{y}"), ("k", "7"),
                            ("_autoremap", rng.choice(["true", "false"]))):
            if rng.random() < 0.5:
                ports.append((port, value))
    kind = "SubTree" if tag == "SubTree" else "Decorator"
    return Node(tag, kind, "", (child,), tuple(ports))


def random_tree(rng: random.Random, forever: bool) -> tuple[Node, dict[str, list[str]]]:
    """A tree of 5-60 nodes, up to 5 levels, and the scripts of its user leaves."""
    scripts: dict[str, list[str]] = {}

    def build(depth: int) -> Node:
        if depth >= 5 or (depth > 1 and rng.random() < 0.45):
            node = leaf(rng, scripts)
        elif rng.random() < 0.35:
            tag = rng.choice(WRAPPERS)
            node = wrapper(tag, build(depth + 1), rng, forever)
        else:
            tag = rng.choice(CONTROLS)
            low, high = {"IfThenElse": (2, 3), "WhileDoElse": (2, 3), "Switch2": (3, 3),
                         "Switch3": (4, 4)}.get(tag, (1, 4))
            children = tuple(build(depth + 1) for _ in range(rng.randint(low, high)))
            n = len(children)
            ports: tuple[tuple[str, str], ...] = ()
            if tag == "Parallel":
                ports = (("success_count", str(rng.randint(-n - 1, n))),
                         ("failure_count", str(rng.randint(-n - 1, n))))
            elif tag == "ParallelAll":
                ports = (("max_failures", str(rng.randint(-n - 1, n))),)
            elif tag == "Switch2":
                ports = (("variable", "{x}"), ("case_1", "1"), ("case_2", "2"))
            elif tag == "Switch3":
                ports = (("variable", "{s}"), ("case_1", "a"), ("case_2", "b"),
                         ("case_3", "abc"))
            node = Node(tag, "Control", "", children, ports)
        extra = conditions(rng)
        return Node(node.tag, node.kind, node.name, node.children, node.attributes + extra)

    body = build(0)
    if rng.random() < 0.85:  # most trees start from known values
        seed = Node("Script", "Action", "", (), (("code", SEED),))
        body = Node("Sequence", "Control", "", (seed, body))
    return body, scripts


TIMERS = {"Timeout", "Delay", "Sleep"}
PERIOD = 0.04
"""s: BT.CPP's tick period on the wall clock for a tree with a timer (BT.CPP's own trees
sleep 300 ms and more, past the last of 6 ticks, and so must neither side's timer fire)."""


def compare(root: Node, scripts: dict[str, list[str]], ticks: int, exactly_once: bool,
            tree: Tree | None = None) -> str:
    """The engine's run against BT.CPP's.  A tree with a timer is ticked in real time, as
    `test_differential` does: ticked back to back, a stall of the machine longer than a
    timer would let BT.CPP's fire (its timers run on the wall clock, the engine's on its
    simulated one); a run with a late tick is repeated."""
    trees = tree.trees if tree is not None else (("", root),)
    period = PERIOD if any(n.tag in TIMERS for _, r in trees for n in r.walk()) else None
    ours = run_engine(root, {k: list(v) for k, v in scripts.items()}, ticks, exactly_once,
                      period, boards=True, tree=tree)
    for _ in range(3):  # a loaded machine may be late; a real difference repeats
        try:
            theirs = run_btcpp(bt, root, {k: list(v) for k, v in scripts.items()}, ticks,
                               exactly_once, period, boards=True, tree=tree)
        except Late:
            continue
        break
    else:
        pytest.skip("every real-time run of BT.CPP was late: the machine is too loaded")
    assert ours == theirs
    return ours.ticks[-1][0]


@pytest.mark.parametrize("exactly_once", [True, False])
def test_trees_with_ports_scripts_and_every_built_in_as_btcpp(exactly_once: bool) -> None:
    rng = random.Random(22 + exactly_once)
    ends: Counter[str] = Counter()
    used: Counter[str] = Counter()
    for _ in range(TREES):
        root, scripts = random_tree(rng, forever=exactly_once)
        used.update(n.tag for n in root.walk())
        used.update(k for n in root.walk() for k, _ in n.attributes if k.startswith("_"))
        ends[compare(root, scripts, rng.randint(3, 9), exactly_once)] += 1
    # the trees reach every kind of end, and use every node and attribute
    assert ends["load"] and ends["error"] and ends["SUCCESS"] and ends["RUNNING"]
    assert set(CONTROLS + WRAPPERS + list(PRE + POST)) <= set(used)
    assert {"Script", "ScriptCondition", "SetBlackboard", "UnsetBlackboard",
            "WasEntryUpdated"} <= set(used)
    assert set(DECORATORS) - {"Timeout", "Delay"} <= set(used)


# ---------------------------------------------------------------- BT.CPP's own trees


def test_btcpp_s_own_trees_as_btcpp(corpus: Path) -> None:
    """Every tree of BT.CPP's tutorials, tests and fuzzing corpus, its custom leaves bound
    as scripted stateful actions (conditions where the file says so) with no ports, as
    `register_simple_*` registers them: the same run, or the same refusal.  A tree refused
    for its custom leaves' ports runs again without them (its scripts, built-ins, SubTree
    remappings and TreeNodesModel kept)."""
    ends: Counter[str] = Counter()
    for path in sorted((corpus / "trees").rglob("*.xml")):
        tree = from_xml(path.read_text(encoding="utf-8"), str(path))
        ends[run_corpus_tree(tree)] += 1
        ends[run_corpus_tree(tree, without_ports=True)] += 1
    assert ends["load"] and ends["error"] and ends["SUCCESS"] and ends["RUNNING"]
    assert ends["SUCCESS"] + ends["RUNNING"] >= 20


def run_corpus_tree(tree: Tree, without_ports: bool = False) -> str:
    leaves = {n.tag for _, root in tree.trees for n in root.walk()
              if n.is_leaf and n.tag not in BUILTIN}
    scripts: dict[str, list[str]] = {}

    def bind(node: Node) -> Node:
        children = tuple(bind(c) for c in node.children)
        if node.is_leaf and node.tag in leaves:
            name = f"{node.tag}{len(scripts)}"
            kind = "C" if node.kind == "Condition" else "S"
            scripts[name] = ["RUNNING", "SUCCESS"] if kind == "S" else ["SUCCESS", "FAILURE"]
            kept = tuple(a for a in node.attributes if not without_ports or a[0][:1] == "_")
            return Node(kind, "Condition" if kind == "C" else "Action", name, (), kept)
        return Node(node.tag, node.kind, node.name, children, node.attributes)

    document = tree.document
    if document is not None:  # an <include> would be looked for in the working folder
        document = replace(document, parts=tuple(
            p for p in document.parts if not isinstance(p, Element) or p.tag != "include"))
        if len(tree.trees) > 1:  # the main tree btsynth infers, which BT.CPP must be told
            document = replace(document, attributes=(
                *document.attributes, ("main_tree_to_execute", tree.main)))
    bound = Tree(tuple((i, bind(r)) for i, r in tree.trees), tree.main,
                 (("A", "Action"), ("C", "Condition"), ("S", "Action")), (), document)
    return compare(bound.root, scripts, 6, False, tree=bound)


BUILTIN = {"AlwaysSuccess", "AlwaysFailure", "Sleep", "Script", "ScriptCondition",
           "SetBlackboard", "UnsetBlackboard", "WasEntryUpdated"}
