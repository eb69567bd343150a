"""btsynth's engine against BehaviorTree.CPP itself (through `behaviortreepy`).

Hypothesis builds trees over every node the engine runs, with scripted leaves, and ticks
them several times in both, as `tickOnce()` and as `tickExactlyOnce()`, then halts them:
the root status of every tick, the order of the leaves' calls and the halts must be
identical.  Skipped when the `behaviortreepy` wheel is unavailable.
"""

from __future__ import annotations

import os
import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_runtime.spec import Node
from btcpp_harness import run_btcpp, run_engine

bt = pytest.importorskip("behaviortreepy")

CONTROLS = ["Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback",
            "SequenceWithMemory", "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse"]
DECORATORS = ["Inverter", "ForceSuccess", "ForceFailure", "Repeat", "RetryUntilSuccessful",
              "KeepRunningUntilFailure", "SubTree"]
BRANCHES = ("IfThenElse", "WhileDoElse")  # 2 or 3 children
EXAMPLES = int(os.environ.get("BTSYNTH_DIFFERENTIAL_EXAMPLES", "1000"))
SEEDS = int(os.environ.get("BTSYNTH_DIFFERENTIAL_SEEDS", "500"))

shapes = st.recursive(
    st.sampled_from(["C", "A", "S"]),
    lambda inner: st.one_of(
        st.tuples(st.sampled_from(CONTROLS), st.lists(inner, min_size=1, max_size=4)),
        st.tuples(st.sampled_from(DECORATORS), inner.map(lambda child: [child]))),
    max_leaves=16)

LEAF_STATUSES = {"C": ["SUCCESS", "FAILURE"], "A": ["SUCCESS", "FAILURE"],
                 "S": ["RUNNING", "SUCCESS", "FAILURE"]}


@st.composite
def scripted_trees(draw: st.DrawFn, forever: bool) -> tuple[Node, dict[str, list[str]]]:
    """A tree, and the script of each leaf by name."""
    scripts: dict[str, list[str]] = {}

    def build(shape: str | tuple[str, list[object]]) -> Node:
        if isinstance(shape, str):
            name = f"{shape}{len(scripts)}"
            scripts[name] = draw(st.lists(st.sampled_from(LEAF_STATUSES[shape]),
                                          min_size=1, max_size=5))
            return Node(shape, "Condition" if shape == "C" else "Action", name)
        tag, kids = shape
        children = tuple(build(k) for k in kids)  # type: ignore[arg-type]
        if tag in BRANCHES:
            children = (children + (build("C"),))[:3]
        n = len(children)
        attributes: tuple[tuple[str, str], ...] = ()
        counts = st.integers(-n - 1, n)  # -n-1 and 0 both mean "none needed"
        if tag == "Parallel":
            attributes = (("success_count", str(draw(counts))),
                          ("failure_count", str(draw(counts))))
        elif tag == "ParallelAll":
            attributes = (("max_failures", str(draw(counts))),)
        elif tag in ("Repeat", "RetryUntilSuccessful"):
            port = "num_cycles" if tag == "Repeat" else "num_attempts"
            attributes = ((port, str(draw(st.integers(-1 if forever else 0, 3)))),)
        kind = "SubTree" if tag == "SubTree" else "Decorator" if tag in DECORATORS \
            else "Control"
        return Node(tag, kind, "", children, attributes)

    return build(draw(shapes)), scripts


def compare(case: tuple[Node, dict[str, list[str]]], ticks: int, exactly_once: bool) -> None:
    root, scripts = case
    ours = run_engine(root, {k: list(v) for k, v in scripts.items()}, ticks, exactly_once)
    theirs = run_btcpp(bt, root, {k: list(v) for k, v in scripts.items()}, ticks,
                       exactly_once)
    assert ours == theirs


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scripted_trees(forever=True), st.integers(1, 8))
def test_tick_exactly_once_as_btcpp(case: tuple[Node, dict[str, list[str]]],
                                    ticks: int) -> None:
    compare(case, ticks, exactly_once=True)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scripted_trees(forever=False), st.integers(1, 8))
def test_tick_once_as_btcpp(case: tuple[Node, dict[str, list[str]]], ticks: int) -> None:
    compare(case, ticks, exactly_once=False)


def random_tree(rng: random.Random, depth: int = 0) -> tuple[Node, dict[str, list[str]]]:
    """A larger tree than hypothesis tends to draw: 10-80 nodes, up to 6 levels."""
    scripts: dict[str, list[str]] = {}

    def build(depth: int) -> Node:
        if depth >= 6 or (depth > 1 and rng.random() < 0.45):
            kind = rng.choice("CAS")
            name = f"{kind}{len(scripts)}"
            scripts[name] = rng.choices(LEAF_STATUSES[kind], k=rng.randint(1, 6))
            return Node(kind, "Condition" if kind == "C" else "Action", name)
        if rng.random() < 0.25:
            tag = rng.choice(DECORATORS)
            attributes: tuple[tuple[str, str], ...] = ()
            if tag == "Repeat":
                attributes = (("num_cycles", str(rng.randint(0, 3))),)
            elif tag == "RetryUntilSuccessful":
                attributes = (("num_attempts", str(rng.randint(0, 3))),)
            kind = "SubTree" if tag == "SubTree" else "Decorator"
            return Node(tag, kind, "", (build(depth + 1),), attributes)
        tag = rng.choice(CONTROLS)
        low = 2 if tag in BRANCHES else 1
        high = 3 if tag in BRANCHES else 4
        children = tuple(build(depth + 1) for _ in range(rng.randint(low, high)))
        n = len(children)
        if tag == "Parallel":
            attributes = tuple((port, str(rng.randint(-n - 1, n)))
                               for port in ("success_count", "failure_count"))
        elif tag == "ParallelAll":
            attributes = (("max_failures", str(rng.randint(-n - 1, n))),)
        else:
            attributes = ()
        return Node(tag, "Control", "", children, attributes)

    return build(depth), scripts


@pytest.mark.parametrize("exactly_once", [True, False])
def test_larger_random_trees_as_btcpp(exactly_once: bool) -> None:
    rng = random.Random(20261214)
    sizes = []
    for _ in range(SEEDS):
        root, scripts = random_tree(rng)
        sizes.append(sum(1 for _ in root.walk()))
        compare((root, scripts), rng.randint(4, 12), exactly_once)
    assert max(sizes) >= 40
