"""The NAO prompting study: 11 children's storytelling sessions, simulated.

`btsynth study nao-prompting --participants 11 --seed S --out DIR` runs Baraka et al.'s
evaluation (../shared/papers/nao_prompting.txt, §4): per child the session of Fig. 3
(assessment, the profile by eq. (1), the main phase in alternating Exploit and Explore
blocks, first mode and first screen counterbalanced) in the NAO prompting world.  The
prompting tree is compiled from domains/nao_prompting.ppddl (`--domain`) through
`bt_synth.pipeline` when the study runs, so it is never stale; `--tree FILE` runs a given
one instead.  Writes DIR/results.json (the robot log the paper kept, per child), the figure
DIR/figure.svg and DIR/figure.png, and DIR/report.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btsynth.cli.arguments import study_count, world_file
from btsynth.cli.files import read_text, read_tree
from btsynth.cli.progress import Meter
from btsynth.cli.studies import check_out, study_tree, tree_source, write_study
from btsynth.cli.worlds import bundled, shown

MODEL = "nao_prompting.ppddl"
SESSION = "nao_prompting_session.xml"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--participants", type=study_count, default=11, metavar="N",
                        help="simulated children (default 11, as the paper)")
    parser.add_argument("--session", type=Path, default=bundled(SESSION), metavar="FILE",
                        help="the session tree (default domains/nao_prompting_session.xml)")
    world_file(parser, "NAO prompting world (bt_runtime/mocks/nao_prompting_world.toml)")
    tree_source(parser, MODEL, "prompting tree")


def study(args: argparse.Namespace) -> int:
    """Run the study, write its files, and print what it found."""
    from bt_runtime.mocks.nao_world import load_world
    from bt_study.nao_prompting import MODES, figure, results_json, study_trees

    out: Path = args.out
    session = read_tree(args.session)
    world = load_world() if args.world is None else load_world(read_text(args.world),
                                                               str(args.world))
    check_out(args)
    prompting, source = study_tree(args, args.tree, args.labels, args.domain)
    meter = Meter()
    try:
        result = study_trees(prompting, session, world, children=int(args.participants),
                             seed=args.seed, progress=meter.progress,
                             session_path=str(args.session),
                             sources={"prompting": source, "session": shown(args.session),
                                      "world": "bt_runtime/mocks/nao_prompting_world.toml"
                                      + (f" with {shown(args.world)}" if args.world else "")})
    finally:
        meter.done()
    files = {"results.json": results_json(result.results).encode("utf-8"),
             "figure.svg": result.svg, "figure.png": figure(result.results, "png"),
             "report.md": result.report.encode("utf-8")}
    write_study(out, files)
    summary = result.results.summary
    for task in ("jatt", "name"):
        a = summary.profile_accuracy[task]
        if a.children and a.exact is not None and a.within_one is not None:
            print(f"profile {task.upper()}: eq. (1) exact for {a.exact:.0%} of "
                  f"{a.children} children, within one level for {a.within_one:.0%}")
    for mode in MODES:
        m = summary.modes[mode].all
        if m.trials and m.hit_rate is not None and m.mean_level is not None:
            to_hit = "-" if m.presses_to_hit is None else f"{m.presses_to_hit:.2f}"
            print(f"{mode}: {m.trials} sequences, hit rate {m.hit_rate:.0%}, "
                  f"{to_hit} presses to a hit, mean level {m.mean_level:.2f}")
    print(f"wrote {', '.join(str(out / name) for name in files)}")
    return 0
