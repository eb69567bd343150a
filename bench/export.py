"""Time `bt_synth.export` on models of about 10^5 states: every format, with its size.

    .venv/bin/python bench/export.py [--shared /work/shared] [--bits 17] [--storm]

Two models: IPPC 2006 blocksworld p01 (reachable states, 330 ground actions, each available
in few states), and a synthetic domain of `--bits` independent binary atoms (every valid
state, an action per atom that is false there).  For each, the MDP is built once, then each
export runs once in this process (they are pure functions of the MDP).  With `--storm`,
stormpy then reads each `.drn`, and builds the `.prism` of smaller synthetic models
(`--prism-bits`): Storm checks every command's guard in every state, so the PRISM form of
an explicit MDP (a command per state and action) is for models of thousands of states.
Prints markdown tables for bench/RESULTS.md.
"""

from __future__ import annotations

import argparse
import platform
import resource
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_synth import export, pipeline  # noqa: E402
from bt_synth.mdp import MDP  # noqa: E402
from bt_synth.options import Options, StateSpace  # noqa: E402
from ppddl import decode, parse  # noqa: E402
from ppddl.ast import Domain, Problem  # noqa: E402

BLOCKSWORLD = "luisenp__mdp-lib/data/ppddl/ippc2006/blocksworld"


def synthetic(bits: int) -> str:
    """`bits` atoms; `(set ?b)` makes `(on ?b)` true with 0.7 (reward 1), else clears the
    next bit: every assignment is a valid state."""
    names = " ".join(f"b{i}" for i in range(bits))
    chain = " ".join(f"(next b{i} b{(i + 1) % bits})" for i in range(bits))
    return f"""(define (domain bits) (:requirements :typing :probabilistic-effects :rewards
  :conditional-effects) (:types bit) (:predicates (on ?b - bit) (next ?a ?b - bit))
  (:action set :parameters (?b - bit) :precondition (not (on ?b))
    :effect (probabilistic 0.7 (and (on ?b) (increase (reward) 1))
                           0.3 (forall (?c - bit) (when (next ?b ?c) (not (on ?c)))))))
(define (problem bits-{bits}) (:domain bits) (:objects {names} - bit) (:init {chain}))
"""


def built(definitions: Sequence[object], states: StateSpace) -> tuple[MDP, float]:
    domain = next(d for d in definitions if isinstance(d, Domain))
    problem = next(d for d in definitions if isinstance(d, Problem))
    started = time.perf_counter()
    result = pipeline.run(domain, problem, Options(states=states, max_states=2**21),
                          until=pipeline.Stage.MDP)
    return result.mdp, time.perf_counter() - started


def row(name: str, mdp: MDP, build_seconds: float, storm: bool) -> list[str]:
    pairs = int(mdp.selectable.sum())
    transitions = sum(m.nnz for m in mdp.P)
    cells = [name, f"{mdp.n_states:,}", f"{mdp.n_actions:,}", f"{pairs:,}",
             f"{transitions:,}", f"{build_seconds:.2f} s"]
    folder = Path(tempfile.mkdtemp())
    for suffix in export.SUFFIXES:
        started = time.perf_counter()
        data = export.export(mdp, 0.96, suffix)
        seconds = time.perf_counter() - started
        (folder / f"model{suffix}").write_bytes(data)
        cells.append(f"{seconds:.2f} s ({len(data) / 2**20:.1f} MiB)")
    if storm:
        import stormpy  # type: ignore[import-untyped]
        started = time.perf_counter()
        stormpy.build_model_from_drn(str(folder / "model.drn"))
        cells.append(f"{time.perf_counter() - started:.1f} s")
    return cells


def prism_row(bits: int) -> list[str]:
    """Storm on the `.prism` and the `.drn` of the synthetic model: its explicit builder
    checks every command's guard in every state, so a PRISM file of one command per
    (state, action) takes time ~ S × commands."""
    import stormpy
    mdp, _ = built(parse(synthetic(bits)), StateSpace.VALID)
    folder = Path(tempfile.mkdtemp())
    (folder / "model.prism").write_text(export.to_prism(mdp))
    (folder / "model.drn").write_text(export.to_drn(mdp))
    started = time.perf_counter()
    program = stormpy.parse_prism_program(str(folder / "model.prism"))
    parsed = time.perf_counter() - started
    stormpy.build_model(program, options=stormpy.BuilderOptions(build_full=True))
    prism = time.perf_counter() - started
    started = time.perf_counter()
    stormpy.build_model_from_drn(str(folder / "model.drn"))
    drn = time.perf_counter() - started
    return [f"{bits} binary atoms", f"{mdp.n_states:,}", f"{int(mdp.selectable.sum()):,}",
            f"{parsed:.2f} s", f"{prism:.2f} s", f"{drn:.2f} s"]


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--shared", type=Path, default=Path("/work/shared"))
    parser.add_argument("--bits", type=int, default=17)
    parser.add_argument("--storm", action="store_true", help="read the files with stormpy")
    parser.add_argument("--prism-bits", type=lambda s: [int(b) for b in s.split(",")],
                        default=[8, 10, 12], help="sizes at which Storm builds the .prism")
    args = parser.parse_args(argv)
    head = ["model", "states", "actions", "(s, a) pairs", "transitions", "build MDP",
            *(f"`{s}`" for s in export.SUFFIXES)]
    if args.storm:
        head.append("Storm reads the .drn")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    folder = args.shared / "corpus" / BLOCKSWORLD
    if folder.is_dir():
        text = decode((folder / "domain.pddl").read_bytes()) + \
            decode((folder / "p01.pddl").read_bytes())
        mdp, seconds = built(parse(text), StateSpace.REACHABLE)
        print("| " + " | ".join(row("blocksworld 2006 p01 (reachable)", mdp, seconds,
                                    args.storm)) + " |")
        del mdp
    mdp, seconds = built(parse(synthetic(args.bits)), StateSpace.VALID)
    print("| " + " | ".join(row(f"{args.bits} binary atoms (valid)", mdp, seconds,
                                args.storm)) + " |")
    del mdp
    if args.storm:
        print("\n| model | states | PRISM commands | Storm parses the .prism | parses and "
              "builds it | Storm reads the .drn |\n|---|---|---|---|---|---|")
        for bits in args.prism_bits:
            print("| " + " | ".join(prism_row(bits)) + " |", flush=True)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    print(f"\npeak RSS {peak:.2f} GB; Python {platform.python_version()}, "
          f"{platform.machine()}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
