"""bt_study.stats against statsmodels' AnovaRM, pingouin, R's documented example and scipy."""

from __future__ import annotations

import json
import math
from itertools import combinations, product

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_study.errors import StudyError
from bt_study.stats import (
    Relation,
    analyse,
    count_paired,
    describe,
    mauchly,
    rm_anova,
    signed_rank,
    tukey_p,
    tukey_paired,
)
from ppddl.errors import BtsynthError

pd = pytest.importorskip("pandas")
pg = pytest.importorskip("pingouin")
anova_rm = pytest.importorskip("statsmodels.stats.anova").AnovaRM

# R's ?SSD example (Baron & Li, from Maxwell & Delaney p. 497): 10 subjects × 6 conditions.
# ?mauchly.test documents, for mauchly.test(mlmfit, X = ~1): W = 0.031084, p-value = 0.04765.
REACTTIME = np.array([
    [420, 420, 480, 480, 600, 780], [420, 480, 480, 360, 480, 600],
    [480, 480, 540, 660, 780, 780], [420, 540, 540, 480, 780, 900],
    [540, 660, 540, 480, 660, 720], [360, 420, 360, 360, 480, 540],
    [480, 480, 600, 540, 720, 840], [480, 600, 660, 540, 720, 900],
    [540, 600, 540, 480, 720, 780], [480, 420, 540, 540, 660, 780]], dtype=float)

PHASES = ("control", "M-BT", "S-BT")


def as_data(table: np.ndarray, names: tuple[str, ...] | None = None) -> dict[str, list[float]]:
    names = names or tuple(f"c{j}" for j in range(table.shape[1]))
    return {name: [float(v) for v in table[:, j]] for j, name in enumerate(names)}


def long_frame(table: np.ndarray) -> object:
    n, k = table.shape
    return pd.DataFrame([(f"s{i:02d}", f"c{j}", table[i, j])
                         for i in range(n) for j in range(k)], columns=["s", "c", "v"])


def gobot_like(seed: int) -> np.ndarray:
    """11 children × (control, M-BT, S-BT) distances: child effects, closer with a robot."""
    rng = np.random.default_rng(seed)
    child = rng.normal(0.0, 0.35, size=(11, 1))
    phase = np.array([[2.1, 1.45, 1.4]])
    return np.clip(phase + child + rng.normal(0.0, 0.3, size=(11, 3)), 0.2, None)


def random_table(seed: int, n: int, k: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    y = rng.normal(size=(n, k)) + rng.normal(0.0, 1.5, size=(n, 1)) + 0.4 * np.arange(k)
    y[:, 0] *= 2.5  # unequal variances: sphericity is not a given
    return y


def sphericity_violated() -> np.ndarray:
    rng = np.random.default_rng(7)
    y = rng.normal(size=(12, 4))
    y[:, 3] = y[:, 2] + rng.normal(0.0, 0.05, size=12)  # two nearly identical conditions
    y[:, 0] *= 6.0
    return y


TABLES = {
    "gobot-like-1": gobot_like(1),
    "gobot-like-2": gobot_like(2),
    "gobot-like-3": gobot_like(3),
    "random-11x3": random_table(11, 11, 3),
    "random-5x3": random_table(5, 5, 3),
    "random-8x4": random_table(8, 8, 4),
    "random-20x5": random_table(20, 20, 5),
    "random-30x2": random_table(30, 30, 2),
    "reacttime-10x6": REACTTIME,
    "violated-12x4": sphericity_violated(),
    "integers-9x3": np.array([[3, 4, 6], [2, 2, 5], [4, 6, 6], [1, 3, 2], [5, 5, 7],
                              [2, 4, 4], [3, 3, 6], [4, 5, 5], [2, 3, 5]], dtype=float),
}
TOL = 1e-10


@pytest.mark.parametrize("name", sorted(TABLES))
def test_anova_agrees_with_statsmodels(name: str) -> None:
    table = TABLES[name]
    ours = rm_anova(as_data(table))
    theirs = anova_rm(long_frame(table), "v", "s", within=["c"]).fit().anova_table.iloc[0]
    assert ours.df == (int(theirs["Num DF"]), int(theirs["Den DF"]))
    assert ours.f == pytest.approx(theirs["F Value"], rel=TOL, abs=TOL)
    assert ours.p == pytest.approx(theirs["Pr > F"], rel=1e-8, abs=TOL)


@pytest.mark.parametrize("name", sorted(TABLES))
def test_anova_agrees_with_pingouin(name: str) -> None:
    table = TABLES[name]
    frame = long_frame(table)
    ours = rm_anova(as_data(table))
    n2 = pg.rm_anova(frame, dv="v", within="c", subject="s", detailed=True, effsize="n2")
    np2 = pg.rm_anova(frame, dv="v", within="c", subject="s", detailed=True, effsize="np2")
    assert ours.ss_effect == pytest.approx(n2["SS"].iloc[0], rel=TOL)
    assert ours.ss_error == pytest.approx(n2["SS"].iloc[1], rel=TOL)
    assert ours.df == (int(n2["DF"].iloc[0]), int(n2["DF"].iloc[1]))
    assert ours.f == pytest.approx(n2["F"].iloc[0], rel=TOL)
    assert ours.p == pytest.approx(n2["p_unc"].iloc[0], rel=1e-8, abs=TOL)
    assert ours.eta2 == pytest.approx(n2["n2"].iloc[0], rel=TOL)
    assert ours.partial_eta2 == pytest.approx(np2["np2"].iloc[0], rel=TOL)


@pytest.mark.parametrize("name", sorted(n for n in TABLES if TABLES[n].shape[1] > 2))
def test_sphericity_agrees_with_pingouin(name: str) -> None:
    table = TABLES[name]
    frame = long_frame(table)
    ours = rm_anova(as_data(table))
    s = ours.sphericity
    theirs = pg.sphericity(frame, dv="v", within="c", subject="s")
    assert s.w == pytest.approx(theirs.W, rel=1e-9, abs=TOL)
    assert s.chi2 == pytest.approx(theirs.chi2, rel=1e-9, abs=TOL)
    assert s.df == theirs.dof
    assert s.p == pytest.approx(theirs.pval, rel=1e-8, abs=TOL)
    assert s.gg_epsilon == pytest.approx(pg.epsilon(frame, dv="v", within="c", subject="s"),
                                         rel=TOL)
    assert s.hf_epsilon == pytest.approx(
        pg.epsilon(frame, dv="v", within="c", subject="s", correction="hf"), rel=TOL)
    corrected = pg.rm_anova(frame, dv="v", within="c", subject="s", correction=True)
    assert ours.p_gg == pytest.approx(corrected["p_GG_corr"].iloc[0], rel=1e-8, abs=TOL)


def test_sphericity_matches_r_documented_example() -> None:
    s = rm_anova(as_data(REACTTIME)).sphericity
    assert s.w == pytest.approx(0.031084, abs=5e-7)
    assert s.p == pytest.approx(0.04765, abs=5e-6)
    assert s.df == 14


def test_eta_squared_is_the_papers_classical_one() -> None:
    """Build 11 × 3 data with GoBot's F(2, 20) = 16.5 and η² = 0.466 exactly (§5).

    Partial η² would then be 33/53 = 0.623, so the paper's η² includes the between-child SS.
    """
    rng = np.random.default_rng(0)
    effect = np.array([0.6, -0.25, -0.35])
    ss_effect = 11 * float(np.sum(effect ** 2))
    noise = rng.normal(size=(11, 3))
    noise -= noise.mean(axis=0) + noise.mean(axis=1, keepdims=True) - noise.mean()
    noise *= math.sqrt(ss_effect * 20 / (2 * 16.5) / float(np.sum(noise ** 2)))
    child = rng.normal(size=11)
    child -= child.mean()
    ss_subjects = ss_effect / 0.466 - ss_effect - ss_effect * 20 / 33
    child *= math.sqrt(ss_subjects / (3 * float(np.sum(child ** 2))))
    table = 1.8 + effect[None, :] + child[:, None] + noise
    a = rm_anova(as_data(table, PHASES))
    assert a.df == (2, 20)
    assert a.f == pytest.approx(16.5, rel=1e-12)
    assert a.eta2 == pytest.approx(0.466, rel=1e-12)
    assert a.partial_eta2 == pytest.approx(33 / 53, rel=1e-12)
    assert a.p is not None and a.p < 0.001


@pytest.mark.parametrize("name", sorted(TABLES))
def test_tukey_pairs_are_paired_t_tests_adjusted_by_the_studentized_range(name: str) -> None:
    from scipy import stats

    table = TABLES[name]
    n, k = table.shape
    pairs = tukey_paired(as_data(table))
    assert [(p.a, p.b) for p in pairs] == [(f"c{i}", f"c{j}")
                                           for i, j in combinations(range(k), 2)]
    for pair, (i, j) in zip(pairs, combinations(range(k), 2)):
        t = stats.ttest_rel(table[:, i], table[:, j])
        assert pair.df == n - 1
        assert pair.diff == pytest.approx(float(np.mean(table[:, i] - table[:, j])), rel=TOL)
        assert pair.t == pytest.approx(float(t.statistic), rel=TOL)
        assert pair.se == pytest.approx(pair.diff / pair.t, rel=TOL)
        expected = stats.studentized_range.sf(math.sqrt(2) * abs(float(t.statistic)), k, n - 1)
        assert pair.p == pytest.approx(float(expected), rel=1e-9, abs=1e-12)
        if k == 2:  # with two means Tukey's adjustment is none: the paired t-test's p
            assert pair.p == pytest.approx(float(t.pvalue), rel=1e-6, abs=1e-9)
        else:  # adjusted for k means: never below the unadjusted p
            assert pair.p >= float(t.pvalue) - 1e-12


# Critical values of the studentized range from the standard tables (α = .05 and .01).
TABLE_Q = [(0.05, 2, 10, 3.151), (0.05, 3, 10, 3.877), (0.05, 4, 10, 4.327),
           (0.05, 5, 10, 4.654), (0.05, 3, 20, 3.578), (0.05, 4, 20, 3.958),
           (0.01, 2, 10, 4.482), (0.01, 3, 10, 5.270)]


@pytest.mark.parametrize(("alpha", "k", "df", "q"), TABLE_Q)
def test_tukey_p_at_tabled_critical_values(alpha: float, k: int, df: int, q: float) -> None:
    assert tukey_p(q / math.sqrt(2), k, df) == pytest.approx(alpha, abs=3e-4)


def studentized_range_sf_by_quadrature(q: float, k: int, df: int) -> float:
    """P(Q > q) from its definition, by Simpson's rule on grids (not scipy's own routine).

    P(Q <= q) = ∫ f_s(s) · P(range of k standard normals <= q·s) ds, s = sqrt(χ²_df / df),
    and P(range <= w) = k ∫ φ(z) (Φ(z) − Φ(z − w))^(k−1) dz.
    """
    from scipy.integrate import simpson
    from scipy.special import gammaln, ndtr

    z = np.linspace(-8.5, 8.5, 3401)
    s = np.linspace(1e-9, 5.0, 2001)
    phi = np.exp(-z * z / 2) / math.sqrt(2 * math.pi)
    w = q * s[:, None]
    range_cdf = simpson(k * phi * (ndtr(z) - ndtr(z - w)) ** (k - 1), x=z, axis=1)
    log_density = (math.log(2.0) + (df / 2) * math.log(df / 2) - gammaln(df / 2)
                   + (df - 1) * np.log(s) - df * s * s / 2)
    return 1.0 - float(simpson(np.exp(log_density) * range_cdf, x=s))


@pytest.mark.parametrize(("q", "k", "df"), [(2.5, 3, 10), (3.5, 3, 10), (4.2, 4, 8),
                                            (3.0, 3, 20)])
def test_tukey_p_against_an_independent_quadrature(q: float, k: int, df: int) -> None:
    assert tukey_p(q / math.sqrt(2), k, df) == pytest.approx(
        studentized_range_sf_by_quadrature(q, k, df), abs=1e-9)


@pytest.mark.slow
def test_tukey_p_against_monte_carlo() -> None:
    """Draw Q = range(Z_1..Z_k) / sqrt(χ²_ν/ν) and compare tail frequencies with tukey_p."""
    rng = np.random.default_rng(2024)
    draws = 2_000_000
    for k, df in ((3, 10), (4, 5)):
        z = rng.standard_normal((draws, k))
        s = np.sqrt(rng.chisquare(df, draws) / df)
        q = (z.max(axis=1) - z.min(axis=1)) / s
        for threshold in (2.0, 3.0, 4.0, 5.0):
            freq = float(np.mean(q > threshold))
            p = tukey_p(threshold / math.sqrt(2), k, df)
            assert abs(freq - p) < 5 * math.sqrt(p * (1 - p) / draws) + 1e-4


def test_two_conditions_report_sphericity_as_trivial_not_nan() -> None:
    a = rm_anova(as_data(TABLES["random-30x2"]))
    s = a.sphericity
    assert (s.w, s.chi2, s.p, s.df) == (None, None, None, 0)
    assert (s.gg_epsilon, s.hf_epsilon) == (1.0, 1.0)
    assert "two conditions" in s.note
    assert a.p_gg == pytest.approx(a.p)
    json.dumps(a.as_json(), allow_nan=False)


def test_fewer_participants_than_conditions_has_no_mauchly_test() -> None:
    table = random_table(3, 4, 6)
    s = rm_anova(as_data(table)).sphericity
    assert s.w is None and s.p is None
    assert "at least 6 participants" in s.note
    assert s.gg_epsilon is not None and 1 / 5 - 1e-12 <= s.gg_epsilon <= 1.0


def test_all_values_equal() -> None:
    a = rm_anova({c: [2.0] * 11 for c in PHASES})
    assert (a.f, a.p, a.eta2, a.partial_eta2) == (None, None, None, None)
    assert "all values are equal" in a.note
    assert a.sphericity.gg_epsilon is None
    json.dumps(a.as_json(), allow_nan=False)
    pairs = tukey_paired({c: [2.0] * 11 for c in PHASES})
    assert all(p.p == 1.0 and p.t == 0.0 and p.se == 0.0 for p in pairs)


def test_no_error_variance_means_an_infinite_f_and_p_zero() -> None:
    child = np.linspace(0.0, 1.0, 11)[:, None]
    table = child + np.array([[2.0, 1.5, 1.0]])
    a = rm_anova(as_data(table, PHASES))
    assert a.f == math.inf and a.p == 0.0 and a.partial_eta2 == 1.0
    assert "no error variance" in a.note
    assert a.as_json()["F"] is None
    json.dumps(a.as_json(), allow_nan=False)
    pairs = tukey_paired(as_data(table, PHASES))
    assert all(p.p == 0.0 and math.isinf(p.t) for p in pairs)
    assert pairs[0].diff == pytest.approx(0.5)


def test_only_between_subject_variance() -> None:
    table = np.repeat(np.linspace(1.0, 2.0, 11)[:, None], 3, axis=1)
    a = rm_anova(as_data(table, PHASES))
    assert a.f is None and a.p is None and a.eta2 == 0.0
    assert "no variance within participants" in a.note


@pytest.mark.parametrize(("data", "message"), [
    ({"a": [1.0, 2.0], "b": [2.0, 3.0]}, "at least 3 participants"),
    ({"a": [1.0, 2.0, 3.0]}, "at least 2 conditions"),
    ({"a": [1.0, 2.0, 3.0], "b": [1.0, 2.0]}, "a: 3, b: 2"),
    ({"a": [1.0, float("nan"), 3.0], "b": [1.0, 2.0, 3.0]}, "condition a, participant 2"),
    ({"a": [1.0, "x", 3.0], "b": [1.0, 2.0, 3.0]}, "not a number: 'x'"),
])
def test_bad_input_is_a_clear_error(data: dict[str, list[object]], message: str) -> None:
    for test in (rm_anova, tukey_paired, analyse):
        with pytest.raises(BtsynthError, match=message):
            test(data)  # type: ignore[arg-type]


def test_conditions_pick_and_order_the_levels() -> None:
    data = as_data(gobot_like(4), PHASES) | {"LIDAR": list(np.linspace(1, 2, 11))}
    a = analyse(data, PHASES)
    assert a.anova.conditions == PHASES and a.anova.df == (2, 20)
    assert [d.condition for d in a.descriptives] == list(PHASES)
    with pytest.raises(StudyError, match="no data for condition"):
        rm_anova(data, ("control", "nothing"))


def test_analysis_json_has_the_issues_shape() -> None:
    out = analyse(as_data(gobot_like(5), PHASES)).as_json()
    assert {"F", "df", "p", "eta2", "partial_eta2", "tukey", "sphericity"} <= set(out)
    assert out["df"] == [2, 20]
    assert {"a", "b", "diff", "p"} <= set(out["tukey"][0])
    assert json.loads(json.dumps(out, allow_nan=False)) == out


def test_significant_pairs_wait_for_a_significant_main_effect() -> None:
    a = analyse(as_data(gobot_like(1), PHASES))
    assert a.anova.significant()
    assert {(p.a, p.b) for p in a.significant_pairs()} >= {("control", "M-BT"),
                                                            ("control", "S-BT")}
    flat = analyse({c: list(np.random.default_rng(9).normal(size=11)) for c in PHASES})
    if not flat.anova.significant():
        assert flat.significant_pairs() == ()


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(3, 15), k=st.integers(2, 5),
       shift=st.floats(-50, 50), scale=st.floats(0.01, 100))
def test_anova_invariances(seed: int, n: int, k: int, shift: float, scale: float) -> None:
    """SS partition adds up; F, p and partial η² ignore per-person offsets, scale and order."""
    rng = np.random.default_rng(seed)
    y = rng.normal(size=(n, k)) + rng.normal(size=(n, 1)) + rng.normal(size=(1, k))
    a = rm_anova(as_data(y))
    assert a.ss_effect + a.ss_subjects + a.ss_error == pytest.approx(a.ss_total, rel=1e-9)
    assert a.partial_eta2 == pytest.approx(a.f * a.df[0] / (a.f * a.df[0] + a.df[1]))
    moved = y * scale + shift + rng.normal(0, 10, size=(n, 1))
    b = rm_anova(as_data(moved))
    assert b.f == pytest.approx(a.f, rel=1e-6)
    assert b.partial_eta2 == pytest.approx(a.partial_eta2, rel=1e-6, abs=1e-12)
    order = rng.permutation(n)
    columns = rng.permutation(k)
    c = rm_anova(as_data(y[order][:, columns]))
    assert c.f == pytest.approx(a.f, rel=1e-9)
    assert c.sphericity.gg_epsilon == pytest.approx(a.sphericity.gg_epsilon, rel=1e-9)
    if a.sphericity.w is not None:
        assert c.sphericity.w == pytest.approx(a.sphericity.w, rel=1e-7, abs=1e-12)


def test_mauchly_on_spherical_population_is_rarely_significant() -> None:
    rng = np.random.default_rng(11)
    ps = [mauchly(rng.normal(size=(20, 4))).p for _ in range(200)]
    rejected = sum(p is not None and p < 0.05 for p in ps) / len(ps)
    assert rejected < 0.12  # nominal 5 %; a wrong χ² or df would be far off
    assert mauchly(sphericity_violated()).p < 0.001


def test_descriptives_agree_with_pandas() -> None:
    values = list(gobot_like(2)[:, 0])
    d = describe("control", values)
    s = pd.Series(values)
    assert (d.n, d.mean, d.sd, d.median) == (11, pytest.approx(s.mean()),
                                            pytest.approx(s.std()), pytest.approx(s.median()))
    assert (d.q1, d.q3) == (pytest.approx(s.quantile(0.25)), pytest.approx(s.quantile(0.75)))
    assert (d.min, d.max) == (min(values), max(values))
    assert describe("one", [3.0]).sd is None


def test_paired_counts() -> None:
    data = {"control": [2.0, 2.0, 3.0, 1.0], "S-BT": [1.0, 2.0, 2.5, 1.5]}
    assert count_paired(data, "S-BT", "control", Relation.LESS).count == 2
    assert count_paired(data, "S-BT", "control", Relation.LESS_EQUAL).count == 3
    assert count_paired(data, "S-BT", "control", Relation.GREATER).count == 1
    c = count_paired(data, "S-BT", "control", Relation.GREATER_EQUAL)
    assert (c.count, c.ties, c.n) == (2, 1, 4)
    assert c.as_json() == {"a": "S-BT", "b": "control", "relation": ">=", "count": 2,
                           "ties": 1, "n": 4}
    with pytest.raises(StudyError, match="no data for condition M-BT"):
        count_paired(data, "M-BT", "control", Relation.LESS)
    with pytest.raises(StudyError, match="not paired"):
        count_paired({"a": [1.0], "b": [1.0, 2.0]}, "a", "b", Relation.LESS)




def exact_signed_rank_p(a: list[float], b: list[float]) -> float:
    from scipy.stats import rankdata

    d = [x - y for x, y in zip(a, b) if x != y]
    ranks = rankdata([abs(v) for v in d])
    total = sum(ranks)
    observed = min(sum(r for r, v in zip(ranks, d) if v > 0), sum(r for r, v in zip(ranks, d)
                                                                 if v < 0))
    count = 0
    for signs in product((0, 1), repeat=len(d)):
        plus = sum(r for r, s in zip(ranks, signs) if s)
        count += min(plus, total - plus) <= observed + 1e-12
    return count / 2 ** len(d)




def test_signed_rank_is_the_exact_wilcoxon_test() -> None:
    a, b = [4.2, 6.8, 5.5, 9.1, 3.3, 7.0], [2.1, 7.0, 3.9, 5.0, 1.2, 6.0]
    t = signed_rank(a, b)
    assert t.p == pytest.approx(exact_signed_rank_p(a, b), abs=1e-12)
    assert signed_rank([1.0, 2.0], [1.0, 2.0]).p == 1.0
    with pytest.raises(StudyError, match="not paired"):
        signed_rank([1.0, 2.0], [1.0])
