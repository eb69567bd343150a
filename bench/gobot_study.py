"""Benchmark the simulated GoBot study: the whole command, and its parts.

    .venv/bin/python bench/gobot_study.py [--repeat 3]

1. `btsynth study gobot --participants 11 --phase-minutes 5` end to end, as a user runs it
   (a fresh process: imports, the S-BT compiled from domains/gobot.ppddl, 11 children x
   control / M-BT / S-BT x 5 min at 10 Hz = 99,000 ticks, the analysis, Fig. 9 as SVG and
   PNG, the report), with `--no-lidar` and with the LIDAR baseline (132,000 ticks); wall
   clock and the child process's CPU time, best of `--repeat`.
2. In this process: the sessions alone (world + engine + measures), in ticks per second of
   wall clock and of CPU time; then the analysis and the figure.
The machine is shared: the CPU-time figures are the steadier ones.  Prints markdown.
"""

from __future__ import annotations

import argparse
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_runtime.mocks.gobot_config import load_world  # noqa: E402
from bt_runtime.spec import from_xml  # noqa: E402
from bt_study.gobot import run_study  # noqa: E402
from bt_study.gobot_report import figure  # noqa: E402
from bt_study.within import Condition  # noqa: E402


def command(extra: list[str], repeat: int) -> tuple[float, float]:
    """Best wall clock and CPU time of the study command over `repeat` runs."""
    best_wall = best_cpu = float("inf")
    for seed in range(repeat):
        with tempfile.TemporaryDirectory() as out:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            subprocess.run([str(ROOT / ".venv/bin/btsynth"), "study", "gobot", "--participants",
                            "11", "--phase-minutes", "5", "--seed", str(seed), "--out", out,
                            *extra], check=True, capture_output=True)
            wall = time.perf_counter() - start
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        best_wall, best_cpu = min(best_wall, wall), min(best_cpu, cpu)
    return best_wall, best_cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"Python {platform.python_version()}, {platform.machine()}, best of {args.repeat}\n")
    print("| `btsynth study gobot --participants 11 --phase-minutes 5` | ticks | wall clock | "
          "CPU time |")
    print("|---|---:|---:|---:|")
    for label, extra, ticks in (("`--no-lidar` (control, M-BT, S-BT)", ["--no-lidar"], 99_000),
                                ("default (and the LIDAR baseline)", [], 132_000)):
        wall, cpu = command(extra, args.repeat)
        print(f"| {label} | {ticks:,} | {wall:.1f} s | {cpu:.1f} s |", flush=True)

    world = load_world()
    paths = {"M-BT": "domains/gobot_manual.xml", "S-BT": "docs/gobot.xml"}
    conditions = [Condition("control", None, "inactive")] + [
        Condition(name, from_xml((ROOT / path).read_text(), path), path)
        for name, path in paths.items()]
    best = (float("inf"), float("inf"))
    for seed in range(args.repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = run_study(conditions, world, participants=11, seconds=300.0, hz=10.0,
                           seed=seed)
        best = min(best, (time.perf_counter() - start, time.process_time() - start_cpu))
    start, start_cpu = time.perf_counter(), time.process_time()
    figure(result)
    drawn = (time.perf_counter() - start, time.process_time() - start_cpu)
    wall, cpu = best
    print(f"\nIn one process: the sessions (99,000 ticks of world + engine + measures) "
          f"{wall:.1f} s wall clock ({99_000 / wall:,.0f} ticks/s), {cpu:.1f} s CPU "
          f"({99_000 / cpu:,.0f} ticks/s), the analysis of four measures included; Fig. 9 "
          f"(SVG and PNG) "
          f"{drawn[0]:.1f} s wall, {drawn[1]:.1f} s CPU (matplotlib's import included).")


if __name__ == "__main__":
    main()
