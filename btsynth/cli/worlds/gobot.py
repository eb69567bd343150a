"""`btsynth simulate gobot TREE`: the GoBot world, a TurtleBot2 and a child at play.

The world of `bt_runtime.mocks.gobot` (GoBot paper §3: Kobuki base, LIDAR stop, overhead
tracking, the paper's zones and motion floor, a simulated child), its parameters from
`--world FILE` merged over the documented defaults.  Prints one line per simulated second
(zone, child's motion, action running, tracked distance, what the child does) and a last
line with the paper's measures; `--json` writes the log of DESIGN.md §9 (positions every
tick), `--svg` the play space from above with both paths above the timeline.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from btsynth.cli.files import read_labels, read_text, read_tree, write
from btsynth.cli.worlds import common, limits

if TYPE_CHECKING:
    from bt_runtime.mocks.gobot import GobotRun
    from bt_runtime.mocks.gobot_config import World

DURATION = 300.0  # s: one phase of the paper's study (§4)
# The paper's abbreviations (§3.2), for the per-second lines and the picture's legend.
SHORT = {
    "(infant-robot-distance direct-social-interaction)": "DSI",
    "(infant-robot-distance social-interaction)": "SI",
    "(infant-robot-distance solitary-play)": "SP",
    "(infant-activity moving-toward)": "MT", "(infant-activity moving-away)": "MA",
    "(infant-activity stationary)": "S",
    "(follow)": "F", "(keep-away)": "KA", "(bubbles)": "B", "(lights)": "L", "(sounds)": "S",
    "(keep-away-bubbles)": "KA+B", "(follow-sounds)": "F+S", "(bubbles-lights-sounds)": "B+L+S",
    "(drive-forward)": "forward", "(turn-away)": "turn-away",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    common(parser, picture="the GoBot picture",
           world="GoBot world (bt_runtime/mocks/gobot_world.toml)",
           duration=f"default {DURATION:g}, one phase of the study",
           child="the simulated child: key=value traits (age=3.5,seed=7, ...) (default: "
                 "drawn from the world's population with --seed)")


def load(path: Path | None) -> World:
    """The GoBot world, with `path`'s TOML merged over the defaults."""
    from bt_runtime.mocks.gobot_config import load_world
    return load_world() if path is None else load_world(read_text(path), str(path))


def simulate(args: argparse.Namespace) -> int:
    """Run TREE in the GoBot world and print it second by second."""
    import numpy as np

    from bt_runtime.engine import describe
    from bt_runtime.mocks.gobot import GobotRun, GobotWorld
    from bt_runtime.mocks.gobot_log import log_json, run_svg
    from bt_runtime.mocks.gobot_population import child_from_text
    from bt_runtime.world import simulate as tick_all
    from bt_study.gobot_measures import measure

    world = load(args.world)
    labels = read_labels(args.labels)
    tree = read_tree(args.tree, labels)
    seed = args.seed
    seconds = DURATION if args.duration is None else args.duration
    rng = np.random.default_rng(seed)
    child = child_from_text(args.child, world, rng)
    bounds = limits(args)
    mock = GobotWorld(world, child, rng, seconds=seconds, hz=args.hz, path=str(args.tree),
                      max_steps=bounds.steps)
    steps, engine = tick_all(tree, mock, hz=args.hz, path=str(args.tree), limits=bounds)
    run = GobotRun(tuple(steps), world, child, args.hz, seconds, mock.kid.steps, mock.carry())
    measures = measure(run)
    kid = child.as_json()
    print(f"child: {kid['age']:.1f} years, walks {kid['speed']:.2f} m/s in steps of "
          f"{kid['step_length']:.2f} m, interest in robot {kid['interest_robot']:.2f}, "
          f"motion {kid['interest_motion']:.2f}, bubbles {kid['interest_bubbles']:.2f}, "
          f"lights {kid['interest_lights']:.2f}, sounds {kid['interest_sounds']:.2f}")
    print(f"{'time':>7}  zone  motion  {'action':<9}  distance  {'robot (x, y)':<13}  "
          f"{'child (x, y)':<13}  child")
    per_second = max(1, round(args.hz))
    for step in run.steps:
        if args.trace:
            for line in describe(step.record, engine.nodes):
                print("    " + line)
        if step.tick % per_second == 0:
            print(_line(step.time, step.true_atoms, step.actions, step.state or {}))
    print(summary(run, measures))
    if args.json:
        write(args.json, log_json(run, {"seed": seed, "tree": str(args.tree),
                                        "child_text": args.child}))
    if args.svg:
        title = args.title or f"{args.tree.name} in the GoBot world, seed {seed}"
        write(args.svg, run_svg(run, title, {v: k for k, v in SHORT.items()
                                             if k.startswith("(") and "-distance" not in k
                                             and "activity" not in k},
                                start=args.window_from, end=args.window_to))
    return 0


def _line(time: float, atoms: tuple[str, ...], actions: tuple[str, ...],
          state: Mapping[str, object]) -> str:
    zone = next((SHORT[a] for a in atoms if "distance" in a), "?")
    motion = next((SHORT[a] for a in atoms if "activity" in a), "?")
    action = " ".join(SHORT.get(a, a) for a in actions) or "-"
    tracked, robot, child = state.get("tracked"), state.get("robot"), state.get("child")
    distance = "?"
    if isinstance(tracked, dict):
        (rx, ry), (cx, cy) = tracked["robot"], tracked["child"]
        distance = f"{math.hypot(cx - rx, cy - ry):.2f} m"
    where = [f"({b['x']:.2f}, {b['y']:.2f})" if isinstance(b, dict) else "?"
             for b in (robot, child)]
    doing = str(state.get("child_state", "")).replace(":", " → ")
    return (f"{time:>5.0f} s  {zone:<4}  {motion:<6}  {action:<9}  {distance:>8}  "
            f"{where[0]:<13}  {where[1]:<13}  {doing}")


def summary(run: GobotRun, measures: Any) -> str:
    """The last line: the paper's measures of the run, and how long each action ran."""
    counts: dict[str, int] = {}
    for step in run.steps:
        for action in step.actions:
            counts[action] = counts.get(action, 0) + 1
    ticks = len(run.steps)
    shares = ", ".join(f"{SHORT.get(a, a)} {100 * n / ticks:.0f}%"
                       for a, n in sorted(counts.items(), key=lambda x: (-x[1], x[0])))
    return (f"{run.seconds:g} s at {run.hz:g} Hz ({ticks:,} ticks): mean distance "
            f"{measures.mean_distance:.2f} m, ambulatory movement {measures.ambulatory:.1f} m, "
            f"{measures.steps} steps, {measures.time_near:.1f} s at SI or closer; "
            f"actions: {shares or 'none'}")
