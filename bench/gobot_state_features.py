"""Which richer GoBot state passes the GoBot loop's Markov check?  (Issue 23, part 5.)

    .venv/bin/python bench/gobot_state_features.py 60 200

Offline, from logged steps: SESSIONS sessions of the study's trees (control, M-BT, S-BT as
the paper ran them, the loop's world stream) and PHASES phases of a random robot (the loop's
explore stream).  Each decision's state, the paper's zone and motion atoms, gets candidate
features computed from the steps (`last`: the robot's previous action; `band`: the tracked
distance in six bands; `zone2`: solitary play split at 2.5 m; `walk:D`: the tracked child
moved more than D m over the last second); `bt_study.gobot_loop.markov` compares the two
samples per (state, action) with at least 100 (and 30) decisions in both.  Fewer states
compared is less power: read "differ" against "of".  The world's `(infant-walking)` is
`walk:0.2` (sensing.motion_floor per frame over one second).
"""
import math, sys
from collections import Counter
import numpy as np
from bt_runtime.mocks.gobot_config import load_world
from bt_runtime.spec import from_xml
from bt_study.gobot import run_study, CONTROL, MANUAL, SYNTHESIZED
from bt_study.within import Condition
from bt_study.gobot_loop import (run_random, _stream, Sample, markov, short, WORLD, EXPLORE)
from bt_study.models import Compiler
from bt_study.design import sample_participants
from bt_runtime.mocks.gobot_population import sample_child
from bt_synth import fit as fitting
from bt_synth.fit import Transition

SESS, PHASES = int(sys.argv[1]), int(sys.argv[2])
world = load_world()
text = open("domains/gobot.ppddl").read()
written = Compiler(text, "domains/gobot.ppddl").written()
manual = from_xml(open("domains/gobot_manual.xml").read(), "m")
actions = [a.text for a in written.run.grounding.actions]

def steps_of(run):
    return [{"true_atoms": list(s.true_atoms), "actions": list(s.actions), "status": str(s.status)} for s in run.steps]

def dist(s):
    t = s.state["tracked"]
    (rx, ry), (cx, cy) = t["robot"], t["child"]
    return math.hypot(cx - rx, cy - ry)

def feats(run):
    """per decision: (step index, atoms, action, next atoms, next index)"""
    ds = fitting.decisions(steps_of(run), "x")
    out = []
    for k, d in enumerate(ds):
        i = int(d.where.split("step ")[-1])
        out.append((i, d))
    return out

BANDS = (0.5, 0.91, 1.37, 1.83, 2.5)
def band(x):
    return sum(x >= b for b in BANDS)

def moved(run, i, window, th):
    """The tracked child moved more than `th` m over the last `window` ticks."""
    j = max(0, i - window)
    a, b = run.steps[j].state["tracked"]["child"], run.steps[i].state["tracked"]["child"]
    return math.hypot(a[0]-b[0], a[1]-b[1]) > th

def transitions(run, kind):
    fs = feats(run)
    out = []
    prev = "none"
    for k, (i, d) in enumerate(fs):
        ok = len(d.actions) == 1 and d.next_true_atoms is not None and not d.cut
        if not ok:
            prev = d.actions[0] if d.actions else prev
            continue
        a = d.actions[0]
        nxt = fs[k + 1][0] if k + 1 < len(fs) else len(run.steps) - 1
        s, t = set(d.true_atoms), set(d.next_true_atoms)
        if "last" in kind:
            s.add(f"(last {prev})"); t.add(f"(last {a})")
        if "band" in kind:
            s.add(f"(band {band(dist(run.steps[i]))})"); t.add(f"(band {band(dist(run.steps[nxt]))})")
        if "zone2" in kind:  # SP split at 2.5 m only
            s.add(f"(far {dist(run.steps[i]) > 2.5})"); t.add(f"(far {dist(run.steps[nxt]) > 2.5})")
        if "walk" in kind:
            th = float(kind.split("walk:")[1])
            s.add(f"(walk {moved(run, i, 10, th)})"); t.add(f"(walk {moved(run, nxt, 10, th)})")
        out.append(Transition(tuple(sorted(s)), a, tuple(sorted(t)), "", None))
        prev = a
    return out

runs_study, runs_random = [], []
conditions = [Condition(CONTROL, None), Condition(MANUAL, manual), Condition(SYNTHESIZED, written.tree)]
run_study(conditions, world, participants=SESS, seconds=300.0, hz=10.0,
          keep=lambda c, r: runs_study.append(r), rng=_stream(0, WORLD), prefix="W")
people_rng, explore_rng = _stream(0, EXPLORE).spawn(2)
people = sample_participants(lambda g: sample_child(world, g), PHASES, people_rng)
for child, stream in zip(people, explore_rng.spawn(PHASES)):
    w, p = stream.spawn(2)
    runs_random.append(run_random(actions, world, child, w, p, 300.0, 10.0))
print("runs", len(runs_study), len(runs_random), "state recorded:", runs_study[0].steps[0].state is not None, flush=True)
for kind in ["", "last", "band", "walk:0.05", "zone2", "last+band", "last+walk:0.05",
             "band+walk:0.05", "last+band+walk:0.05", "walk:0.2", "walk:0.1"]:
    a = [t for r in runs_study for t in transitions(r, kind)]
    b = [t for r in runs_random for t in transitions(r, kind)]
    A = Sample("a", "", tuple(a), None); B = Sample("b", "", tuple(b), None)
    for least in (100, 30):
        m = markov(A, B, least)
        print(f"{kind or 'paper':16} ≥{least:3}: {m.different:3} of {m.compared:3} differ, mean tv {m.mean_tv if m.mean_tv is not None else float('nan'):.3f}  (n {len(a)}/{len(b)}, states {len({frozenset(t.true_atoms) for t in a+b})})", flush=True)
