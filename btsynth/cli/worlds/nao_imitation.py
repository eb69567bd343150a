"""`btsynth simulate nao-imitation TREE`: NAO's imitation trials with one child.

Zheng et al. 2014 (../shared/papers/nao_imitation.txt, §III.B, Fig. 4): TREE is the
compiled trial flow (`btsynth compile domains/nao_imitation.ppddl`), run for each gesture
of `--gestures` (default: a sub-session, two of the four drawn at random) against the
kinematic child of `--child` in front of a Kinect, the PC/TC grader as the robot's
perception, NAO mirroring the child in the mirroring parts.  Prints what the robot says
and every trial (gesture, trial, score, what the child did), then per gesture the best
score and the mirroring's joint-range check.  `--world` replaces the world file
(bt_runtime/mocks/imitation/world.toml), `--json` writes the log of DESIGN.md §9, `--svg`
the timeline.
"""

from __future__ import annotations

import argparse

from btsynth.cli.files import read_labels, read_text, read_tree, write_json
from btsynth.cli.worlds import common, limits, shown, write_timeline
from btsynth.errors import BtsynthError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    common(parser, trace=False, world="NAO imitation world (bt_runtime/mocks/imitation/world.toml)",
           child="the simulated child: td, asd, or profile=...,age=...,skill=...,hand=... "
                 "(default: asd, drawn with --seed)")
    group = parser.add_argument_group("the trials")
    group.add_argument("--gestures", metavar="LIST",
                       help="NAO imitation: the gestures in order, comma-separated, of wave, "
                            "raise-one, raise-two, reach-out (default: two drawn, a "
                            "sub-session)")


def gestures_of(text: str | None, rng: object) -> tuple[str, ...]:
    """The `--gestures` list, or two of the four drawn with `rng`."""
    import numpy as np

    from bt_runtime.mocks.imitation.grader import GESTURES
    if text is None:
        assert isinstance(rng, np.random.Generator)
        return tuple(GESTURES[int(i)] for i in rng.permutation(len(GESTURES))[:2])
    names = tuple(g.strip().lower() for g in text.split(",") if g.strip())
    unknown = [g for g in names if g not in GESTURES]
    if unknown or not names:
        raise BtsynthError(f"--gestures {text}: the gestures are {', '.join(GESTURES)}")
    return names


def simulate(args: argparse.Namespace) -> int:
    """Run the trials and print them."""
    import numpy as np

    from bt_runtime.mocks.imitation import child as kid
    from bt_runtime.mocks.imitation.world import ImitationWorld, child_from_text
    from bt_runtime.world import simulate as tick_all

    tree = read_tree(args.tree, read_labels(args.labels))
    config = kid.load_config() if args.world is None else kid.load_config(
        read_text(args.world), str(args.world))
    seed = args.seed
    rng = np.random.default_rng(seed)
    gestures = gestures_of(args.gestures, rng)
    child = child_from_text(config, args.child or "asd", rng)
    world = ImitationWorld(config, child, gestures, rng)
    steps, _ = tick_all(tree, world, hz=args.hz, path=str(args.tree), limits=limits(args))
    about = child.as_json()
    print(f"NAO imitation: {shown(args.tree)}, seed {seed}; {str(about['profile']).upper()} "
          f"child, age {about['age']:.1f}, skill {about['skill']:.2f}, "
          f"{'right' if about['right_handed'] else 'left'}-handed; gestures "
          f"{', '.join(gestures)}")
    for line in transcript(world):
        print(line)
    if args.json:
        write_json(args.json, {"tree": shown(args.tree), "seed": seed, **world.header(),
                               "trials": [t.as_json() for t in world.trials],
                               "speech": [{"time": round(t, 3), "text": x}
                                          for t, x in sorted(world.speech)],
                               "violations": [{"time": round(t, 3), "what": w}
                                              for t, w in world.violations],
                               "steps": [s.as_json() for s in steps]})
    write_timeline(args, steps, "NAO imitation trials")
    return 0


def transcript(world: object) -> list[str]:
    """What the robot said and every trial, in time order; then per gesture its best."""
    from bt_runtime.mocks.imitation.world import ImitationWorld
    assert isinstance(world, ImitationWorld)
    events: list[tuple[float, int, str]] = [(t, 0, f'NAO: "{text}"') for t, text in world.speech]
    events += [(t, 1, what) for t, what in world.events if what.startswith("NAO demonstrates")]
    for trial in world.trials:
        lead = None if trial.onset is None else trial.onset - trial.you_do_it
        moved = "did not move" if lead is None else (
            f"{trial.variant}, moving {abs(lead):.1f} s "
            f"{'after' if lead >= 0 else 'before'} \"You do it!\"")
        extra = ", robot mirroring" if trial.mirrored else \
            f", {trial.extra:g} s more" if trial.extra else ""
        events.append((trial.end, 2, f"{trial.gesture} {trial.trial}{extra}: score "
                                     f"{trial.score:.2f} / 10 ({trial.band}); the child: "
                                     f"{moved}"))
    lines = [f"{t:7.1f} s  {text}" for t, _, text in sorted(events)]
    for gesture in world.gestures:
        trials = [t for t in world.trials if t.gesture == gesture]
        if not trials:
            lines.append(f"{gesture}: no trial")
            continue
        best = max(trials, key=lambda t: t.score)
        lines.append(f"{gesture}: {len(trials)} trials, best score {best.score:.2f} "
                     f"({best.trial}){', correct' if best.band == 'correct' else ''}")
    lines.append(f"protocol violations refused: {len(world.violations)}; mirrored "
                 f"{world.mirrored_frames} frames, {world.clamped_joints} joint values moved "
                 f"to NAO's range limits, {world.outside_range} outside it")
    return lines
