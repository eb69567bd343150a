"""The live (incremental) gesture grader agrees with the batch grader exactly: on random
recordings of the kinematic child (gestures and their approximations, Kinect noise,
tracking loss, posture shifts) under random thresholds, every field of every grade."""

from __future__ import annotations

import dataclasses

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
    recognize,
    window_scores,
)
from bt_runtime.mocks.imitation.holt import smooth
from bt_runtime.mocks.imitation.live import LiveGrader
from bt_runtime.mocks.imitation.skeleton import Frames

CONFIG = kid.load_config()
PERIOD = 1.0 / 30.0


def recording(seed: int, performances: int, lossy: bool) -> Frames:
    """Gestures one after another, each a random variant, posture shifted before each."""
    rng = np.random.default_rng(seed)
    config = CONFIG
    if lossy:  # tracking lost often: runs broken by gaps, windows over missing frames
        config = dataclasses.replace(CONFIG, kinect={**CONFIG.kinect, "loss_rate": 0.5,
                                                     "loss_mean": 0.3, "glitch_rate": 0.5})
    body = kid.draw_body(config, float(rng.uniform(3.0, 18.0)), rng)
    home = kid.home_posture(config)
    ts, js, start = [], [], 0.0
    for _ in range(performances):
        gesture = GESTURES[int(rng.integers(4))]
        variants = kid.VARIANTS[gesture]
        p = kid.perform(config, body, gesture, variants[int(rng.integers(len(variants)))], rng)
        posture = kid.shift_posture(config, home, rng)
        stop = start + p.duration + float(rng.uniform(0.3, 1.5))
        f = kid.render(config, body, posture, p, start + float(rng.uniform(0.0, 0.8)), start,
                       stop, rng, float(rng.uniform(0.0, 0.3)))
        ts.append(f.t)
        js.append(f.joints)
        start = stop
    return Frames(np.concatenate(ts), np.concatenate(js))


thresholds = st.builds(
    Thresholds,
    ang1=st.sampled_from([np.pi, 2.8]), ang3=st.sampled_from([np.pi / 2, 1.3]),
    up1=st.sampled_from([0.20, 0.10, 0.0]), up2=st.sampled_from([0.10, 0.05]),
    x_dis=st.sampled_from([0.20, 0.10, 0.05]), hold=st.integers(4, 12),
    hold_short=st.integers(3, 9),
    windows=st.sampled_from([(1.0, 2.0, 3.0, 4.0, 5.0), (0.5, 1.0, 1.5), (0.3, 2.0)]))


def check(frames: Frames, th: Thresholds, rng: np.random.Generator, probes: int) -> None:
    live = LiveGrader(GESTURES, th)
    smoothed = smooth(frames)
    # every window's score, from the batch grader: at every frame from which all window
    # lengths fit, the live score is the best of the windows that end there
    every = {g: window_scores(smoothed, g, th, PERIOD) for g in GESTURES}
    longest = max(max(lengths) for lengths in every.values())
    checks = set(rng.choice(len(frames), size=min(probes, len(frames)), replace=False).tolist())
    for i in range(len(frames)):
        live.push(float(frames.t[i]), frames.joints[i])
        if i + 1 >= longest:
            for g, by_length in every.items():
                assert live.scores()[g] == max(s[i - n + 1] for n, s in by_length.items()), (
                    i, g)
        if i not in checks:
            continue
        prefix = Frames(smoothed.t[:i + 1], smoothed.joints[:i + 1])
        latest = {g: grade_one(prefix, g, th, latest=True, period=PERIOD) for g in GESTURES}
        for g in GESTURES:
            assert live.latest(g) == latest[g], (i, g)
            assert live.scores()[g] == latest[g].score
        assert live.recognized() == recognize(latest).recognized
    best = {g: grade_one(smoothed, g, th, period=PERIOD) for g in GESTURES}
    for g in GESTURES:
        assert live.best(g) == best[g], g
    assert live.best("auto") == recognize(best)


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 3), st.booleans(), thresholds)
def test_live_grades_equal_the_batch_grader(seed: int, performances: int, lossy: bool,
                                            th: Thresholds) -> None:
    check(recording(seed, performances, lossy), th, np.random.default_rng(seed), 3)


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 6), st.booleans(), thresholds)
def test_live_grades_equal_the_batch_grader_on_long_recordings(
        seed: int, performances: int, lossy: bool, th: Thresholds) -> None:
    check(recording(seed, performances, lossy), th, np.random.default_rng(seed), 8)


def test_the_default_grade_is_the_batch_grade_of_the_raw_recording() -> None:
    frames = recording(4, 4, False)  # > 5 s: the ring buffer turns over
    live = LiveGrader()
    live.extend(frames)
    for g in (*GESTURES, "auto"):
        assert live.best(g) == grade(frames, g, period=PERIOD)
        # at 30 fps the median frame period is 1/30 to the last bits: the same grade
        assert live.best(g).as_json() == grade(frames, g).as_json()


def test_few_frames_and_gaps() -> None:
    frames = recording(9, 1, True)
    for n in (1, 2, 3, 11):
        live = LiveGrader()
        live.extend(Frames(frames.t[:n], frames.joints[:n]))
        for g in GESTURES:
            assert live.best(g) == grade(Frames(frames.t[:n], frames.joints[:n]), g,
                                         period=PERIOD)
    empty = LiveGrader()
    assert empty.best("wave") == grade_one(Frames(np.zeros(0), np.zeros((0, 6, 3))), "wave")
    assert empty.scores() == {g: 0.0 for g in GESTURES}
    assert empty.recognized() == "not recognized"


def test_bad_input_is_refused_clearly() -> None:
    live = LiveGrader(["wave"])
    live.push(0.0, np.zeros((6, 3)))
    with pytest.raises(GradeError, match="must increase"):
        live.push(0.0, np.zeros((6, 3)))
    with pytest.raises(GradeError, match="6 joints x 3"):
        live.push(1.0, np.zeros((5, 3)))
    with pytest.raises(GradeError, match="unknown gesture"):
        LiveGrader(["clap"])
    with pytest.raises(GradeError, match="not 'reach-out'"):
        live.best("reach-out")
    with pytest.raises(GradeError, match="all four"):
        live.best("auto")
