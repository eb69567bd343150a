"""A within-subjects study in a world of one's own, analysed as the papers' studies are.

`btsynth study within WORLD --condition NAME=TREE ... --participants N --out DIR` runs the
one study runner (`bt_study.within`) in WORLD (`package.module:Name`, or a `btsynth.worlds`
entry point; `btsynth simulate WORLD --help`): every participant drawn from the world's
population (`draw_person`), every condition a phase of `--phase-seconds`, orders from a
Williams design (`--orders`), each phase measured by the world's `measures`.  The analysis
is an RM-ANOVA with Tukey post hocs, or Friedman with Wilcoxon post hocs
(`--nonparametric`).  Writes DIR/results.json, DIR/figure.svg, DIR/figure.png and
DIR/report.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from btsynth.cli.arguments import MAX_HZ, MAX_SECONDS, positive, study_count, world_file
from btsynth.cli.files import read_labels, read_tree
from btsynth.cli.progress import Meter
from btsynth.cli.studies import check_out, write_study
from btsynth.cli.worlds import shown
from btsynth.errors import BtsynthError
from btsynth.precision import json_text

ORDERS = ("williams", "latin", "random")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("world_spec", metavar="WORLD",
                        help="package.module:Name, or a btsynth.worlds entry point")
    parser.add_argument("--condition", action="append", default=[], metavar="NAME=TREE",
                        help="a condition and its tree (.xml or .tree); repeatable")
    parser.add_argument("--control", metavar="NAME",
                        help="add a condition NAME with no tree (the robot present and "
                             "inactive) and count every other against it")
    parser.add_argument("--participants", type=study_count, default=12, metavar="N",
                        help="simulated participants (default 12)")
    parser.add_argument("--phase-seconds", type=positive(float, MAX_SECONDS),
                        default=60.0, metavar="S",
                        help="length of every phase (default 60)")
    parser.add_argument("--hz", type=positive(float, MAX_HZ), default=10.0,
                        help="tick rate of the simulated clock (default 10)")
    parser.add_argument("--orders", choices=ORDERS, default="williams",
                        help="a Williams design (default), a cyclic Latin square, or a "
                             "random order per participant")
    parser.add_argument("--nonparametric", action="store_true",
                        help="Friedman + Wilcoxon (Holm) instead of RM-ANOVA + Tukey")
    world_file(parser, "world (its `defaults`)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="one parameter, in TOML; after --world; repeatable")
    parser.add_argument("--labels", type=Path, metavar="FILE",
                        help="label map for abbreviated leaves of the trees")
    parser.add_argument("--records", action="store_true",
                        help="also write every phase's log, DIR/records/PID_CONDITION.json "
                             "(as `simulate --json` writes it; `btsynth fit` reads them)")


def study(args: argparse.Namespace) -> int:
    """Run the study, write its files, and print the tests."""
    from bt_study.within import Condition, Design, Orders, Test, run_within
    from bt_study.within_report import files
    from bt_study.world_phases import WorldPhases
    from btsynth.cli.worlds.plugin import parameters, world_class

    out: Path = args.out
    check_out(args)
    spec: str = args.world_spec
    cls = world_class(spec)
    params = parameters(cls, spec, args.world, args.set)
    labels = read_labels(args.labels)
    conditions = []
    for given in args.condition:
        name, sep, file = given.partition("=")
        if not sep or not name.strip() or not file:
            raise BtsynthError(f"--condition {given}: write NAME=TREE (e.g. mine=my.xml)")
        tree = read_tree(Path(file), labels)
        conditions.append(Condition(name.strip(), tree, shown(Path(file)),
                                    tree.counts()["total"]))
    if args.control:
        conditions.insert(0, Condition(args.control, None, "the robot present and inactive"))
    if len(conditions) < 2:
        raise BtsynthError("a within-subjects study needs two conditions or more "
                           "(--condition NAME=TREE, --control NAME)")
    design = Design(tuple(conditions), int(args.participants), args.phase_seconds, args.hz,
                    Orders(args.orders), back_to_back=False, control=args.control,
                    test=Test.NONPARAMETRIC if args.nonparametric else Test.PARAMETRIC)
    phases = WorldPhases(cls, params, spec, record=args.records)
    meter = Meter()
    try:
        result = run_within(design, phases, None, seed=args.seed, progress=meter.progress,
                            meta={"name": "within", "world": spec, "params": params.data})
        written = files(result, spec)
    finally:
        meter.done()
    runs = iter(phases.records)
    for p in result.participants if args.records else ():
        for name in p.order:
            ran, steps = next(runs)
            header = {"world": spec, "participant": p.id, "condition": ran,
                      "person": p.described["person"], "seed": args.seed,
                      "hz": args.hz, "measures": dict(p.phases[name])}
            log = json_text({"header": header, "steps": steps}) + "\n"
            written[f"records/{p.id}_{_safe(name)}.json"] = log.encode("utf-8")
    write_study(out, written)
    for name, found in result.measures.items():
        test = found.test_json(design)
        said = ", ".join(f"{k}={test[k]:.4g}" for k in ("F", "chi2", "p")
                         if isinstance(test.get(k), float))
        print(f"{name}: {said or test.get('note', 'no test')}")
    shown_files = [name for name in written if not name.startswith("records/")]
    if args.records:
        shown_files.append(f"records/ ({len(written) - len(shown_files)} logs)")
    print(f"wrote {', '.join(str(out / name) for name in shown_files)}")
    return 0


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
