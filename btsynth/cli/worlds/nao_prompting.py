"""`btsynth simulate nao-prompting TREE`: one child's storytelling session with NAO.

Baraka et al. (../shared/papers/nao_prompting.txt): TREE is the compiled prompting tree
(`btsynth compile domains/nao_prompting.ppddl`); the session tree (`--session`, default
domains/nao_prompting_session.xml, Fig. 3's timeline) runs it as its `Prompting` SubTree
for every JATT and NAME task, in the world of `--world` (default
domains/nao_prompting_world.toml: the robot, the screens, the child, the Wizard).  Prints
the robot log the paper kept (§4.2): every press with its time, phase, task, mode, level,
screen and hit or timeout; then the assessment's samples, the profile eq. (1) estimated
from them beside the child's true one, and per mode the hit rate, presses to a hit and mean
level.  `--json` writes the log of DESIGN.md §9 (the world's parameters, the robot log, the
events, a record per tick), `--svg` the session's timeline.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from btsynth.cli.files import read_labels, read_text, read_tree, write_json
from btsynth.cli.worlds import bundled, common, limits, shown, write_timeline

SESSION = "nao_prompting_session.xml"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    common(parser, trace=False,
           world="NAO prompting world (bt_runtime/mocks/nao_prompting_world.toml)",
           child="the simulated child's true profile, f_jatt=L,f_name=L with levels 1-5 "
                 "(default: drawn from the world's population with --seed)")
    group = parser.add_argument_group("the session")
    group.add_argument("--session", type=Path, metavar="FILE",
                       help="NAO prompting: the session tree that runs TREE as its "
                            "Prompting SubTree (default domains/nao_prompting_session.xml)")
    group.add_argument("--first-mode", choices=("exploit", "explore"),
                       help="NAO prompting: the main phase's first mode (default: drawn)")
    group.add_argument("--first-screen", choices=("left", "right"),
                       help="NAO prompting: the assessment's first JATT screen (default: "
                            "drawn)")


def simulate(args: argparse.Namespace) -> int:
    """Run one child's session and print the robot's log."""
    from bt_runtime.mocks.nao_prompting import parse_child, run_session, simulation_json
    from bt_runtime.mocks.nao_world import World, load_world

    prompting = read_tree(args.tree, read_labels(args.labels))
    session_path: Path = args.session or bundled(SESSION)
    session = read_tree(session_path)
    world = load_world() if args.world is None else load_world(read_text(args.world),
                                                               str(args.world))
    if args.hz != 10.0:
        world = World(dict(world.session, hz=float(args.hz)), world.robot, world.lines,
                      world.story, world.population, world.child, world.wizard)
    profile = None if args.child is None else parse_child(args.child)
    seed = args.seed
    record = bool(args.json or args.svg)
    mock, steps = run_session(prompting, session, world, profile=profile, seed=seed,
                              first_mode=args.first_mode, first_screen=args.first_screen,
                              record=record, path=str(session_path), limits=limits(args))
    log = simulation_json(mock, steps) if record else mock.log()
    given = "given" if profile is not None else "drawn from the population"
    print(f"NAO prompting: {shown(args.tree)} in {shown(session_path)}, seed {seed}; child "
          f"f_jatt={log['true_profile']['jatt']} f_name={log['true_profile']['name']} "
          f"({given}); first mode {log['first_mode']}, first screen {log['first_screen']}")
    for line in robot_log(log):
        print(line)
    if args.json:
        write_json(args.json, {"tree": shown(args.tree), "session": shown(session_path),
                               "seed": seed, **log})
    write_timeline(args, steps, "NAO prompting session")
    return 0


def robot_log(log: dict[str, Any]) -> list[str]:
    """The robot log as text: a line per press, then the profile and the measures."""
    lines = [f"{'time':>8}  {'phase':<10}  {'task':<4}  {'mode':<7}  {'screen':<6}  level  "
             "outcome"]
    for trial in log["trials"]:
        presses = trial["presses"]
        if not presses:
            lines.append(f"{'':>8}  {trial['phase']:<10}  {trial['task'].upper():<4}  "
                         f"{trial['mode']:<7}  {trial['screen'] or '-':<6}  -      "
                         f"{trial['outcome']}")
        for press in presses:
            outcome = "hit" if press["outcome"] == "hit" else "timeout"
            lasted = press["end"] - press["time"]
            lines.append(f"{press['time']:>6.1f} s  {trial['phase']:<10}  "
                         f"{trial['task'].upper():<4}  {trial['mode']:<7}  "
                         f"{trial['screen'] or '-':<6}  p{press['level']}     {outcome} "
                         f"({lasted:.1f} s)")
    samples, profile, true = log["samples"], log["profile"], log["true_profile"]
    if profile is not None:
        lines.append(f"assessment: JATT {samples['jatt']}, NAME {samples['name']} -> "
                     f"profile by eq. (1) JATT {profile['jatt']}, NAME {profile['name']} "
                     f"(true: JATT {true['jatt']}, NAME {true['name']})")
    for mode in ("assess", "exploit", "explore"):
        trials = [t for t in log["trials"] if t["mode"] == mode]
        if not trials:
            continue
        hits = [t for t in trials if t["outcome"] == "hit"]
        levels = [p["level"] for t in trials for p in t["presses"]]
        to_hit = sum(len(t["presses"]) for t in hits) / len(hits) if hits else None
        lines.append(f"{mode}: {len(trials)} sequences, a hit in {len(hits)} "
                     f"({len(hits) / len(trials):.0%}), "
                     f"{'-' if to_hit is None else f'{to_hit:.2f}'} presses to a hit, "
                     f"mean level {sum(levels) / len(levels) if levels else 0:.2f}")
    state = "completed" if log["completed"] else "not completed"
    lines.append(f"{state} after {log['duration_s']:.1f} s "
                 f"({sum(len(t['presses']) for t in log['trials'])} presses)")
    return lines
