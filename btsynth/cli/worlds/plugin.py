"""`btsynth simulate package.module:Name TREE`: a world of the user's own.

WORLD names a subclass of `bt_runtime.world.World` (DESIGN.md §9) as `package.module:Name`
(importable from the current folder, as `python -m` finds modules) or as the name of an
entry point in the `btsynth.worlds` group of an installed package.  Its parameters are its
`defaults` (TOML) with `--world FILE` and each `--set KEY=VALUE` merged over them, checked
key by key; the simulated person is drawn from the seed (`draw_person`) unless `--person`
gives it.  Prints a line per tick and the world's measures; `--json` writes the log,
`--svg` the timeline.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from btsynth.cli.files import read_labels, read_text, read_tree, write_json
from btsynth.cli.worlds import WORLDS, common, limits, shown, write_timeline
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    from bt_runtime.parameters import Parameters
    from bt_runtime.world import World

GROUP = "btsynth.worlds"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    common(parser, world="world (its `defaults`)",
           duration="default: until the world is over")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="one parameter, in TOML (child.patience=4, name=\"x\"); after "
                             "--world; repeatable")
    parser.add_argument("--person", metavar="JSON",
                        help="the simulated person, as the world's draw_person gives it "
                             "(default: drawn with --seed)")


def world_class(spec: str) -> type[World]:
    """The World subclass `spec` names: `package.module:Name` or an entry point's name."""
    import inspect

    from bt_runtime.world import World

    if ":" in spec:
        module_name, _, attribute = spec.partition(":")
        if not module_name.strip() or not attribute.strip():
            raise BtsynthError(f"{spec}: write package.module:Name (a module, a colon, and "
                               "the bt_runtime.world.World subclass it defines)")
        if os.getcwd() not in sys.path:  # as `python -m` and uvicorn find an app
            sys.path.insert(0, os.getcwd())
        try:
            module = importlib.import_module(module_name)
            found = getattr(module, attribute, None)
        except Exception as error:  # the user's module, whatever it raises on import
            raise BtsynthError(f"{spec}: cannot import {module_name}: "
                               f"{type(error).__name__}: {error}") from None
        if found is None:
            raise BtsynthError(f"{spec}: {module_name} has no {attribute}")
    else:
        from importlib.metadata import entry_points
        points = {p.name: p for p in entry_points(group=GROUP)}
        if spec not in points:
            installed = ", ".join(sorted(points)) or "none installed"
            raise BtsynthError(f"{spec}: no such world: the bundled worlds are "
                               f"{', '.join(sorted(WORLDS))}; a world of your own is "
                               f"package.module:Name or a {GROUP} entry point ({installed})")
        try:
            found = points[spec].load()
        except Exception as error:  # the user's package, whatever it raises on import
            raise BtsynthError(f"{spec}: the entry point {points[spec].value} cannot be "
                               f"loaded: {error}") from None
    if not (isinstance(found, type) and issubclass(found, World)):
        raise BtsynthError(f"{spec}: {found!r} is not a bt_runtime.world.World subclass")
    if found is World:
        raise BtsynthError(f"{spec}: World is the base class itself: name a subclass of "
                           "bt_runtime.world.World that defines its abstract methods")
    if inspect.isabstract(found):
        missing = ", ".join(sorted(getattr(found, "__abstractmethods__", ())))
        raise BtsynthError(f"{spec}: {found.__qualname__} is abstract (it does not define "
                           f"{missing}): name a subclass of bt_runtime.world.World that "
                           "defines them")
    return found


def parameters(cls: type[World], spec: str, world: Path | None,
               sets: Sequence[str]) -> Parameters:
    """The world's defaults with `--world` and every `--set` merged over them."""
    from bt_runtime.parameters import Source, load

    more = []
    for i, text in enumerate(sets, 1):
        key, sep, value = text.partition("=")
        if not sep or not key.strip():
            raise BtsynthError(f"--set {text}: write KEY=VALUE (e.g. --set child.patience=4)")
        more.append(Source(f"{key.strip()} = {value.strip()}\n", f"--set #{i}"))
    user = None if world is None else Source(read_text(world), str(world))
    return load(Source(cls.defaults, f"{spec} (its defaults)"), user, more=more)


def person_of(text: str | None, cls: type[World], params: Parameters,
              rng: Any) -> Mapping[str, object]:
    if text is None:
        return cls.draw_person(params, rng)
    from btsynth.precision import JSONInputError, read_json
    try:
        found = read_json(text)
    except JSONInputError as error:
        raise BtsynthError(f"--person: {error.message}") from None
    if not isinstance(found, dict):
        raise BtsynthError("--person: a JSON object, as the world's draw_person gives it")
    return found


def simulate(args: argparse.Namespace) -> int:
    """Run TREE in the user's world and print it tick by tick."""
    import numpy as np

    from bt_runtime.engine import describe
    from bt_runtime.world import run, start

    spec: str = args.world_spec
    cls = world_class(spec)
    params = parameters(cls, spec, args.world, args.set)
    tree = read_tree(args.tree, read_labels(args.labels))
    rng = np.random.default_rng(args.seed)
    person_rng, world_rng = rng.spawn(2)
    person = person_of(args.person, cls, params, person_rng)
    world = cls(params, world_rng, person)  # type: ignore[call-arg]
    bounds = limits(args)
    engine = start(tree, world, hz=args.hz, path=str(args.tree), limits=bounds)
    ticks = None if args.duration is None else max(1, round(args.duration * args.hz))
    steps = run(engine, world, max_ticks=ticks, limits=bounds)
    width = max(4, len(str(len(steps) - 1)))
    print(f"{spec}: {shown(args.tree)}, seed {args.seed}; person {json.dumps(person)}")
    print(f"{'tick':>{width}}  {'time':>7}  {'status':<7}  {'actions':<24}  true atoms")
    for step in steps:
        actions = " ".join(step.actions) or "-"
        print(f"{step.tick:>{width}}  {step.time:>5.1f} s  {step.status!s:<7}  "
              f"{actions:<24}  {' '.join(step.true_atoms)}")
        if args.trace:
            for line in describe(step.record, engine.nodes):
                print("    " + line)
    measures = dict(world.measures(steps))
    said = ", ".join(f"{k} {v:.4g}" for k, v in measures.items())
    print(f"{len(steps)} ticks at {args.hz:g} Hz" + (f"; {said}" if said else ""))
    if args.json:
        write_json(args.json, {"header": {"world": spec, "tree": shown(args.tree),
                                          "seed": args.seed, "hz": args.hz,
                                          "person": dict(person), "params": params.data,
                                          **world.header()},
                               "measures": measures,
                               "steps": [step.as_json() for step in steps]})
    write_timeline(args, steps, f"{args.tree.name} in {spec}, seed {args.seed}")
    return 0

