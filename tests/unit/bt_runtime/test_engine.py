"""The engine's semantics, case by case: what BT.CPP 4.8 does, written out by hand.

(The differential test checks the same against BT.CPP itself; these say what is expected
in words, and run without the bindings.)
"""

from __future__ import annotations

import pytest
from btcpp_harness import run_engine

from bt_runtime.engine import (
    FAILURE,
    RUNNING,
    SUCCESS,
    Engine,
    LoadError,
    Registry,
    Status,
    TickError,
    describe,
)
from bt_runtime.spec import Node, Tree, from_xml

R, S, F = "RUNNING", "SUCCESS", "FAILURE"


def cond(name: str) -> Node:
    return Node("C", "Condition", name)


def act(name: str) -> Node:
    return Node("A", "Action", name)


def slow(name: str) -> Node:
    return Node("S", "Action", name)


def ctrl(tag: str, *children: Node, **ports: int) -> Node:
    kind = "Decorator" if tag in ("Inverter", "ForceSuccess", "ForceFailure", "Repeat",
                                  "RetryUntilSuccessful", "KeepRunningUntilFailure",
                                  "Timeout", "Delay") \
        else "Control"
    return Node(tag, kind, "", children, tuple((k, str(v)) for k, v in ports.items()))


def calls(root: Node, scripts: dict[str, list[str]], ticks: int,
          exactly_once: bool = True) -> list[tuple[str, list[str]]]:
    """Per tick: the root status and the calls, as "name.call" strings."""
    outcome = run_engine(root, scripts, ticks, exactly_once)
    rows = [(status, [f"{n}.{c}" for n, c in log]) for status, log in outcome.ticks]
    return rows + [("halt", [f"{n}.{c}" for n, c in outcome.halt])]


def test_sequence_resumes_the_running_child_without_re_ticking_the_ones_before() -> None:
    tree = ctrl("Sequence", cond("c"), slow("a"))
    assert calls(tree, {"c": [S, F], "a": [R, R, S]}, 3) == [
        (R, ["c.tick", "a.start"]), (R, ["a.running"]), (S, ["a.running"]), ("halt", [])]


def test_reactive_sequence_re_checks_and_halts_the_running_action() -> None:
    tree = ctrl("ReactiveSequence", cond("c"), slow("a"))
    assert calls(tree, {"c": [S, F], "a": [R]}, 2) == [
        (R, ["c.tick", "a.start"]), (F, ["c.tick", "a.halted"]), ("halt", [])]


def test_reactive_fallback_preempts_a_lower_priority_action() -> None:
    tree = ctrl("ReactiveFallback", slow("high"), slow("low"))
    assert calls(tree, {"high": [F, R], "low": [R]}, 2) == [
        (R, ["high.start", "low.start"]), (R, ["high.start", "low.halted"]),
        ("halt", ["high.halted"])]


def test_fallback_without_reactivity_keeps_the_lower_priority_action() -> None:
    tree = ctrl("Fallback", slow("high"), slow("low"))
    assert calls(tree, {"high": [F, R], "low": [R]}, 2) == [
        (R, ["high.start", "low.start"]), (R, ["low.running"]), ("halt", ["low.halted"])]


def test_sequence_with_memory_retries_the_failed_child_not_the_first() -> None:
    tree = ctrl("SequenceWithMemory", act("a"), act("b"))
    # BT.CPP yields after each child that finished at once, asking to be ticked again.
    assert calls(tree, {"a": [S], "b": [F, S]}, 4) == [
        (R, ["a.tick"]), (F, ["b.tick"]), (S, ["b.tick"]), (R, ["a.tick"]), ("halt", [])]


def test_sequence_with_memory_keeps_its_place_even_across_a_halt() -> None:
    # BT.CPP 4.8: halting the tree does not send SequenceWithMemory back to its first child.
    tree = ctrl("SequenceWithMemory", act("a"), slow("b"))
    outcome = run_engine(tree, {"a": [S], "b": [R]}, 2, True)
    assert outcome.halt == (("b", "halted"),)
    assert outcome.after[0] == (R, (("b", "start"),))


def test_sequence_with_memory_finishes_in_one_tick_once_woken() -> None:
    tree = ctrl("SequenceWithMemory", act("a"), act("b"))
    assert calls(tree, {"a": [S], "b": [S]}, 1, exactly_once=False) == [
        (S, ["a.tick", "b.tick"]), ("halt", [])]


def test_parallel_counts_from_the_end_and_halts_the_rest() -> None:
    # success_count=-1: all must succeed; one failure (failure_count=1) ends it.
    tree = ctrl("Parallel", slow("a"), slow("b"), success_count=-1, failure_count=1)
    assert calls(tree, {"a": [R, F], "b": [R]}, 2) == [
        (R, ["a.start", "b.start"]), (F, ["a.running", "b.halted"]), ("halt", [])]


def test_parallel_does_not_re_tick_finished_children() -> None:
    tree = ctrl("Parallel", act("a"), slow("b"), success_count=2, failure_count=2)
    assert calls(tree, {"a": [S], "b": [R, R, S]}, 3) == [
        (R, ["a.tick", "b.start"]), (R, ["b.running"]), (S, ["b.running"]), ("halt", [])]


def test_parallel_fails_when_success_is_out_of_reach() -> None:
    tree = ctrl("Parallel", act("a"), act("b"), act("c"), success_count=3, failure_count=3)
    assert calls(tree, {"a": [F], "b": [S], "c": [S]}, 1)[0] == (F, ["a.tick"])


def test_decorators() -> None:
    assert calls(ctrl("Inverter", cond("c")), {"c": [S]}, 1)[0] == (F, ["c.tick"])
    assert calls(ctrl("ForceSuccess", act("a")), {"a": [F]}, 1)[0] == (S, ["a.tick"])
    assert calls(ctrl("ForceFailure", slow("a")), {"a": [R, S]}, 2)[:2] == [
        (R, ["a.start"]), (F, ["a.running"])]


def test_repeat_runs_one_cycle_per_tick_unless_woken() -> None:
    tree = ctrl("Repeat", act("a"), num_cycles=3)
    assert [s for s, _ in calls(tree, {"a": [S]}, 3)] == [R, R, S, "halt"]
    assert calls(tree, {"a": [S]}, 1, exactly_once=False)[0] == (S, ["a.tick"] * 3)
    assert calls(tree, {"a": [S, F]}, 2)[1] == (F, ["a.tick"])


def test_retry_until_successful() -> None:
    tree = ctrl("RetryUntilSuccessful", act("a"), num_attempts=2)
    assert calls(tree, {"a": [F]}, 1, exactly_once=False)[0] == (F, ["a.tick"] * 2)
    assert calls(tree, {"a": [F, S]}, 1, exactly_once=False)[0] == (S, ["a.tick"] * 2)


def test_if_then_else_does_not_re_check_while_its_branch_runs() -> None:
    tree = ctrl("IfThenElse", cond("c"), slow("then"), slow("else"))
    assert calls(tree, {"c": [S, F], "then": [R, R, S], "else": [S]}, 4) == [
        (R, ["c.tick", "then.start"]), (R, ["then.running"]), (S, ["then.running"]),
        (S, ["c.tick", "else.start"]), ("halt", [])]
    assert calls(ctrl("IfThenElse", cond("c"), act("a")), {"c": [F], "a": [S]}, 1)[0] == \
        (F, ["c.tick"])


def test_while_do_else_re_checks_every_tick_and_halts_the_other_branch() -> None:
    tree = ctrl("WhileDoElse", cond("c"), slow("do"), slow("else"))
    assert calls(tree, {"c": [S, F], "do": [R], "else": [R]}, 2) == [
        (R, ["c.tick", "do.start"]), (R, ["c.tick", "do.halted", "else.start"]),
        ("halt", ["else.halted"])]


def test_keep_running_until_failure() -> None:
    tree = ctrl("KeepRunningUntilFailure", act("a"))
    assert calls(tree, {"a": [S, S, F]}, 3) == [
        (R, ["a.tick"]), (R, ["a.tick"]), (F, ["a.tick"]), ("halt", [])]


def test_parallel_all_waits_for_every_child() -> None:
    tree = ctrl("ParallelAll", act("a"), slow("b"), max_failures=1)
    assert calls(tree, {"a": [F], "b": [R, S]}, 2) == [
        (R, ["a.tick", "b.start"]), (F, ["b.running"]), ("halt", [])]


def test_a_timeout_halts_its_child_at_the_tick_its_time_is_up_and_fails() -> None:
    # 3.5 s at 10 Hz: the timer fires as tick 35 begins, halts the press, wakes the tree.
    tree = ctrl("Timeout", slow("press"), msec=3500)
    rows = calls(tree, {"press": [R]}, 37, exactly_once=True)
    assert rows[0] == (R, ["press.start"])
    assert rows[1:35] == [(R, ["press.running"])] * 34
    assert rows[35] == (F, ["press.halted"])
    assert rows[36] == (R, ["press.start"])  # started afresh, with a timer of its own


def test_a_timeout_passes_a_finished_child_through_and_cancels_its_timer() -> None:
    tree = ctrl("Sequence", ctrl("Timeout", slow("a"), msec=300), slow("b"))
    rows = calls(tree, {"a": [R, S], "b": [R]}, 6)
    assert rows[:3] == [(R, ["a.start"]), (R, ["a.running", "b.start"]), (R, ["b.running"])]
    assert all(log == ["b.running"] for _, log in rows[3:6])  # no halt of `a` at 0.3 s


def test_a_timeout_of_zero_never_expires() -> None:
    rows = calls(ctrl("Timeout", slow("a"), msec=0), {"a": [R]}, 50)
    assert all(status == R for status, _ in rows[:50])


def test_the_wake_up_of_an_expired_timeout_ticks_the_tree_again_at_once() -> None:
    # tickOnce(): the timer's wake-up makes BT.CPP tick the root again in the same tick.
    tree = ctrl("Fallback", ctrl("Timeout", slow("a"), msec=200), slow("b"))
    rows = calls(tree, {"a": [R], "b": [R]}, 3, exactly_once=False)
    assert rows[2] == (R, ["a.halted", "b.start", "b.running"])
    rows = calls(tree, {"a": [R], "b": [R]}, 3, exactly_once=True)
    assert rows[2] == (R, ["a.halted", "b.start"])


def test_a_delay_ticks_its_child_only_once_its_time_is_up() -> None:
    tree = ctrl("Delay", act("a"), delay_msec=300)
    rows = calls(tree, {"a": [S]}, 5)
    assert rows[:5] == [(R, []), (R, []), (R, []), (S, ["a.tick"]), (R, [])]


def test_halting_a_delay_cancels_its_timer() -> None:
    tree = ctrl("ReactiveSequence", cond("go"), ctrl("Delay", act("a"), delay_msec=200))
    rows = calls(tree, {"go": [S, F, S, S, S], "a": [S]}, 5)
    # Halted at tick 1, restarted at tick 2: its 0.2 s count from then, not from tick 0.
    assert rows[:5] == [(R, ["go.tick"]), (F, ["go.tick"]), (R, ["go.tick"]),
                        (R, ["go.tick"]), (S, ["go.tick", "a.tick"])]


def test_sleep_succeeds_after_its_time_and_at_once_for_zero() -> None:
    def sleep(msec: int) -> Node:
        return Node("Sleep", "Action", "", (), (("msec", str(msec)),))

    assert [s for s, _ in calls(ctrl("Sequence", sleep(200), act("a")), {"a": [S]}, 3)][:3] \
        == [R, R, S]
    assert calls(ctrl("Sequence", sleep(0), act("a")), {"a": [S]}, 1)[0] == (S, ["a.tick"])


def test_timer_ports_are_checked_as_btcpp_checks_them() -> None:
    """A literal that is not an `unsigned int`, or a port the node lacks, is refused at
    load; a missing or unwritten duration when the node first needs it (BT.CPP's
    messages)."""
    registry = Registry().action("A", lambda leaf: SUCCESS)
    for node, message in [
            (ctrl("Delay", act("a"), msec=3), r"a port with name \[msec\] is found in the XML"),
            (ctrl("Timeout", act("a"), msec=-1),
             'The port with name "msec" and value "-1" can not be converted to unsigned int')]:
        with pytest.raises(LoadError, match=message):
            Engine(Tree((("T", node),), "T"), registry)
    for node, message in [
            (ctrl("Timeout", act("a")), r"Missing parameter \[msec\] in TimeoutNode"),
            (Node("Sleep", "Action", "", (), (("msec", "{t}"),)),
             r"Missing parameter \[msec\] in SleepNode")]:
        with pytest.raises(TickError, match=message):
            Engine(Tree((("T", node),), "T"), registry).tick()


def test_halting_reaches_running_descendants_in_tick_order() -> None:
    tree = ctrl("Parallel", ctrl("Sequence", slow("a")), ctrl("Inverter", slow("b")),
                success_count=2, failure_count=2)
    assert calls(tree, {"a": [R], "b": [R]}, 1)[-1] == ("halt", ["a.halted", "b.halted"])


def test_the_trace_lists_every_ticked_node_in_tick_order() -> None:
    tree = Tree((("T", ctrl("Fallback", ctrl("Sequence", cond("c"), act("a")), act("b"))),),
                "T", (("A", "Action"), ("C", "Condition")))
    registry = Registry().condition("C", lambda leaf: False).action("A", lambda leaf: SUCCESS)
    engine = Engine(tree, registry)
    record = engine.record(engine.tick())
    assert record.status is SUCCESS and record.tick == 0 and record.time == 0.0
    assert describe(record, engine.nodes) == [
        "Fallback: SUCCESS", "  Sequence: FAILURE", "    c: FAILURE", "  b: SUCCESS"]
    assert [leaf.name for leaf in engine.ticked_actions()] == ["b"]
    engine.tick()
    assert engine.now == pytest.approx(0.2)


def test_leaves_see_the_simulated_clock() -> None:
    tree = Tree((("T", Node("Clock", "Condition", "c")),), "T", (("Clock", "Condition"),))
    seen: list[float] = []
    engine = Engine(tree, Registry().condition("Clock", lambda leaf: seen.append(leaf.now)
                                               is None), hz=4)
    engine.run(3)
    assert seen == [0.0, 0.25, 0.5]


def test_subtrees_are_expanded() -> None:
    tree = from_xml("""<root BTCPP_format="4">
      <BehaviorTree ID="Main"><Sequence><SubTree ID="Sub"/><AlwaysSuccess/></Sequence>
      </BehaviorTree>
      <BehaviorTree ID="Sub"><Inverter><AlwaysFailure/></Inverter></BehaviorTree></root>""")
    assert tree.main == "Main"
    assert Engine(tree, Registry()).tick() is SUCCESS


def test_an_unregistered_leaf_is_a_load_error_with_its_id_and_line() -> None:
    tree = from_xml("""<root BTCPP_format="4">
      <BehaviorTree ID="Main">
        <Sequence>
          <IsChildNear name="near"/>
        </Sequence>
      </BehaviorTree></root>""", "t.xml")
    with pytest.raises(LoadError) as error:
        Engine(tree, Registry(), path="t.xml")
    assert str(error.value) == ("t.xml:4: error: leaf 'IsChildNear' ('near') is not "
                                "registered: bind it to a callable")


def test_unknown_nodes_and_bad_ports_are_load_errors_and_thresholds_tick_errors() -> None:
    registry = Registry().action("A", lambda leaf: SUCCESS)
    with pytest.raises(LoadError, match="Switch7 is not a registered node"):
        Engine(Tree((("T", ctrl("Switch7", act("a"))),), "T"), registry)
    with pytest.raises(LoadError, match="The node 'Inverter' must have exactly 1 child"):
        Engine(Tree((("T", ctrl("Inverter", act("a"), act("b"))),), "T"), registry)
    with pytest.raises(LoadError, match="is a Condition, but it is bound to an action"):
        Engine(Tree((("T", cond("c")),), "T"), Registry().action("C", lambda leaf: SUCCESS))
    for node, message in [
            (ctrl("IfThenElse", act("a")), "IfThenElseNode must have either 2 or 3 children"),
            (ctrl("Parallel", act("a"), success_count=2), "Can never succeed"),
            (Node("Repeat", "Decorator", "", (act("a"),), (("num_cycles", "{n}"),)),
             r"Missing parameter \[num_cycles\] in RepeatNode")]:
        with pytest.raises(TickError, match=message):  # BT.CPP finds these when ticking
            Engine(Tree((("T", node),), "T"), registry).tick()


def test_a_synchronous_action_must_not_return_running() -> None:
    engine = Engine(Tree((("T", act("a")),), "T"), Registry().action("A", lambda leaf: RUNNING))
    with pytest.raises(TickError, match="returns SUCCESS or FAILURE, not RUNNING"):
        engine.tick()


def test_a_condition_returning_nothing_is_an_error() -> None:
    registry = Registry().condition("C", lambda leaf: None)  # type: ignore[arg-type,return-value]
    engine = Engine(Tree((("T", cond("c")),), "T"), registry)
    with pytest.raises(TickError, match="not None"):
        engine.tick()


def test_status_names_are_btcpp_s() -> None:
    assert [str(s) for s in Status] == ["IDLE", "RUNNING", "SUCCESS", "FAILURE", "SKIPPED"]
    assert FAILURE is Status("FAILURE")


GROOT2 = """<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="Approach">
    <ReactiveFallback>
      <IsNear/>
      <MoveTo goal="{target}" _uid="7"/>
    </ReactiveFallback>
  </BehaviorTree>
  <BehaviorTree ID="MainTree" _description="saved by Groot2">
    <Sequence>
      <CheckBattery name="battery_ok"/>
      <SubTree ID="Approach" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>
  <!-- Description of Node Models (used by Groot) -->
  <TreeNodesModel>
    <Condition ID="CheckBattery" editable="true"/>
    <Condition ID="IsNear"/>
    <Action ID="MoveTo"><input_port name="goal"/></Action>
  </TreeNodesModel>
</root>
"""


def test_a_groot2_saved_file_runs() -> None:
    tree = from_xml(GROOT2, "groot.xml")
    assert tree.main == "MainTree"  # inferred: the tree no SubTree refers to
    near = [False, False, True]
    log: list[str] = []
    registry = (Registry()
                .condition("CheckBattery", lambda leaf: True)
                .condition("IsNear", lambda leaf: near[engine.ticks])
                .stateful_action("MoveTo", lambda leaf: log.append(leaf.ports["goal"]) or RUNNING,
                                 lambda leaf: RUNNING, lambda leaf: log.append("halted")))
    engine = Engine(tree, registry, path="groot.xml")
    assert [r.status for r in engine.run(3)] == [RUNNING, RUNNING, SUCCESS]
    assert log == ["{target}", "halted"]  # reactive: MoveTo halted once the robot is near
    del registry.bindings["IsNear"]
    with pytest.raises(LoadError, match=r"groot.xml:5: error: leaf 'IsNear' is not registered"):
        Engine(tree, registry, path="groot.xml")
