"""Learning the ABA trial from demonstrations: simulated sessions, fit, recompile, compare.

The ABA paper (../shared/papers/aba_lfd.txt) learned a therapist's next verbal behaviour
from 100 tuples of 8 therapists' sessions (72 trials): 75 to train a DNN, 25 held out, on
which it chose the therapist's behaviour 43.48 % of the time (§IV.D, §V, Table II).  This
study runs the same protocol on a model instead of a network:

1. `bt_runtime.mocks.aba` simulates sessions (a therapist with slips, a child);
2. the tuples are every behaviour that has a last behaviour (§IV.B: the first SD of a
   session has none), `keep` of them drawn at random as the paper kept 100, split 3 : 1;
3. `bt_synth.fit` estimates the child-response probabilities of domains/aba_trial.ppddl
   from the training tuples (they are transitions: state, action, next state), the fitted
   text is compiled again through `bt_synth.pipeline`;
4. the refit tree is ticked in the state of each held-out tuple and its behaviour compared
   with the therapist's: accuracy overall and per behaviour, and the confusion matrix laid
   out as Table II (rows predicted, columns actual, the paper's order).

Beside the tree: the most frequent training behaviour (the baseline every classifier must
beat), a lookup table from the paper's two inputs (§IV.C: last behaviour, the child's
utterance - here the word, where the paper had its spectrogram) to the majority next
behaviour, and a lookup table from the model's state.  A sweep over the number of sessions
shows how the fitted probabilities approach the simulated child's (mean absolute error,
coverage of the 95 % intervals) and how each predictor's accuracy changes.

When the refit model's optimal action sets equal the written model's in every state, the
written model's tree is the refit model's too (it was verified to pick an optimal action
in every state, and stop where the task is over): it is reused, not searched again.

One `numpy.random.Generator` seeded with `seed` drives everything, in a fixed order (the
main run, then each sweep point): the same seed gives byte-identical results.  `run_study`
gives the runs (`Study`: fits, models, tuples); `results` what they found, typed
(`Results`, its parts in `bt_study.aba_results`; `as_json` is results.json).

Here the therapist follows the model's own rule, so the refit tree's accuracy is about one
minus the slip rate by construction; `bt_study.aba_styles` is the other half of the study:
therapists of other styles, whose trees are learned from their demonstrations.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_runtime.mocks.aba import CORRECT, PRAISE, SD, START, World, behaviour_label, sessions
from bt_runtime.mocks.table import TableWorld
from bt_runtime.spec import Tree
from bt_runtime.world import simulate
from bt_study.aba_results import (
    ArmResult,
    BehaviourScore,
    ChildBranch,
    ChildErrors,
    ChildNode,
    Confusion,
    FitCounts,
    RefitTree,
    Scores,
    Settings,
    StyleResult,
    TableIRow,
)
from bt_study.errors import StudyError
from bt_study.models import Compiler, Model
from bt_synth.fit import Fit, Transition
from ppddl.ast import FluentValue
from ppddl.printer import print_effect

PAPER_ACCURACY = 0.4348
"""§V: "The overall classification accuracy of the model was 43.48%"."""
PAPER_TUPLES, PAPER_TRAIN = 100, 75  # §IV.D
PAPER_SESSIONS = 8  # §III.C: eight therapists, one session each
LABELS = ("Angry", "Surprised", "Tired", "Random", "Scared", "Happy", "Social Praise", "SD",
          "Sad")
"""Table II's rows and columns, in its order."""
PAPER_CONFUSION = (  # Table II: rows predicted, columns actual, LABELS order
    (0, 0, 0, 0, 0, 0, 1, 0, 0),
    (1, 0, 0, 0, 0, 0, 0, 0, 0),
    (0, 0, 0, 0, 0, 0, 1, 1, 0),
    (0, 0, 0, 0, 0, 0, 0, 0, 0),
    (0, 0, 0, 0, 0, 0, 0, 2, 0),
    (0, 0, 0, 0, 0, 0, 0, 0, 0),
    (1, 0, 0, 0, 0, 0, 5, 2, 0),
    (0, 0, 0, 0, 0, 1, 2, 5, 0),
    (0, 0, 0, 0, 0, 0, 0, 0, 0),
)
NONE = "none"
"""What the tree did where it ticked no action (the task over)."""
TABLE_I = (  # §IV.D Table I: (last behaviour, the child's words, target, the behaviour)
    ("sad", "happy", "sad", "sad"),
    ("sad", "sad", "sad", PRAISE),
    (PRAISE, None, "tired", SD),
    (SD, "tired", "tired", PRAISE),
    (PRAISE, None, "angry", SD),
    (SD, "tired", "angry", "angry"),
)
PREDICTORS = ("tree", "written_tree", "majority", "lookup_utterance", "lookup_state")


@dataclass(frozen=True, slots=True)
class Sample:
    """One demonstration tuple: the state, what the paper's tuple holds, and the label."""

    true_atoms: tuple[str, ...]
    action: str
    next_true_atoms: tuple[str, ...]
    last: str  # the therapist's last behaviour
    said: str | None  # the child's word since then (None: silent)
    target: str
    behaviour: str  # what the therapist did: sd, praise, or the prompt's emotion
    session: int

    @property
    def transition(self) -> Transition:
        return Transition(self.true_atoms, self.action, self.next_true_atoms,
                          f"session {self.session}")

    def as_json(self) -> dict[str, Any]:
        return {"true_atoms": list(self.true_atoms), "action": self.action,
                "next_true_atoms": list(self.next_true_atoms), "session": self.session,
                "last": self.last, "said": self.said, "target": self.target}


# ---------------------------------------------------------------- tuples and predictors


def samples(records: Iterable[Mapping[str, Any]]) -> list[Sample]:
    """The tuples of a session's records: every behaviour that has a last behaviour."""
    return [Sample(tuple(r["true_atoms"]), r["action"], tuple(r["next_true_atoms"]),
                   r["last"], r["said"], r["target"], r["behaviour"], r["session"])
            for r in records if r["last"] != START]


def split(tuples: Sequence[Sample], rng: np.random.Generator, keep: int | None,
          train: float = PAPER_TRAIN / PAPER_TUPLES) -> tuple[list[Sample], list[Sample]]:
    """`keep` tuples drawn at random (all when None), the first `train` share for training."""
    order = [int(i) for i in rng.permutation(len(tuples))]
    if keep is not None:
        order = order[:keep]
    cut = round(len(order) * train)
    if cut < 1 or cut >= len(order):
        raise StudyError(f"{len(order)} tuples cannot be split into training and held-out "
                         "tuples (simulate more sessions)")
    return [tuples[i] for i in order[:cut]], [tuples[i] for i in order[cut:]]


def behaviour_of_action(text: str) -> str:
    """`(prompt sad)` → sad, `(sd)` → sd, `(praise)` → praise."""
    words = re.sub(r"[()]", " ", text).split()
    return words[1] if len(words) == 2 and words[0] == "prompt" else words[0] if words else NONE


def tree_choices(tree: Tree, states: Sequence[Sequence[str]]) -> list[str]:
    """The behaviour the tree ticks in each state (`NONE` where it ticks none)."""
    if not states:
        return []
    steps, _ = simulate(tree, TableWorld([tuple(s) for s in states]))
    return [behaviour_of_action(s.actions[0]) if s.actions else NONE for s in steps]


def majority(training: Sequence[Sample]) -> str:
    """The most frequent behaviour of the training tuples (ties: the first in name order)."""
    counts = Counter(s.behaviour for s in training)
    return min(counts, key=lambda b: (-counts[b], b))


def lookup(training: Sequence[Sample], key: Any) -> dict[Any, str]:
    """Per value of `key(sample)`, the majority behaviour of the training tuples."""
    cells: dict[Any, Counter[str]] = {}
    for s in training:
        cells.setdefault(key(s), Counter())[s.behaviour] += 1
    return {k: min(c, key=lambda b: (-c[b], b)) for k, c in cells.items()}


def utterance_key(s: Sample) -> tuple[str, str]:
    """The paper's DNN inputs (§IV.C): the last behaviour, the child's response."""
    return s.last, s.said or "....."


def state_key(s: Sample) -> tuple[str, ...]:
    """What the model's state holds."""
    return s.true_atoms


def predictions(tree: Tree, written: Tree, training: Sequence[Sample],
                test: Sequence[Sample]) -> dict[str, list[str]]:
    """Every predictor's behaviour for each held-out tuple."""
    base = majority(training)
    by_utterance = lookup(training, utterance_key)
    by_state = lookup(training, state_key)
    states = [s.true_atoms for s in test]
    return {
        "tree": tree_choices(tree, states),
        "written_tree": tree_choices(written, states),
        "majority": [base] * len(test),
        "lookup_utterance": [by_utterance.get(utterance_key(s), base) for s in test],
        "lookup_state": [by_state.get(state_key(s), base) for s in test],
    }


def label(behaviour: str) -> str:
    return "none" if behaviour == NONE else behaviour_label(behaviour)


def scores(predicted: Sequence[str], actual: Sequence[str]) -> Scores:
    """Accuracy, per behaviour (its held-out count, recall and precision) and the confusion
    matrix as Table II (rows predicted, columns actual; a `none` row if the tree stopped)."""
    labels = LABELS + (("none",) if NONE in predicted else ())
    index = {name: i for i, name in enumerate(labels)}
    matrix = np.zeros((len(labels), len(LABELS)), dtype=int)
    for p, a in zip(predicted, actual):
        matrix[index[label(p)], index[label(a)]] += 1
    right = sum(p == a for p, a in zip(predicted, actual))
    per = {}
    for i, name in enumerate(LABELS):
        held = int(matrix[:, i].sum())
        chosen = int(matrix[i].sum()) if i < len(labels) else 0
        hit = int(matrix[i, i])
        per[name] = BehaviourScore(held, hit, hit / held if held else None,
                                   hit / chosen if chosen else None)
    return Scores(right / len(actual) if actual else None, right, len(actual), per,
                  Confusion(labels, LABELS, tuple(tuple(r) for r in matrix.tolist())))


# ---------------------------------------------------------------- the child, fitted and true


def truths(result: Fit, text: str, world: World) -> list[ChildNode]:
    """Each fitted child-response node beside the simulated child's numbers: which node it
    is (after the SD or a prompt, for which target), per branch the estimate, its interval
    and the truth.  Nodes whose context is not recognized (another model) are left out."""
    rows = []
    for n in result.nodes:
        context = text[max(0, n.node.span.start - 60):n.node.span.start]
        targets = re.findall(r"\(target (\??[\w-]+)\)", context)
        if not targets:
            continue  # the session plan's draw of the target, not the child
        target = targets[-1]
        if n.node.action == "sd" and target in world.sd:
            kind, answer = "sd", world.sd[target]
        elif n.node.action == "prompt" and target in world.prompt:
            kind, answer = "prompt", world.prompt[target]
        elif n.node.action == "prompt" and target.startswith("?"):
            kind, answer, target = "wrong_prompt", world.wrong_prompt, "any"
        else:
            continue
        truth = {"correct": answer.correct, "incorrect": answer.incorrect,
                 "silent": answer.silent}
        branches = []
        for c in n.categories:
            if c.number is None:
                continue
            effect = n.node.source.branches[c.number.branch or 0].effect
            if isinstance(effect, FluentValue):
                continue  # only in :init
            response = re.sub(r"[()]", " ", print_effect(effect)).split()[-1]
            if response not in truth:
                continue
            branches.append(ChildBranch(response, c.number.written, estimate=c.estimate,
                                        low=c.low, high=c.high, truth=truth[response],
                                        count=c.count))
        rows.append(ChildNode(kind, target, n.observations, n.node.span.line,
                              tuple(branches)))
    return rows


def errors(rows: Sequence[ChildNode]) -> ChildErrors:
    """Mean absolute error of the fitted child numbers against the truth, and how often the
    95 % intervals hold the truth (over branches of nodes with data)."""
    branches = [b for r in rows if r.observations > 0 for b in r.branches]
    written = _mae_written([b for r in rows for b in r.branches])
    if not branches:
        return ChildErrors(0, None, None, written)
    return ChildErrors(len(branches),
                       float(np.mean([abs(b.estimate - b.truth) for b in branches])),
                       float(np.mean([b.low <= b.truth <= b.high for b in branches])),
                       written)


def _mae_written(branches: Sequence[ChildBranch]) -> float | None:
    if not branches:
        return None
    return float(np.mean([abs(float(_fraction(b.written)) - b.truth) for b in branches]))


def _fraction(text: str) -> float:
    top, _, bottom = text.partition("/")
    return float(top) / float(bottom) if bottom else float(top)


# ---------------------------------------------------------------- the study


@dataclass(frozen=True)
class Arm:
    """One run of the protocol: its tuples, the fit, the refit model and the scores."""

    sessions: int
    training: tuple[Sample, ...]
    test: tuple[Sample, ...]
    fit: Fit
    model: Model
    predicted: Mapping[str, Sequence[str]]
    child: tuple[ChildNode, ...]

    def result(self) -> ArmResult:
        """What the run found: sizes, the refit tree, the scores, the fitted child."""
        actual = [s.behaviour for s in self.test]
        return ArmResult(
            self.sessions, train=len(self.training), test=len(self.test),
            refit_tree=RefitTree(self.model.reused, self.model.tree.counts()["total"]),
            scores={name: scores(self.predicted[name], actual) for name in PREDICTORS},
            child=errors(self.child),
            fit=FitCounts(self.fit.transitions, self.fit.explained, self.fit.mismatch_counts),
            child_nodes=self.child)


def arm(compiler: Compiler, world: World, count: int, rng: np.random.Generator,
        keep: int | None, prior: float) -> Arm:
    """Simulate `count` sessions and run the protocol on them."""
    records = [r for s in sessions(world, count, rng) for r in s]
    training, test = split(samples(records), rng, keep)
    result, model = compiler.refit([s.transition for s in training], prior)
    written = compiler.written().tree
    return Arm(count, tuple(training), tuple(test), result, model,
               predictions(model.tree, written, training, test),
               tuple(truths(result, compiler.text, world)))


def table_i(tree: Tree) -> list[TableIRow]:
    """Table I's six tuples and what the tree does in each state they describe (every
    trial and prompt count where the trial can go on)."""
    rows = []
    for number, (last, said, target, expected) in enumerate(TABLE_I, start=1):
        states = list(table_i_states(last, said, target))
        chosen = Counter(tree_choices(tree, states))
        rows.append(TableIRow(number, last=behaviour_label(last),
                              child=f"{said.capitalize()}!" if said else ".....",
                              target=target, expected=behaviour_label(expected),
                              tree={label(b): n for b, n in sorted(chosen.items())},
                              states=len(states), reproduced=set(chosen) == {expected}))
    return rows


def table_i_states(last: str, said: str | None, target: str) -> Iterable[tuple[str, ...]]:
    """The model's states a Table I tuple describes: the response as the therapist judges
    it, in every trial and prompt count the tuple can occur in with the trial going on."""
    response = "silent" if said is None else CORRECT if said == target else "incorrect"
    last_atom = f"(last {last})" if last in (SD, PRAISE) else f"(prompted {last})"
    counts = (0,) if last == SD else (0, 1, 2, 3) if last == PRAISE \
        else (1, 2, 3) if response == CORRECT else (1, 2)  # after a third prompt: the next SD
    trials = range(1, 9) if last == PRAISE else range(1, 10)
    for trial in trials:
        for k in counts:
            yield tuple(sorted((f"(target {target})", last_atom, f"(response {response})",
                                f"(trial t{trial})", f"(prompts k{k})")))


@dataclass(frozen=True)
class Study:
    """The main run (the paper's size by default), the sweep, and Table I."""

    main: Arm
    sweep: tuple[Arm, ...]
    table_i: tuple[TableIRow, ...]
    written: Model
    settings: Settings


def run_study(compiler: Compiler, world: World, *, sessions_count: int, seed: int,
              keep: int | None, sweep: Sequence[int], prior: float = 1.0) -> Study:
    """The study: the main run with `keep` tuples of `sessions_count` sessions, then one run
    with every tuple per entry of `sweep`."""
    if sessions_count < 1 or any(n < 1 for n in sweep):
        raise StudyError("a run needs at least one session")
    rng = np.random.default_rng(seed)
    written = compiler.written()
    main = arm(compiler, world, sessions_count, rng, keep, prior)
    points = tuple(arm(compiler, world, n, rng, None, prior) for n in sweep)
    settings = Settings(sessions_count, seed, keep, tuple(sweep), prior,
                        compiler.options.discount, compiler.options.orders)
    return Study(main, points, tuple(table_i(written.tree)), written, settings)


@dataclass(frozen=True, slots=True)
class Results:
    """Everything the study found; `as_json` is results.json."""

    settings: Settings
    domain: str
    world: World
    written_nodes: int
    table_i: tuple[TableIRow, ...]
    main: ArmResult
    sweep: tuple[ArmResult, ...]
    styles: tuple[StyleResult, ...]

    def as_json(self) -> dict[str, Any]:
        return {
            "study": {**self.settings.as_json(), "domain": self.domain,
                      "world": self.world.as_json()},
            "paper": {"accuracy": PAPER_ACCURACY, "tuples": PAPER_TUPLES,
                      "train": PAPER_TRAIN, "sessions": PAPER_SESSIONS,
                      "labels": list(LABELS), "confusion": [list(r) for r in PAPER_CONFUSION]},
            "written_tree": {"nodes": self.written_nodes},
            "table_i": [r.as_json() for r in self.table_i],
            "main": {**self.main.as_json(),
                     "child_nodes": [n.as_json() for n in self.main.child_nodes]},
            "sweep": [a.as_json() for a in self.sweep],
            "styles": [s.as_json() for s in self.styles],
        }


def results(study: Study, world: World, domain: str,
            styles: Sequence[StyleResult] = ()) -> Results:
    """The study's results (`as_json` is results.json); `styles` are the therapists' styles
    (`bt_study.aba_styles`)."""
    return Results(study.settings, domain, world,
                   written_nodes=study.written.tree.counts()["total"], table_i=study.table_i,
                   main=study.main.result(), sweep=tuple(a.result() for a in study.sweep),
                   styles=tuple(styles))
