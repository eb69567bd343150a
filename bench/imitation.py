"""NAO imitation: grading and mirroring throughput, in frames per second (the Kinect
delivers 30).

    .venv/bin/python bench/imitation.py [--seconds 60] [--repeat 3]

Offline: one recording of a simulated child performing gestures for --seconds, graded as
each gesture and as `auto` (Holt filter included), and mirrored onto NAO.  Frame by frame,
as the robot's perception runs at every new frame: the windows ending there (1-5 s) graded
for all four gestures and recognized with the batch grader (`grade_one(..., latest=True)`,
the Holt filter measured on its own), and the frame mirrored.  Best of --repeat runs.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bt_runtime.mocks.imitation import child as kid
from bt_runtime.mocks.imitation import nao
from bt_runtime.mocks.imitation.grader import GESTURES, grade, grade_one, recognize
from bt_runtime.mocks.imitation.holt import smooth
from bt_runtime.mocks.imitation.skeleton import Frames


def recording(seconds: float, rng: np.random.Generator) -> Frames:
    config = kid.load_config()
    body = kid.draw_body(config, 4.0, rng)
    parts_t, parts_j = [], []
    t = 0.0
    while t < seconds:
        gesture = GESTURES[int(rng.integers(0, 4))]
        p = kid.perform(config, body, gesture, "correct", rng)
        f = kid.render(config, body, kid.home_posture(config), p, t + 0.5, t,
                       t + p.duration + 1.0, rng)
        parts_t.append(f.t)
        parts_j.append(f.joints)
        t += p.duration + 1.0
    return Frames(np.concatenate(parts_t), np.concatenate(parts_j))


def best(fn: object, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()  # type: ignore[operator]
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    frames = recording(args.seconds, np.random.default_rng(0))
    n = len(frames)
    print(f"recording: {n} frames ({frames.t[-1]:.1f} s at 30 fps)")
    for gesture in (*GESTURES, "auto"):
        s = best(lambda g=gesture: grade(frames, g), args.repeat)
        print(f"offline grade {gesture:<10} {n / s:10.0f} frames/s  ({s * 1000:.1f} ms)")
    s = best(lambda: nao.mirror(frames), args.repeat)
    print(f"offline mirror            {n / s:10.0f} frames/s  ({s * 1000:.1f} ms)")
    window = 150
    steps = min(300, n - window)

    # The Holt filter is causal: smoothing the stream once is what it does frame by frame.
    s = best(lambda: smooth(frames), args.repeat)
    print(f"Holt filter               {n / s:10.0f} frames/s  ({s / n * 1000:.3f} ms per frame)")
    smoothed = smooth(frames)

    def streaming() -> None:
        for i in range(window, window + steps):
            live = Frames(smoothed.t[i - window:i], smoothed.joints[i - window:i])
            recognize({g: grade_one(live, g, latest=True) for g in GESTURES})
            nao.mirror(Frames(frames.t[i - 1:i], frames.joints[i - 1:i]))

    s = best(streaming, args.repeat)
    print(f"re-grading auto + mirror  {steps / s:10.0f} frames/s  ({s / steps * 1000:.2f} ms "
          f"per frame over {steps} frames; the Kinect needs 30)")


if __name__ == "__main__":
    main()
