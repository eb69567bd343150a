"""`btsynth study NAME`: a paper's study, simulated and analysed (DESIGN.md §10).

Each study is a module of `btsynth.cli.studies` with its own options (`add_arguments`) and its
run (`study`); `STUDIES` names them.  Every study takes a seed and an output folder.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from pathlib import Path

from btsynth.cli.arguments import seed
from btsynth.cli.commands import Commands

STUDIES: dict[str, str] = {"aba": "btsynth.cli.studies.aba", "gobot": "btsynth.cli.studies.gobot",
                           "within": "btsynth.cli.studies.within",
                           "gobot-loop": "btsynth.cli.studies.gobot_loop",
                           "nao-imitation": "btsynth.cli.studies.nao_imitation",
                           "nao-prompting": "btsynth.cli.studies.nao_prompting"}
"""`btsynth study NAME` → the module that runs that study."""


def register(commands: Commands, argv: Sequence[str] = ()) -> None:
    parser = commands.add_parser(
        "study", help="run a paper's study in simulation and analyse it",
        description="Run the study of one of the papers with simulated participants, "
                    "analyse it as the paper did, and write results.json, the figures and "
                    "report.md into --out.")
    studies = parser.add_subparsers(dest="study", metavar="NAME", required=True)
    if "study" not in argv:
        return  # the studies' own options matter only to `btsynth study` (and its --help)
    for name in sorted(STUDIES):
        module = importlib.import_module(STUDIES[name])
        sub = studies.add_parser(name, help=module.__doc__.splitlines()[0] if module.__doc__
                                 else None)
        sub.add_argument("--seed", type=seed, default=0, help="the study's seed (default 0)")
        sub.add_argument("--out", type=Path, required=True, metavar="DIR",
                         help="the folder to write results.json, figures and report.md to "
                              "(written as a whole; a folder of other files, or of a "
                              "study's files since changed, is refused)")
        sub.add_argument("--force", action="store_true",
                         help="replace --out even when it holds files a study did not "
                              "write, or has changed since")
        module.add_arguments(sub)
        sub.set_defaults(run=module.study)
