"""ABA as the paper meant it: each therapist's own style, learned from demonstrations.

The ABA paper learns "the verbal behavior of an ABA therapist" from demonstrations
(../shared/papers/aba_lfd.txt §I, §IV), because therapists personalize interventions and
a robot pre-programmed with one set of rules cannot follow them (§I).  Here simulated
therapists of different styles (`bt_runtime.mocks.aba.Style`, documented with sources in
aba_world.toml: the model's own rule as the control, prompting by emotion, praising
attempts, a second SD before prompting) demonstrate the paper's sessions (8 sessions of 9
trials, §III.C), and two trees are scored on each style's held-out sessions:

- the tree `btsynth learn` learns from the other sessions (`bt_synth.learn`: per state
  the majority, the states never demonstrated don't-cares, a verified decision list over
  the model's atoms, no action where the model's task is over);
- the model-compiled tree (domains/aba_trial.ppddl through the pipeline), which encodes
  one rule whatever the therapist does.

Held out means k-fold over sessions (`bt_synth.learn.evaluate`), beside the most frequent
action and a lookup table of each state's majority; agreement is with the therapist's
behaviour in each held-out demonstration, slips included, so the best a tree can do is
about one minus the slip rate.  Each style is run with `seeds` independent generators
spawned from the study's seed (`SeedSequence(seed).spawn`, one per style and run, in a
fixed order), so the same seed gives the same bytes and adding a style changes no other
style's numbers.  Per style the confusion matrix of each tree, pooled over the runs, is
laid out as Table II; the tree learned from all sessions of each run is set against the
model (where it leaves the model's optimal actions, and its value under the model).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_runtime.mocks.aba import Style, World, sessions
from bt_study.aba import NONE, behaviour_of_action, scores
from bt_study.aba_results import Spread, StyleResult, StyleRunResult
from bt_study.errors import StudyError
from bt_study.models import Compiler
from bt_synth.learn import (
    NOTHING,
    AgainstModel,
    Demonstration,
    Evaluation,
    Vocabulary,
    against_model,
    choices,
    encode,
    evaluate,
    learn,
    tally,
    task_states,
)
from bt_synth.options import LEARN_ORDERS

SEEDS = 10
SESSIONS = 8  # §III.C: eight sessions of nine trials
FOLDS = 4
PREDICTORS = ("learned_tree", "model_tree", "most_frequent", "lookup")
"""What is scored on the held-out sessions: the learned tree, the model-compiled tree, and
`bt_synth.learn`'s two baselines."""


@dataclass(frozen=True)
class Run:
    """One run of a style: its demonstrations, the held-out folds and the model tree's
    choices on them, and the tree learned from every session set against the model."""

    demonstrations: int
    evaluation: Evaluation
    model: tuple[tuple[int, ...], ...]  # per fold, the model tree's action per held-out one
    nodes: int
    against: AgainstModel

    def accuracy(self, name: str, seen: bool | None = None) -> float | None:
        if name == "learned_tree":
            return self.evaluation.accuracy("tree", seen)
        if name != "model_tree":
            return self.evaluation.accuracy(name, seen)
        pairs = [(p, a) for fold, predicted in zip(self.evaluation.folds, self.model)
                 for p, a, s in zip(predicted, fold.actual, fold.seen)
                 if seen is None or s == seen]
        return sum(p == a for p, a in pairs) / len(pairs) if pairs else None

    def result(self) -> StyleRunResult:
        """What the run found: held-out agreement, tree sizes, the tree against the model."""
        folds = self.evaluation.folds
        return StyleRunResult(
            self.demonstrations, held_out=self.evaluation.tested,
            held_out_unseen_states=sum(sum(1 for s in f.seen if not s) for f in folds),
            accuracy={n: self.accuracy(n) for n in PREDICTORS},
            accuracy_unseen_states={n: self.accuracy(n, False) for n in PREDICTORS},
            fold_nodes=tuple(f.nodes for f in folds), nodes=self.nodes,
            against_model=self.against)


@dataclass(frozen=True)
class StyleRuns:
    """One style's runs, and the vocabulary their actions are numbered in."""

    style: Style
    runs: tuple[Run, ...]
    vocabulary: Vocabulary
    sessions: int
    folds: int

    def behaviours(self, name: str) -> tuple[list[str], list[str]]:
        """(predicted, actual) behaviours of every held-out demonstration of every run."""
        predicted: list[str] = []
        actual: list[str] = []
        for run in self.runs:
            for fold, model in zip(run.evaluation.folds, run.model):
                chosen = fold.predicted["tree"] if name == "learned_tree" else model
                predicted += [self._behaviour(a) for a in chosen]
                actual += [self._behaviour(a) for a in fold.actual]
        return predicted, actual

    def _behaviour(self, action: int) -> str:
        return NONE if action == NOTHING else \
            behaviour_of_action(self.vocabulary.actions[action])

    def result(self) -> StyleResult:
        """The style's runs, each predictor's agreement over them, Table II of each tree."""
        runs = tuple(r.result() for r in self.runs)
        accuracy = {n: Spread.of([v for v in (r.accuracy[n] for r in runs) if v is not None])
                    for n in PREDICTORS}
        tables = {n: scores(*self.behaviours(n)) for n in ("learned_tree", "model_tree")}
        return StyleResult(self.style, self.sessions, self.folds, runs, accuracy, tables)


def demonstrations(records: Sequence[Mapping[str, Any]]) -> list[Demonstration]:
    """A style's session records as demonstrations, each session a unit."""
    return [Demonstration(tuple(r["true_atoms"]), r["action"],
                          f"session {r['session']} step {r['step']}", f"session {r['session']}")
            for r in records]


def run_styles(compiler: Compiler, world: World, names: Sequence[str], *, seed: int,
               seeds: int = SEEDS, sessions_count: int = SESSIONS, folds: int = FOLDS,
               budget: int | None = None) -> tuple[StyleRuns, ...]:
    """Every style of `names`, `seeds` runs each (see the module docstring)."""
    written = compiler.written()
    solved = written.run
    vocabulary = Vocabulary.of_grounding(solved.grounding)
    over, going = task_states(solved.mdp, solved.solution)
    work = budget if budget is not None else LEARN_ORDERS
    streams = np.random.SeedSequence(seed).spawn(len(world.styles) * seeds)
    order = list(world.styles)
    results = []
    for name in names:
        style = world.styles[name]
        runs = []
        for r in range(seeds):
            rng = np.random.default_rng(streams[order.index(name) * seeds + r])
            records = [x for s in sessions(world, sessions_count, rng, style) for x in s]
            demos = demonstrations(records)
            evaluation = evaluate(demos, vocabulary, folds, rng, budget=work, over=over,
                                  going=going)
            model = []
            for fold in evaluation.folds:
                held = set(fold.held_out)
                states = [_state(d, vocabulary) for d in demos if d.unit in held]
                model.append(tuple(choices(written.tree, vocabulary, states)))
            whole = learn(tally(demos, vocabulary), vocabulary, over=over, going=going,
                          budget=work)
            runs.append(Run(len(demos), evaluation, tuple(model), whole.nodes,
                            against_model(whole, solved.mdp, solved.solution)))
        results.append(StyleRuns(style, tuple(runs), vocabulary, sessions_count, folds))
    return tuple(results)


def _state(d: Demonstration, vocabulary: Vocabulary) -> int:
    found = encode(d, vocabulary)
    if isinstance(found, str):  # the world logs the model's atoms and actions only
        raise StudyError(f"{d.where}: {found}")
    return found[0]
