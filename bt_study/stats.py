"""Statistics as the papers report them, with numpy and scipy only (scipy imported lazily).

GoBot §4.4 analysed every measure in jamovi 2.3.21 with a one-way repeated-measures ANOVA
(α = 0.05), Tukey's HSD for pairwise comparisons after a significant main effect, η² as the
effect size, and counts of participants with a higher (or equal) value in a robot phase than
in control (§5).  What is computed here, and how it matches jamovi:

- RM-ANOVA: SS_total = SS_effect + SS_subjects + SS_error over the n × k table;
  F(k−1, (k−1)(n−1)) = MS_effect / MS_error; η² = SS_effect / SS_total (the classical η²,
  between-subject SS included: GoBot's η² = 0.466 with F(2, 20) = 16.5 is this one, its
  partial η² would be 0.623); partial η² = SS_effect / (SS_effect + SS_error).
- Sphericity: Mauchly's W = det(M) / (tr(M)/d)^d on the covariance M of d = k−1 orthonormal
  contrasts, χ² = −(n−1)·ρ·ln W with ρ = 1 − (2d² + d + 2) / (6d(n−1)), d(d+1)/2 − 1
  degrees of freedom, and the p-value with the second-order term of R's `mauchly.test`
  (which jamovi reaches through `car`; that term vanishes for k = 3).  Greenhouse–Geisser
  ε = tr(M)² / (d·tr(M²)); Huynh–Feldt ε = (n·d·ε_GG − 2) / (d·(n − 1 − d·ε_GG)), capped at 1.
  The corrected p-values are reported beside the uncorrected one, never silently applied.
- Tukey on paired differences, as jamovi's RM post hoc: for each pair the differences
  d_i = a_i − b_i, se = sd(d)/√n, t = mean(d)/se with n − 1 degrees of freedom, and
  p = P(Q > √2·|t|) for the studentized range Q with k groups and n − 1 degrees of freedom.

Undefined numbers are None (and `as_json` writes every non-finite float as null), with a
`note` that says why: no variance at all, no error variance, two conditions (sphericity
holds trivially), fewer participants than conditions (Mauchly's test needs n ≥ k).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from itertools import combinations
from typing import Any

import numpy as np

from bt_study.errors import StudyError

# A sum of squares this small against the sum of the squared values is rounding, not data.
_ZERO = 1e-20


def _num(x: float | None) -> float | None:
    """Return a plain float, or None where the number is undefined or infinite."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _table(data: Mapping[str, Sequence[float]],
           conditions: Sequence[str] | None) -> tuple[tuple[str, ...], np.ndarray]:
    """Return the condition names and the n × k float table, or say what is wrong."""
    names = tuple(data) if conditions is None else tuple(conditions)
    if len(names) < 2:
        raise StudyError(f"a within-subjects test needs at least 2 conditions, got {len(names)}")
    if len(set(names)) != len(names):
        raise StudyError(f"conditions repeat: {', '.join(names)}")
    missing = [c for c in names if c not in data]
    if missing:
        raise StudyError(f"no data for condition(s) {', '.join(missing)}; "
                         f"the data has {', '.join(data) or 'none'}")
    lengths = {c: len(data[c]) for c in names}
    if len(set(lengths.values())) != 1:
        shown = ", ".join(f"{c}: {m}" for c, m in lengths.items())
        raise StudyError(f"every participant needs a value in every condition ({shown})")
    n = lengths[names[0]]
    if n < 3:
        raise StudyError(f"a repeated-measures test needs at least 3 participants, got {n}")
    table = np.empty((n, len(names)), dtype=np.float64)
    for j, c in enumerate(names):
        for i, value in enumerate(data[c]):
            try:
                table[i, j] = float(value)
            except (TypeError, ValueError):
                raise StudyError(f"condition {c}, participant {i + 1}: "
                                 f"not a number: {value!r}") from None
            if not math.isfinite(table[i, j]):
                raise StudyError(f"condition {c}, participant {i + 1}: "
                                 f"not a finite number: {value!r}")
    return names, table


# ---------------------------------------------------------------- descriptives


@dataclass(frozen=True, slots=True)
class Descriptives:
    """One condition's n, mean, sd (n − 1), median, quartiles (linear, R type 7), range."""

    condition: str
    n: int
    mean: float
    sd: float | None
    median: float
    q1: float
    q3: float
    min: float
    max: float

    def as_json(self) -> dict[str, Any]:
        return {"n": self.n, "mean": _num(self.mean), "sd": _num(self.sd),
                "median": _num(self.median), "q1": _num(self.q1), "q3": _num(self.q3),
                "min": _num(self.min), "max": _num(self.max)}


def describe(condition: str, values: Sequence[float]) -> Descriptives:
    """Summarise one condition's values."""
    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        raise StudyError(f"condition {condition}: no values to describe")
    if not np.all(np.isfinite(x)):
        raise StudyError(f"condition {condition}: values must be finite numbers")
    q1, median, q3 = (float(q) for q in np.percentile(x, [25.0, 50.0, 75.0]))
    return Descriptives(condition=condition, n=int(x.size), mean=float(x.mean()),
                        sd=float(x.std(ddof=1)) if x.size > 1 else None, median=median,
                        q1=q1, q3=q3, min=float(x.min()), max=float(x.max()))


def describe_all(data: Mapping[str, Sequence[float]],
                 conditions: Sequence[str] | None = None) -> tuple[Descriptives, ...]:
    """Summarise each condition, in the order given (default: the mapping's)."""
    names = tuple(data) if conditions is None else tuple(conditions)
    missing = [c for c in names if c not in data]
    if missing:
        raise StudyError(f"no data for condition(s) {', '.join(missing)}")
    return tuple(describe(c, data[c]) for c in names)


# ---------------------------------------------------------------- repeated-measures ANOVA


@dataclass(frozen=True, slots=True)
class Sphericity:
    """Mauchly's test and the Greenhouse–Geisser and Huynh–Feldt ε of an RM-ANOVA."""

    w: float | None
    chi2: float | None
    df: int
    p: float | None
    gg_epsilon: float | None
    hf_epsilon: float | None
    note: str = ""

    def as_json(self) -> dict[str, Any]:
        return {"W": _num(self.w), "chi2": _num(self.chi2), "df": self.df, "p": _num(self.p),
                "gg_epsilon": _num(self.gg_epsilon), "hf_epsilon": _num(self.hf_epsilon),
                "note": self.note}


@dataclass(frozen=True, slots=True)
class RMAnova:
    """A one-way repeated-measures ANOVA, as jamovi's table shows it."""

    conditions: tuple[str, ...]
    n: int
    df: tuple[int, int]
    ss_effect: float
    ss_subjects: float
    ss_error: float
    ss_total: float
    f: float | None
    p: float | None
    eta2: float | None
    partial_eta2: float | None
    sphericity: Sphericity
    p_gg: float | None
    p_hf: float | None
    note: str = ""

    @property
    def ms_effect(self) -> float:
        return self.ss_effect / self.df[0]

    @property
    def ms_error(self) -> float:
        return self.ss_error / self.df[1]

    def significant(self, alpha: float = 0.05) -> bool:
        """Whether the uncorrected p is below α (False when p is undefined)."""
        return self.p is not None and self.p < alpha

    def as_json(self) -> dict[str, Any]:
        return {"conditions": list(self.conditions), "n": self.n, "F": _num(self.f),
                "df": list(self.df), "p": _num(self.p), "eta2": _num(self.eta2),
                "partial_eta2": _num(self.partial_eta2),
                "ss": {"effect": _num(self.ss_effect), "subjects": _num(self.ss_subjects),
                       "error": _num(self.ss_error), "total": _num(self.ss_total)},
                "ms": {"effect": _num(self.ms_effect), "error": _num(self.ms_error)},
                "sphericity": self.sphericity.as_json(), "p_gg": _num(self.p_gg),
                "p_hf": _num(self.p_hf), "note": self.note}


def _contrasts(k: int) -> np.ndarray:
    """Return k × (k−1) orthonormal contrasts (normalised Helmert), each orthogonal to 1."""
    c = np.zeros((k, k - 1))
    for j in range(1, k):
        c[:j, j - 1] = 1.0
        c[j, j - 1] = -float(j)
        c[:, j - 1] /= math.sqrt(j * (j + 1))
    return c


def mauchly(table: np.ndarray) -> Sphericity:
    """Mauchly's test of sphericity and the ε corrections for an n × k table (module doc)."""
    from scipy import stats

    n, k = table.shape
    d = k - 1
    df = d * (d + 1) // 2 - 1
    if d < 2:
        return Sphericity(None, None, 0, None, 1.0, 1.0,
                          "sphericity holds trivially with two conditions: no test")
    contrasts = _contrasts(k)
    m = contrasts.T @ np.cov(table, rowvar=False, ddof=1) @ contrasts
    trace = float(np.trace(m))
    if trace <= _ZERO * max(float(np.sum(table * table)), 1.0):
        return Sphericity(None, None, df, None, None, None,
                          "no variance in the differences between conditions")
    gg = min(1.0, trace * trace / (d * float(np.trace(m @ m))))
    hf_den = d * (n - 1 - d * gg)
    hf = 1.0 if hf_den <= 0 else min(1.0, (n * d * gg - 2.0) / hf_den)
    if n - 1 < d:
        return Sphericity(None, None, df, None, gg, hf,
                          f"Mauchly's test needs at least {k} participants for {k} conditions")
    rho = 1.0 - (2 * d * d + d + 2) / (6.0 * d * (n - 1))
    sign, logdet = np.linalg.slogdet(m)
    if sign <= 0:
        return Sphericity(0.0, math.inf, df, 0.0, gg, hf,
                          "the covariance of the contrasts is singular")
    log_w = float(logdet) - d * math.log(trace / d)
    chi2 = -(n - 1) * rho * log_w
    # R's second-order term (Anderson 1958, as coded in stats::mauchly.test): k, not d, in 3k.
    w2 = ((d + 2) * (d - 1) * (d - 2) * (2 * d ** 3 + 6 * d ** 2 + 3 * k + 2)
          / (288.0 * ((n - 1) * d * rho) ** 2))
    p1, p2 = float(stats.chi2.sf(chi2, df)), float(stats.chi2.sf(chi2, df + 4))
    p = min(1.0, max(0.0, p1 + w2 * (p2 - p1)))
    return Sphericity(math.exp(log_w), chi2, df, p, gg, hf)


def rm_anova(data: Mapping[str, Sequence[float]],
             conditions: Sequence[str] | None = None) -> RMAnova:
    """One-way repeated-measures ANOVA of `data` (condition → one value per participant).

    `conditions` picks and orders the levels (default: all, in the mapping's order); value i
    of every condition belongs to participant i.
    """
    from scipy import stats

    names, y = _table(data, conditions)
    n, k = y.shape
    grand = float(y.mean())
    rows, cols = y.mean(axis=1), y.mean(axis=0)
    ss_total = float(np.sum((y - grand) ** 2))
    ss_effect = float(n * np.sum((cols - grand) ** 2))
    ss_subjects = float(k * np.sum((rows - grand) ** 2))
    residual = y - rows[:, None] - cols[None, :] + grand
    ss_error = float(np.sum(residual * residual))
    df1, df2 = k - 1, (k - 1) * (n - 1)
    scale = max(float(np.sum(y * y)), 1.0)
    sphericity = mauchly(y)
    note = ""
    f: float | None
    p: float | None
    eta2: float | None = ss_effect / ss_total if ss_total > _ZERO * scale else None
    partial: float | None
    if ss_total <= _ZERO * scale:
        ss_effect = ss_subjects = ss_error = ss_total = 0.0
        f = p = partial = None
        note = "all values are equal: nothing to test"
    elif ss_error <= _ZERO * scale:
        ss_error = 0.0
        if ss_effect <= _ZERO * scale:
            f = p = partial = None
            note = "no variance within participants: nothing to test"
        else:
            f, p, partial = math.inf, 0.0, 1.0
            note = "no error variance: every participant shows the same differences"
    else:
        f = (ss_effect / df1) / (ss_error / df2)
        p = float(stats.f.sf(f, df1, df2))
        partial = ss_effect / (ss_effect + ss_error)

    def corrected(epsilon: float | None) -> float | None:
        if f is None or epsilon is None:
            return None
        return float(stats.f.sf(f, epsilon * df1, epsilon * df2))

    return RMAnova(conditions=names, n=n, df=(df1, df2), ss_effect=ss_effect,
                   ss_subjects=ss_subjects, ss_error=ss_error, ss_total=ss_total, f=f, p=p,
                   eta2=eta2, partial_eta2=partial, sphericity=sphericity,
                   p_gg=corrected(sphericity.gg_epsilon), p_hf=corrected(sphericity.hf_epsilon),
                   note=note)


# ---------------------------------------------------------------- Tukey on paired differences


@dataclass(frozen=True, slots=True)
class TukeyPair:
    """One pairwise comparison: diff = mean(a − b), its own se, t(df), Tukey-adjusted p."""

    a: str
    b: str
    diff: float
    se: float
    t: float
    df: int
    p: float
    note: str = ""

    def as_json(self) -> dict[str, Any]:
        return {"a": self.a, "b": self.b, "diff": _num(self.diff), "se": _num(self.se),
                "t": _num(self.t), "df": self.df, "p": _num(self.p), "note": self.note}


def tukey_p(t: float, k: int, df: int) -> float:
    """Return P(Q_{k,df} > √2·|t|), the Tukey-adjusted p of a t statistic among k means."""
    from scipy import stats

    if math.isnan(t):
        raise StudyError("Tukey p of an undefined t statistic")
    if math.isinf(t):
        return 0.0
    return min(1.0, max(0.0, float(stats.studentized_range.sf(math.sqrt(2.0) * abs(t), k, df))))


def tukey_paired(data: Mapping[str, Sequence[float]],
                 conditions: Sequence[str] | None = None) -> tuple[TukeyPair, ...]:
    """Tukey post hoc on paired differences for every pair (a, b), a before b in the order."""
    names, y = _table(data, conditions)
    n, k = y.shape
    pairs = []
    for i, j in combinations(range(k), 2):
        d = y[:, i] - y[:, j]
        diff = float(d.mean())
        se = float(d.std(ddof=1)) / math.sqrt(n)
        scale = max(float(np.sum(y[:, i] ** 2 + y[:, j] ** 2)), 1.0)
        note = ""
        if se * se * n * (n - 1) <= _ZERO * scale:
            se = 0.0
            if diff * diff * n <= _ZERO * scale:
                t, p, note = 0.0, 1.0, "identical in both conditions"
            else:
                t, p, note = math.copysign(math.inf, diff), 0.0, "the same difference for all"
        else:
            t = diff / se
            p = tukey_p(t, k, n - 1)
        pairs.append(TukeyPair(names[i], names[j], diff, se, t, n - 1, p, note))
    return tuple(pairs)


# ---------------------------------------------------------------- everything for one measure


@dataclass(frozen=True, slots=True)
class Analysis:
    """One measure across conditions: descriptives, RM-ANOVA and Tukey post hoc."""

    descriptives: tuple[Descriptives, ...]
    anova: RMAnova
    tukey: tuple[TukeyPair, ...]

    def significant_pairs(self, alpha: float = 0.05) -> tuple[TukeyPair, ...]:
        """The Tukey pairs below α, only after a significant main effect (GoBot §4.4)."""
        if not self.anova.significant(alpha):
            return ()
        return tuple(pair for pair in self.tukey if pair.p < alpha)

    def as_json(self) -> dict[str, Any]:
        """The test as results.json stores it: the ANOVA's keys, then tukey and descriptives."""
        out = self.anova.as_json()
        out["tukey"] = [pair.as_json() for pair in self.tukey]
        out["descriptives"] = {d.condition: d.as_json() for d in self.descriptives}
        return out


def analyse(data: Mapping[str, Sequence[float]],
            conditions: Sequence[str] | None = None) -> Analysis:
    """Describe, test and compare one measure over `conditions` (default: all of `data`)."""
    names, _ = _table(data, conditions)
    return Analysis(descriptives=describe_all(data, names), anova=rm_anova(data, names),
                    tukey=tukey_paired(data, names))


# ---------------------------------------------------------------- counts and two-sample tests


class Relation(Enum):
    """How participant i's value in a compares with its value in b."""

    LESS = "<"
    LESS_EQUAL = "<="
    GREATER = ">"
    GREATER_EQUAL = ">="

    def holds(self, x: float, y: float) -> bool:
        match self:
            case Relation.LESS:
                return x < y
            case Relation.LESS_EQUAL:
                return x <= y
            case Relation.GREATER:
                return x > y
            case Relation.GREATER_EQUAL:
                return x >= y


@dataclass(frozen=True, slots=True)
class PairedCount:
    """How many of n participants had `a relation b` (ties: equal in both)."""

    a: str
    b: str
    relation: Relation
    count: int
    ties: int
    n: int

    def as_json(self) -> dict[str, Any]:
        return {"a": self.a, "b": self.b, "relation": self.relation.value,
                "count": self.count, "ties": self.ties, "n": self.n}


def count_paired(data: Mapping[str, Sequence[float]], a: str, b: str,
                 relation: Relation) -> PairedCount:
    """Count participants whose value in `a` stands in `relation` to their value in `b`.

    GoBot §5: "10 out of 11 children were closer to the robot during the S-BT phase when
    compared to the control" is `count_paired(distance, "S-BT", "control", Relation.LESS)`;
    "equal or more ankle movements" is `Relation.GREATER_EQUAL`.
    """
    if a == b:
        raise StudyError(f"a paired count compares two conditions, got {a} twice")
    for c in (a, b):
        if c not in data:
            raise StudyError(f"no data for condition {c}; the data has {', '.join(data)}")
    xs, ys = list(data[a]), list(data[b])
    if len(xs) != len(ys):
        raise StudyError(f"{a} has {len(xs)} values and {b} {len(ys)}: not paired")
    pairs = [(float(x), float(y)) for x, y in zip(xs, ys)]
    if not all(math.isfinite(x) and math.isfinite(y) for x, y in pairs):
        raise StudyError(f"{a} and {b}: values must be finite numbers")
    return PairedCount(a=a, b=b, relation=relation,
                       count=sum(relation.holds(x, y) for x, y in pairs),
                       ties=sum(x == y for x, y in pairs), n=len(pairs))


@dataclass(frozen=True, slots=True)
class TwoSampleTest:
    """A two-sided two-sample test: its name, statistic and p, and the sample sizes."""

    test: str
    statistic: float
    p: float
    n_a: int
    n_b: int

    def as_json(self) -> dict[str, Any]:
        return {"test": self.test, "statistic": _num(self.statistic), "p": _num(self.p),
                "n_a": self.n_a, "n_b": self.n_b}


def _finite(name: str, values: Sequence[float], at_least: int) -> np.ndarray:
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1 or x.size < at_least or not np.all(np.isfinite(x)):
        raise StudyError(f"{name}: needs at least {at_least} finite numbers, got {list(values)}")
    return x




def signed_rank(a: Sequence[float], b: Sequence[float]) -> TwoSampleTest:
    """Two-sided Wilcoxon signed-rank test of paired values (zero differences dropped)."""
    from scipy import stats

    x, y = _finite("signed-rank sample a", a, 1), _finite("signed-rank sample b", b, 1)
    if x.size != y.size:
        raise StudyError(f"signed-rank: {x.size} and {y.size} values are not paired")
    if not np.any(x != y):
        return TwoSampleTest("Wilcoxon signed-rank", 0.0, 1.0, int(x.size), int(y.size))
    result = stats.wilcoxon(x, y, zero_method="wilcox", alternative="two-sided")
    return TwoSampleTest("Wilcoxon signed-rank", float(result.statistic), float(result.pvalue),
                         int(x.size), int(y.size))


# ---------------------------------------------------------------- non-parametric, on request


@dataclass(frozen=True, slots=True)
class WilcoxonPair:
    """One pairwise post hoc of a Friedman test: Wilcoxon signed-rank, Holm-adjusted p."""

    a: str
    b: str
    test: TwoSampleTest
    p_holm: float

    def as_json(self) -> dict[str, Any]:
        return {"a": self.a, "b": self.b, "statistic": _num(self.test.statistic),
                "p": _num(self.test.p), "p_holm": _num(self.p_holm)}


@dataclass(frozen=True, slots=True)
class Friedman:
    """Friedman's rank test of k related samples, Kendall's W, and the Wilcoxon post hocs.

    Q = 12 / (n k (k+1)) Σ R_j² − 3 n (k+1), corrected for ties, χ² with k−1 df (Friedman
    1937; as scipy's `friedmanchisquare` and jamovi's "Friedman" report it); W = Q / (n (k−1))
    (Kendall & Babington Smith 1939).  The pairs are two-sided Wilcoxon signed-rank tests with
    Holm's step-down adjustment over all k(k−1)/2 pairs (Holm 1979).
    """

    descriptives: tuple[Descriptives, ...]
    statistic: float
    df: int
    p: float
    kendall_w: float
    pairs: tuple[WilcoxonPair, ...]

    def significant(self, alpha: float = 0.05) -> bool:
        return self.p < alpha

    def significant_pairs(self, alpha: float = 0.05) -> tuple[WilcoxonPair, ...]:
        """The post hoc pairs below α (Holm-adjusted), only after a significant test."""
        if not self.significant(alpha):
            return ()
        return tuple(pair for pair in self.pairs if pair.p_holm < alpha)

    def as_json(self) -> dict[str, Any]:
        return {"test": "Friedman", "chi2": _num(self.statistic), "df": self.df,
                "p": _num(self.p), "kendall_w": _num(self.kendall_w),
                "pairs": [pair.as_json() for pair in self.pairs],
                "descriptives": {d.condition: d.as_json() for d in self.descriptives}}


def holm(p: Sequence[float]) -> tuple[float, ...]:
    """Holm's step-down adjusted p-values, in the order given."""
    order = sorted(range(len(p)), key=lambda i: p[i])
    adjusted = [0.0] * len(p)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(p) - rank) * p[i]))
        adjusted[i] = running
    return tuple(adjusted)


def friedman(data: Mapping[str, Sequence[float]],
             conditions: Sequence[str] | None = None) -> Friedman:
    """Friedman's test of one measure over `conditions`, with Wilcoxon post hocs."""
    from scipy import stats

    names, y = _table(data, conditions)
    n, k = y.shape
    if k < 3:
        raise StudyError(f"a Friedman test compares at least 3 conditions, got {k}")
    if np.all(y == y[:, :1]):
        q, p = 0.0, 1.0
    else:
        result = stats.friedmanchisquare(*(y[:, j] for j in range(k)))
        q, p = float(result.statistic), float(result.pvalue)
    tests = [(names[i], names[j], signed_rank(y[:, i].tolist(), y[:, j].tolist()))
             for i, j in combinations(range(k), 2)]
    adjusted = holm([t.p for _, _, t in tests])
    pairs = tuple(WilcoxonPair(a, b, t, h) for (a, b, t), h in zip(tests, adjusted))
    return Friedman(describe_all(data, names), q, k - 1, p, q / (n * (k - 1)), pairs)
