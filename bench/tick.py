"""Benchmark the tick engine: btsynth vs py_trees 2.x vs BehaviorTree.CPP, same trees, same run.

    .venv/bin/python bench/tick.py [--shared ../shared] [--seconds 2]

Trees: the GoBot paper's S-BT (16 nodes) and M-BT (37 nodes), and a 1,000-node decision
list of the synthesized shape (root Fallback over Sequences of possibly negated conditions
ending in an action) over 20 atoms.  Every executor ticks the same tree over the same cycle
of world states; conditions look their name up in the current state's set of true atoms
and actions return SUCCESS, so each tick re-decides.  Before timing, the three must tick the
same action in every state.  py_trees gets its leanest loop (`root.tick_once()`, no
BehaviourTree visitors); BT.CPP runs through `behaviortreepy`, whose leaves are Python
callbacks (so it measures the bindings as much as BT.CPP).  Prints a markdown table.
"""

from __future__ import annotations

import argparse
import platform
import random
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_runtime.engine import SUCCESS, Engine, Leaf, Registry  # noqa: E402
from bt_runtime.spec import Node, Tree, from_tree_text, to_xml  # noqa: E402

State = frozenset[str]


def decision_list(nodes: int, atoms: int, seed: int = 7) -> Tree:
    """A synthesized-shape tree of about `nodes` nodes."""
    rng = random.Random(seed)
    names = [f"(a{i})" for i in range(atoms)]
    children: list[Node] = []
    total = 1
    while total < nodes - 1:
        literals = []
        for atom in rng.sample(names, rng.randint(1, 4)):
            leaf = Node("Cond", "Condition", atom)
            literals.append(Node("Inverter", "Decorator", "", (leaf,)) if rng.random() < 0.5
                            else leaf)
        action = Node("Act", "Action", f"(act{len(children)})")
        sequence = Node("Sequence", "Control", "", (*literals, action))
        size = sum(1 for _ in sequence.walk())
        if total + size > nodes - 1:
            break
        children.append(sequence)
        total += size
    children.append(Node("Act", "Action", "(default)"))
    root = Node("Fallback", "Control", "", tuple(children))
    return Tree((("Main", root),), "Main", (("Act", "Action"), ("Cond", "Condition")))


def chain(nodes: int) -> Tree:
    """A root Sequence over conditions that all hold, then an action: every node ticked."""
    leaves = [Node("Cond", "Condition", "(t)") for _ in range(nodes - 2)]
    root = Node("Sequence", "Control", "", (*leaves, Node("Act", "Action", "(act)")))
    return Tree((("Main", root),), "Main", (("Act", "Action"), ("Cond", "Condition")))


def random_states(atoms: int, count: int, seed: int = 11) -> list[State]:
    rng = random.Random(seed)
    return [frozenset(f"(a{i})" for i in range(atoms) if rng.random() < 0.5)
            for _ in range(count)]


def gobot_states() -> list[State]:
    return [frozenset({d, m}) for d in ("DSI", "SI", "SP") for m in ("MA", "MT", "S")]


def leaf_names(tree: Tree) -> tuple[set[str], set[str]]:
    conditions = {n.tag for n in tree.root.walk() if n.kind == "Condition"}
    actions = {n.tag for n in tree.root.walk() if n.kind == "Action"}
    return conditions, actions


# ---------------------------------------------------------------- the three executors


def btsynth_runner(tree: Tree, trace: bool) -> Callable[[State], str]:
    current: list[State] = [frozenset()]
    ran: list[str] = []
    registry = Registry()
    conditions, actions = leaf_names(tree)
    for ident in conditions:
        registry.condition(ident, lambda leaf: leaf.spec.name in current[0])

    def act(leaf: Leaf) -> object:
        ran.append(leaf.spec.name)
        return SUCCESS

    for ident in actions:
        registry.action(ident, act)  # type: ignore[arg-type]
    engine = Engine(tree, registry, trace=trace)

    def tick(state: State) -> str:
        current[0] = state
        ran.clear()
        engine.tick()
        return ran[-1]

    return tick


def py_trees_runner(tree: Tree) -> Callable[[State], str]:
    import py_trees

    current: list[State] = [frozenset()]
    ran: list[str] = []
    Status = py_trees.common.Status

    class Check(py_trees.behaviour.Behaviour):  # type: ignore[misc]
        def update(self) -> object:
            return Status.SUCCESS if self.name in current[0] else Status.FAILURE

    class Act(py_trees.behaviour.Behaviour):  # type: ignore[misc]
        def update(self) -> object:
            ran.append(self.name)
            return Status.SUCCESS

    def convert(node: Node) -> object:
        if node.kind == "Condition":
            return Check(node.name)
        if node.kind == "Action":
            return Act(node.name)
        children = [convert(c) for c in node.children]
        if node.tag == "Sequence":
            return py_trees.composites.Sequence("Sequence", memory=True, children=children)
        if node.tag == "Fallback":
            return py_trees.composites.Selector("Fallback", memory=True, children=children)
        if node.tag == "Inverter":
            return py_trees.decorators.Inverter("Inverter", child=children[0])
        raise ValueError(node.tag)

    root = convert(tree.root)
    root.setup_with_descendants()

    def tick(state: State) -> str:
        current[0] = state
        ran.clear()
        root.tick_once()
        return ran[-1]

    return tick


def btcpp_runner(tree: Tree) -> Callable[[State], str] | None:
    try:
        import behaviortreepy as bt
    except ImportError:
        return None
    current: list[State] = [frozenset()]
    ran: list[str] = []
    success, failure = bt.NodeStatus.SUCCESS, bt.NodeStatus.FAILURE
    factory = bt.BehaviorTreeFactory()
    conditions, actions = leaf_names(tree)
    for ident in conditions:
        factory.register_simple_condition(
            ident, lambda node: success if node.name() in current[0] else failure)

    def act(node: object) -> object:
        ran.append(node.name())  # type: ignore[attr-defined]
        return success

    for ident in actions:
        factory.register_simple_action(ident, act)
    handle = factory.create_tree_from_text(to_xml(tree))

    def tick(state: State) -> str:
        current[0] = state
        ran.clear()
        handle.tick_exactly_once()
        return ran[-1]

    tick.keep = (factory, handle)  # type: ignore[attr-defined]
    return tick


def mean_ticked(tree: Tree, states: list[State]) -> float:
    current: list[State] = [frozenset()]
    conditions, actions = leaf_names(tree)
    registry = Registry()
    for ident in conditions:
        registry.condition(ident, lambda leaf: leaf.spec.name in current[0])
    for ident in actions:
        registry.action(ident, lambda leaf: SUCCESS)
    engine = Engine(tree, registry)
    total = 0
    for state in states:
        current[0] = state
        engine.tick()
        total += len(engine.events or ())
    return total / len(states)


def rate(tick: Callable[[State], str], states: list[State], seconds: float) -> float:
    """Ticks per second, over whole passes through `states`, for at least `seconds`."""
    for state in states[:50]:
        tick(state)
    count, start = 0, time.perf_counter()
    while True:
        for state in states:
            tick(state)
        count += len(states)
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return count / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--shared", type=Path, default=ROOT.parent / "shared")
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args()
    reference = args.shared / "reference" / "gobot"
    cases = [
        ("GoBot S-BT", from_tree_text((reference / "sbt.tree").read_text()), gobot_states()),
        ("GoBot M-BT", from_tree_text((reference / "mbt.tree").read_text()), gobot_states()),
        ("decision list", decision_list(1000, 20), random_states(20, 500)),
        ("chain, every node ticked", chain(1000), [frozenset({"(t)"})]),
    ]
    print(f"Python {platform.python_version()}, {platform.machine()}; "
          f"{args.seconds:g} s per measurement\n")
    print("| tree | nodes | ticked per tick | btsynth ticks/s | btsynth, traced | "
          "py_trees 2.x | ratio | BT.CPP (behaviortreepy) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for label, tree, states in cases:
        runners = {"btsynth": btsynth_runner(tree, trace=False),
                   "traced": btsynth_runner(tree, trace=True),
                   "py_trees": py_trees_runner(tree)}
        btcpp = btcpp_runner(tree)
        if btcpp is not None:
            runners["btcpp"] = btcpp
        picks = {name: [run(s) for s in states] for name, run in runners.items()}
        first = picks["btsynth"]
        for name, chosen in picks.items():
            if chosen != first:
                raise SystemExit(f"{label}: {name} ticks other actions than btsynth")
        rates = {name: rate(run, states, args.seconds) for name, run in runners.items()}
        nodes = tree.counts()["total"]
        ticked = mean_ticked(tree, states)
        ratio = rates["btsynth"] / rates["py_trees"]
        bt_rate = f"{rates['btcpp']:,.0f}" if "btcpp" in rates else "n/a"
        print(f"| {label} | {nodes:,} | {ticked:.1f} | {rates['btsynth']:,.0f} | "
              f"{rates['traced']:,.0f} | "
              f"{rates['py_trees']:,.0f} | {ratio:.1f}× | {bt_rate} |", flush=True)


if __name__ == "__main__":
    main()
