"""One within-subjects study runner: design, participants, phases, measures, statistics.

A study (DESIGN.md §10) is a `Design` — its conditions (a tree each, or the robot present
and inactive: a control), how many participants, the order scheme (a Williams design, a
cyclic Latin square, or a random order per participant), the phase length and tick rate,
phases back to back or fresh — run in a world by a `Phases` (who the participants are, and
how one phase of a condition is run and measured), and analysed per measure: a one-way
repeated-measures ANOVA with Tukey post hocs as jamovi reports them (the default), or
Friedman's test with Wilcoxon post hocs (`Test.NONPARAMETRIC`), over the analysed
conditions; every other condition is described and compared with the control beside it.
`run_within` returns a typed `WithinResult`, whose `as_json` is results.json.

Randomness: one `numpy.random.Generator(seed)`.  Its first spawned stream draws the plan
(orders, then participants: `bt_study.design.plan_study`), its second the phases: each
participant a stream of its own, each phase of its session one spawned from that.  So adding
a participant changes no one already there, and a condition's phase is the same whatever
the world draws in another.

The GoBot study is an instance (`bt_study.gobot`), and so is a user's own world's study
(`btsynth study within WORLD`, `bt_study.world_phases`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Generic, Protocol, TypeVar

import numpy as np

from bt_runtime.spec import Tree
from bt_study.design import Progress, balanced_orders, no_progress, sample_participants
from bt_study.errors import StudyError
from bt_study.stats import (
    Analysis,
    Descriptives,
    Friedman,
    PairedCount,
    Relation,
    TwoSampleTest,
    analyse,
    count_paired,
    describe,
    friedman,
    signed_rank,
)

P = TypeVar("P")  # a participant, as the world draws it
C = TypeVar("C")  # what one phase leaves for the next (back to back)


class Orders(Enum):
    """How each participant's order of conditions is chosen."""

    WILLIAMS = "williams"  # a balanced Latin square (first-order carry-over balanced)
    LATIN = "latin"  # a cyclic Latin square: each condition once in each position per k
    RANDOM = "random"  # a uniformly random order per participant


class Test(Enum):
    """The omnibus test of each measure."""

    PARAMETRIC = "rm-anova"  # RM-ANOVA + Tukey on the paired differences (GoBot §4.4)
    NONPARAMETRIC = "friedman"  # Friedman + Wilcoxon signed-rank, Holm-adjusted


@dataclass(frozen=True, slots=True)
class Condition:
    """One condition: its name, its tree (None: the robot present and inactive), where the
    tree came from, and its size."""

    name: str
    tree: Tree | None
    source: str = ""
    nodes: int | None = None

    def as_json(self) -> dict[str, Any]:
        return {"source": self.source, "nodes": self.nodes}


@dataclass(frozen=True, slots=True)
class Measure:
    """A measure of a phase: its name (the key the phases give), how a report titles it,
    its unit, and which way a count against the control goes ("closer": LESS)."""

    name: str
    title: str = ""
    unit: str = ""
    relation: Relation = Relation.GREATER
    phrase: str = ""  # what a count says: "were closer to the robot"

    @property
    def label(self) -> str:
        return self.title or self.name


@dataclass(frozen=True)
class Design:
    """What the study is: conditions, participants, orders, phases and the analysis."""

    conditions: tuple[Condition, ...]
    participants: int
    phase_seconds: float
    hz: float = 10.0
    orders: Orders = Orders.WILLIAMS
    back_to_back: bool = True
    control: str | None = None  # the condition the counts compare with
    analysed: tuple[str, ...] = ()  # in the omnibus test (default: every condition)
    test: Test = Test.PARAMETRIC

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.conditions)

    @property
    def tested(self) -> tuple[str, ...]:
        return self.analysed or self.names

    @property
    def beside(self) -> tuple[str, ...]:
        """Conditions described and compared with the control, outside the omnibus test."""
        return tuple(n for n in self.names if n not in self.tested)

    def check(self) -> None:
        names = self.names
        if not names:
            raise StudyError("a study needs at least one condition")
        if len(set(names)) != len(names):
            raise StudyError(f"conditions must be distinct: {', '.join(names)}")
        if self.participants < 1:
            raise StudyError(f"a study needs at least one participant, not "
                             f"{self.participants}")
        if not self.phase_seconds > 0 or not self.hz > 0:
            raise StudyError(f"phases need a positive length and rate, not "
                             f"{self.phase_seconds} s at {self.hz} Hz")
        unknown = [n for n in (*self.analysed, *([self.control] if self.control else ()))
                   if n not in names]
        if unknown:
            raise StudyError(f"no condition {', '.join(unknown)} in this study "
                             f"({', '.join(names)})")
        if self.test is Test.NONPARAMETRIC and len(self.tested) < 3:
            raise StudyError("a Friedman test compares at least 3 conditions")

    def as_json(self) -> dict[str, Any]:
        return {"participants": self.participants, "phase_seconds": self.phase_seconds,
                "hz": self.hz, "conditions": list(self.names),
                "analysed": list(self.tested), "beside": list(self.beside),
                "control": self.control, "orders": self.orders.value,
                "phases": "back to back" if self.back_to_back else "fresh",
                "test": self.test.value,
                "trees": {c.name: c.as_json() for c in self.conditions}}


class Phases(Protocol[P, C]):
    """The world side of a study: who takes part, and one phase of a condition."""

    def person(self, rng: np.random.Generator) -> P:
        """A participant of the world's population, drawn from `rng` alone."""
        ...

    def describe(self, person: P) -> Mapping[str, Any]:
        """The participant as results.json records it."""
        ...

    def check(self, condition: Condition) -> None:
        """Refuse a condition the world cannot run (before minutes of work)."""
        ...

    def phase(self, condition: Condition, person: P, rng: np.random.Generator,
              previous: C | None, design: Design) -> tuple[Mapping[str, float], C | None]:
        """Run one phase and measure it; what it leaves for the next phase."""
        ...


@dataclass(frozen=True)
class Participant(Generic[P]):
    """One participant: an id (P01…), who, the order met, and each phase's measures."""

    id: str
    person: P
    described: Mapping[str, Any]
    order: tuple[str, ...]
    phases: Mapping[str, Mapping[str, float]]

    def as_json(self) -> dict[str, Any]:
        return {"id": self.id, **self.described, "order": list(self.order),
                "phases": {c: dict(self.phases[c]) for c in self.order}}


@dataclass(frozen=True)
class Beside:
    """A condition outside the omnibus test: described, and compared with the control."""

    condition: str
    descriptives: Descriptives
    count: PairedCount | None
    signed_rank: TwoSampleTest | None

    def as_json(self) -> dict[str, Any]:
        return {"descriptives": self.descriptives.as_json(),
                "vs_control": None if self.count is None else {
                    "count": self.count.as_json(),
                    "signed_rank": None if self.signed_rank is None
                    else self.signed_rank.as_json()}}


@dataclass(frozen=True)
class MeasureResult:
    """Everything about one measure: the omnibus test (None below 3 participants, with
    the reason), counts against the control, and the conditions beside the test."""

    measure: Measure
    data: Mapping[str, tuple[float, ...]]  # condition → one value per participant
    analysis: Analysis | Friedman | None
    note: str
    counts: Mapping[str, PairedCount]
    beside: Mapping[str, Beside]

    def test_json(self, design: Design) -> dict[str, Any]:
        if self.analysis is not None:
            return self.analysis.as_json()
        k, n = len(design.tested), design.participants
        if design.test is Test.NONPARAMETRIC:
            return {"test": "Friedman", "conditions": list(design.tested), "n": n,
                    "chi2": None, "df": k - 1, "p": None, "note": self.note}
        return {"conditions": list(design.tested), "n": n, "F": None,
                "df": [k - 1, (k - 1) * (n - 1)], "p": None, "eta2": None,
                "partial_eta2": None, "tukey": [], "note": self.note}


@dataclass(frozen=True)
class WithinResult(Generic[P]):
    """A finished within-subjects study."""

    design: Design
    seed: int | None  # None: drawn from a Generator the caller gave
    participants: tuple[Participant[P], ...]
    measures: Mapping[str, MeasureResult]
    meta: Mapping[str, Any] = field(default_factory=dict)  # what the instance adds

    def data(self, measure: str, conditions: Sequence[str] | None = None
             ) -> dict[str, list[float]]:
        values = self.measures[measure].data
        return {c: list(values[c]) for c in (conditions or self.design.names)}

    def as_json(self) -> dict[str, Any]:
        study = {**self.meta, "seed": self.seed, **self.design.as_json()}
        return {"study": study,
                "participants": [p.as_json() for p in self.participants],
                "tests": {m: r.test_json(self.design) for m, r in self.measures.items()},
                "counts": {m: {c: k.as_json() for c, k in r.counts.items()}
                           for m, r in self.measures.items()},
                "beside": {name: {m: r.beside[name].as_json() for m, r in self.measures.items()}
                           for name in self.design.beside}}


def orders_for(design: Design, rng: np.random.Generator) -> tuple[tuple[str, ...], ...]:
    """Each participant's order of the conditions, by the design's scheme."""
    names, n = design.names, design.participants
    if design.orders is Orders.WILLIAMS:
        return balanced_orders(names, n, rng)
    if design.orders is Orders.LATIN:
        k = len(names)
        shift = [int(i) for i in rng.permutation(k)]
        return tuple(tuple(names[shift[(i + j) % k]] for j in range(k)) for i in range(n))
    return tuple(tuple(names[int(j)] for j in rng.permutation(len(names))) for _ in range(n))


def run_within(design: Design, phases: Phases[P, C], measures: Sequence[Measure] | None, *,
               seed: int | np.random.Generator, progress: Progress = no_progress,
               meta: Mapping[str, Any] | None = None, prefix: str = "P") -> WithinResult[P]:
    """Run every participant's session (see the module docstring) and analyse it; `seed`
    may be a Generator of the caller's (a study inside a study: the GoBot loop's), and
    `measures` None (every measure the phases give, by name)."""
    design.check()
    for condition in design.conditions:
        phases.check(condition)
    by_name = {c.name: c for c in design.conditions}
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    plan_rng, phase_rng = rng.spawn(2)
    order_rng, people_rng = plan_rng.spawn(2)
    orders = orders_for(design, order_rng)
    people = sample_participants(phases.person, design.participants, people_rng)
    digits = max(2, len(str(design.participants)))
    total = design.participants * len(design.conditions)
    progress(0, total, f"{prefix}{1:0{digits}d} {orders[0][0]}")
    done = 0
    participants: list[Participant[P]] = []
    for i, (order, person, stream) in enumerate(zip(orders, people,
                                                    phase_rng.spawn(design.participants))):
        ident = f"{prefix}{i + 1:0{digits}d}"
        measured: dict[str, Mapping[str, float]] = {}
        carry: C | None = None
        for name, rng in zip(order, stream.spawn(len(order))):
            values, left = phases.phase(by_name[name], person, rng, carry, design)
            measured[name] = values
            carry = left if design.back_to_back else None
            done += 1
            progress(done, total, f"{ident} {name}")
        participants.append(Participant(ident, person, phases.describe(person), order,
                                        measured))
    if measures is None:  # the world's own: what its first phase measured
        first = participants[0]
        measures = [Measure(name) for name in first.phases[first.order[0]]]
    results = {m.name: analyse_measure(design, m, participants) for m in measures}
    return WithinResult(design, seed if isinstance(seed, int) else None, tuple(participants),
                        results, dict(meta or {}))


def analyse_measure(design: Design, measure: Measure,
                    participants: Sequence[Participant[Any]]) -> MeasureResult:
    """The omnibus test, the counts and the conditions beside the test, for one measure."""
    missing = [p.id for p in participants for c in design.names
               if measure.name not in p.phases[c]]
    if missing:
        raise StudyError(f"the phases gave no '{measure.name}' for {', '.join(missing[:3])}")
    data = {c: tuple(float(p.phases[c][measure.name]) for p in participants)
            for c in design.names}
    n = len(participants)
    analysis: Analysis | Friedman | None = None
    note = ""
    if n < 3:
        note = f"a repeated-measures test needs at least 3 participants, got {n}"
    elif design.test is Test.NONPARAMETRIC:
        analysis = friedman(data, design.tested)
    else:
        analysis = analyse(data, design.tested)
    control = design.control
    counts = {c: count_paired(data, c, control, measure.relation)
              for c in design.names if control is not None and c != control}
    beside = {}
    for name in design.beside:
        if control is None or name == control:
            beside[name] = Beside(name, describe(name, data[name]), None, None)
        else:
            beside[name] = Beside(name, describe(name, data[name]), counts[name],
                                  signed_rank(data[name], data[control]))
    return MeasureResult(measure, data, analysis, note, counts, beside)
