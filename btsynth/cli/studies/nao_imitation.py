"""The NAO imitation user study: children with ASD and TD children, simulated.

`btsynth study nao-imitation --seed S --out DIR [--asd N --td N]` runs Zheng et al.'s
design (../shared/papers/nao_imitation.txt, §III): per child two robot sub-sessions of two
gestures each, all four gestures in random order, each gesture's trials (Trial1, Trial2A,
Trial2B) as the trial-flow tree decides, in the kinematic imitation world; then the
grader's validation pilot of §II.C (10 people x 4 gestures x 10, and everyday movements
that are none of them), `--pilots` times (default 10; 0 leaves it out).  The tree is
compiled from domains/nao_imitation.ppddl (`--domain`, with every model option of
`compile`) when the study runs; `--tree FILE` runs a given one instead.  Writes
DIR/results.json, DIR/figure.svg, DIR/figure.png and DIR/report.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btsynth.cli.arguments import world_file
from btsynth.cli.files import read_text
from btsynth.cli.progress import Meter
from btsynth.cli.studies import check_out, study_tree, tree_source, write_study
from btsynth.cli.worlds import shown
from btsynth.errors import BtsynthError

MODEL = "nao_imitation.ppddl"


def count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, not {text}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--asd", type=count, default=5, metavar="N",
                        help="simulated children with ASD (default 5, as the paper)")
    parser.add_argument("--td", type=count, default=5, metavar="N",
                        help="simulated typically developing children (default 5)")
    parser.add_argument("--pilots", type=count, default=10, metavar="K",
                        help="runs of the grader's validation pilot (§II.C), each with "
                             "participants of its own, with negatives (default 10; 0: none)")
    world_file(parser, "NAO imitation world (bt_runtime/mocks/imitation/world.toml)")
    tree_source(parser, MODEL, "trial-flow tree")


def study(args: argparse.Namespace) -> int:
    """Run the study, write its files, and print what it found."""
    from bt_runtime.mocks.imitation import child as kid
    from bt_study.imitation import run_study

    out: Path = args.out
    if args.asd + args.td == 0:
        raise BtsynthError("--asd 0 --td 0: a study needs at least one child")
    config = kid.load_config() if args.world is None else kid.load_config(
        read_text(args.world), str(args.world))
    check_out(args)
    tree, source = study_tree(args, args.tree, args.labels, args.domain)
    meter = Meter()
    try:
        result = run_study(tree, args.seed, config=config, asd=args.asd, td=args.td,
                           pilots=args.pilots, progress=meter.progress,
                           sources={"tree": source, "world": "bt_runtime/mocks/imitation/"
                                    "world.toml" if args.world is None else shown(args.world)})
    finally:
        meter.done()
    files = result.files()
    write_study(out, files)
    for group, g in result.results.summary.items():
        print(f"{group.upper()}: {g.children} children, performance "
              f"{g.performance_mean} (SD {g.performance_sd}) on 0-100, "
              f"{g.gestures_correct_in_the_end} of {g.gestures} gestures imitated "
              f"correctly in some trial")
    pilot = result.results.pilot
    if pilot is not None:
        rec, fp = pilot.recognition, pilot.false_positive
        print(f"grader pilot (synthetic recordings), {len(pilot.runs)} pilots: recognition "
              f"{100 * rec.mean:.1f} % ({100 * rec.min:.1f}-{100 * rec.max:.1f} %; "
              f"paper: > 98 % on people), false positives {100 * fp.mean:.1f} % "
              f"({100 * fp.min:.1f}-{100 * fp.max:.1f} %) of "
              f"{pilot.runs[0].negative_recordings} other movements per pilot")
    print(f"wrote {', '.join(str(out / name) for name in files)}")
    return 0
