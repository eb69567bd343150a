"""Estimate a model's probabilities from observed transitions (DESIGN.md §11).

Each `probabilistic` written in the domain (`model_numbers.Node`: one occurrence in the
file, however many ground actions and `when` contexts instantiate it) is one categorical
distribution over its branches and, when its branches sum below 1, "no change".  Every
observed transition (state, action, next state) is explained by the outcomes of the
action that lead from the state to the next one (`Catalogue.outcomes`); its likelihood is
the sum, over those outcomes, of the product of the probabilities of the branches each
takes — outcomes of different branches can reach the same successor, and independent or
nested `probabilistic`s combine.

The prior is a symmetric Dirichlet(α, …, α) over the categories of each node; α = 1 by
default: the uniform distribution over the probability simplex (Laplace's rule of
succession), which keeps every branch possible however rarely it was seen (a branch
estimated at 0 would make the model refuse the next session that shows it) and weighs as
much as one observation per category, so a few sessions already move the numbers.  α = ½
is Jeffreys' prior.

Where each transition has one explanation the counts are observed and the posterior is
exactly Dirichlet(α + n): its mean is the estimate, its Beta marginal
Beta(α + n_i, Σ(α + n) − α − n_i) gives each branch's 95 % credible interval.  Where
branches are confounded in some transitions, the counts are latent: expectation
maximization (Dempster, Laird & Rubin 1977) alternates expected counts under the current
numbers (E) with the posterior mean of Dirichlet(α + expected counts) (M) to a fixed
point.  Expected counts are not observations — those of a transition where two branches
lead to the same state say nothing about how the two split — so each interval is the
Beta with the estimate as its mean and the variance the data leave (the observed
information: the complete-data one less the variance of the complete-data score given the
data, Louis 1982); where the data fix a number not at all, its interval is the prior's.
`confounded` names every pair of branches the data never tell apart (both possible, and
both or neither explaining, wherever either was possible), and every combination of
numbers of several nodes that changes no observed outcome (a null direction of the
Jacobian of the observed successor distributions: Rothenberg 1971).

Transitions no outcome explains — an unknown action, a precondition that does not hold,
a state that breaks a functional group, a successor no branch reaches — are counted and
kept as `Mismatch`es, never used and never silently dropped.  A node that explains no
transition keeps its numbers.  `rewrite` puts the estimates into the file in place: only
the numbers change (`Category.text`: at most 4 decimals, more only where a positive
estimate would round to 0; rounded by largest remainder so the branches of a node sum
exactly to 1 with "no change" counted among them, so a node that summed to 1 still does
and one that left mass to "no change" leaves what the data say).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from decimal import Decimal

import numpy as np

from bt_runtime.spec import model_id
from bt_synth.em import EM
from bt_synth.errors import ModelError
from bt_synth.ground import Grounding, atom_text, holds
from bt_synth.model_numbers import Catalogue, Node, Number
from btsynth.errors import BtsynthError

DECIMALS = 4
"""Decimals of a fitted probability (more only where a positive estimate needs them)."""
MAX_DECIMALS = 12
EXAMPLES = 5
"""Mismatches kept per kind, with where they are in the logs."""
CREDIBLE = 0.95
MAX_PRIOR = 1e6
"""A larger prior says the data do not count: refused rather than written back (issue 26)."""
UNITS_SHOWN = 12
IDLE = "idle"
SEVERAL = "several actions at once"
UNFINISHED = "unfinished at the end of the log"
ENDED = "unfinished at the end of its episode"
UNKNOWN = ("unknown action", "unknown atom")


class LogError(BtsynthError):
    """A session log that is not what `from_steps` reads; the message names the step."""


@dataclass(frozen=True, slots=True)
class Transition:
    """One observed step: the atoms true before, the action taken, the atoms true after.

    `where` says where it was read (`session.json: step 12`) for the messages."""

    true_atoms: tuple[str, ...]
    action: str
    next_true_atoms: tuple[str, ...]
    where: str = ""
    unit: str = ""  # the session and episode it belongs to (`log.json session 2 episode 7`)


@dataclass(frozen=True, slots=True)
class Mismatch:
    """A transition the model cannot explain: `kind` is `unknown action`, `not applicable`,
    `invalid state` or `unexplained`."""

    kind: str
    where: str
    detail: str


@dataclass(frozen=True)
class Category:
    """One branch (or "no change", `number` None) of a node: its expected count, its
    posterior mean and credible interval, and the number to write (`text`, None for "no
    change" and for a node left as written)."""

    number: Number | None
    count: float
    estimate: float
    low: float
    high: float
    text: str | None


@dataclass(frozen=True)
class NodeFit:
    """A node's categories as fitted; `observations` is the (expected) number of times it
    was taken.  A node without data keeps its numbers (`estimate` = as written)."""

    node: Node
    categories: tuple[Category, ...]
    observations: float

    @property
    def has_data(self) -> bool:
        return self.observations > 0


@dataclass(frozen=True)
class Unit:
    """One session or episode of the logs: its transitions, how many the model explains,
    and the numbers (line:col of their `probabilistic`) its explained transitions inform."""

    unit: str
    transitions: int
    explained: int
    informs: tuple[str, ...]

    def as_json(self) -> dict[str, object]:
        return {"unit": self.unit, "transitions": self.transitions,
                "explained": self.explained, "informs": list(self.informs)}


@dataclass(frozen=True)
class Fit:
    """The fitted nodes, and what the data could not explain or tell apart."""

    nodes: tuple[NodeFit, ...]
    prior: float
    transitions: int
    explained: int
    mismatches: tuple[Mismatch, ...]  # the first `EXAMPLES` of each kind
    mismatch_counts: Mapping[str, int]
    confounded: tuple[str, ...]  # one note per pair of branches the data never separate
    iterations: int
    converged: bool
    notes: tuple[str, ...] = ()
    unknown_atoms: tuple[str, ...] = field(default=())
    units: tuple[Unit, ...] = ()

    def as_json(self) -> dict[str, object]:
        return {
            "prior": self.prior, "transitions": self.transitions, "explained": self.explained,
            "mismatches": dict(self.mismatch_counts),
            "mismatch_examples": [{"kind": m.kind, "where": m.where, "detail": m.detail}
                                  for m in self.mismatches],
            "em": {"iterations": self.iterations, "converged": self.converged},
            "nodes": [_node_json(n) for n in self.nodes],
            "no_data": [_where(n.node) for n in self.nodes if not n.has_data],
            "confounded": list(self.confounded), "unknown_atoms": list(self.unknown_atoms),
            "notes": list(self.notes), "units": [u.as_json() for u in self.units],
        }


def fit(grounding: Grounding, transitions: Iterable[Transition], prior: float = 1.0,
        texts: Mapping[str, str] | None = None, *, skip_unknown: bool = False) -> Fit:
    """Posterior estimates of every `probabilistic` of `grounding`'s domain.

    An atom or an action of the logs that the model does not have is a `LogError` naming
    it (a log of another model, a misspelling), unless `skip_unknown`: then the transitions
    that hold one are left out and counted.  Logs that explain no transition at all are a
    `LogError` too: a fit of nothing would write the model back as if it had been fitted.
    """
    if not prior > 0 or not math.isfinite(prior) or prior > MAX_PRIOR:
        raise ModelError(f"the Dirichlet prior must be a number above 0 and at most "
                         f"{MAX_PRIOR:g}, not {prior:g}")
    catalogue = Catalogue(grounding, texts)
    reader = _Reader(catalogue)
    observed: dict[tuple[int, int, int], int] = {}
    units: dict[str, list[int]] = {}
    informs: dict[str, set[int]] = {}
    seen = 0
    for t in transitions:
        seen += 1
        tally = units.setdefault(t.unit, [0, 0])
        tally[0] += 1
        key = reader.read(t)
        if key is not None:
            observed[key] = observed.get(key, 0) + 1
            tally[1] += 1
            informs.setdefault(t.unit, set()).update(
                node for o in catalogue.outcomes(key[0], key[1]) for node, _ in o.choices)
    unknown = {kind: reader.counts.get(kind, 0) for kind in UNKNOWN}
    if any(unknown.values()) and not skip_unknown:
        first, *others = [m for m in reader.mismatches if m.kind in UNKNOWN][:3]
        more = sum(unknown.values()) - 1 - len(others)
        raise LogError(f"{first.where}: error: the logs name what the model does not have: "
                       f"{first.detail}"
                       + "".join(f"; {m.where}: {m.detail}" for m in others)
                       + (f" (and {more} more)" if more else "")
                       + "; are they logs of this model?  --skip-unknown leaves those "
                         "transitions out, with a count")
    if not observed:
        where = f"{reader.mismatches[0].where}: error: " if reader.mismatches else ""
        raise LogError(f"{where}the model explains none of the {seen} transitions of the "
                       "logs (btsynth fit writes nothing it could not fit): "
                       + (", ".join(f"{n} {k}" for k, n in sorted(reader.counts.items()))
                          or "no transition"))
    em = EM(catalogue, observed, prior)
    counts, theta, iterations, converged = em.run()
    kept = em.kept()
    nodes = tuple(_node_fit(catalogue, node, counts[node.index], theta[node.index], prior,
                            kept[em.offset[node.index]:em.offset[node.index + 1]])
                  for node in catalogue.nodes)
    notes = []
    if any(n.node.oneof and n.has_data for n in nodes):
        notes.append("a oneof has no numbers written: its estimates are reported, not written")
    node_where = [f"{node.span.line}:{node.span.column}" for node in catalogue.nodes]
    return Fit(nodes, prior, seen, sum(observed.values()),
               tuple(reader.mismatches), dict(reader.counts),
               em.confounded() + em.unidentified(em.theta, em.counts), iterations,
               converged, tuple(notes), tuple(sorted(reader.unknown)),
               tuple(Unit(u, n, k, tuple(node_where[i] for i in sorted(informs.get(u, ()))))
                     for u, (n, k) in units.items()))


# ---------------------------------------------------------------- reading transitions


@dataclass(frozen=True, slots=True)
class Decision:
    """One decision of a run's steps: the atoms true when it started, the actions it ticked
    (in order, each once), where it starts, the session and episode it belongs to, and the
    atoms of the next step of the same one (None where the decision `ended` with its
    episode, `ENDED`, or with the log, `UNFINISHED`)."""

    true_atoms: tuple[str, ...]
    actions: tuple[str, ...]
    where: str
    unit: str
    next_true_atoms: tuple[str, ...] | None
    ended: str | None = None
    cut: bool = False  # still running at a step marked `end`


def decisions(steps: Sequence[object], source: str = "") -> list[Decision]:
    """The decisions of a run's steps (`simulate --json`'s records, as dicts with
    `true_atoms`, `actions` and `status`).

    A decision runs from the tick the root starts to the tick it returns other than
    RUNNING (every tick when actions take one tick).  Steps that carry a `session` or an
    `episode` belong to it, and a decision never runs into another one: a decision whose
    next step is in another one ended with its episode (`ENDED`), as does one still
    running where the world logged the episode's last state (a step marked `end`, where no
    decision starts)."""
    result: list[Decision] = []
    start: int | None = None
    actions: list[str] = []

    def atoms(i: int) -> tuple[str, ...]:
        step = steps[i]
        value = step.get("true_atoms") if isinstance(step, dict) else None
        if not isinstance(value, list) or not all(isinstance(a, str) for a in value):
            raise LogError(f"{source}: step {i} has no true_atoms (a list of strings such "
                           "as \"(hit)\")")
        return tuple(value)

    def unit(i: int) -> tuple[object, object]:
        step = steps[i]
        assert isinstance(step, dict)
        return step.get("session"), step.get("episode")

    def label(i: int) -> str:
        session, episode = unit(i)
        parts = [source] + ([f"session {session}"] if session is not None else []) + \
            ([f"episode {episode}"] if episode is not None else [])
        return " ".join(p for p in parts if p)

    def decided(begun: int, following: tuple[str, ...] | None, ended: str | None,
                cut: bool = False) -> None:
        result.append(Decision(atoms(begun), tuple(actions), f"{source}: step {begun}",
                               label(begun), following, ended, cut))

    for i, step in enumerate(steps):
        atoms(i)
        assert isinstance(step, dict)
        if step.get("end"):  # the episode's last state: an end, not a decision
            if actions and start is not None:
                decided(start, None, ENDED, cut=True)
            actions, start = [], None
            continue
        ticked = step.get("actions", [])
        if not isinstance(ticked, list):
            raise LogError(f"{source}: step {i}: actions are a list")
        if start is None:
            start = i
        actions += [str(a) for a in ticked if str(a) not in actions]
        if step.get("status") == "RUNNING" and i + 1 < len(steps) and unit(i + 1) == unit(i):
            continue
        if i + 1 >= len(steps):
            decided(start, None, UNFINISHED)
        elif unit(i + 1) != unit(start):
            decided(start, None, ENDED)
        else:
            decided(start, atoms(i + 1), None)
        actions, start = [], None
    return result


def from_steps(steps: Sequence[object], source: str = "") -> tuple[list[Transition],
                                                                      dict[str, int]]:
    """The transitions of a run's steps (`decisions`), and how many decisions made none, by
    reason.

    A decision is a transition when it ticked exactly one action: from the atoms true when
    it started to those of the next step of its episode.  One that ticked no action
    (`IDLE`), several (`SEVERAL`, a parallel node), ended with its episode (`ENDED`) or with
    the log (`UNFINISHED`) is left out and counted.
    """
    result: list[Transition] = []
    skipped: dict[str, int] = {}
    for d in decisions(steps, source):
        reason = None
        if d.cut:
            reason = ENDED
        elif not d.actions:
            reason = IDLE
        elif len(d.actions) > 1:
            reason = SEVERAL
        elif d.next_true_atoms is None:
            reason = d.ended or UNFINISHED
        if reason is not None:
            skipped[reason] = skipped.get(reason, 0) + 1
        else:
            assert d.next_true_atoms is not None
            result.append(Transition(d.true_atoms, d.actions[0], d.next_true_atoms, d.where,
                                     d.unit))
    return result, skipped


def atom_key(text: str) -> str:
    """How atoms and actions are compared: case-folded, single spaces, in parentheses."""
    return "(" + " ".join(re.sub(r"[()]", " ", text).split()).casefold() + ")"


class _Reader:
    """Turns observed transitions into (action, state, successor) of the ground model."""

    def __init__(self, catalogue: Catalogue) -> None:
        self.catalogue = catalogue
        g = catalogue.grounding
        self.grounding = g
        self.variables = {atom_key(atom_text(a)): i for i, a in enumerate(g.atoms)}
        self.static = {atom_key(atom_text(a)) for a in g.static}
        self.actions: dict[str, int] = {}
        for i, a in enumerate(g.actions):
            self.actions.setdefault(atom_key(a.text), i)
            self.actions.setdefault(model_id(a.text).casefold(), i)
        self.mismatches: list[Mismatch] = []
        self.counts: dict[str, int] = {}
        self.unknown: set[str] = set()
        self.missing: str | None = None
        self.known = {atom_key(atom_text(a)) for a in g.atoms}
        self._explained: dict[tuple[int, int, int], bool] = {}
        self._keys: dict[str, str] = {}

    def _miss(self, kind: str, where: str, detail: str) -> None:
        self.counts[kind] = self.counts.get(kind, 0) + 1
        if sum(1 for m in self.mismatches if m.kind == kind) < EXAMPLES:
            self.mismatches.append(Mismatch(kind, where, detail))

    def state(self, atoms: Sequence[str]) -> int:
        s = 0
        for text in atoms:
            key = self._keys.get(text)
            if key is None:
                key = self._keys[text] = atom_key(text)
            v = self.variables.get(key)
            if v is not None:
                s |= 1 << v
            elif key not in self.static and key not in self.known:
                self.unknown.add(key)
                self.missing = key
        return s

    def valid(self, s: int) -> bool:
        for group in self.grounding.groups:
            members = (s & group.mask).bit_count()
            if members > 1 or (group.exactly_one and members == 0):
                return False
        return True

    def read(self, t: Transition) -> tuple[int, int, int] | None:
        a = self.actions.get(atom_key(t.action), self.actions.get(t.action.casefold()))
        if a is None:
            self._miss("unknown action", t.where, f"{t.action} is no ground action of the "
                                                 "model")
            return None
        self.missing = None
        s, s2 = self.state(t.true_atoms), self.state(t.next_true_atoms)
        if self.missing is not None:
            self._miss("unknown atom", t.where, f"{self.missing} is no atom of the model")
            return None
        for label, x in (("before", s), ("after", s2)):
            if not self.valid(x):
                self._miss("invalid state", t.where, f"the state {label} {t.action} breaks a "
                                                     "functional group")
                return None
        action = self.grounding.actions[a]
        if not holds(action.precondition, s):
            self._miss("not applicable", t.where, f"the precondition of {action.text} does "
                                                  "not hold before it")
            return None
        key = (a, s, s2)
        explained = self._explained.get(key)
        if explained is None:
            explained = any(o.successor(s) == s2 for o in self.catalogue.outcomes(a, s))
            self._explained[key] = explained
        if not explained:
            self._miss("unexplained", t.where, f"no outcome of {action.text} leads from "
                                               f"there to {_changed(self, s, s2)}")
            return None
        return key


def _changed(reader: _Reader, s: int, s2: int) -> str:
    atoms = reader.grounding.atoms
    added = [atom_text(atoms[v]) for v in range(len(atoms)) if s2 >> v & 1 and not s >> v & 1]
    deleted = [atom_text(atoms[v]) for v in range(len(atoms)) if s >> v & 1 and not s2 >> v & 1]
    parts = [f"+{a}" for a in added] + [f"-{a}" for a in deleted]
    return " ".join(parts) if parts else "no change"


# ---------------------------------------------------------------- estimates and text


def _node_fit(catalogue: Catalogue, node: Node, counts: np.ndarray, theta: np.ndarray,
              prior: float, kept: np.ndarray) -> NodeFit:
    """The node's estimates and intervals: each branch's Beta marginal of the Dirichlet
    posterior, its total (α₀ + 1) scaled by the information `kept` through the latent
    choices (moment matching: the Beta keeps the mean and takes the observed variance),
    never below the prior's own."""
    from scipy.special import betaincinv  # the Beta quantile, without scipy.stats' import
    n = len(node.probabilities)
    free = list(range(n)) + ([n] if node.rest else [])
    observations = float(counts[free].sum())
    numbers = [catalogue.branch_number(node.index, i) for i in range(n)] + [None]
    if observations <= 0:
        written = catalogue.values[node.index]
        return NodeFit(node, tuple(Category(numbers[i], 0.0, written[i], math.nan, math.nan,
                                            None) for i in free), 0.0)
    alpha = prior + counts[free]
    effective = np.maximum(prior * len(free), (float(alpha.sum()) + 1) * kept[free] - 1)
    mean = np.clip(alpha / alpha.sum(), 1e-300, 1.0)
    a, b = mean * effective, np.maximum((1 - mean) * effective, 1e-300)
    low = betaincinv(a, b, (1 - CREDIBLE) / 2)
    high = betaincinv(a, b, 1 - (1 - CREDIBLE) / 2)
    texts: list[str | None] = list(_decimals(theta[free])) if not node.oneof else [None] * len(free)
    if node.rest:
        texts[-1] = None  # "no change" is what the branches leave
    return NodeFit(node, tuple(Category(numbers[i], float(counts[i]), float(theta[i]),
                                        float(lo), float(hi), text)
                               for i, lo, hi, text in zip(free, low, high, texts)), observations)


def _decimals(values: np.ndarray) -> list[str]:
    """Short decimals for `values` (summing to 1) that sum to exactly 1 (largest remainder)."""
    for places in range(DECIMALS, MAX_DECIMALS + 1):
        unit = 10 ** places
        scaled = np.asarray(values, dtype=np.float64) * unit
        whole = np.floor(scaled).astype(np.int64)
        missing = unit - int(whole.sum())
        order = sorted(range(len(values)), key=lambda i: (-(scaled[i] - whole[i]), i))
        for i in order[:max(0, missing)]:
            whole[i] += 1
        if all(w > 0 for w, v in zip(whole, values) if v > 0) or places == MAX_DECIMALS:
            return [_text(int(w), places) for w in whole]
    raise AssertionError("unreachable")


def _text(units: int, places: int) -> str:
    value = (Decimal(units) / (Decimal(10) ** places)).normalize()
    text = format(value, "f")
    return text


def replacements(result: Fit, path: str) -> list[tuple[Number, str]]:
    """The numbers of `path` that change, with their new text, in file order."""
    found = [(c.number, c.text) for n in result.nodes for c in n.categories
             if c.number is not None and c.text is not None and c.number.path == path
             and c.text != c.number.written]
    return sorted(found, key=lambda item: item[0].span.start)


def rewrite(text: str, path: str, result: Fit) -> str:
    """`text` (the file at `path` the model was read from) with the fitted numbers in place;
    every other character stays as it is."""
    out, position = [], 0
    for number, new in replacements(result, path):
        start, end = number.span.start, number.span.end
        if text[start:end] != number.written:
            raise ModelError(f"{number.where}: the file no longer has {number.written} there")
        out += [text[position:start], new]
        position = end
    out.append(text[position:])
    return "".join(out)


def _where(node: Node) -> str:
    return f"{node.path}:{node.span.line}:{node.span.column}"


def _node_json(n: NodeFit) -> dict[str, object]:
    return {
        "where": _where(n.node), "line": n.node.span.line, "col": n.node.span.column,
        "action": n.node.action, "observations": n.observations,
        "branches": [{
            "line": c.number.line if c.number else None,
            "col": c.number.col if c.number else None,
            "branch": "no change" if c.number is None else c.number.branch,
            "written": c.number.written if c.number else None,
            "count": c.count, "estimate": c.estimate,
            "interval": [None if math.isnan(c.low) else c.low,
                         None if math.isnan(c.high) else c.high],
            "fitted": c.text,
        } for c in n.categories],
    }


def describe(result: Fit) -> str:
    """The fit as text: per node and branch the counts, estimates and 95 % intervals."""
    lines = [f"{result.transitions} transitions, {result.explained} explained; prior "
             f"Dirichlet({result.prior:g}); EM "
             + (f"{result.iterations} iterations" if result.iterations else "not needed")
             + ("" if result.converged else " (did not converge)")]
    for kind, count in sorted(result.mismatch_counts.items()):
        lines.append(f"model mismatch: {count} {kind}")
    for m in result.mismatches:
        lines.append(f"  {m.where}: {m.kind}: {m.detail}")
    lines.append(f"{'branch':<14} {'written':>9} {'count':>9} {'estimate':>9}  "
                 f"{'95 % interval':<17} fitted")
    for n in result.nodes:
        if not n.has_data:
            continue
        lines.append(f"probabilistic at {n.node.span.line}:{n.node.span.column} "
                     f"({n.node.action}), {n.observations:g} observations")
        for c in n.categories:
            where = f"{c.number.line}:{c.number.col}" if c.number else "no change"
            lines.append(f"  {where:<12} {c.number.written if c.number else '-':>9} "
                         f"{c.count:>9.4g} {c.estimate:>9.4f}  [{c.low:.4f}, {c.high:.4f}]"
                         f"  {c.text or '-'}")
    missing = [n for n in result.nodes if not n.has_data]
    if missing:
        lines.append(f"no data ({len(missing)} probabilistic, numbers kept): "
                     + ", ".join(f"{n.node.span.line}:{n.node.span.column}" for n in missing))
    if len(result.units) > 1:
        lines.append(f"per session and episode ({len(result.units)}): transitions, explained, "
                     "the probabilistics they inform")
        for u in result.units[:UNITS_SHOWN]:
            lines.append(f"  {u.unit or '(the log)'}: {u.transitions}, {u.explained}; "
                         + (", ".join(u.informs) or "none"))
        if len(result.units) > UNITS_SHOWN:
            lines.append(f"  (and {len(result.units) - UNITS_SHOWN} more: --report FILE.json "
                         "has them all)")
    lines += [f"note: {c}" for c in result.confounded]
    if result.unknown_atoms:
        lines.append(f"note: {len(result.unknown_atoms)} atoms of the logs are not in the "
                     f"model and were ignored (first: {result.unknown_atoms[0]})")
    lines += [f"note: {n}" for n in result.notes]
    return "\n".join(lines) + "\n"
