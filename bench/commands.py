"""Whole `btsynth` commands in fresh processes: the timings issue 24 asks for.

    .venv/bin/python bench/commands.py [--repeat 5] [--only NAME] [--before DIR]

Each command runs `--repeat` times (default 5) in a fresh process; the table gives the
median wall time and the median CPU time (user + sys of the process, from
`/usr/bin/time`), because the machine is shared and wall time moves with its load, CPU
time much less; and the median over rounds of each run's wall time over numpy's in the
same round (the machine's speed drifts within a run).  `python -c "import numpy"` is timed
in the same run, alternating with the commands, for the start-up ratios.  `--before DIR` also runs each command from another
checkout (`python -m cli` there, with this checkout's interpreter), alternating with this
one, for a before/after table.  Prints a markdown table for bench/RESULTS.md.

The commands run with Python's bytecode cache on, as an installed btsynth runs (pip writes
`.pyc` files at install, and an editable install writes them at the first import): an
environment that sets `PYTHONDONTWRITEBYTECODE` (this machine's does) would otherwise make
every run compile btsynth's ~60 modules from source (~0.1 s), while numpy's, compiled at
install, load from bytecode.  `--no-bytecode` keeps the variable, for comparison.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BTSYNTH = str(ROOT / ".venv" / "bin" / "btsynth")
PYTHON = str(ROOT / ".venv" / "bin" / "python")

BYTECODE = True
"""Whether the commands run with the bytecode cache on (see the module's docstring)."""

COMMANDS = {
    "numpy": [PYTHON, "-c", "import numpy"],
    "help": [BTSYNTH, "--help"],
    "gobot": [BTSYNTH, "compile", "domains/gobot.ppddl", "-o", "{tmp}/gobot.xml"],
    "aba": [BTSYNTH, "compile", "domains/aba_trial.ppddl", "-o", "{tmp}/aba.xml"],
    "aba-groups": [BTSYNTH, "compile", "domains/aba_trial.ppddl", "--groups",
                   "-o", "{tmp}/aba.xml"],
    "nao": [BTSYNTH, "compile", "domains/nao_prompting.ppddl", "-o", "{tmp}/nao.xml"],
    "mastery": [BTSYNTH, "compile", "bench/mastery.ppddl", "-o", "{tmp}/mastery.xml"],
    "sensitivity": [BTSYNTH, "sensitivity", "domains/aba_trial.ppddl", "--discount", "1",
                    "--json", "{tmp}/sensitivity.json"],
}


def run_once(command: list[str], folder: str, checkout: Path | None = None
             ) -> tuple[float, float]:
    """(wall seconds, user + sys seconds) of one run, here or in `checkout`."""
    report = Path(folder) / "time.txt"
    arguments = [a.replace("{tmp}", folder) for a in command]
    env = dict(os.environ)
    if BYTECODE:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    cwd = ROOT
    if checkout is not None and arguments[0] == BTSYNTH:
        arguments = [PYTHON, "-m", "cli", *arguments[1:]]
        arguments = [str(ROOT / a) if a.endswith("ppddl") else a for a in arguments]
        env["PYTHONPATH"] = str(checkout)
        cwd = checkout
    started = time.perf_counter()
    subprocess.run(["/usr/bin/time", "-f", "%U %S", "-o", str(report), *arguments],
                   cwd=cwd, capture_output=True, check=True, env=env)
    wall = time.perf_counter() - started
    user, system = map(float, report.read_text().split()[-2:])
    return wall, user + system


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--only", choices=sorted(COMMANDS), action="append")
    parser.add_argument("--before", type=Path, help="another checkout to compare with")
    parser.add_argument("--no-bytecode", action="store_true",
                        help="keep PYTHONDONTWRITEBYTECODE from the environment")
    args = parser.parse_args()
    global BYTECODE
    BYTECODE = not args.no_bytecode
    names = ["numpy", *[n for n in COMMANDS if n != "numpy" and (not args.only
                                                                or n in args.only)]]
    sides = [None] if args.before is None else [args.before, None]
    times: dict[tuple[str, str], list[tuple[float, float]]] = {}
    with tempfile.TemporaryDirectory() as folder:
        for name in names:  # once each first: caches (Lark's grammar, bytecode) warm
            for side in sides:
                run_once(COMMANDS[name], folder, side)
        for _ in range(args.repeat):
            for name in names:
                for side in sides:
                    key = (name, "before" if side is not None else "now")
                    times.setdefault(key, []).append(run_once(COMMANDS[name], folder, side))
    load = os.getloadavg()[0]
    print(f"{time.strftime('%Y-%m-%d %H:%M')}, {platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, load average {load:.1f} at the end; median "
          f"of {args.repeat}; bytecode cache {'on' if BYTECODE else 'off'}\n")

    def median(name: str, side: str) -> tuple[float, float]:
        runs = times[(name, side)]
        return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)

    def paired(name: str) -> float:
        """The median over rounds of wall / numpy's wall in the same round: each round runs
        numpy's import just before the command, so a drift of the machine's speed over the
        run cancels, which it does not in the ratio of the two medians."""
        return statistics.median(r[0] / b[0] for r, b in zip(times[(name, "now")],
                                                            times[("numpy", "now")]))

    base_wall, base_cpu = median("numpy", "now")
    head = "| command |" + (" before: wall, CPU |" if args.before else "") + \
        " wall | CPU (user + sys) | wall / numpy | CPU / numpy | paired wall / numpy |"
    print(head)
    print("|---|" + ("---:|" if args.before else "") + "---:|---:|---:|---:|---:|")
    for name in names:
        wall, cpu = median(name, "now")
        before = ""
        if args.before is not None:
            old_wall, old_cpu = median(name, "before") if name != "numpy" else (wall, cpu)
            before = f" {old_wall:.3f} s, {old_cpu:.3f} s |"
        shown = " ".join(a.replace("{tmp}", "/tmp").replace(str(ROOT / ".venv" / "bin") + "/", "")
                         for a in COMMANDS[name])
        print(f"| `{shown}` |{before} {wall:.3f} s | {cpu:.3f} s | {wall / base_wall:.2f} | "
              f"{cpu / base_cpu:.2f} | {paired(name):.2f} |")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
