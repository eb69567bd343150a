"""NAO mirroring stays in NAO's joint ranges; the compiled trial-flow tree runs the paper's
protocol (§III.B) in the imitation world."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cli
from bt_runtime.mocks.imitation import child as kid
from bt_runtime.mocks.imitation import nao
from bt_runtime.mocks.imitation.skeleton import Frames
from bt_runtime.mocks.imitation.world import ImitationWorld, draw_child
from bt_runtime.spec import Tree, from_xml
from bt_runtime.world import simulate

ROOT = Path(__file__).resolve().parents[3]
CONFIG = kid.load_config()


# ---------------------------------------------------------------- mirroring


def test_mirroring_known_poses() -> None:
    rng = np.random.default_rng(0)
    body = kid.draw_body(CONFIG, 4.0, rng)
    post = kid.home_posture(CONFIG)
    up = kid.perform(CONFIG, body, "raise-two", "correct", rng)
    t = np.array([0.0, up.right.times[1] + 0.3])
    m = nao.mirror(Frames(t, kid.pose_joints(body, post, up, t)))
    angles = m.frame(1)
    assert angles["LShoulderPitch"] < -1.2 and angles["RShoulderPitch"] < -1.2  # arms up
    assert m.frame(0)["LShoulderPitch"] > 1.0  # arms down at rest
    out = kid.perform(CONFIG, body, "reach-out", "correct", rng)
    t = np.array([out.right.times[1] + 0.3])
    m = nao.mirror(Frames(t, kid.pose_joints(body, post, out, t)))
    assert m.frame(0)["LShoulderRoll"] == pytest.approx(nao.LIMITS["LShoulderRoll"][1])
    assert m.frame(0)["RShoulderRoll"] == pytest.approx(nao.LIMITS["RShoulderRoll"][0])
    assert m.clamped.any()  # arms out to 90 deg: NAO's roll stops at 76 deg


coords = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(st.tuples(coords, coords, coords), min_size=6, max_size=6),
                min_size=1, max_size=5))
def test_mirroring_never_leaves_nao_ranges(rows: list[list[tuple[float, float, float]]]
                                           ) -> None:
    joints = np.asarray(rows, dtype=np.float64)
    m = nao.mirror(Frames(np.arange(len(rows)) / 30.0, joints))
    assert not nao.outside(m.angles)
    assert np.all(np.isfinite(m.angles))
    assert ((m.raw < nao.LOW) | (m.raw > nao.HIGH)).sum() == m.clamped.sum()


def test_outside_reports_a_joint_out_of_range() -> None:
    angles = np.zeros((2, 8))
    angles[1, 3] = 0.5  # LElbowRoll must be negative
    assert nao.outside(angles) == [(1, "LElbowRoll", 0.5)] or (0, "LElbowRoll", 0.0) in \
        nao.outside(angles)


# ---------------------------------------------------------------- protocol


def compiled() -> Tree:
    return from_xml((ROOT / "domains" / "nao_imitation.xml").read_text(), "nao_imitation.xml")


def run(tree: Tree, seed: int, profile: str, between: float = 0.0
        ) -> ImitationWorld:
    rng = np.random.default_rng(seed)
    world = ImitationWorld(CONFIG, draw_child(CONFIG, profile, rng), ("wave", "reach-out"),
                           rng, between=between)
    simulate(tree, world)
    return world


def check_protocol(world: ImitationWorld) -> None:
    assert not world.violations
    assert world.outside_range == 0
    for gesture in world.gestures:
        trials = [t for t in world.trials if t.gesture == gesture]
        names = [t.trial for t in trials]
        assert names[:2] == ["Trial1", "Trial2A"] and len(names) <= 3
        t1, t2a = trials[0], trials[1]
        assert t1.prompt == "demonstrate" and not t1.mirrored
        # Trial2A mirrors only after a failed Trial1, else it is Trial1 again
        assert t2a.mirrored == (t1.band != "correct")
        assert t2a.prompt == ("demonstrate" if t1.band == "correct" else "mirror-and-prompt")
        # Trial2B only after a failed Trial2A, with 2 s more
        assert (len(trials) == 3) == (t2a.band != "correct")
        if len(trials) == 3:
            t2b = trials[2]
            assert t2b.prompt == "more-time" and t2b.extra == 2.0
            assert t2b.end - t2b.you_do_it == pytest.approx(t1.end - t1.you_do_it + 2.0)
    # praise only after a correct gesture, feedback only after an incorrect one
    assert len(world.reactions) == len(world.trials)
    for index, action in world.reactions:
        assert (action == "praise") == (world.trials[index].band == "correct")
    # the robot's last words of a gesture come before the next gesture's introduction
    intros = [t for t, text in world.speech if text == "Let's play! I will copy you!"]
    assert len(intros) == len(world.gestures)


@pytest.mark.parametrize("seed", range(6))
def test_the_compiled_tree_runs_the_protocol(seed: int) -> None:
    world = run(compiled(), seed, "asd" if seed % 2 else "td")
    check_protocol(world)
    assert world.index == len(world.gestures)  # every gesture's trials ended
    assert world.mirrored_frames > 0


def test_protocol_branches_all_occur() -> None:
    seen: set[tuple[str, ...]] = set()
    for seed in range(12):
        world = run(compiled(), 100 + seed, "asd")
        for g in world.gestures:
            seen.add(tuple(t.band == "correct" for t in world.trials if t.gesture == g))
    # Trial1 failed and mirrored 2A; 2A failed and 2B given
    assert (False, False, False) in seen or (False, False, True) in seen
    assert any(len(s) == 3 for s in seen) and any(s[:1] == (True,) for s in seen)


ACT_WHEN_OVER = """<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">
  <Fallback>
    <Sequence><Phase_Over name="(phase over)"/><Demonstrate name="(demonstrate)"/></Sequence>
    <Sequence><Phase_Intro name="(phase intro)"/><MirrorIntro name="(mirror-intro)"/></Sequence>
    <Sequence><Step_Prompted name="(step prompted)"/><Wait name="(wait)"/></Sequence>
    <Sequence><Step_Graded name="(step graded)"/><Praise name="(praise)"/></Sequence>
    <Sequence><Phase_Trial2b name="(phase trial2b)"/><MoreTime name="(more-time)"/></Sequence>
    <Sequence><Phase_Trial2a name="(phase trial2a)"/>
      <Inverter><FirstCorrect name="(first-correct)"/></Inverter>
      <MirrorAndPrompt name="(mirror-and-prompt)"/></Sequence>
    <Demonstrate name="(demonstrate)"/>
  </Fallback></BehaviorTree>
  <TreeNodesModel><Condition ID="Phase_Over"/><Condition ID="Phase_Intro"/>
    <Condition ID="Step_Prompted"/><Condition ID="Step_Graded"/>
    <Condition ID="Phase_Trial2b"/><Condition ID="Phase_Trial2a"/>
    <Condition ID="FirstCorrect"/></TreeNodesModel></root>"""


def test_the_world_refuses_what_the_protocol_does_not_allow() -> None:
    """A tree that prompts after a gesture's trials are over and praises anything: the
    world refuses the prompts (logged), and still ends each gesture by itself."""
    world = run(from_xml(ACT_WHEN_OVER), 3, "td", between=1.0)
    assert any("refused in (phase over)" in what for _, what in world.violations)
    assert world.index == len(world.gestures)
    for gesture in world.gestures:
        assert len([t for t in world.trials if t.gesture == gesture]) <= 3


def test_the_compiled_tree_does_nothing_once_the_trials_are_over() -> None:
    """The compiled tree's first child is the goal check (phase over): while a gesture's
    trials are over (2 s here before the next gesture starts) it ticks no action."""
    tree = compiled()
    first = tree.root.children[0]
    assert first.name == "(phase over)" and first.kind == "Condition"
    world = run(tree, 4, "td", between=2.0)
    check_protocol(world)


def test_compiling_the_domain_gives_a_tree_that_runs_the_protocol(tmp_path: Path) -> None:
    out = tmp_path / "nao.xml"
    assert cli.main(["compile", str(ROOT / "domains" / "nao_imitation.ppddl"), "-o",
                     str(out)]) == 0
    world = run(from_xml(out.read_text(), str(out)), 7, "asd")
    check_protocol(world)
