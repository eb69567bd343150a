"""The grader's validation pilot (Zheng et al. 2014, §II.C), simulated, with negatives.

"Seven adults and 3 TD children ... Each participant made each of the 4 gestures 10 times.
They were instructed to slightly shift their front facing postures between gesturing ...
the gesture recognition algorithm classified them into one of the four categories or a 'not
recognized' category.  These recognition results were compared with the subjective ratings
of a therapist.  The gesture recognition algorithm was remarkably accurate (> 98%)."

Here the "therapist's rating" is the gesture the simulated participant performed (always
the one asked for, correctly: adults and TD children following an instruction), so the
recognition rate measures the grader under Kinect noise, tracking loss, posture shifts and
person-to-person variation of the movement.  The paper has no negatives; this pilot adds
them (`[pilot] negatives` of each everyday movement of `child.OTHER_MOVEMENTS`), so that
the false-positive rate — a movement that is no gesture recognized as one — is measured
too.  The recordings come from the kinematic child (`child.perform`, `perform_other`),
which knows nothing of the grader's thresholds.  Synthetic: no person was recorded.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bt_runtime.mocks.imitation import child as kid
from bt_runtime.mocks.imitation.grader import GESTURES, NOT_RECOGNIZED, Thresholds, grade

LABELS = (*GESTURES, NOT_RECOGNIZED)


@dataclass(frozen=True, slots=True)
class PilotResult:
    """`confusion[i][j]`: recordings of gesture LABELS[i] recognized as LABELS[j];
    `negatives[i][j]`: recordings of OTHER_MOVEMENTS[i] recognized as LABELS[j]."""

    recognition: float  # gestures recognized as the gesture performed
    false_positive: float  # other movements recognized as any gesture
    confusion: tuple[tuple[int, ...], ...]
    negatives: tuple[tuple[int, ...], ...]
    recordings: int
    negative_recordings: int
    participants: int
    failures: tuple[dict[str, object], ...]

    def as_json(self) -> dict[str, object]:
        return {"recognition": round(self.recognition, 6),
                "false_positive": round(self.false_positive, 6), "labels": list(LABELS),
                "confusion": [list(r) for r in self.confusion],
                "movements": list(kid.OTHER_MOVEMENTS),
                "negatives": [list(r) for r in self.negatives],
                "recordings": self.recordings, "negative_recordings": self.negative_recordings,
                "participants": self.participants, "failures": list(self.failures)}


def run_pilot(config: kid.Config, rng: np.random.Generator,
              thresholds: Thresholds = Thresholds(),
              progress: Callable[[int, int, str], None] | None = None) -> PilotResult:
    """Record every participant's 4 gestures x repetitions and the other movements x
    negatives (posture shifted before each recording, in random order within a round) and
    classify them with `auto`; `progress(done, total, label)` hears of each participant."""
    p = config.pilot
    ages = [float(p["adult_age"])] * int(p["adults"])
    lo, hi = p["child_age"]
    ages += [float(rng.uniform(float(lo), float(hi))) for _ in range(int(p["children"]))]
    index = {label: i for i, label in enumerate(LABELS)}
    confusion = np.zeros((len(LABELS), len(LABELS)), dtype=np.int64)
    negatives = np.zeros((len(kid.OTHER_MOVEMENTS), len(LABELS)), dtype=np.int64)
    failures: list[dict[str, object]] = []
    home = kid.home_posture(config)
    rounds = max(int(p["repetitions"]), int(p.get("negatives", 0)))
    for person, age in enumerate(ages):
        body = kid.draw_body(config, age, rng)
        posture = home
        for repetition in range(rounds):
            asked = [(g, True) for g in GESTURES] if repetition < int(p["repetitions"]) else []
            if repetition < int(p.get("negatives", 0)):
                asked += [(m, False) for m in kid.OTHER_MOVEMENTS]
            for i in rng.permutation(len(asked)):
                movement, is_gesture = asked[int(i)]
                shifted = kid.shift_posture(config, home, rng)
                moved, posture = shifted.distance(posture), shifted
                performance = (kid.perform(config, body, movement, "correct", rng) if is_gesture
                               else kid.perform_other(config, body, movement, rng))
                start = float(rng.uniform(0.5, 1.5))
                frames = kid.render(config, body, posture, performance, start, 0.0,
                                    start + performance.duration + 1.0, rng, moved)
                result = grade(frames, "auto", thresholds)
                if is_gesture:
                    confusion[index[movement], index[result.recognized]] += 1
                else:
                    negatives[kid.OTHER_MOVEMENTS.index(movement),
                              index[result.recognized]] += 1
                if result.recognized != (movement if is_gesture else NOT_RECOGNIZED):
                    failures.append({"participant": person, "age": round(age, 2),
                                     "repetition": repetition, "performed": movement,
                                     "recognized": result.recognized,
                                     "scores": {k: round(v, 3) for k, v in
                                                (result.scores or {}).items()},
                                     "frames": len(frames)})
        if progress is not None:
            progress(person + 1, len(ages), f"participant {person + 1}")
    total, others = int(confusion.sum()), int(negatives.sum())
    flagged = others - int(negatives[:, index[NOT_RECOGNIZED]].sum())
    return PilotResult(float(np.trace(confusion)) / total if total else 0.0,
                       flagged / others if others else 0.0,
                       tuple(tuple(int(c) for c in row) for row in confusion),
                       tuple(tuple(int(c) for c in row) for row in negatives), total, others,
                       len(ages), tuple(failures))
