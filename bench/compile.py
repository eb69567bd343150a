"""Benchmark `btsynth compile`: the reference cases, a synthetic family, IPPC problems,
the issue-11 fixtures (a prompting decision and an ABA trial), and start-up.

    .venv/bin/python bench/compile.py [--shared ../shared] [--max-n 20] [--only fixtures]

Prints markdown tables for bench/RESULTS.md.  Every stage is timed separately, as
`bt_synth.pipeline` times them; each tree is verified (as `btsynth compile` always does)
before it counts.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_synth import pipeline  # noqa: E402
from bt_synth.options import SEMANTICS, Options, StateSpace, Terminal  # noqa: E402
from ppddl import decode, parse  # noqa: E402
from ppddl.ast import Domain, Problem  # noqa: E402

CASES = ["auro_infant", "auro_marine", "nri_cdrc_domain4", "nri_domain1", "nri_domain2",
         "nri_domain3", "nri_domain4", "nri_domain5", "nri_domain6"]


def stages(domain: Domain, problem: Problem | None, semantics: str = "default",
           states: str = "valid", max_states: int = 2**20,
           terminal: Terminal = Terminal.NO_ACTION) -> dict[str, object]:
    options = Options(semantics=SEMANTICS[semantics], states=StateSpace(states),
                      max_states=max_states, terminal=terminal)
    run = pipeline.run(domain, problem, options)
    seconds = run.seconds
    times = {"ground": seconds["check"] + seconds["ground"], "mdp": seconds["mdp"],
             "solve": seconds["solve"], "tree": seconds["simplify+tree"],
             "verify": seconds["verify"]}
    g, synthesis = run.grounding, run.synthesis
    return {"states": run.mdp.n_states, "actions": len(g.actions), "variables": len(g.atoms),
            "nodes": synthesis.nodes, "children": len(synthesis.children), "times": times,
            "total": sum(times.values())}


def read(path: Path) -> tuple[Domain, Problem | None]:
    definitions = parse(decode(path.read_bytes()), str(path))
    domains = [d for d in definitions if isinstance(d, Domain)]
    problems = [d for d in definitions if isinstance(d, Problem)]
    return (domains[0] if domains else None), (problems[0] if problems else None)  # type: ignore


def reference_cases(shared: Path) -> list[str]:
    rows = ["| case | states | reference nodes (final / reorder) | btsynth nodes, reference "
            "semantics | default semantics | btsynth time (parse to verified tree) | "
            "reference time |", "|---|---|---|---|---|---|---|"]
    for case in CASES:
        folder = shared / "reference" / "oracle" / case
        policy = json.loads((folder / "final" / "policy.json").read_text())
        summary = json.loads((folder / "final" / "summary.json").read_text())
        reorder = folder / "reorder" / "summary.json"
        base = shared / "corpus" / "REFERENCE__scheidere__policy_to_behavior_tree"
        t = time.perf_counter()
        domain, _ = read(base / policy["domain"])
        _, problem = read(base / policy["problem"])
        parse_time = time.perf_counter() - t
        assert problem is not None
        ours = stages(domain, problem, "reference")  # which ignores :goal
        default = stages(domain, replace(problem, goal=None))  # several goals have arity errors
        final = summary["trees"]["simplified"]["nodes_total"]
        again = json.loads(reorder.read_text())["trees"]["simplified"]["nodes_total"] \
            if reorder.exists() else "–"
        reference_time = summary["timings"]["total_wall_s_parse_to_end"]
        rows.append(f"| {case} | {ours['states']} | {final} / {again} | **{ours['nodes']}** | "
                    f"{default['nodes']} | {parse_time + float(ours['total']):.3f} s | "  # type: ignore[arg-type]
                    f"{reference_time:.2f} s |")
    return rows


def synthetic(n: int) -> str:
    """n Boolean state variables: x1…x4 matter (four repairs and a job that needs x1 ∧ x2),
    the others are set at random initially and never change, so the valid state space has
    2^n states and the optimal policy depends on four of them."""
    relevant = min(4, n)
    predicates = " ".join(f"(x{i})" for i in range(1, n + 1))
    actions = []
    for i in range(1, relevant + 1):
        actions.append(f"(:action fix{i} :precondition (not (x{i})) "
                       f":effect (and (probabilistic 0.{9 - i} (x{i})) (decrease (reward) {i})))")
    job = "(x1) (x2)" if relevant >= 2 else "(x1)"
    bonus = "(when (x3) (increase (reward) 3)) (when (x4) (increase (reward) 1))" \
        if relevant >= 4 else ""
    actions.append(f"(:action work :precondition (and {job}) :effect (and (increase (reward) 2) "
                   f"{bonus} (probabilistic 0.1 (not (x1)) 0.1 (not (x2)))))")
    noise = " ".join(f"(probabilistic 0.5 (x{i}))" for i in range(relevant + 1, n + 1))
    return (f"(define (domain synthetic-{n}) (:requirements :negative-preconditions "
            f":probabilistic-effects :conditional-effects :rewards) (:predicates {predicates}) "
            f"{' '.join(actions)})\n(define (problem synthetic-{n}-p) (:domain synthetic-{n}) "
            f"(:init {noise}))")


def synthetic_family(max_n: int) -> list[str]:
    rows = ["| n | states | ground | mdp | solve | simplify + tree | verify | total | nodes |",
            "|---|---|---|---|---|---|---|---|---|"]
    for n in range(8, max_n + 1, 2):
        domain, problem = parse(synthetic(n))
        assert isinstance(domain, Domain) and isinstance(problem, Problem)
        r = stages(domain, problem)
        t = r["times"]
        assert isinstance(t, dict)
        rows.append(f"| {n} | {r['states']:,} | {t['ground']:.2f} s | {t['mdp']:.2f} s | "
                    f"{t['solve']:.2f} s | {t['tree']:.2f} s | {t['verify']:.2f} s | "
                    f"**{r['total']:.2f} s** | {r['nodes']} |")
        print(rows[-1], file=sys.stderr)
    return rows


IPPC = [
    ("pddlgym river", "tomsilver__pddlgym/pddlgym/pddl/river.pddl",
     "tomsilver__pddlgym/pddlgym/pddl/river/problem1.pddl"),
    ("triangle-tireworld p01", "luisenp__mdp-lib/data/ppddl/ippc2008/triangle-tireworld/p01.pddl",
     None),
    ("sysAdmin-SLP p01", "luisenp__mdp-lib/data/ppddl/ippc2008/sysAdmin-SLP/domain.pddl",
     "luisenp__mdp-lib/data/ppddl/ippc2008/sysAdmin-SLP/p01-n4-l1-s1.pddl"),
    ("search-and-rescue p01", "luisenp__mdp-lib/data/ppddl/ippc2008/search-and-rescue/domain.pddl",
     "luisenp__mdp-lib/data/ppddl/ippc2008/search-and-rescue/p01-z4.pddl"),
    ("elevators p01", "luisenp__mdp-lib/data/ppddl/ippc2006/elevators/p01.pddl", None),
    ("coffee (MDPSim)", "hlsyounes__mdpsim/examples/coffee-domain.pddl",
     "hlsyounes__mdpsim/examples/coffee-problem.pddl"),
    ("tireworld p01", "luisenp__mdp-lib/data/ppddl/ippc2006/tireworld/domain.pddl",
     "luisenp__mdp-lib/data/ppddl/ippc2006/tireworld/p01.pddl"),
]


def ippc(shared: Path) -> list[str]:
    rows = ["| problem | states (reachable) | ground actions | variables | nodes | total time |",
            "|---|---|---|---|---|---|"]
    for name, domain_file, problem_file in IPPC:
        domain, problem = read(shared / "corpus" / domain_file)
        if problem_file is not None:
            _, problem = read(shared / "corpus" / problem_file)
        try:
            r = stages(domain, problem, states="reachable", max_states=200_000)
        except Exception as error:  # noqa: BLE001 - report and go on
            rows.append(f"| {name} | – | – | – | – | {type(error).__name__}: {error} |")
            continue
        rows.append(f"| {name} | {r['states']:,} | {r['actions']} | {r['variables']} | "
                    f"{r['nodes']} | {r['total']:.2f} s |")
        print(rows[-1], file=sys.stderr)
    return rows


FIXTURES = [("prompting (JATT/NAME, p1-p4, profile)", "tests/fixtures/prompting.ppddl"),
            ("ABA discrete trial", "tests/fixtures/aba_trial.ppddl")]


def fixtures() -> list[str]:
    """The two models of issue 11, by what the tree does where the task is over."""
    rows = ["| model | states | ground actions | where the task is over | nodes | "
            "simplify + tree | total |", "|---|---|---|---|---|---|---|"]
    for name, path in FIXTURES:
        domain, problem = read(ROOT / path)
        for terminal in (Terminal.NO_ACTION, Terminal.DONT_CARE):
            r = stages(domain, problem, terminal=terminal)
            t = r["times"]
            assert isinstance(t, dict)
            rows.append(f"| {name} | {r['states']} | {r['actions']} | {terminal.value} | "
                        f"{r['nodes']} | {t['tree']:.2f} s | **{r['total']:.2f} s** |")
            print(rows[-1], file=sys.stderr)
    return rows


def start_up() -> list[str]:
    """Wall time of whole commands in fresh processes, median of 5."""
    commands = [["--help"], ["compile", "domains/gobot.ppddl", "-o", "/tmp/bench-gobot.xml"],
                ["simulate", "table", "docs/gobot.xml",
                 "domains/gobot_session.jsonl"]]
    rows = ["| command | median of 5 |", "|---|---|"]
    for arguments in commands:
        times = []
        for _ in range(5):
            t = time.perf_counter()
            subprocess.run([str(ROOT / ".venv" / "bin" / "btsynth"), *arguments], cwd=ROOT,
                           capture_output=True, check=True)
            times.append(time.perf_counter() - t)
        rows.append(f"| `btsynth {' '.join(arguments)}` | {statistics.median(times):.3f} s |")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--shared", type=Path, default=ROOT.parent / "shared")
    parser.add_argument("--max-n", type=int, default=20)
    parser.add_argument("--only", choices=("reference", "synthetic", "ippc", "fixtures",
                                           "start-up"))
    args = parser.parse_args()
    print(f"{time.strftime('%Y-%m-%d')}, {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}\n")
    tables = {"reference": lambda: reference_cases(args.shared),
              "synthetic": lambda: synthetic_family(args.max_n),
              "ippc": lambda: ippc(args.shared), "fixtures": fixtures, "start-up": start_up}
    for name, table in tables.items():
        if args.only in (None, name):
            print("\n".join(table()) + "\n")


if __name__ == "__main__":
    main()
