"""Closing GoBot's loop: the study's sessions, fit, recompile, the refit tree held out.

`btsynth study gobot-loop --sessions 1,3,11,30 --seed S --out DIR [--world FILE]` runs
the GoBot study's sessions (GoBot paper §4: control, M-BT and S-BT phases back to back) in
the GoBot world, fits the probabilities of domains/gobot.ppddl (`--domain`) to the first N
sessions for each N (`btsynth fit`), recompiles each fitted model, and runs every refit
tree, and the tree compiled for the worst case over each fit's intervals (`compile
--robust`), beside the M-BT, the S-BT and the inactive robot on a fixed set of new children
(`bt_study.gobot_loop`).  Writes DIR/results.json, DIR/gobot_loop.svg and .png,
DIR/report.md, DIR/gobot_fitted_N.ppddl, DIR/gobot_fit_N.json (the fit's report),
DIR/gobot_refit_N.xml and DIR/gobot_robust_N.xml for each N, and the fitted models and
trees of the world's own numbers (`_limit`: under the study's trees, `_random`: under a
random robot); `--no-models` leaves out the fitted models and fit reports.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btsynth.cli.arguments import (
    MAX_HZ,
    MAX_PRIOR,
    MAX_SECONDS,
    MIN_PRIOR,
    model_arguments,
    options_of,
    positive,
    study_count,
    tree_arguments,
    world_file,
)
from btsynth.cli.files import read_text, read_tree
from btsynth.cli.progress import Meter
from btsynth.cli.studies import check_out, session_counts, write_study
from btsynth.cli.worlds import bundled, shown
from btsynth.errors import BtsynthError

MODEL = "gobot.ppddl"
MANUAL = "gobot_manual.xml"
SESSIONS = "1,3,11,30"
WORLD_SESSIONS = 300  # bt_study.gobot_loop's defaults (not imported: --help stays light)
EXPLORE_PHASES = 600


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sessions", default=SESSIONS, metavar="N,N,...",
                        help=f"numbers of sessions to fit to, nested (default {SESSIONS})")
    parser.add_argument("--phase-minutes", type=positive(float, MAX_SECONDS / 60),
                        default=5.0, metavar="M",
                        help="length of every phase (default 5, as the paper)")
    parser.add_argument("--hz", type=positive(float, MAX_HZ), default=10.0,
                        help="tick rate of the simulated clock (default 10)")
    parser.add_argument("--held-out", type=study_count, default=30, metavar="K",
                        help="held-out children every tree meets (default 30)")
    parser.add_argument("--world-sessions", type=study_count, default=WORLD_SESSIONS,
                        metavar="W", help="sessions of the sample that measures the world's "
                        f"numbers under the study's trees (default {WORLD_SESSIONS})")
    parser.add_argument("--explore-phases", type=study_count, default=EXPLORE_PHASES,
                        metavar="P", help="phases of the random robot that measures every "
                        f"branch (default {EXPLORE_PHASES})")
    parser.add_argument("--prior", type=positive(float, MAX_PRIOR, MIN_PRIOR),
                        default=1.0, metavar="ALPHA",
                        help="symmetric Dirichlet prior of fit (default 1)")
    parser.add_argument("--manual", type=Path, default=bundled(MANUAL), metavar="TREE",
                        help="the M-BT (default domains/gobot_manual.xml)")
    parser.add_argument("--sbt", type=Path, default=None, metavar="TREE",
                        help="the S-BT (default: the tree compiled from --domain; with "
                             "domains/gobot_variant.ppddl, docs/gobot.xml is the paper's)")
    parser.add_argument("--no-models", action="store_true",
                        help="write neither the fitted models (gobot_fitted_*.ppddl) nor "
                             "their fit reports (gobot_fit_*.json): results.json holds every "
                             "fitted number with data (for a large model such as "
                             "domains/gobot_variant.ppddl, 3.7 MB a file)")
    world_file(parser, "GoBot world (bt_runtime/mocks/gobot_world.toml)")
    model_arguments(parser, positional=False, domain=bundled(MODEL),
                    domain_help="the model, domain and problem in one file (default "
                                "domains/gobot.ppddl); its tree is the S-BT")
    tree_arguments(parser)


def study(args: argparse.Namespace) -> int:
    """Run the loop, write its files, and print what it found."""
    from bt_study.gobot import CONTROL, SYNTHESIZED, GobotPhases, check_conditions
    from bt_study.gobot import MANUAL as MANUAL_NAME
    from bt_study.gobot_loop import Settings, run_loop, sensing_for
    from bt_study.gobot_loop_report import files
    from bt_study.models import Compiler
    from bt_study.within import Condition
    from btsynth.cli.worlds.gobot import load

    settings = Settings(sessions=counts(args.sessions), seed=args.seed,
                        seconds=60.0 * args.phase_minutes, hz=args.hz,
                        children=int(args.held_out), world_sessions=int(args.world_sessions),
                        explore_phases=int(args.explore_phases), prior=args.prior)
    settings.check()
    out: Path = args.out
    check_out(args)
    world = load(args.world)
    manual = read_tree(args.manual)
    domain = shown(args.domain)
    written = Compiler(read_text(args.domain), domain, options_of(args),
                       progress=Meter()).written()
    world = sensing_for(written, world)
    sbt = written.tree if args.sbt is None else read_tree(args.sbt)
    sources = {MANUAL_NAME: shown(args.manual)}
    if args.sbt is not None:
        sources[SYNTHESIZED] = shown(args.sbt)
    conditions = [Condition(CONTROL, None), Condition(MANUAL_NAME, manual, shown(args.manual)),
                  Condition(SYNTHESIZED, sbt, sources.get(SYNTHESIZED, domain))]
    check_conditions(conditions)
    for condition in conditions:  # every leaf bound before minutes of work
        GobotPhases(world).check(condition)
    meter = Meter()
    try:
        done = run_loop(written, manual, world, settings, domain, progress=meter.progress,
                        sources=sources, sbt=None if args.sbt is None else sbt)
        output = files(done, models=not args.no_models)
    finally:
        meter.done()
    write_study(out, output)
    held = done.results.held_out
    def distance(name: str) -> str:
        d = held.versus(name, "mean_distance")
        return "" if d is None else (
            f"; distance {d.mean_a:.2f} m (S-BT {d.mean_b:.2f} m, p = {d.paired_t.p:.3g})")

    for fitted in done.results.fits:
        print(f"{fitted.sessions:>3} sessions: {fitted.transitions} transitions "
              f"({fitted.explained} explained), {fitted.nodes_with_data} of "
              f"{len(fitted.branches)} probabilistics with data; tree "
              f"{fitted.tree.nodes} nodes, {fitted.tree.changed} states changed"
              f"{distance(f'refit-{fitted.sessions}')}")
        print(f"{'':>3}  robust: tree {fitted.robust.tree.nodes} nodes, "
              f"{fitted.robust.tree.changed} states changed, worst case "
              f"{fitted.robust.tree_worst_case:.3g} (S-BT {fitted.robust.sbt_worst_case:.3g})"
              f"{distance(f'robust-{fitted.sessions}')}")
    print(f"wrote {', '.join(str(out / name) for name in output)}")
    return 0


def counts(text: str) -> tuple[int, ...]:
    """`1,3,11,30` → (1, 3, 11, 30); sorted; each once; an error says what is wrong."""
    found = session_counts(text, "--sessions", SESSIONS, "a fit")
    for k, n in enumerate(found):
        if n in found[:k]:
            raise BtsynthError(f"--sessions {text}: {n} is given twice")
    if not found:
        raise BtsynthError(f"--sessions {text!r}: give at least one session count")
    return tuple(sorted(found))
