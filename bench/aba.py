"""Time the ABA study: its stages, and the whole command.

    .venv/bin/python bench/aba.py [--repeat 3]

Stages, best of `--repeat`: compiling domains/aba_trial.ppddl (`--discount 1`) with the
tree search at its default budget and without the search (`reorder=False`); simulating
8 and 512 sessions (`bt_runtime.mocks.aba.sessions`); `bt_synth.fit.fit` on the training
tuples of those runs; a refit model solved and compared with the written one
(`Compiler.compile` on the fitted text: the written tree reused).  Then `btsynth study
aba` with its defaults (8 sessions, 100 tuples, the sweep 8-512) in a fresh process,
start-up included.  Prints Markdown for bench/RESULTS.md.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_runtime.mocks.aba import load_world, sessions  # noqa: E402
from bt_study.aba import samples, split  # noqa: E402
from bt_study.models import Compiler  # noqa: E402
from bt_synth import fit  # noqa: E402
from bt_synth.options import Options  # noqa: E402

DOMAIN = ROOT / "domains" / "aba_trial.ppddl"


def best(work: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    times, value = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        value = work()
        times.append(time.perf_counter() - started)
    return min(times), value


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    text = DOMAIN.read_text(encoding="utf-8")
    path = "domains/aba_trial.ppddl"
    world = load_world()
    rows = []

    def compiled(options: Options) -> Compiler:
        c = Compiler(text, path, options)
        c.written()
        return c

    seconds, searched = best(lambda: compiled(Options(discount=1.0)), 1)
    rows.append(("compile, tree search (default budget)", seconds,
                 f"{searched.written().tree.counts()['total']} nodes"))
    seconds, quick = best(lambda: compiled(Options(discount=1.0, reorder=False)), args.repeat)
    rows.append(("compile, no search of the order", seconds,
                 f"{quick.written().tree.counts()['total']} nodes"))
    grounding = searched.written().run.grounding
    for count in (8, 512):
        seconds, records = best(lambda: [r for s in sessions(world, count,
                                                             np.random.default_rng(0))
                                         for r in s], args.repeat)
        rows.append((f"simulate {count} sessions", seconds, f"{len(records)} records"))
        training, _ = split(samples(records), np.random.default_rng(1), None)
        transitions = [s.transition for s in training]
        seconds, result = best(lambda: fit.fit(grounding, transitions, 1.0, {path: text}),
                               args.repeat)
        rows.append((f"fit on {len(training)} tuples", seconds,
                     f"{result.explained} explained"))
        fitted = fit.rewrite(text, path, result)

        def refit() -> bool:
            fresh = Compiler(text, path, Options(discount=1.0))
            fresh.base = searched.base
            return fresh.compile(fitted).reused

        seconds, reused = best(refit, args.repeat)
        rows.append((f"solve the refit model ({count} sessions), compare", seconds,
                     "tree reused" if reused else "tree searched"))
    with tempfile.TemporaryDirectory() as folder:
        started = time.perf_counter()
        subprocess.run([str(ROOT / ".venv" / "bin" / "btsynth"), "study", "aba", "--out",
                        folder], check=True, capture_output=True)
        rows.append(("`btsynth study aba --out DIR` (defaults)",
                     time.perf_counter() - started, "fresh process"))
    print("| Step | Seconds | |\n|---|---:|---|")
    for name, seconds, note in rows:
        print(f"| {name} | {seconds:.3f} | {note} |")


if __name__ == "__main__":
    main()
