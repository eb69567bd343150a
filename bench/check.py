"""`btsynth check` on generated PPDDL files of growing size: time and memory per MB.

    .venv/bin/python bench/check.py [--sizes 1,5,10,50] [--repeat 1]

Each file is written by `bench/generate_ppddl.py` (seed 1) and checked in a fresh process
with the size limit lifted (`--max-file-size 0`); `/usr/bin/time` gives the wall time, the
CPU time (user + sys) and the peak resident memory of that process alone.  The interpreter
with the parser loaded takes about 25 MB before it reads anything, given in the last
column's brackets.  Prints a markdown table for bench/RESULTS.md.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from generate_ppddl import generate  # noqa: E402


def measure(command: list[str], folder: Path) -> tuple[float, float, float]:
    """(wall s, CPU s, peak RSS MB) of one fresh process."""
    report = folder / "time.txt"
    started = time.perf_counter()
    subprocess.run(["/usr/bin/time", "-f", "%U %S %M", "-o", str(report), *command],
                   cwd=ROOT, capture_output=True, check=True)
    wall = time.perf_counter() - started
    user, system, peak = report.read_text().split()[-3:]
    return wall, float(user) + float(system), int(peak) / 1000


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", default="1,5,10,50")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    btsynth = str(ROOT / ".venv" / "bin" / "btsynth")
    rows = ["| file | wall | CPU | CPU per MB | peak memory | memory / size |",
            "|---|---:|---:|---:|---:|---:|"]
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        _, _, baseline = measure([str(ROOT / ".venv" / "bin" / "python"), "-c",
                                  "import cli, ppddl.parser, ppddl.check, ppddl.resolve; "
                                  "ppddl.parser._tables()"], folder)
        for size in [float(s) for s in args.sizes.split(",")]:
            path = folder / f"generated-{size:g}MB.ppddl"
            path.write_text(generate(int(size * 1_000_000), 1), encoding="utf-8")
            runs = [measure([btsynth, "check", "--max-file-size", "0", str(path)], folder)
                    for _ in range(args.repeat)]
            wall = statistics.median(r[0] for r in runs)
            cpu = statistics.median(r[1] for r in runs)
            peak = statistics.median(r[2] for r in runs)
            rows.append(f"| {size:g} MB | {wall:.1f} s | {cpu:.1f} s | {cpu / size:.2f} s | "
                        f"{peak:,.0f} MB | {peak / size:.1f} ({(peak - baseline) / size:.1f} "
                        "above the interpreter) |")
            print(rows[-1], file=sys.stderr)
            path.unlink()
    print(f"Interpreter with the parser loaded: {baseline:.0f} MB.\n")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
