"""The NAO imitation grader (Zheng et al. 2014, §II.C): Table I's variables, each equation's
relations on hand-built trajectories, the partial scores the formulas give, frames files."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_runtime.mocks.imitation import child as kid
from bt_runtime.mocks.imitation.grader import (
    GESTURES,
    GradeError,
    Thresholds,
    grade,
    grade_one,
    plausible,
    scores,
)
from bt_runtime.mocks.imitation.holt import HoltParameters, smooth
from bt_runtime.mocks.imitation.skeleton import Frames, FramesError, arm, read_frames

FPS = 30.0
# A child-sized right arm: shoulder at (0.13, 0, 1.5); segments 0.19 m and 0.15 m.
S_R, S_L = np.array([0.13, 0.0, 1.5]), np.array([-0.13, 0.0, 1.5])
UPPER, FORE = 0.19, 0.15
DOWN = np.array([0.0, -1.0, 0.0])
UP = np.array([0.0, 1.0, 0.0])
FORWARD = np.array([0.0, 0.0, -1.0])
LAP_U, LAP_F = kid.REST

# What the paper's grader gives each variant the kinematic child performs (docs/
# imitation_grader.md, "partial scores"): the test's own data, apart from the generator.
EXPECTED: dict[str, dict[str, float]] = {
    "wave": {"correct": 10.0, "raise-hold": 5.0, "small-wave": 5.0, "two-hands": 10 / 3,
             "low-wave": 10 / 6, "none": 0.0},
    "raise-one": {"correct": 10.0, "two-hands": 6.0, "bent": 4.0, "half": 2.0, "none": 0.0},
    "raise-two": {"correct": 10.0, "one-hand": 5.0, "bent": 5.0, "half": 2.5, "none": 0.0},
    "reach-out": {"correct": 10.0, "one-arm": 5.0, "bent": 10 / 3, "forward": 10 / 3,
                  "none": 0.0},
}


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def frames_of(right: list[tuple[np.ndarray, np.ndarray]],
              left: list[tuple[np.ndarray, np.ndarray]] | None = None) -> Frames:
    """Frames at 30 fps from per-frame (upper arm, forearm) directions of each arm (right
    arm vectors; the left arm is mirrored), the left arm resting when not given."""
    left = left or [(LAP_U, LAP_F)] * len(right)
    joints = np.empty((len(right), 6, 3))
    for i, ((ru, rf), (lu, lf)) in enumerate(zip(right, left)):
        flip = np.array([-1.0, 1.0, 1.0])
        for base, s, u, f in ((3, S_R, ru, rf), (0, S_L, lu * flip, lf * flip)):
            e = s + UPPER * unit(u)
            joints[i, base:base + 3] = (s, e, e + FORE * unit(f))
    return Frames(np.arange(len(right)) / FPS, joints)


def ramp(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray], n: int
         ) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(unit((1 - s) * a[0] + s * b[0]), unit((1 - s) * a[1] + s * b[1]))
            for s in np.linspace(0.0, 1.0, n)]


RAISED = (unit(np.array([0.0, 1.0, -0.05])), unit(np.array([0.0, 1.0, -0.05])))
WAVE_U = unit(np.array([0.35, 0.35, -0.75]))
WAVE_POSE = (WAVE_U, unit(np.array([0.0, 1.0, -0.1])))


def tcs(g: object) -> list[bool]:
    return [tc.held for tc in g.tc]  # type: ignore[attr-defined]


# ---------------------------------------------------------------- Table I


def test_table_one_angles_of_known_poses() -> None:
    poses = [(DOWN, DOWN), (UP, UP), (np.array([1.0, 0, 0]), np.array([1.0, 0, 0])),
             (FORWARD, FORWARD), (FORWARD, UP)]
    f = frames_of(poses, poses)
    a = arm(f.joints, "right")
    assert a.A1 == pytest.approx([0, math.pi, math.pi / 2, math.pi / 2, a.A1[4]], abs=1e-9)
    assert a.A4[2] == pytest.approx(0.0, abs=1e-9)  # right arm out along +X
    assert a.A4[0] == pytest.approx(math.pi / 2)
    assert a.A2[3] == pytest.approx(0.0, abs=1e-9) and a.SW[3, 2] < 0  # pointing forward
    assert a.A5[2] == pytest.approx(0.0, abs=1e-9)  # out to the side: in the XY plane
    assert a.A3[3] == pytest.approx(math.pi / 2)  # forearm along z
    assert a.WES[0] == pytest.approx(math.pi) and a.WES[4] == pytest.approx(math.pi / 2)
    left = arm(f.joints, "left")
    assert left.A4[2] == pytest.approx(0.0, abs=1e-9)  # the left arm out along -X


# ---------------------------------------------------------------- eq. (1), (2): wave


def test_pc_wave_needs_the_wrist_above_the_shoulder_and_in_front() -> None:
    th = Thresholds()
    from bt_runtime.mocks.imitation.grader import _wave_pc
    up_front = frames_of([WAVE_POSE])
    behind = frames_of([(unit(np.array([0.3, 0.4, 0.8])), UP)])
    low = frames_of([(DOWN, FORWARD)])
    assert _wave_pc(arm(up_front.joints, "right"), th).all()
    assert not _wave_pc(arm(behind.joints, "right"), th).any()  # SW.z > 0 (R2)
    assert not _wave_pc(arm(low.joints, "right"), th).any()  # W_y < S_y


def wave_frames(hold: int, sweeps: int, amplitude: float) -> Frames:
    tilt = math.asin(min(0.95, amplitude / (2 * FORE)))
    out = (WAVE_U, unit(np.array([math.sin(tilt), math.cos(tilt), -0.1])))
    inn = (WAVE_U, unit(np.array([-math.sin(tilt), math.cos(tilt), -0.1])))
    seq = ramp((LAP_U, LAP_F), WAVE_POSE, 20) + [WAVE_POSE] * hold
    here = WAVE_POSE
    for k in range(sweeps):
        there = out if k % 2 == 0 else inn
        seq += ramp(here, there, 8)
        here = there
    return frames_of(seq + [here] * 3)


def test_wave_tcs_in_order() -> None:
    correct = grade(wave_frames(12, 4, 0.26), "wave", holt=None)
    assert correct.score == 10.0 and tcs(correct) == [True] * 6
    held = grade(wave_frames(30, 0, 0.0), "wave", holt=None)  # raised and held (§III.B)
    assert tcs(held) == [True, True, True, False, False, False]
    assert held.score == pytest.approx(5.0) and held.feedback == "Wave side by side!"
    one_way = grade(wave_frames(12, 2, 0.26), "wave", holt=None)  # half out, then across
    assert tcs(one_way)[:5] == [True, True, True, True, False]
    assert one_way.score == pytest.approx(4 * 10 / 6)


def test_wave_tc1_needs_ten_frames_and_twenty_centimetres() -> None:
    # W_y > E_y for exactly 9 frames is not enough; 10 is
    for frames_up, expect in ((9, 0.0), (10, 5.0)):
        seq = [(LAP_U, LAP_F)] * 5 + [WAVE_POSE] * frames_up + [(LAP_U, LAP_F)] * 5
        assert grade(frames_of(seq), "wave", holt=None).score == expect
    # the same posture without the rise from below (T_up1 = 20 cm) fails TC1
    g = grade(frames_of([WAVE_POSE] * 40), "wave", holt=None)
    assert not g.tc[0].held and g.score == 0.0
    lower = dataclasses.replace(Thresholds(), up1=-0.01)  # the threshold is live
    assert grade(frames_of([WAVE_POSE] * 40), "wave", lower, holt=None).tc[0].held


def test_wave_tc3_only_one_hand_for_seven_frames() -> None:
    up = ramp((LAP_U, LAP_F), WAVE_POSE, 20) + [WAVE_POSE] * 20
    both = grade(frames_of(up, up), "wave", holt=None)
    assert tcs(both)[:3] == [True, True, False] and both.score == pytest.approx(10 / 3)
    # the other hand comes up 6 frames later: 6 frames of one hand are not 7
    late = [(LAP_U, LAP_F)] * 6 + up[:-6]
    assert not grade(frames_of(up, late), "wave", holt=None).tc[2].held
    later = [(LAP_U, LAP_F)] * 8 + up[:-8]
    assert grade(frames_of(up, later), "wave", holt=None).tc[2].held


def test_wave_d_counts_only_inside_the_pc_region() -> None:
    # a big sideways movement with the hand low (below the shoulder) is no wave (R5)
    side = (unit(np.array([1.0, -1.0, -0.3])), unit(np.array([1.0, -0.5, -0.3])))
    seq = ramp((LAP_U, LAP_F), WAVE_POSE, 20) + [WAVE_POSE] * 15
    seq += ramp(WAVE_POSE, (LAP_U, LAP_F), 15) + ramp((LAP_U, LAP_F), side, 10)
    seq += ramp(side, (LAP_U, LAP_F), 10)
    assert np.ptp(frames_of(seq).joints[:, 5, 0]) > 0.3  # the wrist did move sideways
    g = grade(frames_of(seq), "wave", holt=None)
    assert tcs(g)[:4] == [True, True, True, False]


# ---------------------------------------------------------------- eq. (3), (4): raise


def raise_frames(pose: tuple[np.ndarray, np.ndarray], hold: int) -> list:
    return ramp((LAP_U, LAP_F), pose, 20) + [pose] * hold + ramp(pose, (LAP_U, LAP_F), 15)


def test_raise_one_and_two() -> None:
    one = grade(frames_of(raise_frames(RAISED, 15)), "raise-one", holt=None)
    assert one.score == 10.0 and len(one.tc) == 5 and one.hand == "right"
    two = grade(frames_of(raise_frames(RAISED, 15), raise_frames(RAISED, 15)), "raise-two",
                holt=None)
    assert two.score == 10.0 and len(two.tc) == 4  # R11: no "only one hand" for two
    as_one = grade(frames_of(raise_frames(RAISED, 15), raise_frames(RAISED, 15)),
                   "raise-one", holt=None)
    assert tcs(as_one) == [True, True, True, False, True] and as_one.score == 6.0
    half = grade(frames_of(raise_frames(RAISED, 15)), "raise-two", holt=None)
    assert half.score == 5.0 and half.pc_hands["right"]


def test_raise_tc3_straight_and_vertical_for_ten_frames() -> None:
    bent = (WAVE_U, unit(np.array([0.0, 1.0, -0.1])))
    g = grade(frames_of(raise_frames(bent, 20)), "raise-one", holt=None)
    assert tcs(g)[:3] == [True, True, False] and g.score == 4.0
    short = grade(frames_of(raise_frames(RAISED, 6)), "raise-one", holt=None)
    assert not short.tc[2].held or short.tc[2].seconds is not None


def test_raise_tc5_no_sideways_drift() -> None:
    drift = [(unit(np.array([math.sin(a), math.cos(a), -0.05])),) * 2
             for a in np.linspace(-0.9, 0.9, 40)]
    seq = ramp((LAP_U, LAP_F), drift[0], 20) + drift * 3  # type: ignore[operator]
    g = grade(frames_of(seq), "raise-one", holt=None)
    assert not g.tc[4].held  # the wrist sweeps > 20 cm in x in every window


def test_raise_pc_needs_a_start_from_below() -> None:
    g = grade(frames_of([RAISED] * 60), "raise-one", holt=None)  # always up: no start (R1)
    assert not g.pc_hands["right"] and g.score == 0.0


# ---------------------------------------------------------------- eq. (5), (6): reach out


OUT = (unit(np.array([1.0, 0.02, -0.1])), unit(np.array([1.0, 0.02, -0.1])))
SIDE_DOWN = (unit(np.array([0.3, -1.0, -0.1])), unit(np.array([0.3, -1.0, 0.0])))


def test_reach_out() -> None:
    seq = [(LAP_U, LAP_F)] * 5 + ramp((LAP_U, LAP_F), SIDE_DOWN, 8) + ramp(SIDE_DOWN, OUT, 20)
    seq += [OUT] * 15
    g = grade(frames_of(seq, seq), "reach-out", holt=None)
    assert g.pc and g.score == 10.0 and g.hand == "both"
    one = grade(frames_of(seq), "reach-out", holt=None)
    assert one.score == 5.0
    # arms up instead of out: raised (R7) but not along X (R8)
    up = [(LAP_U, LAP_F)] * 5 + ramp((LAP_U, LAP_F), SIDE_DOWN, 8) + ramp(SIDE_DOWN, RAISED, 20)
    up += [RAISED] * 15
    g_up = grade(frames_of(up, up), "reach-out", holt=None)
    assert tcs(g_up) == [True, False, True] and g_up.score == pytest.approx(10 / 3)


def test_reach_out_shows_the_relations_it_evaluates() -> None:
    """As printed, TC1 and TC2 never hold (no angle exceeds pi): the grade says what it
    evaluates (R7, R8) and keeps the paper's formula beside it."""
    seq = [(LAP_U, LAP_F)] * 5 + ramp((LAP_U, LAP_F), SIDE_DOWN, 8) + ramp(SIDE_DOWN, OUT, 20)
    g = grade(frames_of(seq + [OUT] * 15, seq + [OUT] * 15), "reach-out", holt=None)
    assert [(tc.relation, tc.paper is not None) for tc in g.tc] == [
        ("(A1 > pi/3)_10f & Upward Movement > T_up2", True), ("(A4 < pi/6)_10f", True),
        ("(WES > T_ang3)_10f", False)]
    assert g.tc[0].paper is not None and g.tc[0].paper.startswith("(A1 > T_ang1)_10f")
    assert "in place of the paper's (A4 > T_ang2)_10f" in g.text()
    wave = grade(frames_of(seq), "wave", holt=None)
    assert all(tc.paper is None for tc in wave.tc)


# ---------------------------------------------------------------- what can be graded


def recording() -> Frames:
    seq = [(LAP_U, LAP_F)] * 5 + ramp((LAP_U, LAP_F), SIDE_DOWN, 8) + ramp(SIDE_DOWN, OUT, 20)
    return frames_of(seq + [OUT] * 15, seq + [OUT] * 15)


def test_a_recording_in_metres_and_seconds_is_plausible() -> None:
    plausible(recording())


@pytest.mark.parametrize("scale, unit", [(1000.0, "millimetres"), (100.0, "centimetres"),
                                         (0.001, None)])
def test_joints_not_in_metres_are_refused(scale: float, unit: str | None) -> None:
    f = recording()
    with pytest.raises(GradeError) as error:
        plausible(Frames(f.t, f.joints * scale))
    assert error.value.message.startswith("the left upper arm is ")
    assert "the joints must be in metres" in error.value.message
    assert (f"look like {unit}" in error.value.message) is (unit is not None)


def test_times_not_in_seconds_are_refused() -> None:
    f = recording()
    with pytest.raises(GradeError, match="looks like milliseconds"):
        plausible(Frames(f.t * 1000, f.joints))


@pytest.mark.parametrize("n, text", [(1, "1 frame is too short"),
                                     (9, "9 frames (0.30 s at 30 frames per second)"),
                                     (25, "25 frames (0.83 s")])
def test_a_recording_too_short_to_hold_a_tc_is_refused(n: int, text: str) -> None:
    f = recording()
    with pytest.raises(GradeError) as error:
        plausible(Frames(f.t[:n], f.joints[:n]))
    assert error.value.message.startswith(text)
    plausible(Frames(f.t[:30], f.joints[:30]))  # 1 s at 30 fps


def test_reach_pc_needs_the_arm_low_on_its_own_side() -> None:
    from bt_runtime.mocks.imitation.grader import _reach_pc
    a = arm(frames_of([SIDE_DOWN, (LAP_U, LAP_F), OUT]).joints, "right")
    assert _reach_pc(a, Thresholds()).tolist() == [True, False, False]


# ---------------------------------------------------------------- scoring


def test_scores_formula() -> None:
    pc = np.array([[True, True]])
    held = np.array([[[True, True, False, True], [True, False, False, False]]])
    one, hand = scores(pc, held, False)
    assert one[0] == 5.0 and hand[0] == 0
    two, _ = scores(pc, held, True)
    assert two[0] == pytest.approx((5.0 + 2.5) / 2)
    none, _ = scores(np.array([[False, True]]), held, False)
    assert none[0] == 2.5


@settings(max_examples=200, deadline=None)
@given(st.lists(st.booleans(), min_size=6, max_size=6),
       st.lists(st.booleans(), min_size=6, max_size=6), st.booleans(), st.booleans(),
       st.booleans(), st.integers(0, 11))
def test_a_score_never_drops_when_one_more_tc_holds(left: list[bool], right: list[bool],
                                                    pc_l: bool, pc_r: bool, two: bool,
                                                    flip: int) -> None:
    held = np.array([[left, right]])
    more = held.copy()
    more[0, flip // 6, flip % 6] = True
    pc = np.array([[pc_l, pc_r]])
    assert scores(pc, more, two)[0][0] >= scores(pc, held, two)[0][0]


# ---------------------------------------------------------------- the kinematic child


QUIET = kid.load_config(kid.default_config_text()
                        .replace("noise_sd = 0.008", "noise_sd = 0.0")
                        .replace("loss_rate = 0.01", "loss_rate = 0.0")
                        .replace("loss_rate_per_shift = 0.25", "loss_rate_per_shift = 0.0")
                        .replace("glitch_rate = 0.02", "glitch_rate = 0.0"))


@pytest.mark.parametrize("age", [3.5, 18.0])
@pytest.mark.parametrize("gesture", GESTURES)
def test_partial_performances_get_the_formula_scores(gesture: str, age: float) -> None:
    rng = np.random.default_rng(11)
    body = kid.draw_body(QUIET, age, rng)
    for variant in kid.VARIANTS[gesture]:
        for _ in range(2):
            p = kid.perform(QUIET, body, gesture, variant, rng)
            frames = kid.render(QUIET, body, kid.home_posture(QUIET), p, 0.5, 0.0,
                                p.duration + 1.5, rng)
            g = grade(frames, gesture)
            assert g.score == pytest.approx(EXPECTED[gesture][variant]), (variant, g.text())


def test_auto_recognizes_each_correct_gesture() -> None:
    rng = np.random.default_rng(5)
    body = kid.draw_body(QUIET, 4.0, rng)
    for gesture in GESTURES:
        p = kid.perform(QUIET, body, gesture, "correct", rng)
        frames = kid.render(QUIET, body, kid.home_posture(QUIET), p, 0.5, 0.0,
                            p.duration + 1.0, rng)
        g = grade(frames, "auto")
        assert g.recognized == gesture and g.scores is not None and g.scores[gesture] == 10.0
    rest = kid.render(QUIET, body, kid.home_posture(QUIET), kid.rest_performance(), 0.0, 0.0,
                      3.0, rng)
    assert grade(rest, "auto").recognized == "not recognized"


# ---------------------------------------------------------------- Holt, frames, output


def test_holt_keeps_still_joints_and_follows_a_step() -> None:
    still = frames_of([(DOWN, DOWN)] * 10)
    assert np.allclose(smooth(still).joints, still.joints)
    step = frames_of([(DOWN, DOWN)] * 10 + [(UP, UP)] * 40)
    out = smooth(step, HoltParameters(max_deviation_radius=0.0))
    assert np.abs(out.joints[-1] - step.joints[-1]).max() < 5e-3
    assert np.abs(out.joints[11] - step.joints[11]).max() > 0.01  # it lags right after


def test_read_frames_round_trip_and_located_errors() -> None:
    f = frames_of([(DOWN, DOWN), (UP, UP)])
    back = read_frames(f.to_jsonl(), "f.jsonl")
    assert np.allclose(back.joints, f.joints, atol=1e-4) and np.allclose(back.t, f.t, atol=1e-4)
    good = json.loads(f.to_jsonl().splitlines()[0])
    cases = {
        "not json\n": "f.jsonl:1: error: not JSON",
        json.dumps({"t": 0, "joints": {}}) + "\n": "lacks shoulder_left",
        json.dumps({**good, "t": "a"}) + "\n": "\"t\" must be a finite number",
        f.to_jsonl().splitlines()[0] + "\n" + f.to_jsonl().splitlines()[0] + "\n":
            "f.jsonl:2: error: \"t\" = 0.0 does not increase",
        json.dumps({**good, "joints": {**good["joints"], "wrist_right": [0, 1]}}) + "\n":
            "\"wrist_right\" must be [x, y, z]",
        json.dumps({**good, "joints": {**good["joints"], "knee": [0, 1, 2]}}) + "\n":
            "unknown joint 'knee'",
        "\n": "no frames",
    }
    for text, message in cases.items():
        with pytest.raises(FramesError) as error:
            read_frames(text, "f.jsonl")
        assert message in str(error.value)


def test_json_and_text_output() -> None:
    g = grade(wave_frames(30, 0, 0.0), "wave", holt=None)
    out = g.as_json()
    assert {"gesture", "score", "pc", "tc", "recognized"} <= set(out)
    assert out["recognized"] == "not recognized" and len(out["tc"]) == 6  # type: ignore[arg-type]
    assert "TC4 no" in g.text() and "score 5.00" in g.text()
    auto = grade(wave_frames(12, 4, 0.26), "auto", holt=None).as_json()
    assert auto["recognized"] == "wave" and set(auto["scores"]) == set(GESTURES)  # type: ignore[arg-type]
    with pytest.raises(Exception, match="unknown gesture"):
        grade_one(wave_frames(1, 0, 0.0), "clap")
