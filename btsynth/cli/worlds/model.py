"""`btsynth simulate model TREE --domain D`: the tree in the world its model describes.

Episode after episode, and what it earns there next to what `solve` says.

The model world (`bt_runtime.mocks.model`) samples each successor from the MDP of D (built
with the same model options as `compile`); each step earns the model's expected reward
R(s, a) of the action taken (rewards are not sampled), and the log says so.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from typing import TYPE_CHECKING

from btsynth.cli.arguments import MAX_EPISODES, MAX_HORIZON, model_arguments, positive
from btsynth.cli.files import read_labels, read_tree, write_json
from btsynth.cli.progress import Meter
from btsynth.cli.worlds import common, limits, write_timeline
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    from bt_runtime.mocks.model import Model
    from bt_synth.mdp import MDP

SHOWN_EPISODES = 10


def add_arguments(parser: argparse.ArgumentParser) -> None:
    common(parser)
    model_arguments(parser, positional=False, domain_help="the model the world samples")
    group = parser.add_argument_group("the episodes")
    group.add_argument("--episodes", type=positive(int, MAX_EPISODES), default=1, metavar="K",
                       help="episodes to run (default 1)")
    group.add_argument("--horizon", type=positive(int, MAX_HORIZON), metavar="H",
                       help="steps per episode at most (default: until the discount has "
                            "shrunk a reward below a millionth; with --discount 1, until the "
                            "task is over)")
    group.add_argument("--start", metavar="ATOMS",
                       help='the state to start from, its true atoms comma-separated: '
                            '"(a b),(c)" (default: the problem\'s :init)')


def simulate(args: argparse.Namespace) -> int:
    """Run the tree for `--episodes` episodes in the MDP of `--domain`."""
    import numpy as np

    from bt_runtime.engine import describe
    from bt_runtime.mocks.model import ModelWorld, horizon_for
    from bt_runtime.world import simulate
    from bt_synth.pipeline import Stage
    from btsynth.cli.commands.model import run_model
    if args.domain is None:
        raise BtsynthError("btsynth simulate model needs --domain DOMAIN")
    tree = read_tree(args.tree, read_labels(args.labels))
    result, _ = run_model(args, Stage.SOLVE, args.domain, args.problem)
    mdp, solution = result.mdp, result.solution
    start = _start(args.start, mdp) if args.start else mdp.initial
    if start is None:
        raise BtsynthError("the model has no initial state here (no problem, or :init outside "
                           "the state space): give --start ATOMS")
    horizon = args.horizon or horizon_for(solution.discount)
    meter = Meter()
    world = ModelWorld(_model(mdp, solution.discount), start, np.random.default_rng(args.seed),
                       args.episodes, horizon,
                       progress=lambda done, total: meter.progress(done, total, "episodes"))
    # The steps are kept only where they are shown or written: the returns need none.
    kept = bool(args.trace or args.json or args.svg)
    try:
        steps, engine = simulate(tree, world, hz=args.hz, path=str(args.tree), record=kept,
                                 limits=limits(args))
    finally:
        meter.done()
    if args.trace:
        for step in steps:
            print(f"tick {step.tick}: {' '.join(step.true_atoms)} -> "
                  f"{' '.join(step.actions) or '-'}")
            for line in describe(step.record, engine.nodes):
                print("    " + line)
    returns = np.array(world.returns)
    print(f"{'episode':>7}  {'steps':>5}  return")
    for k in range(min(SHOWN_EPISODES, len(returns))):
        print(f"{k:>7}  {world.lengths[k]:>5}  {returns[k]:.4f}")
    if len(returns) > SHOWN_EPISODES:
        print(f"{'…':>7}  ({len(returns) - SHOWN_EPISODES} more)")
    mean = float(returns.mean())
    error = float(returns.std(ddof=1) / math.sqrt(len(returns))) if len(returns) > 1 else 0.0
    value = float(solution.values[start])
    from bt_synth.options import discount_text
    kind = "total" if solution.discount == 1 else \
        f"discounted (γ = {discount_text(solution.discount)})"
    cut = f", at most {horizon} steps each" if horizon else ""
    print(f"{len(returns)} episodes{cut}: mean {kind} return {mean:.4f} ± {error:.4f} (s.e.; "
          f"successors sampled, each step's expected reward); solve's value of the start "
          f"state {value:.4f}"
          + (f" ({(mean - value) / error:+.1f} s.e.)" if error > 0 else ""))
    if world.stopped:
        print(f"note: in {world.stopped} episodes the tree ticked no action where the task "
              "goes on: the robot stopped, and the episode ended there", file=sys.stderr)
    if world.unavailable:
        print(f"note: the tree ticked {world.unavailable} actions the model does not allow "
              "where it ticked them (they failed)", file=sys.stderr)
    if args.json:
        write_json(args.json, {
            "world": {"model": str(args.domain), "start": mdp.true_atoms(start),
                      "discount": solution.discount, "horizon": horizon, "seed": args.seed,
                      "episodes": args.episodes, "value": value},
            "returns": [float(r) for r in returns],
            "steps": [step.as_json() for step in steps]})
    write_timeline(args, steps, f"{args.tree.name} in the world of {args.domain.name}, "
                                f"seed {args.seed}")
    return 0


def _start(text: str, mdp: MDP) -> int:
    wanted = {"(" + " ".join(a.strip("() ").split()) + ")"
              for a in re.findall(r"\([^()]*\)|[^,()]+", text) if a.strip()}
    for s in range(mdp.n_states):
        if set(mdp.true_atoms(s)) == wanted:
            return s
    raise BtsynthError(f"--start {text}: no state of the model has exactly these atoms true")


def _model(mdp: MDP, discount: float) -> Model:
    """The MDP as plain arrays and names, for `bt_runtime.mocks.model`."""
    from bt_runtime.mocks.model import Model
    g = mdp.grounding
    static = tuple("(" + " ".join(a) + ")" for a in sorted(g.static))
    return Model(
        atoms=tuple("(" + " ".join(a) + ")" for a in g.atoms) + static,
        actions=tuple(a.text for a in g.actions),
        true_atoms=tuple(tuple(mdp.true_atoms(s)) + static for s in range(mdp.n_states)),
        P=tuple((m.indptr, m.indices, m.data) for m in mdp.P), R=mdp.R,
        available=mdp.available, over=mdp.terminal | mdp.dead_end, discount=discount)
