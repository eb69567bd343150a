"""The grader's validation pilot (Zheng et al. 2014, §II.C) over several seeds: accuracy per
seed and the confusion matrix pooled over them.

    .venv/bin/python bench/imitation_pilot.py [--seeds 10]

Each seed is one simulated pilot: 7 adults and 3 children x 4 gestures x 10 recordings,
posture shifted before each (bt_runtime/mocks/imitation/pilot.py), recognized with `auto`.
The paper reports "> 98 %" for its one pilot; one simulated pilot's accuracy moves with the
seed (400 recordings: one recording is 0.25 %), so this reports the spread.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bt_runtime.mocks.imitation import child as kid
from bt_runtime.mocks.imitation.pilot import LABELS, run_pilot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    config = kid.load_config()
    pooled = np.zeros((len(LABELS), len(LABELS)), dtype=np.int64)
    accuracies: list[float] = []
    false_positives: list[float] = []
    started = time.perf_counter()
    for seed in range(args.seeds):
        result = run_pilot(config, np.random.default_rng(seed))
        pooled += np.asarray(result.confusion)
        accuracies.append(result.recognition)
        false_positives.append(result.false_positive)
        missed: dict[str, int] = {}
        for failure in result.failures:
            key = f"{failure['performed']} as {failure['recognized']}"
            missed[key] = missed.get(key, 0) + 1
        print(f"seed {seed}: recognition {100 * result.recognition:.2f} %, false positives "
              f"{100 * result.false_positive:.2f} %  "
              + ", ".join(f"{k} x{v}" for k, v in sorted(missed.items())))
    a, f = np.asarray(accuracies), np.asarray(false_positives)
    print(f"\n{args.seeds} pilots of {result.recordings} gestures and "
          f"{result.negative_recordings} other movements (synthetic): recognition mean "
          f"{100 * a.mean():.2f} %, min {100 * a.min():.2f} %, max {100 * a.max():.2f} %; "
          f"{int((a > 0.98).sum())} of {args.seeds} above 98 %; false positives mean "
          f"{100 * f.mean():.2f} %, min {100 * f.min():.2f} %, max {100 * f.max():.2f} %  "
          f"({time.perf_counter() - started:.0f} s)\n")
    print("| performed \\ recognized | " + " | ".join(LABELS) + " |")
    print("|---" * (len(LABELS) + 1) + "|")
    for label, row in zip(LABELS, pooled):
        print(f"| {label} | " + " | ".join(str(int(c)) for c in row) + " |")


if __name__ == "__main__":
    main()
