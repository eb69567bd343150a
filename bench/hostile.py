"""Issue 26's hostile inputs at the default limits: each case's exit status, time and peak
memory (`/usr/bin/time -v`, maximum resident set size), and two costs the issue asks for
(`diff` of two 2,047-node trees with its budget raised; `simulate table` of 10^6 ticks
with its log streamed).

    .venv/bin/python bench/hostile.py [--out DIR] [--only NAME,...]

Writes the inputs into DIR (default: a temporary folder) and prints a markdown table
(bench/RESULTS.md, "Hostile input").  Each refusal is capped at 120 s (the two costs at
600 s, a shared machine's margin) and, through `ulimit
-v`, at 4 GB of address space, so that a regression shows as a failure, not an OOM kill
of the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BTSYNTH = str(Path(sys.executable).parent / "btsynth")
sys.path.insert(0, str(ROOT / "tests" / "unit"))

from test_hostile import JOINTS, unary  # noqa: E402  (the suite's own generated inputs)


def inputs(folder: Path) -> None:
    def w(name: str, text: str) -> None:
        (folder / name).write_text(text, encoding="utf-8")

    w("unary1000.ppddl", unary(1000))
    w("unary400.ppddl", unary(400))
    objects = " ".join(f"o{i}" for i in range(200))
    w("arity3.ppddl", "(define (domain t) (:requirements :typing)\n (:types obj) "
      "(:predicates (q ?x ?y ?z - obj))\n (:action set :parameters (?x ?y ?z - obj) "
      f":effect (q ?x ?y ?z)))\n(define (problem t1) (:domain t) (:objects {objects} - obj) "
      "(:init))\n")
    objects = " ".join(f"o{i}" for i in range(300))
    w("atoms90k.ppddl", "(define (domain a) (:requirements :typing)\n (:types obj) "
      "(:predicates (q ?x ?y - obj))\n (:action set :parameters (?x ?y - obj) :effect "
      f"(q ?x ?y)))\n(define (problem a1) (:domain a) (:objects {objects} - obj) (:init))\n")
    w("reward1e150.ppddl", unary(2, "1e150"))
    w("repeat.xml", '<root BTCPP_format="4"><BehaviorTree ID="M"><Repeat num_cycles="-1">'
      "<AlwaysSuccess/></Repeat></BehaviorTree></root>")
    trees = "".join(f'<BehaviorTree ID="T{i}"><Sequence><SubTree ID="T{i + 1}"/><SubTree '
                    f'ID="T{i + 1}"/></Sequence></BehaviorTree>' for i in range(30))
    w("double.xml", f'<root BTCPP_format="4" main_tree_to_execute="T0">{trees}'
      '<BehaviorTree ID="T30"><AlwaysSuccess/></BehaviorTree></root>')
    trees = "".join(f'<BehaviorTree ID="C{i}"><SubTree ID="C{i + 1}"/></BehaviorTree>'
                    for i in range(5000))
    w("chain.xml", f'<root BTCPP_format="4" main_tree_to_execute="C0">{trees}'
      '<BehaviorTree ID="C5000"><AlwaysSuccess/></BehaviorTree></root>')

    def full(depth: int, tag: str) -> str:
        return '<Condition ID="c" name="(p)"/>' if depth == 0 else \
            f"<{tag}>{full(depth - 1, tag)}{full(depth - 1, tag)}</{tag}>"

    for depth, n in ((10, 2047), (13, 16383)):
        for name, tag in (("a", "Sequence"), ("b", "Fallback")):
            w(f"full{n}{name}.xml", f'<root BTCPP_format="4"><BehaviorTree ID="M">'
              f"{full(depth, tag)}</BehaviorTree></root>")
    w("cond.xml", '<root BTCPP_format="4"><BehaviorTree ID="M"><Fallback><Condition ID="P" '
      'name="(p)"/><Action ID="A" name="(a)"/></Fallback></BehaviorTree></root>')
    w("states1e6.jsonl", ('{"true_atoms": ["(p)"]}\n{"true_atoms": []}\n') * 500_000)
    w("one.jsonl", '{"true_atoms": []}\n')
    w("deep.json", "[" * 10**5 + "]" * 10**5)
    w("bigint.json", '{"true_atoms": [], "x": ' + "9" * 4400 + "}\n")
    w("bigfield.csv", "(p)\n" + "1" * (128 * 1024 + 10) + "\n")
    w("imitation_fps.toml", "[kinect]\nfps = 1e9\n")
    w("prompting_hz0.toml", "[session]\nhz = 0\n")
    frames = "".join(json.dumps({"t": i * 1e-12, "joints": {
        j: [0.1 * (k + 1), 0.05 * k, 2.0] for k, j in enumerate(JOINTS)}}) + "\n"
        for i in range(121))
    w("frames_short.jsonl", frames)
    for a, b in (("loop1.ppddl", "loop2.ppddl"), ("loop2.ppddl", "loop1.ppddl")):
        if not (folder / a).is_symlink():
            os.symlink(b, folder / a)


CASES = {
    "unary1000-reachable": ["compile", "unary1000.ppddl", "--states", "reachable", "-o",
                            "t.xml"],
    "unary400-reachable": ["compile", "unary400.ppddl", "--states", "reachable", "-o",
                           "t.xml"],
    "arity3-200": ["check", "arity3.ppddl"],
    "arity3-200-solve": ["solve", "arity3.ppddl"],
    "atoms90k": ["solve", "atoms90k.ppddl"],
    "reward1e150-sensitivity": ["sensitivity", "reward1e150.ppddl"],
    "repeat-forever": ["simulate", "table", "repeat.xml", "one.jsonl"],
    "subtrees-double": ["simulate", "table", "double.xml", "one.jsonl"],
    "subtree-chain": ["simulate", "table", "chain.xml", "one.jsonl"],
    "diff-2047": ["diff", "full2047a.xml", "full2047b.xml"],
    "diff-16383": ["diff", "full16383a.xml", "full16383b.xml"],
    "imitation-fps-1e9": ["simulate", "nao-imitation", str(ROOT / "domains/nao_imitation.xml"),
                          "--world", "imitation_fps.toml"],
    "prompting-hz-0": ["simulate", "nao-prompting",
                       str(ROOT / "domains/nao_prompting_session.xml"), "--world",
                       "prompting_hz0.toml"],
    "gobot-day-at-1khz": ["simulate", "gobot", str(ROOT / "docs/gobot.xml"), "--duration",
                          "86400", "--hz", "1000"],
    "states-deep-json": ["simulate", "table", "cond.xml", "deep.json"],
    "states-4400-digits": ["simulate", "table", "cond.xml", "bigint.json"],
    "states-128k-field": ["simulate", "table", "cond.xml", "bigfield.csv"],
    "grade-1e-10-s": ["grade", "frames_short.jsonl", "--gesture", "wave"],
    "symlink-loop": ["compile", "loop1.ppddl", "-o", "t.xml"],
    # the costs, not refusals
    "diff-2047-raised": ["diff", "full2047a.xml", "full2047b.xml", "--max-edit-work",
                         "200000000"],
    "table-1e6-streamed": ["simulate", "table", "cond.xml", "states1e6.jsonl", "--json",
                           "log.json"],
}


COSTS = ("diff-2047-raised", "table-1e6-streamed")


def measure(folder: Path, args: list[str], cap: int = 120) -> tuple[int, float, float, str]:
    """(exit status, seconds, peak MB, the last line of stderr)."""
    command = f"ulimit -v 4000000; exec /usr/bin/time -v timeout {cap} {BTSYNTH} " + \
        " ".join(f"'{a}'" for a in args) + " > /dev/null"
    done = subprocess.run(["bash", "-c", command], cwd=folder, capture_output=True, text=True)
    err = done.stderr
    status = int(re.search(r"Exit status: (\d+)", err).group(1))  # type: ignore[union-attr]
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", err)
    parts = [float(x) for x in wall.group(1).split(":")] if wall else [0.0]
    seconds = sum(p * 60 ** i for i, p in enumerate(reversed(parts)))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", err).group(1))  # type: ignore[union-attr]
    lines = [line for line in err.split("\tCommand being timed")[0].splitlines()
             if line.strip() and not line.startswith((" ", "Command exited"))]
    return status, seconds, rss / 1024, lines[-1] if lines else ""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path)
    parser.add_argument("--only")
    args = parser.parse_args()
    folder = args.out or Path(tempfile.mkdtemp(prefix="btsynth-hostile."))
    folder.mkdir(parents=True, exist_ok=True)
    inputs(folder)
    wanted = args.only.split(",") if args.only else list(CASES)
    print("| case | command | exit | time | peak memory | message |")
    print("|---|---|---|---|---|---|")
    for name in wanted:
        status, seconds, mb, last = measure(folder, CASES[name],
                                            600 if name in COSTS else 120)
        shown = last.replace("|", "\\|")
        if len(shown) > 150:
            shown = shown[:147] + "..."
        command = " ".join(CASES[name]).replace(str(ROOT) + "/", "")
        print(f"| {name} | `btsynth {command}` | {status} | {seconds:.1f} s | "
              f"{mb:.0f} MB | {shown} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
