"""`btsynth learn`: a tree learned from demonstrations (`bt_synth.learn`).

The demonstrations are read from any log `btsynth fit` reads (`commands.learn`'s readers:
`simulate --json`, JSON lines, a tracker's CSV), as (observed atoms, action) records.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from bt_synth.options import LEARN_ORDERS as ORDERS
from btsynth.cli.arguments import model_arguments, positive, seed
from btsynth.cli.commands import Commands
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    import numpy as np

    from bt_synth.learn import AgainstModel, Demonstration, Evaluation, Learned, Vocabulary

FOLDS = 5


def register(commands: Commands) -> None:
    parser = commands.add_parser(
        "learn", help="a tree learned from demonstrations (observed atoms, action taken)",
        description="Learn a behavior tree from DEMOS (the JSON of simulate --json, JSON "
                    "lines of true_atoms and action, or a tracker's CSV): per state the "
                    "action demonstrated most often (ties and disagreements reported with "
                    "their counts), the states never demonstrated left as don't-cares, "
                    "and the smallest verified decision list over them, as compile builds "
                    "one.  Held out: k-fold over the demonstrations' sessions, beside the "
                    "most frequent action and a lookup table.  With --domain, the atoms "
                    "and actions are the model's, the tree does nothing where the model's "
                    "task is over, and the report says where the tree leaves the model's "
                    "optimal actions and what that costs.")
    parser.add_argument("demos", type=Path, nargs="+", metavar="DEMOS")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="TREE",
                        help="the learned tree (.xml, BT.CPP v4; .tree, the reference's; "
                             "- for stdout)")
    parser.add_argument("--folds", type=int, default=None, metavar="K",
                        help=f"k-fold over sessions for the held-out accuracy (default "
                             f"{FOLDS}, or as many as there are sessions if fewer; 0: none)")
    parser.add_argument("--seed", type=seed, default=0,
                        help="seed of the order in which sessions go into folds (default 0)")
    parser.add_argument("--report", type=Path, metavar="FILE",
                        help="write the counts of every state, the held-out scores and, "
                             "with --domain, the states the tree leaves the model's optimal "
                             "actions in (.json, or text)")
    parser.add_argument("--skip-unknown", action="store_true",
                        help="with --domain, leave out, with a count, the demonstrations "
                             "that name an atom or an action the model does not have "
                             "(default: an error)")
    parser.add_argument("--orders", type=positive(int), default=ORDERS, metavar="N",
                        help="the tree search's work, in orders of the root's children, as "
                             f"for compile (default {ORDERS}: a learned tree's conditions "
                             "are minimum over more atoms, each costlier)")
    parser.add_argument("--reactive", action="store_true",
                        help="build of ReactiveFallback / ReactiveSequence")
    parser.add_argument("--where-over", choices=("no-action", "dont-care"),
                        default="no-action",
                        help="with --domain, the model's states where the task is over: "
                             "the tree ticks no action there (default), or don't-cares")
    model_arguments(parser, positional=False,
                    domain_help="a model whose atoms and actions the demonstrations name")
    parser.set_defaults(run=learn)


def learn(args: argparse.Namespace) -> int:
    import numpy as np

    from bt_runtime.spec import to_tree_text, to_xml
    from bt_synth import learn as learning
    from btsynth.cli.commands.learn import read_demonstrations
    from btsynth.cli.files import STDOUT, once_each, read_text, write, write_json

    suffix = args.output.suffix.lower()
    if args.output != STDOUT and suffix not in (".xml", ".tree"):
        raise BtsynthError(f"{args.output}: write the tree as .xml (BT.CPP v4) or .tree")
    if args.folds is not None and args.folds < 0:
        raise BtsynthError(f"--folds must be 0 (none) or at least 2, not {args.folds}")
    if args.domain is None and getattr(args, "problem", None) is not None:
        raise BtsynthError(f"--problem {args.problem}: a problem is read with its --domain "
                           "(give both, or neither)")
    once_each(list(args.demos), "file of demonstrations")
    skipped: dict[str, int] = {}
    demos: list[Demonstration] = []
    for path in args.demos:
        demos += read_demonstrations(read_text(path), str(path), skipped)
    if not demos:
        raise BtsynthError(f"{', '.join(map(str, args.demos))}: the files hold no "
                           "demonstration (observed atoms and the action taken)"
                           + (f"; left out: {_counts(skipped)}" if skipped else ""))
    budget = int(args.orders)
    over: list[int] = []
    going: list[int] = []
    compared: AgainstModel | None = None
    solved = None
    if args.domain is not None:
        from bt_synth.pipeline import Stage
        from btsynth.cli.commands.model import run_model
        solved, _ = run_model(args, Stage.SOLVE, args.domain, args.problem)
        vocabulary = learning.Vocabulary.of_grounding(solved.grounding)
        if args.where_over == "no-action":
            over, going = learning.task_states(solved.mdp, solved.solution)
    else:
        if args.skip_unknown:
            print("note: --skip-unknown has nothing to skip without --domain: every atom "
                  "and action of the demonstrations is learned from", file=sys.stderr)
        vocabulary = learning.Vocabulary.of_demonstrations(demos)
    votes = learning.tally(demos, vocabulary, skip_unknown=args.skip_unknown)
    if not votes.votes:
        raise BtsynthError("no demonstration is left to learn from: "
                           + _counts(dict(votes.skipped)))
    learned = learning.learn(votes, vocabulary, over=over, going=going, budget=budget,
                             reactive=args.reactive)
    sys.stdout.write(f"read {len(demos)} demonstrations from {len(args.demos)} file"
                     f"{'s' if len(args.demos) > 1 else ''}"
                     + (f" (left out: {_counts(skipped)})" if skipped else "") + "\n")
    sys.stdout.write(learning.describe(learned))
    if solved is not None:
        compared = learning.against_model(learned, solved.mdp, solved.solution)
        sys.stdout.write(_model_text(compared))
    evaluation = _evaluate(args, demos, vocabulary, (over, going), budget,
                           np.random.default_rng(args.seed))
    if evaluation is not None:
        sys.stdout.write(_held_out_text(evaluation, args.seed))
    text = to_tree_text(learned.tree) if suffix == ".tree" else to_xml(learned.tree)
    write(args.output, text)
    if args.output != STDOUT:
        print(f"wrote {args.output} ({learned.nodes} node{'' if learned.nodes == 1 else 's'})")
    if args.report is not None:
        data = _report(learned, compared, evaluation, skipped)
        if args.report.suffix.lower() == ".json":
            write_json(args.report, data)
        else:
            write(args.report, learning.describe(learned, shown=10 ** 9)
                  + (_model_text(compared) if compared else "")
                  + (_held_out_text(evaluation, args.seed) if evaluation else ""))
    return 0


def _evaluate(args: argparse.Namespace, demos: list[Demonstration], vocabulary: Vocabulary,
              task: tuple[list[int], list[int]], budget: int, rng: np.random.Generator
              ) -> Evaluation | None:
    from bt_synth import learn as learning
    sessions = learning.units(demos)
    folds = args.folds
    if folds == 0:
        return None
    if folds is None:
        if len(sessions) < 2:
            print("note: no held-out accuracy: the demonstrations are one session (give "
                  "several files, or records with session or episode ids)", file=sys.stderr)
            return None
        folds = min(FOLDS, len(sessions))
    return learning.evaluate(demos, vocabulary, folds, rng, budget=budget,
                             skip_unknown=args.skip_unknown, over=task[0], going=task[1])


def _counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))


def _percent(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.1f} %"


def _held_out_text(evaluation: Evaluation, seed_value: int) -> str:
    from bt_synth.learn import PREDICTORS
    names = {"tree": "learned tree", "most_frequent": "most frequent action",
             "lookup": "lookup table"}
    unseen = sum(sum(1 for s in f.seen if not s) for f in evaluation.folds)
    nodes = [f.nodes for f in evaluation.folds]
    line = (f"held out ({len(evaluation.folds)}-fold over {evaluation.units} sessions, seed "
            f"{seed_value}; {evaluation.tested} demonstrations): "
            + ", ".join(f"{names[n]} {_percent(evaluation.accuracy(n))}" for n in PREDICTORS)
            + f"; trees of {min(nodes)}–{max(nodes)} nodes\n")
    if unseen:
        line += (f"  in the {unseen} held-out states never demonstrated in training: "
                 + ", ".join(f"{names[n]} {_percent(evaluation.accuracy(n, False))}"
                             for n in PREDICTORS) + "\n")
    return line


def _model_text(compared: AgainstModel) -> str:
    lines = [f"against the model: the tree leaves the optimal actions in "
             f"{compared.not_optimal} of the {compared.acting} states where the task goes on"
             + (f" ({compared.not_available} with an action that cannot be taken there: "
                "the robot stops)" if compared.not_available else "")
             + (f", and acts in {compared.acts_where_over} where it is over"
                if compared.acts_where_over else "")
             + f"; {compared.demonstrated_not_optimal} of the {compared.demonstrated} "
               "demonstrated states' majorities are not optimal",
             f"value, averaged over the {compared.states} states: tree {compared.value:.6g}"
             + (f" ({compared.percent:.1f} % of optimal)" if compared.percent is not None
                else "") + f", optimal {compared.value_optimal:.6g}"
             + (f"; from the initial state {compared.initial_value:.6g} against "
                f"{compared.initial_optimal:.6g}" if compared.initial_value is not None else "")]
    for row in compared.rows[:5]:
        atoms = " ".join(row.true_atoms) or "(nothing true)"
        if row.over:
            lines.append(f"  {atoms}: {row.tree} where the task is over")
        else:
            lines.append(f"  {atoms}: {row.tree or 'no action'}"
                         + (f", loss {row.loss:.4g}" if row.loss is not None
                            else ", not available" if row.tree else "")
                         + " (optimal: " + ", ".join(row.optimal) + ")")
    if len(compared.rows) > 5:
        lines.append(f"  (and {len(compared.rows) - 5} more: --report FILE.json has them all)")
    return "\n".join(lines) + "\n"


def _report(learned: Learned, compared: AgainstModel | None, evaluation: Evaluation | None,
            skipped: dict[str, int]) -> dict[str, object]:
    from bt_synth import learn as learning
    t = learned.tally
    return {
        "demonstrations": t.demonstrations, "states": len(t.votes),
        "left_out": dict(sorted(skipped.items())) | dict(t.skipped),
        "ties": len(t.ties), "disagreements": len(t.disagreements),
        "nodes": learned.nodes, "verified": True, "stop_states": learned.stop_states,
        "children": [("no action" if c.action == learning.NOTHING
                      else learned.vocabulary.actions[c.action]) for c in learned.children],
        "votes": learning.tally_json(learned),
        "held_out": evaluation.as_json(learned.vocabulary) if evaluation else None,
        "against_model": compared.as_json() if compared else None,
    }
