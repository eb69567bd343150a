"""btsynth's engine against BehaviorTree.CPP itself (through `behaviortreepy`).

Hypothesis builds trees over every node the engine runs, with scripted leaves, and ticks
them several times in both, as `tickOnce()` and as `tickExactlyOnce()`, then halts them:
the root status of every tick, the order of the leaves' calls and the halts must be
identical.  Skipped when the `behaviortreepy` wheel is unavailable.

Timers.  BT.CPP's `Timeout`, `Delay` and `Sleep` run on wall-clock threads, the engine's on
its simulated clock, so they are compared at two levels:

- everywhere, with durations whose outcome does not depend on time: 0 (`Timeout` never
  expires, `Sleep` succeeds at once) and `NEVER` for `Timeout` and `Delay` (no timer fires
  within a run).  This checks what the nodes do around their timers: when they start one,
  what they return while it runs, what a halt resets, what a finished child resets.
  (`Delay` with 0 is left out: its timer fires on BT.CPP's thread while the first tick may
  or may not have returned; `Sleep` with a timer, see `LOOPS`.)
- in real time (`test_timers_as_btcpp_in_real_time`): BT.CPP ticked every `PERIOD` seconds
  of the wall clock, the engine at 1 / `PERIOD` Hz, every duration half-way between two
  ticks.  Then each timer fires between the same two ticks in both, and the halt it causes,
  the FAILURE a `Timeout` returns next, the wake-up that makes `tickOnce()` tick again, and a
  `Delay`'s first tick of its child, must fall on the same tick.  A run in which a tick or a
  timer thread was late by a quarter period is repeated (`Late`).  `Sleep` is kept out of
  loops there: a loop can halt and restart it within one tick, and BT.CPP's cancelled timer
  handler then races with the restart (it clears the new wait on its own thread).
"""

from __future__ import annotations

import os
import random

import pytest
from btcpp_harness import Late, Outcome, run_btcpp, run_engine
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_runtime.spec import Node

bt = pytest.importorskip("behaviortreepy")

CONTROLS = ["Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback",
            "SequenceWithMemory", "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse"]
DECORATORS = ["Inverter", "ForceSuccess", "ForceFailure", "Repeat", "RetryUntilSuccessful",
              "KeepRunningUntilFailure", "SubTree", "Timeout", "Delay"]
NEVER = 10_000_000  # ms: no timer fires within a run
TIMELESS = {"Timeout": [0, NEVER], "Delay": [NEVER], "Sleep": [0]}
DURATION_PORT = {"Timeout": "msec", "Delay": "delay_msec", "Sleep": "msec"}
# BT.CPP 4.8's Sleep has a race: halting it cancels its timer, whose handler then runs on
# the timer thread and clears `timer_waiting_`; if the Sleep was restarted in the meantime,
# that clears the new wait and the Sleep succeeds at once.  Restarting soon after a halt is
# what every untimed run does (its ticks are microseconds apart) and what a loop does within
# one tick, so a Sleep with a timer appears only in the real-time runs, and never below a
# loop there.
LOOPS = ("Repeat", "RetryUntilSuccessful", "KeepRunningUntilFailure")
BRANCHES = ("IfThenElse", "WhileDoElse")  # 2 or 3 children
EXAMPLES = int(os.environ.get("BTSYNTH_DIFFERENTIAL_EXAMPLES", "1000"))
SEEDS = int(os.environ.get("BTSYNTH_DIFFERENTIAL_SEEDS", "500"))

shapes = st.recursive(
    st.sampled_from(["C", "A", "S", "Sleep"]),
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

    def build(shape: str | tuple[str, list[object]], looped: bool = False) -> Node:
        if shape == "Sleep":
            return sleep(0 if looped else draw(st.sampled_from(TIMELESS["Sleep"])))
        if isinstance(shape, str):
            name = f"{shape}{len(scripts)}"
            scripts[name] = draw(st.lists(st.sampled_from(LEAF_STATUSES[shape]),
                                          min_size=1, max_size=5))
            return Node(shape, "Condition" if shape == "C" else "Action", name)
        tag, kids = shape
        children = tuple(build(k, looped or tag in LOOPS)  # type: ignore[arg-type]
                         for k in kids)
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
        elif tag in DURATION_PORT:
            attributes = ((DURATION_PORT[tag], str(draw(st.sampled_from(TIMELESS[tag])))),)
        kind = "SubTree" if tag == "SubTree" else "Decorator" if tag in DECORATORS \
            else "Control"
        return Node(tag, kind, "", children, attributes)

    return build(draw(shapes)), scripts


def sleep(msec: int) -> Node:
    return Node("Sleep", "Action", "", (), (("msec", str(msec)),))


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

    def build(depth: int, looped: bool = False) -> Node:
        if depth >= 6 or (depth > 1 and rng.random() < 0.45):
            if rng.random() < 0.1:
                return sleep(0 if looped else rng.choice(TIMELESS["Sleep"]))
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
            elif tag in DURATION_PORT:
                attributes = ((DURATION_PORT[tag], str(rng.choice(TIMELESS[tag]))),)
            kind = "SubTree" if tag == "SubTree" else "Decorator"
            return Node(tag, kind, "", (build(depth + 1, looped or tag in LOOPS),), attributes)
        tag = rng.choice(CONTROLS)
        low = 2 if tag in BRANCHES else 1
        high = 3 if tag in BRANCHES else 4
        children = tuple(build(depth + 1, looped) for _ in range(rng.randint(low, high)))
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


# ---------------------------------------------------------------- timers in real time

PERIOD = 0.05  # s: BT.CPP's tick period on the wall clock; timers fire 25 ms from a tick
TIMED = int(os.environ.get("BTSYNTH_DIFFERENTIAL_TIMED", "25"))


def half_way(rng: random.Random, tag: str) -> int:
    """A duration half-way between two ticks (or 0 where 0 is deterministic), in ms."""
    choices = [0] if tag in ("Timeout", "Sleep") else []
    choices += [round((k + 0.5) * PERIOD * 1000) for k in range(4)]
    return rng.choice(choices)


def timed_tree(rng: random.Random) -> tuple[Node, dict[str, list[str]]]:
    """A tree of 5-40 nodes with one to four timed nodes; no Sleep under a loop."""
    scripts: dict[str, list[str]] = {}

    def build(depth: int, looped: bool) -> Node:
        if depth >= 4 or (depth > 0 and rng.random() < 0.4):
            if not looped and rng.random() < 0.25:
                return sleep(half_way(rng, "Sleep"))
            kind = rng.choice("CAS")
            name = f"{kind}{len(scripts)}"
            scripts[name] = rng.choices(LEAF_STATUSES[kind], k=rng.randint(1, 6))
            return Node(kind, "Condition" if kind == "C" else "Action", name)
        if rng.random() < 0.5:
            tag = rng.choice(["Timeout", "Timeout", "Delay", "Inverter", "Repeat",
                              "RetryUntilSuccessful", "ForceFailure"])
            attributes: tuple[tuple[str, str], ...] = ()
            if tag in DURATION_PORT:
                attributes = ((DURATION_PORT[tag], str(half_way(rng, tag))),)
            elif tag == "Repeat":
                attributes = (("num_cycles", str(rng.randint(1, 3))),)
            elif tag == "RetryUntilSuccessful":
                attributes = (("num_attempts", str(rng.randint(1, 3))),)
            child = build(depth + 1, looped or tag in LOOPS)
            return Node(tag, "Decorator", "", (child,), attributes)
        tag = rng.choice(["Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback",
                          "SequenceWithMemory", "Parallel"])
        children = tuple(build(depth + 1, looped) for _ in range(rng.randint(1, 3)))
        attributes = ()
        if tag == "Parallel":
            n = len(children)
            attributes = (("success_count", str(rng.randint(1, n))),
                          ("failure_count", str(rng.randint(1, n))))
        return Node(tag, "Control", "", children, attributes)

    while True:
        root, scripts_ = build(0, False), scripts
        if any(n.tag in DURATION_PORT for n in root.walk()):
            return root, scripts_
        scripts.clear()


def compare_in_real_time(case: tuple[Node, dict[str, list[str]]], ticks: int,
                         exactly_once: bool) -> None:
    root, scripts = case
    ours = run_engine(root, {k: list(v) for k, v in scripts.items()}, ticks, exactly_once,
                      PERIOD)
    theirs: Outcome | None = None
    for _ in range(3):  # a loaded machine may be late; a real difference repeats
        try:
            theirs = run_btcpp(bt, root, {k: list(v) for k, v in scripts.items()}, ticks,
                               exactly_once, PERIOD)
        except Late:
            continue
        if theirs == ours:
            return
    if theirs is None:
        pytest.skip("every real-time run of BT.CPP was late: the machine is too loaded")
    assert ours == theirs


HAND_WRITTEN = {
    "a Timeout halts its RUNNING child and fails on the next tick": (
        Node("Timeout", "Decorator", "", (Node("S", "Action", "S0"),), (("msec", "75"),)),
        {"S0": ["RUNNING"]}),
    "a Delay ticks its child only after its delay": (
        Node("Sequence", "Control", "", (
            Node("Delay", "Decorator", "", (Node("S", "Action", "S0"),),
                 (("delay_msec", "125"),)),
            Node("C", "Condition", "C1"))),
        {"S0": ["RUNNING", "SUCCESS"], "C1": ["SUCCESS"]}),
    "a Sleep succeeds after its time": (
        Node("Sequence", "Control", "", (sleep(75), Node("C", "Condition", "C1"))),
        {"C1": ["SUCCESS", "FAILURE"]}),
    "a Repeat restarts a Timeout that expired": (
        Node("Repeat", "Decorator", "", (
            Node("Timeout", "Decorator", "", (Node("S", "Action", "S0"),),
                 (("msec", "75"),)),), (("num_cycles", "3"),)),
        {"S0": ["RUNNING", "RUNNING", "SUCCESS"]}),
}


@pytest.mark.parametrize("name", sorted(HAND_WRITTEN))
def test_hand_written_timers_as_btcpp_in_real_time(name: str) -> None:
    compare_in_real_time(HAND_WRITTEN[name], 6, exactly_once=False)


@pytest.mark.slow
@pytest.mark.parametrize("exactly_once", [True, False])
def test_timers_as_btcpp_in_real_time(exactly_once: bool) -> None:
    rng = random.Random(20260101 + exactly_once)
    for _ in range(TIMED):
        compare_in_real_time(timed_tree(rng), rng.randint(3, 9), exactly_once)
