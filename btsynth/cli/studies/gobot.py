"""The GoBot paper's study: control, M-BT and S-BT phases with simulated children.

`btsynth study gobot --participants 11 --phase-minutes 5 --seed S --out DIR` runs the
paper's within-subjects data collection (GoBot paper §4) in the GoBot world
(`bt_study.gobot`): the M-BT is domains/gobot_manual.xml, the S-BT is compiled from
domains/gobot.ppddl (`--domain`, with every model option of `compile`) when the study runs,
the LIDAR baseline is domains/gobot_lidar.xml (`--no-lidar` leaves it out), and `--tree
NAME=FILE` adds a condition or, with the name M-BT, S-BT or LIDAR, replaces that tree; every
condition is counterbalanced.  Writes DIR/results.json, DIR/fig9.svg, DIR/fig9.png and
DIR/report.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from btsynth.cli.arguments import (
    MAX_HZ,
    MAX_SECONDS,
    model_arguments,
    positive,
    study_count,
    tree_arguments,
    world_file,
)
from btsynth.cli.files import read_labels, read_tree
from btsynth.cli.progress import Meter
from btsynth.cli.studies import check_out, compiled, write_study
from btsynth.cli.worlds import bundled, shown
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    from bt_study.within import Condition

MANUAL = "gobot_manual.xml"
MODEL = "gobot.ppddl"
LIDAR = "gobot_lidar.xml"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--participants", type=study_count, default=11, metavar="N",
                        help="simulated children (default 11, as the paper)")
    parser.add_argument("--phase-minutes", type=positive(float, MAX_SECONDS / 60),
                        default=5.0, metavar="M",
                        help="length of each phase (default 5, as the paper)")
    parser.add_argument("--hz", type=positive(float, MAX_HZ), default=10.0,
                        help="tick rate of the simulated clock (default 10)")
    parser.add_argument("--tree", action="append", default=[], metavar="NAME=FILE",
                        help="another condition (a .xml or .tree file), counterbalanced with "
                             "the paper's three; the names M-BT, S-BT and LIDAR replace "
                             "that tree")
    parser.add_argument("--no-lidar", action="store_true",
                        help="leave out the LIDAR-policy baseline (GoBot paper §6.2)")
    parser.add_argument("--fresh-phases", action="store_true",
                        help="start every phase as the first (robot at the world's start, "
                             "child at a free spot) instead of where the last one left them")
    world_file(parser, "GoBot world (bt_runtime/mocks/gobot_world.toml)")
    parser.add_argument("--labels", type=Path, metavar="FILE",
                        help="label map for abbreviated leaves of the trees (as for render)")
    model_arguments(parser, positional=False, domain=bundled(MODEL),
                    domain_help="the model the S-BT is compiled from (default "
                                "domains/gobot.ppddl)")
    tree_arguments(parser)


def study(args: argparse.Namespace) -> int:
    """Run the study, write its files, and print what it found."""
    from bt_study.gobot import MEASURES, run_study
    from bt_study.gobot_report import files
    from btsynth.cli.worlds.gobot import load

    out: Path = args.out
    check_out(args)
    world = load(args.world)
    conditions = _conditions(args, read_labels(args.labels))
    meter = Meter()
    try:
        result = run_study(conditions, world, participants=int(args.participants),
                           seconds=60.0 * args.phase_minutes, hz=args.hz, seed=args.seed,
                           fresh=args.fresh_phases, progress=meter.progress)
        written = files(result)
    finally:
        meter.done()
    write_study(out, written)
    for measure in MEASURES:
        found = result.measures[measure]
        test = found.test_json(result.design)
        f = "undefined" if test["F"] is None else f"{test['F']:.2f}"
        p = "" if test["p"] is None else f", p = {test['p']:.3g}"
        said = ", ".join(f"{c} {k.count}/{k.n}" for c, k in found.counts.items())
        print(f"{measure}: F({test['df'][0]}, {test['df'][1]}) = {f}{p}; vs control: {said}")
    print(f"wrote {', '.join(str(out / name) for name in written)}")
    return 0


def _conditions(args: argparse.Namespace, labels: dict[str, str]) -> list[Condition]:
    from bt_study.gobot import CONTROL, SYNTHESIZED
    from bt_study.gobot import LIDAR as LIDAR_NAME
    from bt_study.gobot import MANUAL as MANUAL_NAME
    from bt_study.within import Condition

    given: dict[str, Path] = {}
    for spec in args.tree:
        name, sep, file = spec.partition("=")
        name = name.strip()
        if not sep or not name or not file:
            raise BtsynthError(f"--tree {spec}: write NAME=FILE (e.g. --tree mine=my.xml)")
        if name == CONTROL:
            raise BtsynthError(f"--tree {spec}: control is the inactive robot; it takes no "
                               "tree (pick another name)")
        if name in given:
            raise BtsynthError(f"--tree {spec}: a second tree named {name}")
        given[name] = Path(file)

    def from_file(name: str, path: Path) -> Condition:
        tree = read_tree(path, labels)
        return Condition(name, tree, shown(path), tree.counts()["total"])

    conditions = [Condition(CONTROL, None, "the robot present and inactive")]
    conditions.append(from_file(MANUAL_NAME, given.pop(MANUAL_NAME, bundled(MANUAL))))
    if SYNTHESIZED in given:
        conditions.append(from_file(SYNTHESIZED, given.pop(SYNTHESIZED)))
    else:
        tree = compiled(args, args.domain, args.problem)
        conditions.append(Condition(SYNTHESIZED, tree, f"compiled from {shown(args.domain)}",
                                    tree.counts()["total"]))
    lidar = given.pop(LIDAR_NAME, None)
    if lidar is not None or not args.no_lidar:
        conditions.append(from_file(LIDAR_NAME, lidar or bundled(LIDAR)))
    conditions += [from_file(name, path) for name, path in given.items()]
    return conditions
