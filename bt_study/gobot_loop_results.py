"""The GoBot loop's results, typed: what `bt_study.gobot_loop.run_loop` found, part by part.

Each part is a frozen dataclass whose `as_json` is its part of results.json (the same keys
in the same order; floats unrounded: `btsynth.precision.json_text` rounds them on writing).
The report and the figure (`bt_study.gobot_loop_report`) read the attributes.  Mappings
keyed by data — a condition's name (`S-BT`, `refit-3`), a measure's name (`mean_distance`),
an action — stay mappings; a world's parameters pass through as JSON-ready data.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar

import numpy as np

from bt_runtime.mocks.gobot import MOTIONS
from bt_runtime.mocks.gobot_population import Child
from bt_study.gobot import MANUAL, SYNTHESIZED
from bt_study.gobot_measures import PhaseMeasures
from bt_study.stats import Descriptives, PairedCount, TukeyPair, TwoSampleTest
from bt_synth.fit import Transition

TOWARD, AWAY = MOTIONS[0], MOTIONS[1]
STUDY_TREES, RANDOM_ROBOT = "study_trees", "random_robot"
"""The world's two samples: under the study's trees, and under a random robot."""
STREAMS = ("numpy Generator(seed) spawned: 0 and 1 the sessions (as `btsynth study gobot "
           "--no-lidar`), 2 the held-out children, 3 the world's sessions, 4 the random robot")
DESIGN = ("every held-out child meets every condition in a fresh phase (robot at [robot] "
          "start, the child at a free spot), with the same random stream in every condition "
          "(common random numbers)")
EXPECTED = ("the approach per decision each tree's own model (the written one for the M-BT "
            "and S-BT, the fitted one for a refit tree and a robust refit tree) expects of the (state, action) pairs "
            "the tree took in the world")


class Jsonable(Protocol):
    def as_json(self) -> Any: ...


J = TypeVar("J", bound=Jsonable)
T = TypeVar("T")


def _json(x: Jsonable | None) -> Any:
    return None if x is None else x.as_json()


@dataclass(frozen=True, slots=True)
class BySample(Generic[T]):
    """One value for each of the world's samples, in results.json's order."""

    study_trees: T
    random_robot: T

    def items(self) -> tuple[tuple[str, T], tuple[str, T]]:
        return (STUDY_TREES, self.study_trees), (RANDOM_ROBOT, self.random_robot)

    def values(self) -> tuple[T, T]:
        return self.study_trees, self.random_robot


def by_sample_json(values: BySample[J] | BySample[J | None]) -> dict[str, Any]:
    return {name: _json(v) for name, v in values.items()}


# ---------------------------------------------------------------- what was run


@dataclass(frozen=True, slots=True)
class TreeSource:
    """A tree the loop starts from: where it came from, and its size."""

    source: str
    nodes: int

    def as_json(self) -> dict[str, Any]:
        return {"source": self.source, "nodes": self.nodes}


@dataclass(frozen=True, slots=True)
class StudyInfo:
    """What was run: the settings, the model file, the M-BT and S-BT, the world."""

    seed: int
    sessions: tuple[int, ...]
    phase_seconds: float
    hz: float
    prior: float
    held_out_children: int
    world_sessions: int
    explore_phases: int
    domain: str
    manual: TreeSource
    synthesized: TreeSource
    world: Mapping[str, Any]  # the world's parameters, as `World.as_json` gives them

    def as_json(self) -> dict[str, Any]:
        return {"name": "gobot-loop", "seed": self.seed, "sessions": list(self.sessions),
                "phase_seconds": self.phase_seconds, "hz": self.hz, "prior": self.prior,
                "held_out_children": self.held_out_children,
                "world_sessions": self.world_sessions,
                "explore_phases": self.explore_phases, "domain": self.domain,
                "trees": {MANUAL: self.manual.as_json(),
                          SYNTHESIZED: self.synthesized.as_json()},
                "streams": STREAMS, "world": self.world}


# ---------------------------------------------------------------- sessions


@dataclass(frozen=True, slots=True)
class Decisions:
    """The transitions of one phase (`from_steps`) and the decisions it left out."""

    transitions: tuple[Transition, ...]
    skipped: Mapping[str, int]

    @property
    def outcomes(self) -> tuple[int, int, int]:
        """Decisions, and after how many of them the child moved toward / away."""
        toward = sum(TOWARD in t.next_true_atoms for t in self.transitions)
        away = sum(AWAY in t.next_true_atoms for t in self.transitions)
        return len(self.transitions), toward, away


@dataclass(frozen=True, slots=True)
class Recorded:
    """One session as the paper ran it: who, the order, each phase's measures and
    decisions (the control phase's are all idle)."""

    id: str
    child: Child
    order: tuple[str, ...]
    measures: Mapping[str, PhaseMeasures]
    phases: Mapping[str, Decisions]

    @property
    def transitions(self) -> tuple[Transition, ...]:
        """The session's transitions, in the order its phases ran."""
        return tuple(t for name in self.order for t in self.phases[name].transitions)

    def as_json(self) -> dict[str, Any]:
        return {"id": self.id, "age": round(self.child.age, 3), "order": list(self.order),
                "transitions": {c: len(self.phases[c].transitions) for c in self.order},
                "skipped": {c: dict(self.phases[c].skipped) for c in self.order},
                "measures": {c: self.measures[c].as_json() for c in self.order}}


# ---------------------------------------------------------------- coverage


@dataclass(frozen=True, slots=True)
class CoveredNode:
    """A `probabilistic` of the model: the (state, action) pairs whose outcomes it decides,
    and those of them each tree takes (trees that take none left out)."""

    index: int
    node: str  # line:column
    applies: tuple[str, ...]
    data_from: Mapping[str, tuple[str, ...]]

    def as_json(self) -> dict[str, Any]:
        return {"node": self.node, "applies": list(self.applies),
                "data_from": {t: list(p) for t, p in self.data_from.items()}}


@dataclass(frozen=True, slots=True)
class Coverage:
    """Which (state, action) pairs each tree takes, and so which nodes its data informs."""

    pairs: Mapping[str, tuple[str, ...]]  # tree → `SP·S (follow)`, sorted
    nodes: tuple[CoveredNode, ...]

    def informs(self, index: int) -> Mapping[str, tuple[str, ...]]:
        """The trees whose data inform node `index`, with the pairs."""
        return next((n.data_from for n in self.nodes if n.index == index), {})

    @property
    def informed(self) -> frozenset[str]:
        """The (state, action) pairs of every node some tree's data inform."""
        return frozenset(p for n in self.nodes if n.data_from for p in n.applies)

    def as_json(self) -> dict[str, Any]:
        return {"pairs": {n: list(p) for n, p in self.pairs.items()},
                "nodes": [n.as_json() for n in self.nodes]}


# ---------------------------------------------------------------- the world's samples


@dataclass(frozen=True, slots=True)
class Successors:
    """One (state, action) of a sample: its decisions, the share the written model can
    explain, and the world's successor distribution."""

    state: str
    action: str
    n: int
    explained: float
    next: Mapping[str, float]  # successor state (`SI·MT`) → share

    def as_json(self) -> dict[str, Any]:
        return {"state": self.state, "action": self.action, "n": self.n,
                "explained": self.explained, "next": dict(self.next)}


@dataclass(frozen=True, slots=True)
class WorldSample:
    """One of the world's samples: how it was drawn, what fit made of it, its structure."""

    how: str
    transitions: int
    explained: int
    mismatches: Mapping[str, int]
    no_data: tuple[str, ...]
    structure: tuple[Successors, ...]

    def as_json(self) -> dict[str, Any]:
        return {"how": self.how, "transitions": self.transitions, "explained": self.explained,
                "mismatches": dict(self.mismatches), "no_data": list(self.no_data),
                "structure": [s.as_json() for s in self.structure]}


@dataclass(frozen=True, slots=True)
class MarkovPair:
    """One (state, action) with enough decisions in both samples: total variation, χ² p."""

    state: str
    action: str
    n: tuple[int, int]
    tv: float
    p: float

    def as_json(self) -> dict[str, Any]:
        return {"state": self.state, "action": self.action, "n": list(self.n),
                "tv": self.tv, "p": self.p}


@dataclass(frozen=True, slots=True)
class Markov:
    """How far apart the successor distributions of one (state, action) are in two
    samples (a Markov state would make them equal)."""

    samples: tuple[str, str]
    at_least: int
    pairs: tuple[MarkovPair, ...]

    @property
    def compared(self) -> int:
        return len(self.pairs)

    @property
    def different(self) -> int:
        return sum(float(p.p) < 0.05 for p in self.pairs)

    @property
    def different_holm(self) -> int:
        """The pairs that differ at a family-wise .05 over all pairs compared (Holm 1979:
        the k-th smallest p against .05 / (m − k + 1), stopping at the first that is not
        below): beside `different`, which expects 5 % of Markov pairs to differ."""
        ps = sorted(float(p.p) for p in self.pairs)
        m = len(ps)
        for k, p in enumerate(ps):
            if not p <= 0.05 / (m - k):
                return k
        return m

    @property
    def mean_tv(self) -> float | None:
        return float(np.mean([p.tv for p in self.pairs])) if self.pairs else None

    @property
    def max_tv(self) -> float | None:
        return max(p.tv for p in self.pairs) if self.pairs else None

    def as_json(self) -> dict[str, Any]:
        return {"samples": list(self.samples), "at_least": self.at_least,
                "pairs": [p.as_json() for p in self.pairs], "compared": self.compared,
                "different": self.different, "different_holm": self.different_holm,
                "mean_tv": self.mean_tv, "max_tv": self.max_tv}


# ---------------------------------------------------------------- the fits


Interval = tuple[float | None, float | None]


@dataclass(frozen=True, slots=True)
class Frequency:
    """A branch's frequency in one world sample, among the transitions the node explains."""

    frequency: float
    n: float  # the node's observations in the sample
    interval: Interval

    def as_json(self) -> dict[str, Any]:
        return {"frequency": self.frequency, "n": self.n, "interval": list(self.interval)}


@dataclass(frozen=True, slots=True)
class BranchFit:
    """One branch of a `probabilistic`: written, fitted (with its 95 % interval), and the
    world's frequency in each sample (None: no data there)."""

    line: int
    col: int
    outcome: str  # in the paper's abbreviations: `MT →SI`
    written: str
    written_value: float
    count: float
    estimate: float
    interval: Interval
    fitted: str | None
    world: BySample[Frequency | None]

    def as_json(self) -> dict[str, Any]:
        return {"line": self.line, "col": self.col, "outcome": self.outcome,
                "written": self.written, "written_value": self.written_value,
                "count": self.count, "estimate": self.estimate,
                "interval": list(self.interval), "fitted": self.fitted,
                **by_sample_json(self.world)}


@dataclass(frozen=True, slots=True)
class NodeFit:
    """One `probabilistic` as fitted: where it is, its data, its branches."""

    node: str  # line:column
    action: str
    observations: float
    applies: tuple[str, ...]
    data_from: Mapping[str, tuple[str, ...]]
    branches: tuple[BranchFit, ...]

    def as_json(self) -> dict[str, Any]:
        return {"node": self.node, "action": self.action, "observations": self.observations,
                "applies": list(self.applies),
                "data_from": {t: list(p) for t, p in self.data_from.items()},
                "branches": [b.as_json() for b in self.branches]}


@dataclass(frozen=True, slots=True)
class Errors:
    """Against one world sample: mean |fitted − world| and |written − world| over the
    branches with data in both, and how often the fitted interval holds the world's."""

    branches: int
    mae_fitted: float | None
    mae_written: float | None
    coverage: float | None

    def as_json(self) -> dict[str, Any]:
        return {"branches": self.branches, "mae_fitted": self.mae_fitted,
                "mae_written": self.mae_written, "coverage": self.coverage}


@dataclass(frozen=True, slots=True)
class StateAction:
    """A state, and the action the S-BT and the refit tree take there."""

    state: str
    sbt: str | None
    refit: str | None
    sbt_optimal: bool
    sbt_loss: float | None

    @property
    def changed(self) -> bool:
        return self.sbt != self.refit

    def as_json(self) -> dict[str, Any]:
        return {"state": self.state, "sbt": self.sbt, "refit": self.refit,
                "changed": self.changed, "sbt_optimal": self.sbt_optimal,
                "sbt_loss": self.sbt_loss}


@dataclass(frozen=True, slots=True)
class Values:
    """Mean discounted values over the states, and from the initial state."""

    sbt: float
    refit: float
    optimal: float
    sbt_initial: float | None
    refit_initial: float | None

    def as_json(self) -> dict[str, Any]:
        return {"sbt": self.sbt, "refit": self.refit, "optimal": self.optimal,
                "sbt_initial": self.sbt_initial, "refit_initial": self.refit_initial}


@dataclass(frozen=True, slots=True)
class RefitTree:
    """A refit tree against the S-BT: size, edit distance, the action in each state, and
    both trees' values under the refit model and under the random robot's."""

    nodes: int
    counts: Mapping[str, int]
    edit_distance: int
    states: tuple[StateAction, ...]
    fitted_model: Values
    explored_model: Values

    @property
    def changed(self) -> int:
        """States where the refit tree takes another action than the S-BT."""
        return sum(s.changed for s in self.states)

    def as_json(self) -> dict[str, Any]:
        return {"nodes": self.nodes, "counts": dict(self.counts),
                "edit_distance": self.edit_distance,
                "states": [s.as_json() for s in self.states], "changed": self.changed,
                "values": {"fitted_model": self.fitted_model.as_json(),
                           "explored_model": self.explored_model.as_json()}}


@dataclass(frozen=True, slots=True)
class RobustTree:
    """The robust refit tree of one N (`compile FITTED --robust REPORT`: the worst case over
    the fit's 95 % intervals, a node without data at the prior's interval): the tree against
    the S-BT (`tree`, its values in the fitted point model), and at the initial state its
    worst case, the robust optimum, its value in the point model, the point optimum, and
    the S-BT's and the point refit tree's worst cases over the same intervals."""

    tree: RefitTree
    robust_value: float
    tree_worst_case: float
    tree_point_value: float
    point_optimal: float
    sbt_worst_case: float
    refit_worst_case: float
    from_data: int
    from_prior: int
    moved: int  # states whose action is not optimal in the fitted point model
    untried: tuple[str, ...]  # states (`SP·S`) whose action no data of this N tried there

    def as_json(self) -> dict[str, Any]:
        return {"tree": self.tree.as_json(), "robust_value": self.robust_value,
                "tree_worst_case": self.tree_worst_case,
                "tree_point_value": self.tree_point_value,
                "point_optimal": self.point_optimal, "sbt_worst_case": self.sbt_worst_case,
                "refit_worst_case": self.refit_worst_case,
                "probabilistics": {"data": self.from_data, "prior": self.from_prior},
                "moved_off_point_optimal": self.moved, "untried": list(self.untried)}


@dataclass(frozen=True, slots=True)
class FitResult:
    """The model fitted to the first `sessions` sessions, its tree, and its robust tree."""

    sessions: int
    transitions: int
    explained: int
    mismatches: Mapping[str, int]
    nodes_with_data: int
    errors: BySample[Errors]
    branches: tuple[NodeFit, ...]
    tree: RefitTree
    robust: RobustTree

    @property
    def no_data(self) -> tuple[str, ...]:
        """The nodes no transition informed."""
        return tuple(n.node for n in self.branches if not n.observations)

    def as_json(self) -> dict[str, Any]:
        return {"sessions": self.sessions, "transitions": self.transitions,
                "explained": self.explained, "mismatches": dict(self.mismatches),
                "nodes_with_data": self.nodes_with_data, "no_data": list(self.no_data),
                "errors": by_sample_json(self.errors),
                # only the probabilistics with data: the others (no_data) keep their written
                # numbers, and the world's numbers of every one are in "world"
                "branches": [n.as_json() for n in self.branches if n.observations],
                "tree": self.tree.as_json(), "robust": self.robust.as_json()}


@dataclass(frozen=True, slots=True)
class Limits:
    """The trees of the world's own numbers: under the study's trees (the refit trees'
    limit as N grows) and under the random robot (every branch measured)."""

    limit: RefitTree
    random: RefitTree

    def as_json(self) -> dict[str, Any]:
        return {"limit": self.limit.as_json(), "random": self.random.as_json()}


# ---------------------------------------------------------------- held out


@dataclass(frozen=True, slots=True)
class HeldChild:
    id: str
    child: Child

    def as_json(self) -> dict[str, Any]:
        return {"id": self.id, "child": self.child.as_json()}


@dataclass(frozen=True, slots=True)
class Summary:
    """One condition held out: descriptives of every measure (None: no value), its
    decisions, and the share of them each action took."""

    measures: Mapping[str, Descriptives | None]
    decisions: int
    actions: Mapping[str, float]

    def as_json(self) -> dict[str, Any]:
        return {**{m: _json(d) for m, d in self.measures.items()},
                "decisions": self.decisions, "actions": dict(self.actions)}


@dataclass(frozen=True, slots=True)
class Paired:
    """One condition against another on one measure: the paired mean difference (a − b),
    paired t (Tukey with two conditions) and its 95 % interval, Wilcoxon, the count."""

    n: int
    mean_a: float
    mean_b: float
    paired_t: TukeyPair
    ci95: Interval
    signed_rank: TwoSampleTest
    count: PairedCount

    def as_json(self) -> dict[str, Any]:
        return {"n": self.n, "mean_a": self.mean_a, "mean_b": self.mean_b,
                "paired_t": self.paired_t.as_json(), "ci95": list(self.ci95),
                "signed_rank": self.signed_rank.as_json(), "count": self.count.as_json()}


@dataclass(frozen=True, slots=True)
class TooFew:
    """No comparison: fewer than 3 children with a value in both conditions."""

    n: int
    note: str = "fewer than 3 children with a value in both"

    def as_json(self) -> dict[str, Any]:
        return {"n": self.n, "note": self.note}


@dataclass(frozen=True, slots=True)
class Expected:
    """What a tree's own model expects of the decisions it took, per child and on average."""

    per_child: tuple[float | None, ...]
    mean: float | None

    def as_json(self) -> dict[str, Any]:
        return {"per_child": list(self.per_child), "mean": self.mean}


@dataclass(frozen=True, slots=True)
class HeldOut:
    """Every condition with every held-out child: values, summaries, each tree against
    the S-BT, and what each tree's model expected."""

    children: tuple[HeldChild, ...]
    conditions: tuple[str, ...]
    values: Mapping[str, Mapping[str, tuple[float | None, ...]]]  # condition → measure →
    summary: Mapping[str, Summary]
    vs_sbt: Mapping[str, Mapping[str, Paired | TooFew]]  # condition → measure →
    expected: Mapping[str, Expected]  # the conditions with a model, in their order
    vs_mbt: Mapping[str, Mapping[str, Paired | TooFew]]  # the learned trees against the M-BT

    def mean(self, condition: str, measure: str) -> float | None:
        d = self.summary[condition].measures[measure]
        return None if d is None else float(d.mean)

    def versus(self, condition: str, measure: str, against: str = SYNTHESIZED
               ) -> Paired | None:
        """`condition` against the S-BT (or the M-BT) on `measure` (None: no
        comparison)."""
        table = self.vs_sbt if against == SYNTHESIZED else self.vs_mbt
        found = table[condition][measure]
        return found if isinstance(found, Paired) else None

    def as_json(self) -> dict[str, Any]:
        return {"children": [c.as_json() for c in self.children],
                "conditions": list(self.conditions), "design": DESIGN,
                "values": {c: {m: list(v) for m, v in by.items()}
                           for c, by in self.values.items()},
                "summary": {c: s.as_json() for c, s in self.summary.items()},
                "vs_sbt": {c: {m: v.as_json() for m, v in by.items()}
                           for c, by in self.vs_sbt.items()},
                "vs_mbt": {c: {m: v.as_json() for m, v in by.items()}
                           for c, by in self.vs_mbt.items()},
                "expected_approach": {"what": EXPECTED, "by_condition": {
                    c: e.as_json() for c, e in self.expected.items()}}}


# ---------------------------------------------------------------- the whole


@dataclass(frozen=True, slots=True)
class LoopResult:
    """Everything the loop found; `as_json` is results.json."""

    study: StudyInfo
    sessions: tuple[Recorded, ...]
    coverage: Coverage
    world: BySample[WorldSample]
    markov: Markov
    fits: tuple[FitResult, ...]
    limits: Limits
    held_out: HeldOut
    written: RefitTree | None = None
    """The written model's own tree against the S-BT, where the S-BT is another model's
    (`--sbt`); held out as `written`."""

    def as_json(self) -> dict[str, Any]:
        data = {"study": self.study.as_json(),
                "sessions": [s.as_json() for s in self.sessions],
                "coverage": self.coverage.as_json(), "world": by_sample_json(self.world),
                "markov": self.markov.as_json(), "fits": [f.as_json() for f in self.fits],
                "limits": self.limits.as_json(), "held_out": self.held_out.as_json()}
        if self.written is not None:
            data["written"] = self.written.as_json()
        return data
