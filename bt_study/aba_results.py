"""The ABA study's results, typed: what `bt_study.aba` and `bt_study.aba_styles` found.

Each part is a frozen dataclass whose `as_json` is its part of results.json (the same keys
in the same order; floats unrounded: `btsynth.precision.json_text` rounds them on writing).
The report and the figure (`bt_study.aba_report`) read the attributes.  Mappings keyed by
data — a predictor's name (`tree`, `lookup_state`), a behaviour's label (`Social Praise`),
a child's response — stay mappings; a style's parameters pass through as JSON-ready data.
The whole, `bt_study.aba.Results`, sits beside the paper's numbers it writes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from bt_runtime.mocks.aba import Style

if TYPE_CHECKING:
    from bt_synth.learn import AgainstModel


def _defined(value: float) -> float | None:
    """A fit's interval end, None where the fit has none (NaN: `bt_synth.fit`), as JSON
    writes "undefined" (`btsynth.precision` refuses NaN)."""
    return None if math.isnan(value) else value


# ---------------------------------------------------------------- settings


@dataclass(frozen=True, slots=True)
class Settings:
    """What `run_study` was asked for, and the model options it compiled with."""

    sessions: int
    seed: int
    keep: int | None  # tuples of the main run drawn at random (None: all)
    sweep: tuple[int, ...]
    prior: float
    discount: float
    orders: int

    def as_json(self) -> dict[str, Any]:
        return {"sessions": self.sessions, "seed": self.seed, "keep": self.keep,
                "sweep": list(self.sweep), "prior": self.prior, "discount": self.discount,
                "orders": self.orders}


# ---------------------------------------------------------------- scores


@dataclass(frozen=True, slots=True)
class BehaviourScore:
    """One behaviour of Table II: its held-out count, how many the predictor got right,
    recall and precision (None: nothing to divide by)."""

    held_out: int
    correct: int
    recall: float | None
    precision: float | None

    def as_json(self) -> dict[str, Any]:
        return {"held_out": self.held_out, "correct": self.correct, "recall": self.recall,
                "precision": self.precision}


@dataclass(frozen=True, slots=True)
class Confusion:
    """A confusion matrix laid out as Table II: rows predicted, columns actual."""

    rows: tuple[str, ...]
    columns: tuple[str, ...]
    matrix: tuple[tuple[int, ...], ...]

    def as_json(self) -> dict[str, Any]:
        return {"rows": list(self.rows), "columns": list(self.columns),
                "matrix": [list(r) for r in self.matrix]}


@dataclass(frozen=True, slots=True)
class Scores:
    """One predictor on held-out tuples: accuracy (None: no tuple), per behaviour, the
    confusion matrix."""

    accuracy: float | None
    correct: int
    tuples: int
    per_behaviour: Mapping[str, BehaviourScore]  # Table II's labels, in its order
    confusion: Confusion

    def as_json(self) -> dict[str, Any]:
        return {"accuracy": self.accuracy, "correct": self.correct, "tuples": self.tuples,
                "per_behaviour": {b: s.as_json() for b, s in self.per_behaviour.items()},
                "confusion": self.confusion.as_json()}


# ---------------------------------------------------------------- the child, fitted and true


@dataclass(frozen=True, slots=True)
class ChildBranch:
    """One child response of a node: the number as written, the fitted estimate with its
    95 % interval (NaN ends: no interval), the simulated child's number, the count."""

    response: str
    written: str
    estimate: float
    low: float
    high: float
    truth: float
    count: float

    def as_json(self) -> dict[str, Any]:
        return {"response": self.response, "written": self.written,
                "estimate": self.estimate, "low": _defined(self.low),
                "high": _defined(self.high), "truth": self.truth, "count": self.count}


@dataclass(frozen=True, slots=True)
class ChildNode:
    """A fitted child-response node: after the SD, a prompt or a wrong prompt (`behaviour`),
    for which target, its observations, its line in the model, its branches."""

    behaviour: str
    target: str
    observations: float
    line: int
    branches: tuple[ChildBranch, ...]

    def as_json(self) -> dict[str, Any]:
        return {"behaviour": self.behaviour, "target": self.target,
                "observations": self.observations, "line": self.line,
                "branches": [b.as_json() for b in self.branches]}


@dataclass(frozen=True, slots=True)
class ChildErrors:
    """The fitted child numbers against the truth: over the branches of nodes with data,
    the mean absolute error and the intervals' coverage; the numbers as written, over all."""

    branches: int
    mae: float | None
    coverage: float | None
    mae_written: float | None

    def as_json(self) -> dict[str, Any]:
        return {"branches": self.branches, "mae": self.mae, "coverage": self.coverage,
                "mae_written": self.mae_written}


# ---------------------------------------------------------------- Table I and the runs


@dataclass(frozen=True, slots=True)
class TableIRow:
    """A tuple of Table I and what the written model's tree does in the states it
    describes (the tree's behaviours by label, with how many states chose each)."""

    sample: int
    last: str
    child: str
    target: str
    expected: str
    tree: Mapping[str, int]
    states: int
    reproduced: bool

    def as_json(self) -> dict[str, Any]:
        return {"sample": self.sample, "last": self.last, "child": self.child,
                "target": self.target, "expected": self.expected, "tree": dict(self.tree),
                "states": self.states, "reproduced": self.reproduced}


@dataclass(frozen=True, slots=True)
class RefitTree:
    """The refit model's tree: the written model's reused, or searched again."""

    reused: bool
    nodes: int

    def as_json(self) -> dict[str, Any]:
        return {"reused_written_tree": self.reused, "nodes": self.nodes,
                "searched": not self.reused}


@dataclass(frozen=True, slots=True)
class FitCounts:
    """What `fit` made of the training tuples."""

    transitions: int
    explained: int
    mismatches: Mapping[str, int]

    def as_json(self) -> dict[str, Any]:
        return {"transitions": self.transitions, "explained": self.explained,
                "mismatches": dict(self.mismatches)}


@dataclass(frozen=True, slots=True)
class ArmResult:
    """One run of the protocol: its sizes, the refit tree, every predictor's scores, the
    fitted child against the simulated one (`child_nodes` written for the main run only)."""

    sessions: int
    train: int
    test: int
    refit_tree: RefitTree
    scores: Mapping[str, Scores]  # by predictor, `bt_study.aba.PREDICTORS` order
    child: ChildErrors
    fit: FitCounts
    child_nodes: tuple[ChildNode, ...]

    def as_json(self) -> dict[str, Any]:
        return {"sessions": self.sessions, "train": self.train, "test": self.test,
                "refit_tree": self.refit_tree.as_json(),
                "scores": {name: s.as_json() for name, s in self.scores.items()},
                "child": self.child.as_json(), "fit": self.fit.as_json()}


# ---------------------------------------------------------------- the therapists' styles


@dataclass(frozen=True, slots=True)
class Spread:
    """Mean, least and greatest of some runs' values (all None: no value)."""

    mean: float | None
    min: float | None
    max: float | None

    @staticmethod
    def of(values: Sequence[float]) -> Spread:
        if not values:
            return Spread(None, None, None)
        return Spread(float(np.mean(values)), min(values), max(values))

    def as_json(self) -> dict[str, Any]:
        return {"mean": self.mean, "min": self.min, "max": self.max}


@dataclass(frozen=True, slots=True)
class StyleRunResult:
    """One run of a style: its demonstrations, the held-out agreement of each predictor
    (overall and in states the training sessions never showed), the folds' tree sizes, and
    the tree learned from every session set against the model."""

    demonstrations: int
    held_out: int
    held_out_unseen_states: int
    accuracy: Mapping[str, float | None]  # by predictor, `aba_styles.PREDICTORS` order
    accuracy_unseen_states: Mapping[str, float | None]
    fold_nodes: tuple[int, ...]
    nodes: int
    against_model: AgainstModel

    def as_json(self) -> dict[str, Any]:
        a = self.against_model
        return {"demonstrations": self.demonstrations, "held_out": self.held_out,
                "held_out_unseen_states": self.held_out_unseen_states,
                "accuracy": dict(self.accuracy),
                "accuracy_unseen_states": dict(self.accuracy_unseen_states),
                "fold_nodes": list(self.fold_nodes), "nodes": self.nodes,
                "against_model": {"not_optimal": a.not_optimal,
                                  "not_available": a.not_available, "acting": a.acting,
                                  "acts_where_over": a.acts_where_over,
                                  "demonstrated_not_optimal": a.demonstrated_not_optimal,
                                  "demonstrated": a.demonstrated,
                                  "percent_of_optimal": a.percent}}


@dataclass(frozen=True, slots=True)
class StyleResult:
    """One therapist style: its runs, each predictor's agreement over them, and Table II of
    the learned and of the model's tree over the held-out demonstrations of every run."""

    style: Style
    sessions: int
    folds: int
    runs: tuple[StyleRunResult, ...]
    accuracy: Mapping[str, Spread]  # per predictor, over the runs that have a value
    tables: Mapping[str, Scores]  # learned_tree, model_tree

    @property
    def nodes(self) -> tuple[int, ...]:
        """The size of the tree learned from every session, per run."""
        return tuple(r.nodes for r in self.runs)

    @property
    def percent_of_optimal(self) -> tuple[float | None, ...]:
        """The learned tree's value under the model, per run, in percent of the optimum."""
        return tuple(r.against_model.percent for r in self.runs)

    def as_json(self) -> dict[str, Any]:
        return {"style": self.style.name, "summary": self.style.summary,
                "parameters": self.style.as_json(), "sessions": self.sessions,
                "folds": self.folds, "runs": len(self.runs),
                "accuracy": {n: s.as_json() for n, s in self.accuracy.items()},
                "nodes": list(self.nodes), "percent_of_optimal": list(self.percent_of_optimal),
                "per_run": [r.as_json() for r in self.runs],
                "tables": {n: s.as_json() for n, s in self.tables.items()}}
