"""`btsynth grade`: score a recorded gesture with the NAO imitation grader.

The rule-based PC/TC grader of Zheng et al. 2014 (§II.C, eqs. (1)-(6); how btsynth reads
the paper's formulas: docs/imitation_grader.md) on Kinect skeleton frames: the joints
smoothed by the Holt filter, every sliding window of 1-5 s, the best window's score.  A
recording that is not in metres and seconds, or too short to hold a TC, is refused
(`grader.plausible`); the relations printed are the ones evaluated, with the paper's
formula beside any that btsynth reads otherwise (reach-out's TC1 and TC2).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btsynth.cli.commands import Commands
from btsynth.cli.files import STDOUT, read_text, write_json

GESTURE_CHOICES = ("wave", "raise-one", "raise-two", "reach-out", "auto")


def register(commands: Commands) -> None:
    parser = commands.add_parser(
        "grade", help="score a recorded gesture as the NAO imitation grader does",
        description="Grade FRAMES (JSON lines {\"t\": seconds, \"joints\": {\"shoulder_left\": "
                    "[x, y, z], \"elbow_left\": ..., \"wrist_left\": ..., \"shoulder_right\": "
                    "..., \"elbow_right\": ..., \"wrist_right\": ...}}, Kinect camera space, "
                    "metres) as a gesture with the PC/TC rules of Zheng et al. 2014, or "
                    "recognize which of the four it is (--gesture auto).  Prints the score, "
                    "which PC and TCs held and for how long, each TC as the relation "
                    "evaluated.  Refuses a recording not in metres and seconds, or of fewer "
                    "than 10 frames or under 1 s.")
    parser.add_argument("frames", type=Path, metavar="FRAMES")
    parser.add_argument("--gesture", choices=GESTURE_CHOICES, required=True,
                        help="the gesture to grade, or auto: the one graded correct, if any")
    parser.add_argument("--json", type=Path, metavar="FILE",
                        help="write {\"gesture\", \"score\", \"pc\", \"tc\": [...], "
                             "\"recognized\"} (with auto: the recognized gesture's fields and "
                             "\"scores\" of all four) to FILE, or to stdout with -")
    parser.add_argument("--no-filter", action="store_true",
                        help="the frames are smoothed already: no Holt filter")
    parser.set_defaults(run=grade)


def grade(args: argparse.Namespace) -> int:
    from bt_runtime.mocks.imitation.grader import grade as grade_frames
    from bt_runtime.mocks.imitation.grader import plausible
    from bt_runtime.mocks.imitation.holt import HoltParameters
    from bt_runtime.mocks.imitation.skeleton import read_frames

    frames = read_frames(read_text(args.frames), str(args.frames))
    plausible(frames)
    result = grade_frames(frames, args.gesture, holt=None if args.no_filter else
                          HoltParameters())
    if args.json is not None:
        write_json(args.json, result.as_json())
    if args.json != STDOUT:
        print(f"{args.frames}: {len(frames)} frames, {frames.t[-1] - frames.t[0]:.2f} s")
        print(result.text())
    return 0
