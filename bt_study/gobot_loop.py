"""Closing GoBot's loop: the study's sessions → `fit` → recompile → the refit tree, held out.

The GoBot paper ends (§6.2): "we only had limited data to inform the synthesis of the S-BT
... In future work, we aim to incorporate the data collected from our evaluation sessions
... to more accurately represent the reality of the child mobility domain".  This study
does that in the simulated world (`bt_runtime.mocks.gobot`):

1. **Sessions as the paper ran them** (§4, §4.2; `bt_study.gobot`): each simulated child
   plays control, M-BT and S-BT phases back to back in a Latin-square order.  Each tree
   phase's log becomes transitions with `bt_synth.fit.from_steps` (one decision while the
   root is RUNNING: from the atoms when the action started to those after it ended); the
   control phase ticks no action and gives none.  A tree gives data only on the (state,
   action) pairs it takes: every other `probabilistic` of the model keeps its written
   numbers (`coverage` says which tree informs which branch).
2. **For each N** of `sessions` (nested: the first N sessions of one stream), fit the
   model's probabilities to the first N sessions (`bt_synth.fit`, Dirichlet prior),
   rewrite the file in place (`fit.rewrite`), recompile it (`bt_synth.pipeline`) and
   compare the refit tree with the S-BT under the fitted model (`bt_synth.diff.behaviour`).
3. **The world's numbers**: what `fit` estimates is the frequency of each branch among the
   transitions it explains.  Measured on a large sample of further sessions of the same
   study (the limit the fitted numbers approach as N grows) and on a robot that picks a
   uniformly random action at every decision (every branch gets data).  If the discretized
   state were Markov in this world, both samples would show the same successor
   distribution for every (state, action); `markov` says how far apart they are.
4. **Held out**: a fixed set of new children (the same for every N, spawned from the seed)
   meets every tree — the inactive robot, the M-BT, the S-BT, each refit tree, and the trees
   compiled from the world's numbers — each in a fresh phase with the same random stream
   per child (common random numbers: the child, its start and its draws are the same in
   every condition, so the paired differences come from the trees).  Measures as the
   paper's (`bt_study.gobot_measures`), and the model's own reward measured in the world:
   the share of decisions after which the child moves toward the robot, less the share
   after which it moves away — beside what the tree's own model expected of those very
   decisions (`expected_approach`).  Each tree against the S-BT: paired t (Tukey with two
   conditions), Wilcoxon signed-rank and the paper's counts (`bt_study.stats`).

Randomness: one `numpy.random.Generator(seed)` and its spawned streams, in a fixed layout:
0 and 1 are exactly `bt_study.gobot.plan`'s (so the sessions are those of `btsynth study
gobot --no-lidar --seed S`, the first N of them for N participants), 2 the held-out
children, 3 the world's sample of sessions, 4 the random robot.  Same seed, same results.
"""

from __future__ import annotations

import json
import math
import re
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from bt_runtime.engine import Leaf
from bt_runtime.mocks.gobot import (
    LAST_ACTIONS,
    MOTIONS,
    WALKING,
    ZONES,
    GobotRun,
    GobotWorld,
)
from bt_runtime.mocks.gobot_config import World
from bt_runtime.mocks.gobot_population import Child, sample_child
from bt_runtime.spec import Node, Tree, control, leaf, model_id, to_xml
from bt_runtime.world import simulate
from bt_study.design import Progress, no_progress, sample_participants
from bt_study.errors import StudyError
from bt_study.gobot import CONTROL, COUNTS, MANUAL, MEASURES, SYNTHESIZED, run_study
from bt_study.gobot_loop_results import (
    AWAY,
    RANDOM_ROBOT,
    STUDY_TREES,
    TOWARD,
    BranchFit,
    BySample,
    Coverage,
    CoveredNode,
    Decisions,
    Errors,
    Expected,
    FitResult,
    Frequency,
    HeldChild,
    HeldOut,
    Limits,
    LoopResult,
    Markov,
    MarkovPair,
    NodeFit,
    Paired,
    Recorded,
    RefitTree,
    RobustTree,
    StateAction,
    StudyInfo,
    Successors,
    Summary,
    TooFew,
    TreeSource,
    Values,
    WorldSample,
)
from bt_study.gobot_measures import PhaseMeasures, run_phase
from bt_study.models import Compiler, Model
from bt_study.stats import count_paired, describe, signed_rank, tukey_paired
from bt_study.within import Condition
from bt_synth import diff, robust
from bt_synth import fit as fitting
from bt_synth.fit import Fit, Transition
from bt_synth.model_numbers import Catalogue
from bt_synth.options import Options
from bt_synth.pipeline import RobustCompiled
from btsynth.precision import json_text
from ppddl.ast import FluentValue
from ppddl.printer import print_effect

SESSIONS = (1, 3, 11, 30)
"""The issue's session counts: one child, a few, the paper's 11, about three studies."""
CHILDREN = 30
"""Held-out children (more than the paper's 11: the comparison is paired and simulated)."""
WORLD_SESSIONS = 300
"""Sessions of the world's sample under the study's trees: ten times the largest N (about
50,000 transitions).  With 100 the refit-N results are the same but the limit's tree is
another in two states (bench/RESULTS.md): close decisions need the large sample."""
EXPLORE_PHASES = 600
"""Five-minute phases of the random robot: about 57,000 decisions, ~800 per (state, action)."""
TRAINING, HELD_OUT, WORLD, EXPLORE = 0, 2, 3, 4  # the seed's streams (1: training phases)
LIMIT, RANDOM = "limit", "random"
WRITTEN = "written"
"""The written model's own tree, held out where the S-BT is another model's (`--sbt`)."""
STUDY_LIMIT, EXPLORED = "refit-limit", "refit-random"
"""The trees compiled from the world's numbers: under the study's trees (the refit trees'
limit as N grows) and under the random robot (every branch measured)."""
MIN_COMPARED = 100
"""Decisions of one (state, action) in each sample for the Markov comparison."""
SHORT = {  # the paper's abbreviations of the conditions (§3.2)
    "(infant-robot-distance direct-social-interaction)": "DSI",
    "(infant-robot-distance social-interaction)": "SI",
    "(infant-robot-distance solitary-play)": "SP",
    "(infant-activity moving-toward)": "MT", "(infant-activity moving-away)": "MA",
    "(infant-activity stationary)": "S",
    WALKING: "W",  # domains/gobot_variant.ppddl: the child is walking (a bout)
}
ACTION_SHORT = {  # and of the actions; sounds is "S" there too, so the reports spell actions
    "(follow)": "F", "(keep-away)": "KA", "(bubbles)": "B", "(lights)": "L", "(sounds)": "S",
    "(keep-away-bubbles)": "KA+B", "(follow-sounds)": "F+S", "(bubbles-lights-sounds)": "B+L+S",
}
SHORT |= {  # domains/gobot_variant.ppddl: the robot's last action, as `after-KA+B`
    form: "after-" + ACTION_SHORT["(" + form.split()[1]] for form in LAST_ACTIONS}


def refit_name(n: int) -> str:
    return f"refit-{n}"


def robust_name(n: int) -> str:
    return f"robust-{n}"


# ---------------------------------------------------------------- the model, compiled


# ---------------------------------------------------------------- decisions in a log


def decisions(run: GobotRun, source: str) -> Decisions:
    """The decisions of a run, as `btsynth fit` reads its `simulate --json` log."""
    steps = [{"true_atoms": list(s.true_atoms), "actions": list(s.actions),
              "status": str(s.status)} for s in run.steps]
    transitions, skipped = fitting.from_steps(steps, source)
    return Decisions(tuple(transitions), dict(sorted(skipped.items())))


# ---------------------------------------------------------------- sessions as the paper's


Tick = Callable[[str], None]
"""One unit of work done, with its label (the study's progress)."""


def record_sessions(trees: Mapping[str, Tree | None], world: World, sessions: int,
                    rng: np.random.Generator, seconds: float, hz: float, tick: Tick,
                    prefix: str = "P") -> tuple[Recorded, ...]:
    """Run the sessions of `btsynth study gobot --no-lidar` (the same runner, the same
    streams, phase for phase) and keep each phase's decisions."""
    kept: list[tuple[str, Decisions]] = []
    digits = max(2, len(str(sessions)))

    def keep(condition: Condition, run: GobotRun) -> None:  # phases run participant by one
        ident = f"{prefix}{len(kept) // len(trees) + 1:0{digits}d}"
        kept.append((condition.name, decisions(run, f"{ident} {condition.name}")))

    def progress(done: int, total: int, label: str) -> None:
        if done:
            tick(label)

    conditions = [Condition(name, tree) for name, tree in trees.items()]
    result = run_study(conditions, world, participants=sessions, seconds=seconds, hz=hz,
                       progress=progress, keep=keep, rng=rng, prefix=prefix)
    out = []
    runs = iter(kept)
    for p in result.participants:
        phases = {}
        for name in p.order:
            ran, found = next(runs)
            assert ran == name
            phases[name] = found
        out.append(Recorded(p.id, p.person, p.order,
                            {c: _measures(p.phases[c]) for c in p.order}, phases))
    return tuple(out)


def _measures(values: Mapping[str, float]) -> PhaseMeasures:
    return PhaseMeasures(float(values["mean_distance"]), float(values["ambulatory"]),
                         int(values["steps"]), float(values["time_near"]))


# ---------------------------------------------------------------- the random robot


PICK = "RandomPick"


def random_robot(actions: Sequence[str]) -> Tree:
    """A tree that takes one of `actions` (PPDDL forms) at random at every decision: a
    fallback over (pick i → action i).  Pick 0 is ticked first at every decision and draws
    the choice."""
    leaves = [leaf("Action", model_id(a), a) for a in actions]
    picks = [Node(PICK, "Condition", str(i)) for i in range(len(actions))]
    root = control("Fallback", *(control("Sequence", p, a) for p, a in zip(picks, leaves)))
    models = tuple(sorted({(x.tag, x.kind) for x in leaves + picks}))
    return Tree((("RandomRobot", root),), "RandomRobot", models)


def run_random(actions: Sequence[str], world: World, child: Child,
               rng: np.random.Generator, picks: np.random.Generator, seconds: float,
               hz: float) -> GobotRun:
    """One phase of the random robot: the world draws from `rng`, the robot from `picks`."""
    tree = random_robot(actions)
    mock = GobotWorld(world, child, rng, seconds=seconds, hz=hz)
    registration = mock.registration()
    unknown = [a for a in actions if registration.find(a, "") is None]
    if unknown:
        raise StudyError(f"the random robot cannot run every action of the model: the "
                         f"GoBot world has no {', '.join(unknown)}")
    choice = [0]

    def pick(node: Leaf) -> bool:
        i = int(node.spec.name)
        if i == 0:
            choice[0] = int(picks.integers(len(actions)))
        return i == choice[0]

    registration.condition(PICK, pick)
    steps, _ = simulate(tree, mock, hz=hz, registration=registration)
    return GobotRun(tuple(steps), world, child, hz, seconds, mock.kid.steps, mock.carry())


# ---------------------------------------------------------------- the world's numbers


@dataclass(frozen=True)
class Sample:
    """A sample of the world's transitions, how it was drawn, and the fit of it."""

    name: str
    how: str
    transitions: tuple[Transition, ...]
    fit: Fit


def successors(transitions: Iterable[Transition]) -> dict[tuple[frozenset[str], str],
                                                           Counter[frozenset[str]]]:
    """(state, action) → how often each next state followed."""
    table: dict[tuple[frozenset[str], str], Counter[frozenset[str]]] = {}
    for t in transitions:
        key = (frozenset(t.true_atoms), t.action)
        table.setdefault(key, Counter())[frozenset(t.next_true_atoms)] += 1
    return table


def short(atoms: Iterable[str]) -> str:
    """`(infant-activity stationary), (… solitary-play)` → `SP·S` (zone first)."""
    names = sorted(atoms, key=lambda a: (a not in ZONES, a))
    return "·".join(SHORT.get(a, a) for a in names)


def markov(a: Sample, b: Sample, at_least: int = MIN_COMPARED) -> Markov:
    """How far the successor distribution of each (state, action) is apart in two samples:
    total variation distance and a χ² test of homogeneity, where both have `at_least`
    decisions.  A Markov state would give the same distribution under any policy."""
    from scipy.stats import chi2_contingency

    left, right = successors(a.transitions), successors(b.transitions)
    rows: list[MarkovPair] = []
    for key in sorted(set(left) & set(right), key=lambda k: (short(k[0]), k[1])):
        x, y = left[key], right[key]
        nx, ny = sum(x.values()), sum(y.values())
        if nx < at_least or ny < at_least:
            continue
        states = sorted(set(x) | set(y), key=short)
        tv = 0.5 * sum(abs(x[s] / nx - y[s] / ny) for s in states)
        table = np.array([[x[s] for s in states], [y[s] for s in states]], dtype=float)
        p = 1.0 if len(states) < 2 else float(chi2_contingency(table)[1])
        rows.append(MarkovPair(short(key[0]), key[1], (nx, ny), tv, p))
    return Markov((a.name, b.name), at_least, tuple(rows))


def structure(sample: Sample, model: Model) -> tuple[Successors, ...]:
    """Per (state, action) of the sample: its decisions, the share the written model can
    explain (successors its outcomes reach), and the world's successor distribution."""
    mdp = model.run.mdp
    index = {frozenset(mdp.true_atoms(s)): s for s in range(mdp.n_states)}
    actions = {x.text: i for i, x in enumerate(mdp.grounding.actions)}
    rows: list[Successors] = []
    table = successors(sample.transitions)
    for (state, action), counts in sorted(table.items(), key=lambda kv: (short(kv[0][0]),
                                                                         kv[0][1])):
        n = sum(counts.values())
        s, a = index.get(state), actions.get(action)
        allowed: set[frozenset[str]] = set()
        if s is not None and a is not None:
            row = mdp.P[a].getrow(s)
            allowed = {frozenset(mdp.true_atoms(int(j))) for j in row.indices[row.data > 0]}
        rows.append(Successors(
            short(state), action, n, sum(c for x, c in counts.items() if x in allowed) / n,
            {short(x): c / n for x, c in sorted(counts.items(), key=lambda kv: short(kv[0]))}))
    return tuple(rows)


# ---------------------------------------------------------------- which data informs what


def contexts(model: Model) -> dict[int, list[str]]:
    """Node index → the (state, action) pairs whose outcomes it decides, as `SP·S F`."""
    mdp, grounding = model.run.mdp, model.run.grounding
    catalogue = Catalogue(grounding)
    found: dict[int, list[str]] = {}
    for a, action in enumerate(grounding.actions):
        for s in range(mdp.n_states):
            if not mdp.available[a, s]:
                continue
            nodes = {node for o in catalogue.outcomes(a, mdp.states[s]) for node, _ in o.choices}
            for node in sorted(nodes):
                found.setdefault(node, []).append(f"{short(mdp.true_atoms(s))} {action.text}")
    return found


def policy_of(tree: Tree, mdp: Any, solution: Any) -> dict[str, str | None]:
    """The action `tree` ticks in every state of `mdp`, by state (`SP·S`)."""
    found = diff.behaviour(tree, tree, mdp, solution)
    return {short(row.true_atoms): row.a.action for row in found.states}


def coverage(model: Model, trees: Mapping[str, Tree]) -> Coverage:
    """Which (state, action) pairs each tree takes, and so which nodes its data informs."""
    mdp, solution = model.run.mdp, model.run.solution
    where = contexts(model)
    catalogue = Catalogue(model.run.grounding)
    pairs = {name: {f"{s} {a}" for s, a in policy_of(t, mdp, solution).items()
                    if a is not None} for name, t in trees.items()}
    nodes = []
    for index, states in sorted(where.items()):
        informs = {name: tuple(sorted(set(states) & taken)) for name, taken in pairs.items()}
        nodes.append(CoveredNode(index, _node_at(catalogue, index), tuple(states),
                                 {name: found for name, found in informs.items() if found}))
    return Coverage({n: tuple(sorted(p)) for n, p in pairs.items()}, tuple(nodes))


# ---------------------------------------------------------------- held out


@dataclass(frozen=True)
class Played:
    """One held-out phase: the paper's measures and the model's reward in the world."""

    measures: PhaseMeasures
    decisions: int
    toward: int
    away: int
    actions: Mapping[str, int]
    taken: Mapping[tuple[frozenset[str], str], int]  # (state, action) → decisions

    @property
    def approach(self) -> float | None:
        """Share of decisions followed by moving toward, less those followed by away."""
        return None if not self.decisions else (self.toward - self.away) / self.decisions

    def value(self, measure: str) -> float | None:
        if measure == "approach":
            return self.approach
        return float(self.measures.as_json()[measure])


HELD_MEASURES = MEASURES + ("approach",)


def held_out_children(world: World, seed: int, count: int) -> tuple[Child, ...]:
    """The held-out children: the seed's stream 2, first child stream."""
    return sample_participants(lambda g: sample_child(world, g), count,
                               _stream(seed, HELD_OUT, 0))


def play(tree: Tree | None, world: World, child: Child, rng: np.random.Generator,
         seconds: float, hz: float, source: str) -> Played:
    """One fresh phase of `tree` (None: the inactive robot) with `child`, measured."""
    phase = run_phase(tree, world, child, rng, seconds, hz, path=source)
    found = decisions(phase.run, source)
    count, toward, away = found.outcomes
    actions = Counter(t.action for t in found.transitions)
    taken = Counter((frozenset(t.true_atoms), t.action) for t in found.transitions)
    return Played(phase.measures, count, toward, away, dict(sorted(actions.items())),
                  dict(taken))


def expected_approach(model: Model, played: Played) -> float | None:
    """What `model` expects of the decisions of a phase: the mean, over the (state, action)
    pairs the tree took in the world, of P(moving toward next) − P(moving away next) — to
    set beside what the world gave (`Played.approach`).  Pairs outside the model are
    skipped."""
    mdp = model.run.mdp
    atoms = [frozenset(mdp.true_atoms(s)) for s in range(mdp.n_states)]
    index = {state: s for s, state in enumerate(atoms)}
    actions = {x.text: a for a, x in enumerate(mdp.grounding.actions)}
    gain = np.array([(TOWARD in x) - (AWAY in x) for x in atoms], dtype=float)
    total = weight = 0.0
    for (state, action), n in played.taken.items():
        s, a = index.get(state), actions.get(action)
        if s is None or a is None or not mdp.available[a, s]:
            continue
        total += n * float((mdp.P[a].getrow(s) @ gain)[0])
        weight += n
    return total / weight if weight else None


def held_out(conditions: Sequence[tuple[str, Tree | None]], world: World, seed: int,
             children: Sequence[Child], seconds: float, hz: float,
             tick: Tick) -> dict[str, tuple[Played, ...]]:
    """Every condition with every held-out child, fresh phases, child j's stream the same in
    every condition; a tree already played (the same XML) is not played again."""
    played: dict[str, tuple[Played, ...]] = {}
    by_tree: dict[str | None, tuple[Played, ...]] = {}
    for name, tree in conditions:
        key = None if tree is None else to_xml(tree)
        if key not in by_tree:
            rows = []
            for j, child in enumerate(children):
                rows.append(play(tree, world, child, _stream(seed, HELD_OUT, 1, j), seconds,
                                 hz, f"held-out {j + 1} {name}"))
                tick(f"held-out {j + 1} {name}")
            by_tree[key] = tuple(rows)
        else:
            for j in range(len(children)):
                tick(f"held-out {j + 1} {name} (the same tree as before)")
        played[name] = by_tree[key]
    return played


def compare(played: Mapping[str, Sequence[Played]], a: str, b: str
            ) -> dict[str, Paired | TooFew]:
    """Condition `a` against `b` on the held-out children, per measure: the paired mean
    difference (a − b), paired t, Wilcoxon signed-rank and the paper's count."""
    out: dict[str, Paired | TooFew] = {}
    for m in HELD_MEASURES:
        pairs = [(x.value(m), y.value(m)) for x, y in zip(played[a], played[b])]
        xs = [float(x) for x, y in pairs if x is not None and y is not None]
        ys = [float(y) for x, y in pairs if x is not None and y is not None]
        if len(xs) < 3:
            out[m] = TooFew(len(xs))
            continue
        data = {a: xs, b: ys}
        t = tukey_paired(data, [a, b])[0]
        relation = COUNTS[m][0] if m in COUNTS else COUNTS["ambulatory"][0]
        out[m] = Paired(len(xs), float(np.mean(xs)), float(np.mean(ys)), t,
                        _interval(t.diff, t.se, t.df), signed_rank(xs, ys),
                        count_paired(data, a, b, relation))
    return out


def _interval(mean: float, se: float, df: int) -> tuple[float | None, float | None]:
    from scipy.stats import t

    if not math.isfinite(se) or df < 1:
        return None, None
    half = float(t.ppf(0.975, df)) * se
    return mean - half, mean + half


def summarize(played: Sequence[Played]) -> Summary:
    """Descriptives of every measure, the decisions and the actions taken."""
    measures = {}
    for m in HELD_MEASURES:
        values = [v for v in (p.value(m) for p in played) if v is not None]
        measures[m] = describe(m, values) if values else None
    total: Counter[str] = Counter()
    for p in played:
        total.update(p.actions)
    decided = sum(total.values())
    return Summary(measures, sum(p.decisions for p in played),
                   {a: c / decided for a, c in sorted(total.items())} if decided else {})


# ---------------------------------------------------------------- one refit


@dataclass(frozen=True)
class Refit:
    """The model fitted to the first `sessions` sessions, its text and its compile."""

    sessions: int
    transitions: int
    fit: Fit
    model: Model
    robust: Model  # the fitted text compiled --robust with the fit's report
    tried: frozenset[tuple[str, str]]  # the (state `SP·S`, action) pairs of the data
    report: str  # the fit's report, as `btsynth fit --report` writes it


def refit(written: Model, path: str, transitions: Sequence[Transition], prior: float,
          sessions: int, options: Options = Options()) -> Refit:
    """Fit the written model's numbers to `transitions`, rewrite them in place, compile;
    and compile the fitted file for the worst case over the fit's intervals, as `btsynth
    fit … --report R.json` then `btsynth compile FITTED --robust R.json` do."""
    compiler = Compiler(written.text, path, options, base=written)
    found, model = compiler.refit(transitions, prior)
    report = json_text(found.as_json()) + "\n"  # as `fit --report` writes it, read back
    robust = compiler.robust(model.text, json.loads(report), f"the fit of {sessions} "
                             f"session{'s' if sessions != 1 else ''}")
    tried = frozenset((short(t.true_atoms), t.action) for t in transitions)
    return Refit(sessions, len(transitions), found, model, robust, tried, report)


def branches(found: Fit, world: BySample[Fit], where: Mapping[int, list[str]],
             cover: Coverage) -> tuple[NodeFit, ...]:
    """Per node and branch: written, fitted, interval, and each world sample's frequency
    among the transitions it explains (with its interval)."""
    worlds = [{n.node.index: n for n in f.nodes} for f in world.values()]
    rows = []
    for n in found.nodes:
        categories = []
        for i, c in enumerate(n.categories):
            if c.number is None:
                continue
            effect = n.node.source.branches[c.number.branch or 0].effect
            frequencies = []
            for nodes in worlds:
                w = nodes[n.node.index]
                wc = w.categories[i]
                frequencies.append(None if not w.has_data else Frequency(
                    wc.count / w.observations, w.observations,
                    (_finite(wc.low), _finite(wc.high))))
            categories.append(BranchFit(
                c.number.line, c.number.col,
                "" if isinstance(effect, FluentValue) else _outcome(print_effect(effect)),
                c.number.written, float(c.number.value), c.count, c.estimate,
                (_finite(c.low), _finite(c.high)), c.text, BySample(*frequencies)))
        rows.append(NodeFit(f"{n.node.span.line}:{n.node.span.column}", n.node.action,
                            n.observations, tuple(where.get(n.node.index, [])),
                            cover.informs(n.node.index), tuple(categories)))
    return tuple(rows)


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _outcome(effect: str) -> str:
    """A branch's effect in the paper's abbreviations, rewards left out: `MT →SI`."""
    atoms = [f"({a})" for a in re.findall(r"\(([\w-]+ [\w-]+)\)", effect)]
    parts = [SHORT[a] for a in atoms if a in MOTIONS] + \
        [f"→{SHORT[a]}" for a in atoms if a in ZONES]
    if re.search(r"(?<!\(not )\(infant-walking\)", effect):  # the variant's state
        parts.append(SHORT[WALKING])
    return " ".join(parts) or effect


# ---------------------------------------------------------------- streams


def _stream(seed: int, *path: int) -> np.random.Generator:
    """The Generator at `path` of the seed's spawn tree, drawn fresh each call."""
    rng = np.random.default_rng(seed)
    for i in path:
        rng = rng.spawn(i + 1)[i]
    return rng


# ---------------------------------------------------------------- the whole loop


@dataclass(frozen=True, slots=True)
class Settings:
    sessions: tuple[int, ...] = SESSIONS
    seed: int = 0
    seconds: float = 300.0
    hz: float = 10.0
    children: int = CHILDREN
    world_sessions: int = WORLD_SESSIONS
    explore_phases: int = EXPLORE_PHASES
    prior: float = 1.0

    def check(self) -> None:
        if not self.sessions or any(n < 1 for n in self.sessions):
            raise StudyError("the loop needs session counts of at least 1")
        if list(self.sessions) != sorted(set(self.sessions)):
            raise StudyError(f"session counts must increase, each once: "
                             f"{', '.join(map(str, self.sessions))}")
        if not self.seconds > 0 or not self.hz > 0:
            raise StudyError(f"phases need a positive length and rate, not {self.seconds} s "
                             f"at {self.hz} Hz")
        if self.children < 3:
            raise StudyError(f"the paired comparison needs at least 3 held-out children, "
                             f"not {self.children}")
        if self.world_sessions < 1 or self.explore_phases < 1:
            raise StudyError("the world's numbers need at least one session and one phase")
        if not self.prior > 0 or not math.isfinite(self.prior):
            raise StudyError(f"the Dirichlet prior must be a positive number, not {self.prior}")


@dataclass(frozen=True, slots=True)
class LoopRun:
    """Everything the loop found (results.json is `results.as_json()`), and the fitted
    texts."""

    results: LoopResult
    fitted: Mapping[str, str] = field(default_factory=dict)
    """The fitted texts: by N ("1", "3", …), and "limit" and "random" for the world's."""
    trees: Mapping[str, str] = field(default_factory=dict)
    """The trees as XML, by condition name (S-BT, refit-N, robust-N, refit-limit,
    refit-random)."""
    reports: Mapping[str, str] = field(default_factory=dict)
    """The fit reports (`btsynth fit --report`) by N, whose intervals the robust-N trees
    are compiled for: `btsynth compile gobot_fitted_N.ppddl --robust gobot_fit_N.json`."""


def sensing_for(model: Model, world: World) -> World:
    """The world, sensing what the model's state holds beyond the paper's atoms: a model
    with `(infant-walking)` (domains/gobot_variant.ppddl) turns on `sensing.walking`, one
    with `(robot-last-action …)` `sensing.last_action` (they only observe: the same streams,
    the same children, the same runs)."""
    atoms = {"(" + " ".join(a) + ")" for a in model.run.grounding.atoms}
    sensing = world.sensing
    if WALKING in atoms:
        sensing = replace(sensing, walking=True)
    if atoms & set(LAST_ACTIONS):
        sensing = replace(sensing, last_action=True)
    return world if sensing == world.sensing else replace(world, sensing=sensing)


def run_loop(written: Model, manual: Tree, world: World, settings: Settings, path: str,
             progress: Progress = no_progress, sources: Mapping[str, str] | None = None,
             sbt: Tree | None = None) -> LoopRun:
    """The study (see the module docstring): `written` is the model as written, `manual`
    the M-BT, `sbt` the S-BT (by default the written model's tree; another model's, such
    as the paper's for domains/gobot_variant.ppddl), `path` where the model was read (for
    spans), `sources` where the trees came from (for results.json)."""
    settings.check()
    world = sensing_for(written, world)
    sbt = written.tree if sbt is None else sbt
    reference = Model(written.text, written.run, sbt)  # the S-BT, in the written model
    own_tree = reference.tree is not written.tree  # the written model's tree is not the S-BT
    trees: dict[str, Tree | None] = {CONTROL: None, MANUAL: manual, SYNTHESIZED: sbt}
    total = (3 * settings.sessions[-1] + 3 * settings.world_sessions
             + settings.explore_phases
             + settings.children * (5 + 2 * len(settings.sessions) + own_tree))
    done = [0]

    def tick(label: str) -> None:
        done[0] += 1
        progress(done[0], total, label)

    progress(0, total, "sessions")
    # 1. the sessions, as `btsynth study gobot --no-lidar` runs them
    sessions = record_sessions(trees, world, settings.sessions[-1],
                               np.random.default_rng(settings.seed), settings.seconds,
                               settings.hz, tick)
    # the world's numbers (sampled before the fits: nothing after them draws again)
    samples = world_samples(written, trees, world, settings, tick)
    # 2. the refits, and the trees of the world's numbers
    models = [refit(written, path, [t for s in sessions[:n] for t in s.transitions],
                    settings.prior, n) for n in settings.sessions]
    compiler = Compiler(written.text, path, base=written)
    limit, explored = (compiler.compile(fitting.rewrite(written.text, path, s.fit))
                       for s in samples.values())
    where = contexts(written)
    cover = coverage(written, {MANUAL: manual, SYNTHESIZED: sbt})
    fits = tuple(fit_result(r, reference, explored, samples, where, cover) for r in models)
    # 4. held out
    conditions: list[tuple[str, Tree | None]] = [(CONTROL, None), (MANUAL, manual),
                                                 (SYNTHESIZED, sbt)]
    if own_tree:
        conditions.append((WRITTEN, written.tree))
    conditions += [(refit_name(r.sessions), r.model.tree) for r in models]
    conditions += [(robust_name(r.sessions), r.robust.tree) for r in models]
    conditions += [(STUDY_LIMIT, limit.tree), (EXPLORED, explored.tree)]
    children = held_out_children(world, settings.seed, settings.children)
    played = held_out(conditions, world, settings.seed, children, settings.seconds,
                      settings.hz, tick)
    own = ({WRITTEN: written} if own_tree else {}) | {
           MANUAL: written, SYNTHESIZED: written, STUDY_LIMIT: limit,
           EXPLORED: explored} | {refit_name(r.sessions): r.model for r in models} \
        | {robust_name(r.sessions): r.model for r in models}  # robust: the fitted model
    sources = dict(sources or {})
    study = StudyInfo(
        settings.seed, settings.sessions, settings.seconds, settings.hz, settings.prior,
        settings.children, settings.world_sessions, settings.explore_phases, path,
        TreeSource(sources.get(MANUAL, ""), manual.counts()["total"]),
        TreeSource(sources.get(SYNTHESIZED, f"compiled from {path}"),
                   sbt.counts()["total"]), world.as_json())
    results = LoopResult(
        study, sessions, cover,
        BySample(*(world_sample(s, written) for s in samples.values())),
        markov(samples.study_trees, samples.random_robot), fits,
        Limits(refit_tree(limit, reference, explored),
               refit_tree(explored, reference, explored)),
        held_results(played, [c for c, _ in conditions], children, own),
        refit_tree(written, reference, explored) if own_tree else None)
    fitted = {str(r.sessions): r.model.text for r in models} | \
        {LIMIT: limit.text, RANDOM: explored.text}
    xml = {SYNTHESIZED: reference.xml} | ({WRITTEN: written.xml} if own_tree else {}) | {refit_name(r.sessions): r.model.xml for r in models} \
        | {robust_name(r.sessions): r.robust.xml for r in models} \
        | {STUDY_LIMIT: limit.xml, EXPLORED: explored.xml}
    reports = {str(r.sessions): r.report for r in models}
    return LoopRun(results, fitted, xml, reports)


def world_samples(written: Model, trees: Mapping[str, Tree | None], world: World,
                  settings: Settings, tick: Tick) -> BySample[Sample]:
    """The world's two large samples (the seed's streams 3 and 4), each fitted."""
    grounding = written.run.grounding
    seconds, hz = settings.seconds, settings.hz
    study = tuple(t for s in record_sessions(trees, world, settings.world_sessions,
                                             _stream(settings.seed, WORLD), seconds, hz,
                                             tick, prefix="W") for t in s.transitions)
    people_rng, explore_rng = _stream(settings.seed, EXPLORE).spawn(2)
    people = sample_participants(lambda g: sample_child(world, g), settings.explore_phases,
                                 people_rng)
    actions = [a.text for a in grounding.actions]
    explored: list[Transition] = []
    for j, (child, stream) in enumerate(zip(people,
                                            explore_rng.spawn(settings.explore_phases))):
        world_rng, picks = stream.spawn(2)
        phase = run_random(actions, world, child, world_rng, picks, seconds, hz)
        explored += decisions(phase, f"random robot {j + 1}").transitions
        tick(f"random robot {j + 1}")
    return BySample(
        Sample(STUDY_TREES, f"{settings.world_sessions} further sessions as the paper ran "
               "them (control, M-BT, S-BT)", study,
               fitting.fit(grounding, study, settings.prior)),
        Sample(RANDOM_ROBOT, f"{settings.explore_phases} fresh phases of a robot that takes "
               "a uniformly random action at every decision", tuple(explored),
               fitting.fit(grounding, explored, settings.prior)))


def held_results(played: Mapping[str, Sequence[Played]], names: Sequence[str],
                 children: Sequence[Child], own: Mapping[str, Model]) -> HeldOut:
    """The held-out phases, summarized and compared with the S-BT; `own` is each tree's
    own model (for what it expects)."""
    expected = {}
    for name, model in own.items():
        values = [expected_approach(model, p) for p in played[name]]
        known = [v for v in values if v is not None]
        expected[name] = Expected(tuple(values), float(np.mean(known)) if known else None)
    return HeldOut(
        tuple(HeldChild(f"H{j + 1:02d}", c) for j, c in enumerate(children)), tuple(names),
        {c: {m: tuple(p.value(m) for p in played[c]) for m in HELD_MEASURES} for c in names},
        {c: summarize(played[c]) for c in names},
        {c: compare(played, c, SYNTHESIZED) for c in names
         if c not in (CONTROL, SYNTHESIZED)},
        {c: expected[c] for c in names if c in expected},
        {c: compare(played, c, MANUAL) for c in names
         if c not in (CONTROL, SYNTHESIZED, MANUAL)})


def _node_at(catalogue: Catalogue, index: int) -> str:
    node = catalogue.nodes[index]
    return f"{node.span.line}:{node.span.column}"


def world_sample(s: Sample, written: Model) -> WorldSample:
    """What `fit` made of one of the world's samples, and its structure."""
    return WorldSample(s.how, s.fit.transitions, s.fit.explained, dict(s.fit.mismatch_counts),
                       tuple(f"{n.node.span.line}:{n.node.span.column}" for n in s.fit.nodes
                             if not n.has_data),
                       structure(s, written))


def refit_tree(model: Model, written: Model, under: Model) -> RefitTree:
    """The refit tree against the S-BT: size, edit distance, the action in each state, and
    both trees' values under `model` (the refit model) and `under` (the explored one)."""
    mdp, solution = model.run.mdp, model.run.solution
    distance, _ = diff.edit_distance(written.tree.root, model.tree.root)
    own = diff.behaviour(written.tree, model.tree, mdp, solution)
    emdp, esolution = under.run.mdp, under.run.solution
    other = diff.behaviour(written.tree, model.tree, emdp, esolution)
    states = tuple(StateAction(short(r.true_atoms), r.a.action, r.b.action, r.a.optimal,
                               r.a.loss) for r in own.states)
    return RefitTree(model.nodes, model.tree.counts(), distance, states, _values(own),
                     _values(other))


def _values(b: diff.Behaviour) -> Values:
    return Values(b.value_a, b.value_b, b.value_optimal, b.initial_a, b.initial_b)


def fit_result(r: Refit, written: Model, explored: Model, samples: BySample[Sample],
               where: Mapping[int, list[str]], cover: Coverage) -> FitResult:
    f = r.fit
    rows = branches(f, BySample(*(s.fit for s in samples.values())), where, cover)
    return FitResult(r.sessions, f.transitions, f.explained, dict(f.mismatch_counts),
                     sum(n.has_data for n in f.nodes), errors(rows), rows,
                     refit_tree(r.model, written, explored), robust_tree(r, written, explored))


def robust_tree(r: Refit, written: Model, explored: Model) -> RobustTree:
    """The robust refit tree against the S-BT (values in the fitted point model), its
    guarantee, and the S-BT's and the point refit tree's worst cases over the same
    intervals."""
    run = r.robust.run
    assert isinstance(run, RobustCompiled)
    g, u = run.guarantee, run.uncertainty
    as_point = Model(r.model.text, r.model.run, r.robust.tree)
    tree = refit_tree(as_point, written, explored)
    catalogue = Catalogue(run.grounding)
    actions = {x.text: i for i, x in enumerate(run.mdp.grounding.actions)}

    def worst(t: Tree) -> float:
        chosen = policy_in(t, run)
        return robust.worst_case(catalogue, run.mdp, u, run.solution.discount,
                                 [None if a is None else actions[a] for a in chosen])

    untried = tuple(st.state for st in tree.states
                    if st.refit is not None and (st.state, st.refit) not in r.tried)
    return RobustTree(tree, g.robust_value, g.tree_worst_case, g.tree_point_value,
                      g.point_optimal, worst(written.tree), worst(r.model.tree),
                      u.observed, u.from_prior, len(g.moved), untried)


def policy_in(tree: Tree, run: Any) -> list[str | None]:
    """The action `tree` ticks in every state of `run.mdp`, in state order."""
    found = diff.behaviour(tree, tree, run.mdp, run.solution)
    return [row.a.action for row in found.states]


def errors(rows: Sequence[NodeFit]) -> BySample[Errors]:
    """Mean |fitted − world| and |written − world| over branches of nodes with data in both
    (per world sample), and how often the fitted 95 % interval holds the world's number."""
    return BySample(_errors(rows, lambda b: b.world.study_trees),
                    _errors(rows, lambda b: b.world.random_robot))


def _errors(rows: Sequence[NodeFit], world: Callable[[BranchFit], Frequency | None]
            ) -> Errors:
    fitted, written, covered = [], [], []
    for node in rows:
        if not node.observations:
            continue
        for b in node.branches:
            w = world(b)
            if w is None:
                continue
            fitted.append(abs(b.estimate - w.frequency))
            written.append(abs(b.written_value - w.frequency))
            low, high = b.interval
            covered.append(low is not None and high is not None
                           and low <= w.frequency <= high)
    return Errors(len(fitted), float(np.mean(fitted)) if fitted else None,
                  float(np.mean(written)) if written else None,
                  float(np.mean(covered)) if covered else None)
