"""The ABA paper's learning from demonstration: simulated sessions, fit, recompile, compare.

`btsynth study aba --sessions 8 --tuples 100 --seed S --out DIR` simulates the therapists'
sessions of the ABA emotion-recognition intervention (bt_runtime/mocks/aba.py, numbers in
its aba_world.toml; `--world FILE` merges changes over them), fits the child-response
probabilities of domains/aba_trial.ppddl (`--domain`) to 75 % of the demonstration tuples,
compiles the fitted model, and scores the tree's choice on the held-out tuples beside
simple baselines, as the paper's Table II; then the same with every tuple of each
`--sweep` number of sessions.  Then each therapist style of the world (`--styles`)
demonstrates `--style-sessions` sessions, `--style-runs` times, and the tree `btsynth
learn` learns from them is scored on held-out sessions (`--folds`) beside the
model-compiled tree (`bt_study.aba_styles`).  Writes DIR/results.json, DIR/aba.svg and .png,
DIR/report.md, the main run's DIR/train.jsonl and DIR/test.jsonl (the JSON lines `btsynth
fit` reads, with the paper's tuple fields beside), DIR/fitted.ppddl and DIR/tree.xml.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btsynth.cli.arguments import (
    MAX_PRIOR,
    MIN_PRIOR,
    model_arguments,
    options_of,
    positive,
    study_count,
    tree_arguments,
    world_file,
)
from btsynth.cli.files import read_text
from btsynth.cli.progress import Meter
from btsynth.cli.studies import check_out, session_counts, write_study
from btsynth.cli.worlds import bundled, shown
from btsynth.errors import BtsynthError

MODEL = "aba_trial.ppddl"
SWEEP = "8,16,32,64,128,256,512"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sessions", type=study_count, default=8, metavar="N",
                        help="sessions of the main run (default 8: the paper's eight "
                             "therapists, 72 trials)")
    parser.add_argument("--tuples", type=int, default=100, metavar="K",
                        help="tuples of the main run drawn at random, 3:1 into training "
                             "and held out (default 100, as the paper; 0: all)")
    parser.add_argument("--sweep", default=SWEEP, metavar="N,N,...",
                        help=f"session counts of the runs with every tuple (default {SWEEP};"
                             " empty for none)")
    parser.add_argument("--prior", type=positive(float, MAX_PRIOR, MIN_PRIOR),
                        default=1.0, metavar="ALPHA",
                        help="symmetric Dirichlet prior of fit (default 1)")
    world_file(parser, "ABA world (bt_runtime/mocks/aba_world.toml)")
    parser.add_argument("--styles", default=None, metavar="NAME,NAME,...",
                        help="the therapists' styles that demonstrate for btsynth learn "
                             "(default: every style of the world file, rules,by-emotion,"
                             "attempts,second-sd; empty for none: they take most of the "
                             "study's time, 200 learned trees with the defaults)")
    parser.add_argument("--style-runs", type=study_count, default=10, metavar="N",
                        help="runs of each style, each with its own seed (default 10)")
    parser.add_argument("--style-sessions", type=study_count, default=8, metavar="N",
                        help="sessions each style demonstrates per run (default 8, as the "
                             "paper's eight)")
    parser.add_argument("--folds", type=int, default=4, metavar="K",
                        help="k-fold over the sessions of a run (default 4)")
    model_arguments(parser, positional=False, domain=bundled(MODEL),
                    domain_help="the model (default domains/aba_trial.ppddl), domain and "
                                "problem in one file")
    tree_arguments(parser)
    parser.set_defaults(discount=1.0)  # expected total reward: the bundled model is proper


def study(args: argparse.Namespace) -> int:
    """Run the study, write its files, and print the accuracies."""
    from bt_runtime.mocks.aba import load_world
    from bt_study.aba import results, run_study
    from bt_study.aba_report import files, percent
    from bt_study.aba_styles import run_styles
    from bt_study.models import Compiler
    from ppddl.errors import PPDDLError

    sweep = session_counts(args.sweep, "--sweep", "8,32,128", "a run")
    if args.tuples < 0:
        raise BtsynthError(f"--tuples must be 0 (all) or positive, not {args.tuples}")
    world = load_world(None if args.world is None else read_text(args.world),
                       str(args.world or ""))
    styles = list(world.styles) if args.styles is None else \
        [n.strip() for n in args.styles.split(",") if n.strip()]
    unknown = [n for n in styles if n not in world.styles]
    if unknown:
        raise BtsynthError(f"--styles: no style '{unknown[0]}' in the world (its styles: "
                           f"{', '.join(world.styles)})")
    if styles and not 2 <= args.folds <= args.style_sessions:
        raise BtsynthError(f"--folds must be from 2 to --style-sessions "
                           f"({args.style_sessions}), not {args.folds}")
    text = read_text(args.domain)
    path = shown(args.domain)
    options = options_of(args)
    out: Path = args.out
    check_out(args)
    meter = Meter()
    try:
        compiler = Compiler(text, path, options, progress=meter)
        done = run_study(compiler, world, sessions_count=int(args.sessions), seed=args.seed,
                         keep=args.tuples or None, sweep=sweep, prior=args.prior)
        learned = run_styles(compiler, world, styles, seed=args.seed,
                             seeds=int(args.style_runs), sessions_count=int(args.style_sessions),
                             folds=args.folds)
    except PPDDLError as error:
        raise BtsynthError(str(error)) from None
    finally:
        meter.done()
    found = results(done, world, path, [st.result() for st in learned])
    write_study(out, files(done, found, text))
    main = done.main
    print(f"{main.sessions} sessions, {len(main.training)} training and {len(main.test)} "
          "held-out tuples: " + ", ".join(
              f"{name} {percent(s.accuracy)}" for name, s in found.main.scores.items()
              if s.accuracy is not None) + " (the paper's DNN: 43.48 %)")
    reproduced = sum(r.reproduced for r in found.table_i)
    print(f"Table I: {reproduced} of 6 tuples reproduced by the written model's tree")
    for point in found.sweep:
        mae = "–" if point.child.mae is None else f"{point.child.mae:.3f}"
        print(f"{point.sessions:>5} sessions: tree "
              f"{percent(point.scores['tree'].accuracy)}, fitted child MAE {mae}")
    for st in found.styles:
        acc = st.accuracy
        print(f"style {st.style.name}: held out, learned tree "
              f"{percent(acc['learned_tree'].mean)}, model's tree "
              f"{percent(acc['model_tree'].mean)} (mean of {len(st.runs)} runs)")
    print(f"wrote {out}/results.json, aba.svg, aba.png, report.md, train.jsonl, test.jsonl, "
          "fitted.ppddl, tree.xml")
    return 0


