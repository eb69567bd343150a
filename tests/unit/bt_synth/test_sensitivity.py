"""`bt_synth.sensitivity`: each number's interval, against hand-solved breakpoints and
against re-solving the moved model with `pipeline.run`."""

from __future__ import annotations

import json
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import cli
from bt_synth import pipeline, sensitivity
from bt_synth.model_numbers import Number
from bt_synth.options import Options
from btsynth.cli.files import Files
from ppddl.ast import Domain, Probabilistic, Problem
from ppddl.parser import parse
from ppddl.resolve import Library

ROOT = Path(__file__).resolve().parents[3]
GOBOT = ROOT / "domains" / "gobot.ppddl"
NAO = ROOT / "domains" / "nao_prompting.ppddl"

# Safe pays 1 now; risky pays 2 with probability p, else the robot may try again.  With
# γ = 0.96 and V = 1 (safe), risky is worth 2p + γ(1 − p): safe stays optimal exactly while
# p ≤ (1 − γ)/(2 − γ) = 1/26, the risky reward r ≤ (1 − γ(1 − p))/p = 2.96, the safe one
# x ≥ 2p/(1 − γ(1 − p)) = 0.04/0.0592, and the goal reward g ≥ −0.0192/0.0392.
GAMBLE = """\
(define (domain gamble)
  (:requirements :probabilistic-effects :negative-preconditions :rewards)
  (:predicates (done))
  (:action safe
    :precondition (not (done))
    :effect (and (done) (increase (reward) 1)))
  (:action risky
    :precondition (not (done))
    :effect (probabilistic 0.02 (and (done) (increase (reward) 2)))))
(define (problem gamble-1) (:domain gamble) (:init) (:goal (done)) (:goal-reward 0))
"""


def solved(path: Path, options: Options = Options()) -> tuple[pipeline.Run, dict[str, str]]:
    library = Library(Files())
    resolved = library.model(str(path), None)
    run = pipeline.run(resolved.domain, resolved.problem, options, until=pipeline.Stage.SOLVE)
    return run, {f.path: f.text for f in library.files.values()}


def solved_text(text: str, path: str = "model.ppddl") -> tuple[pipeline.Run, dict[str, str]]:
    definitions = parse(text, path)
    domain = next(d for d in definitions if isinstance(d, Domain))
    problem = next((d for d in definitions if isinstance(d, Problem)), None)
    return pipeline.run(domain, problem, Options(), until=pipeline.Stage.SOLVE), {path: text}


def by_place(result: sensitivity.Sensitivity) -> dict[tuple[int, int], sensitivity.Interval]:
    return {(i.number.line, i.number.col): i for i in result.intervals}


def test_hand_solved_breakpoints() -> None:
    run, texts = solved_text(GAMBLE)
    found = by_place(sensitivity.sensitivity(run, texts, verify=True))
    p, risky, safe, goal = found[(9, 28)], found[(9, 64)], found[(6, 44)], found[(10, 82)]
    assert p.number.kind == "probability" and p.number.written == "0.02"
    assert p.lower is None and p.upper == pytest.approx(1 / 26, abs=1e-12)
    assert (p.low_limit, p.high_limit) == (0.0, 1.0)  # a lone branch trades with no change
    assert p.at_upper == sensitivity.Change((), "(safe)", "(risky)", 1)
    assert risky.lower is None and risky.upper == pytest.approx(2.96, abs=1e-9)
    assert safe.upper is None and safe.lower == pytest.approx(0.04 / 0.0592, abs=1e-9)
    assert safe.at_lower is not None and safe.at_lower.after == "(risky)"
    assert goal.number.goal and goal.lower == pytest.approx(-0.0192 / 0.0392, abs=1e-9)
    assert goal.upper is None
    assert all(i.verified for i in found.values())
    # Every width is infinite (one side open): then the nearest bound, relatively, first.
    order = [i.number.written for i in sensitivity.sensitivity(run, texts).intervals]
    assert order == ["1", "2", "0.02", "0"]


def test_moving_a_number_just_past_its_bound_changes_the_policy_as_reported() -> None:
    run, texts = solved_text(GAMBLE)
    interval = by_place(sensitivity.sensitivity(run, texts))[(9, 28)]
    assert interval.upper is not None
    inside = sensitivity.solve_moved(run, interval.number, interval.upper - 1e-7)
    outside = sensitivity.solve_moved(run, interval.number, interval.upper + 1e-7)
    assert inside.solution is not None and outside.solution is not None
    assert inside.mdp is not None
    texts_of = [a.text for a in inside.mdp.grounding.actions]
    start = next(i for i, s in enumerate(inside.mdp.states) if s == 0)  # (done) false
    assert [texts_of[a] for a in inside.solution.optimal[start]] == ["(safe)"]
    assert [texts_of[a] for a in outside.solution.optimal[start]] == ["(risky)"]


def test_gobot_sample_holds_inside_and_changes_outside() -> None:
    run, texts = solved(GOBOT)
    result = sensitivity.sensitivity(run, texts)
    assert len(result.intervals) == 128
    sample = result.intervals[::9]  # 15 numbers, narrowest to widest
    bounded = [i for i in sample if i.at_lower or i.at_upper]
    assert len(bounded) >= 12
    for interval in sample:
        assert sensitivity.check(run, interval), interval.number.where
    # The narrowest: keep-away-bubbles' 0.75 for a near child not leaving.
    first = result.intervals[0]
    assert (first.number.line, first.number.written) == (122, "0.75")
    assert first.lower is not None and first.upper is not None
    assert first.lower < 0.75 < first.upper


def test_probability_moves_scale_the_siblings() -> None:
    run, _ = solved(GOBOT)
    catalogue_number = next(n for n in _numbers(run) if n.line == 122 and n.col == 24)
    domain, _ = sensitivity.moved(run.model.domain, run.model.problem, catalogue_number,
                                  Fraction(1, 2))
    again = pipeline.run(domain, run.model.problem, Options(), until=pipeline.Stage.GROUND)
    probabilistic = _node_at(again, 122)
    # 0.75 0.1 0.15 → 0.5 and the others scaled by 0.5/0.25: 0.2, 0.3.
    assert [b.probability for b in probabilistic.branches] == [Fraction(1, 2), Fraction(1, 5),
                                                               Fraction(3, 10)]


def _numbers(run: pipeline.Run) -> tuple[Number, ...]:
    from bt_synth.model_numbers import Catalogue
    assert run.grounding is not None
    return Catalogue(run.grounding).numbers


def _node_at(run: pipeline.Run, line: int) -> Probabilistic:
    from bt_synth.model_numbers import Catalogue
    assert run.grounding is not None
    return next(n.source for n in Catalogue(run.grounding).nodes if n.span.line == line)


def test_nao_reward_window_is_the_exploit_rule_s() -> None:
    # The p2 reward at profile f1 is r(f+1) with r(f) = 1: the window of the per-level
    # ratio.  At γ → 1 the model's comments derive 11/12 < ρ ≤ 55/56; at the default 0.96
    # bench/nao_prompting_rewards.py finds the paper's sequence for ρ from 0.905 to 0.960.
    for discount, low, high in ((0.96, 0.9046, 0.9630), (0.999999, 11 / 12, 55 / 56)):
        run, texts = solved(NAO, Options(discount=discount))
        result = sensitivity.sensitivity(run, texts,
                                         only=lambda n: (n.line, n.col) == (135, 103))
        (interval,) = result.intervals
        assert interval.number.written == "0.95" and interval.number.kind == "reward"
        assert interval.lower == pytest.approx(low, abs=1e-4)
        assert interval.upper == pytest.approx(high, abs=1e-4)
        assert interval.at_lower is not None and interval.at_upper is not None
        # Below: the third press stays p1; above: the second press already escalates.
        assert "(presses n2)" in interval.at_lower.state
        assert interval.at_lower.before.endswith("p2)") and interval.at_lower.after.endswith("p1)")
        assert "(presses n1)" in interval.at_upper.state
        assert interval.at_upper.after.endswith("p2)")
        assert interval.at_lower.states == 5  # (drawn none, p1 … p4) copies


def test_a_number_no_ground_action_uses_is_unbounded() -> None:
    text = GAMBLE.replace("(:action risky", "(:action never :precondition (and (done) (not "
                          "(done))) :effect (increase (reward) 5))\n  (:action risky")
    run, texts = solved_text(text)
    result = sensitivity.sensitivity(run, texts)
    never = next(i for i in result.intervals if i.number.written == "5")
    assert never.rows == 0 and never.lower is None and never.upper is None
    assert any("enter no ground action" in note for note in result.notes)


def test_sensitivity_command_writes_the_json(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    model = tmp_path / "gamble.ppddl"
    model.write_text(GAMBLE, encoding="utf-8")
    out = tmp_path / "s.json"
    assert cli.main(["sensitivity", str(model), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "discount 0.96" in printed and "(safe) -> (risky)" in printed
    assert sensitivity.HELD in printed.splitlines()[0]
    data = json.loads(out.read_text("utf-8"))
    assert data["held"] == sensitivity.HELD
    rows = data["numbers"]
    assert {tuple(sorted(r)) for r in rows} == {tuple(sorted(
        ["path", "line", "col", "kind", "written", "value", "lower", "upper", "at_lower",
         "at_upper", "range", "relative_width", "rows", "verified", "others"]))}
    p = next(r for r in rows if r["written"] == "0.02")
    assert p["others"] == "trades with no change"  # a lone branch
    assert {r["others"] for r in rows if r["kind"] == "reward"} == {"others fixed"}
    assert p["lower"] is None and p["at_lower"] is None and p["range"] == [0.0, 1.0]
    assert p["at_upper"] == {"state": [], "from": "(safe)", "to": "(risky)", "states": 1}
    assert p["upper"] == pytest.approx(1 / 26) and p["verified"] is True
    widths = [r["relative_width"] if r["relative_width"] is not None else math.inf
              for r in rows]
    assert widths == sorted(widths)


# ---------------------------------------------------------------- episodic systems by depth


def _random_dag(seed: int, n: int = 300) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """COO entries of a substochastic P over n states in which state i reaches only
    states after it (a random order), with self-loops."""
    rng = np.random.default_rng(seed)
    order = rng.permutation(n)
    rows, cols, vals = [], [], []
    for k in range(n - 1):
        i = int(order[k])
        after = order[k + 1:]
        targets = rng.choice(after, size=min(len(after), int(rng.integers(1, 4))), replace=False)
        weights = rng.dirichlet(np.ones(len(targets) + 1)) * 0.95
        rows += [i] * (len(targets) + 1)
        cols += [i, *map(int, targets)]
        vals += list(weights)
    return np.array(rows), np.array(cols), np.array(vals)


@pytest.mark.parametrize("seed", range(5))
def test_an_acyclic_system_solved_by_depth_equals_the_direct_solve(seed: int) -> None:
    from bt_synth.parametric import Levels, _solve
    from bt_synth.solve import depths
    rows, cols, vals = _random_dag(seed)
    n, gamma = 300, 1.0
    moved = np.random.default_rng(seed + 100).random(len(rows)) < 0.2  # the number's entries
    depth = depths(n, rows, cols)
    assert depth is not None
    levels = Levels(n, rows[~moved], cols[~moved], vals[~moved], rows[moved], cols[moved],
                    depth, gamma)
    rhs = np.random.default_rng(seed + 200).normal(size=n)
    for scale in (1.0, 0.5, 0.0):  # the number's entries as the number moves
        moved_vals = vals[moved] * scale
        direct = _solve(n, np.concatenate([rows[~moved], rows[moved]]),
                        np.concatenate([cols[~moved], cols[moved]]),
                        np.concatenate([vals[~moved], moved_vals]), gamma, rhs)
        assert np.allclose(levels.solve(moved_vals, rhs), direct, rtol=1e-12, atol=1e-12)


def test_a_cycle_has_no_depths() -> None:
    from bt_synth.solve import depths
    rows, cols, _ = _random_dag(0, 50)
    assert depths(50, rows, cols) is not None
    back = (np.array([int(cols[1])]), np.array([int(rows[1])]))  # an edge back closes a cycle
    assert depths(50, np.concatenate([rows, back[0]]), np.concatenate([cols, back[1]])) is None


@pytest.mark.parametrize("seed", range(5))
def test_depths_are_the_longest_paths_and_substitution_is_the_direct_solve(seed: int) -> None:
    """`solve.depths` against the longest path computed by recursion, and
    `solve.acyclic_solve` (a warm-started solve's evaluation) against SuperLU."""
    import functools

    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from bt_synth.solve import acyclic_solve, depths
    n = 300
    rows, cols, vals = _random_dag(seed, n)
    successors: dict[int, set[int]] = {}
    for r, c in zip(rows.tolist(), cols.tolist()):
        if r != c:
            successors.setdefault(r, set()).add(c)

    @functools.cache
    def longest(s: int) -> int:
        return max((1 + longest(t) for t in successors.get(s, ())), default=0)

    depth = depths(n, rows, cols)
    assert depth is not None and depth.tolist() == [longest(s) for s in range(n)]
    assert depth.max() > 3
    matrix = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    reward = np.random.default_rng(seed + 300).normal(size=n)
    for gamma in (1.0, 0.9):
        V = acyclic_solve(matrix, reward, gamma)
        direct = spla.spsolve((sp.identity(n, format="csc") - gamma * matrix).tocsc(), reward)
        assert V is not None and np.allclose(V, direct, rtol=1e-12, atol=1e-12)
    cycle = matrix + sp.csr_matrix(([0.01], ([int(cols[1])], [int(rows[1])])), shape=(n, n))
    assert acyclic_solve(cycle.tocsr(), reward, 0.9) is None


@pytest.mark.slow
def test_the_aba_trial_by_depth_is_the_direct_solve_and_holds_through_solve(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The bundled ABA trial (episodic, `--discount 1`): its systems are solved by depth; a
    sample of numbers gets the same interval as with the direct solve, and each end found
    holds when the moved model is solved afresh."""
    import bt_synth.parametric as parametric
    run, texts = solved(ROOT / "domains" / "aba_trial.ppddl", Options(discount=1.0))
    picked = {(119, 9), (120, 33), (148, 44), (171, 73)}

    def only(n: Number) -> bool:
        return (n.line, n.col) in picked

    fast = sensitivity.sensitivity(run, texts, only=only)
    monkeypatch.setattr(parametric, "LEVELS_FROM", 10 ** 9)
    direct = sensitivity.sensitivity(run, texts, only=only)
    assert len(fast.intervals) == len(picked)
    for a, b in zip(fast.intervals, direct.intervals):
        assert a.number.where == b.number.where
        for x, y in ((a.lower, b.lower), (a.upper, b.upper)):
            assert (x is None) == (y is None)
            if x is not None and y is not None:
                assert x == pytest.approx(y, abs=1e-9)
        assert (a.at_lower, a.at_upper) == (b.at_lower, b.at_upper)
        assert sensitivity.check(run, a), a.number.where


def test_every_printed_interval_says_how_the_other_numbers_are_held(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """DESIGN.md §11: a branch rescales its siblings, a lone branch trades with "no
    change", a reward moves with every other number fixed; each line says which."""
    model = tmp_path / "coin.ppddl"
    model.write_text(GAMBLE.replace("(probabilistic 0.02 (and (done) (increase (reward) 2)))",
                                    "(probabilistic 0.5 (and (done) (increase (reward) 2)) "
                                    "0.5 (done))"), encoding="utf-8")
    assert cli.main(["sensitivity", str(model), "--no-verify"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines()
            if line.startswith(str(model))]
    kinds = {(line.split()[1], line.split("  ")[-1].strip()) for line in rows}
    assert kinds == {("probability", "siblings rescaled"), ("reward", "others fixed")}



# A `when` makes an action's outcomes depend on the state; a branch into a state outside the
# valid space (both of a group's values) is left out of the table.
CONTEXTS = """\
(define (domain ctx)
  (:requirements :probabilistic-effects :conditional-effects :rewards :negative-preconditions)
  (:predicates (a) (b) (c))
  (:action go
    :effect (and (when (a) (probabilistic 0.3 (b) 0.5 (c)))
                 (when (not (a)) (probabilistic 0.6 (a)))
                 (increase (reward) 1)))
  (:action back
    :precondition (b)
    :effect (and (not (b)) (probabilistic 0.25 (not (a))) (increase (reward) 2))))
(define (problem ctx-1) (:domain ctx) (:init))
"""


@pytest.mark.parametrize("model", [GOBOT, NAO, ROOT / "domains" / "aba_trial.ppddl", None],
                         ids=["gobot", "nao", "aba", "contexts"])
def test_the_outcome_table_by_context_equals_the_one_by_state(model: Path | None) -> None:
    """The vectorized table (outcomes labelled per context, expanded with numpy) is the
    state-by-state one, array for array, dtype for dtype."""
    from dataclasses import fields

    from bt_synth.model_numbers import Catalogue
    from bt_synth.parametric import OutcomeTable, _outcome_table, _outcome_table_by_state
    run = solved(model)[0] if model is not None else solved_text(CONTEXTS)[0]
    actions, states = np.nonzero(run.mdp.selectable & ~run.mdp.terminal)
    fast = _outcome_table(Catalogue(run.grounding), run.mdp, actions, states)
    slow = _outcome_table_by_state(Catalogue(run.grounding), run.mdp, actions, states)
    assert len(fast.row) > 0
    for f in fields(OutcomeTable):
        a, b = getattr(fast, f.name), getattr(slow, f.name)
        assert a.dtype == b.dtype and np.array_equal(a, b), f.name
    # and the table is not trivially the same: dropping one pair changes it
    fewer = _outcome_table(Catalogue(run.grounding), run.mdp, actions[1:], states[1:])
    assert len(fewer.row) < len(fast.row)


# An episode of stages (acyclic but for `leap`'s self-loop): `bold` gambles on skipping a
# stage for more reward, `careful` takes one, and which is better where moves with the
# probabilities, through pairs they do not enter.
STAGES = """\
(define (domain stages)
  (:requirements :typing :probabilistic-effects :negative-preconditions :rewards)
  (:types stage)
  (:predicates (at ?s - stage) (next ?a ?b - stage))
  (:action careful
    :parameters (?s ?t - stage)
    :precondition (and (at ?s) (next ?s ?t))
    :effect (and (not (at ?s)) (at ?t) (increase (reward) 1)))
  (:action bold
    :parameters (?s ?t ?u - stage)
    :precondition (and (at ?s) (next ?s ?t) (next ?t ?u))
    :effect (and (not (at ?s)) (probabilistic 0.55 (and (at ?u) (increase (reward) 2.5))
                                              0.45 (at ?t))))
  (:action leap
    :parameters (?s ?t ?u - stage)
    :precondition (and (at ?s) (next ?s ?t) (next ?t ?u))
    :effect (and (not (at ?s))
                 (probabilistic 0.3 (at ?u) 0.5 (and (at ?t) (increase (reward) 1.5))
                                0.2 (at ?s)))))
(define (problem stages-1) (:domain stages)
  (:objects s0 s1 s2 s3 s4 s5 s6 s7 s8 s9 - stage)
  (:init (at s0) (next s0 s1) (next s1 s2) (next s2 s3) (next s3 s4) (next s4 s5) (next s5 s6)
         (next s6 s7) (next s7 s8) (next s8 s9))
  (:goal (at s8)) (:goal-reward 0))
"""


def test_the_grid_skips_only_pairs_that_cannot_reach_zero() -> None:
    """`largest_many` leaves out the pairs whose advantage the values' change cannot bring
    to 0 (`PairRows.reach`): at every grid value of every probability it says "above the
    noise" exactly where one evaluation of all the pairs does, and where that maximum is
    near 0 it is that maximum.  Without the plain pairs (every `reach` infinite) the
    answers change: they are what finds the crossings here."""
    from dataclasses import replace as copy

    from bt_synth.model_numbers import Catalogue
    from bt_synth.parametric import NOISE, Analysis, limits
    definitions = parse(STAGES, "stages.ppddl")
    domain = next(d for d in definitions if isinstance(d, Domain))
    problem = next(d for d in definitions if isinstance(d, Problem))
    run = pipeline.run(domain, problem, Options(discount=1.0), until=pipeline.Stage.SOLVE)
    analysis = Analysis(Catalogue(run.grounding), run.mdp, run.solution)
    noise = NOISE * analysis.scale
    numbers = [n for n in analysis.catalogue.numbers if n.kind == "probability"
               and not n.goal and analysis._rows_of(n)]
    assert len(numbers) == 5
    crossings = pruned = differs = 0
    for number in numbers:
        moving = analysis._problem(number, analysis._rows_of(number))
        low, high = limits(analysis.catalogue, number)
        assert low is not None and high is not None
        grid = analysis._grid(float(number.value), low) + analysis._grid(float(number.value),
                                                                         high)
        seen = analysis.largest_many(moving, grid)
        exact = np.array([analysis.advantages(moving, t).max() for t in grid])
        assert np.array_equal(seen > noise, exact > noise), number.where
        assert (seen <= exact + noise).all()
        near = exact > -0.01 * analysis.scale
        assert np.allclose(seen[near], exact[near], rtol=0, atol=noise)
        crossings += int((exact > noise).sum())
        assert moving.pairs is not None
        pruned += int(np.isfinite(moving.pairs.reach).sum())
        blind = copy(moving, pairs=copy(moving.pairs, reach=np.full_like(
            moving.pairs.reach, np.inf)), cache={})
        differs += int(np.not_equal(analysis.largest_many(blind, grid) > noise,
                                    exact > noise).sum())
    assert crossings > 0 and pruned > 0 and differs > 0


@pytest.mark.slow
def test_the_check_never_probes_a_probability_past_its_limit(
        capsys: pytest.CaptureFixture[str]) -> None:
    """Near γ = 1 an end's change hides under the tie tolerance, and the check probes out by
    decades: never past a probability's limit, where a sibling would go negative (this run
    ended on `negative probability` at a line of the bundled model).  The ends it cannot
    confirm there are said, and the header gives the discount as given."""
    status = cli.main(["sensitivity", str(GOBOT), "--discount", "0.999999999"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "negative probability" not in captured.err
    assert captured.out.startswith("discount 0.999999999: ")
