"""`compile --robust` (issue 23, point 4): the tree optimal for the worst case over a fit's
intervals.  Exactness (points ≡ the ordinary solve, a closed form, a plain robust value
iteration, models sampled inside the set), the refit behaviour on logs sampled from worlds
apart from the code under test, the errors, and byte-identical output."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cli
from bt_synth import pipeline, robust
from bt_synth.model_numbers import Catalogue
from bt_synth.pipeline import Solved, Stage

ROOT = Path(__file__).resolve().parents[3]
GOBOT = ROOT / "domains" / "gobot.ppddl"
ABA = ROOT / "domains" / "aba_trial.ppddl"
FIXTURES = ROOT / "tests" / "fixtures" / "robust"
CHOOSE = FIXTURES / "choose.ppddl"
GAMBLE = FIXTURES / "gamble.xml"

# One try: it costs 1 and finishes with probability p (the goal pays G on entry), else the
# robot may try again.  V = −1 + pG + γ(1 − p)V, so V = (pG − 1)/(1 − γ(1 − p)); with
# G > γV the worst p in [low, high] is low; with G < γV (a goal that costs more than trying
# for ever, −1/(1 − γ) = −25) it is high.
TRY = """\
(define (domain try)
  (:requirements :probabilistic-effects :negative-preconditions :rewards)
  (:predicates (done))
  (:action try
    :precondition (not (done))
    :effect (and (decrease (reward) 1) (probabilistic 0.5 (done)))))
(define (problem try-1) (:domain try) (:init) (:goal (done)) (:goal-reward GOAL))
"""


def solved(text: str, path: str = "model.ppddl") -> Solved:
    return pipeline.compile_text(text, path, until=Stage.SOLVE)


def solved_file(path: Path) -> Solved:
    return solved(path.read_text(), str(path))


def robust_of(run: Solved, uncertainty: robust.Uncertainty) -> robust.Robust:
    catalogue = Catalogue(run.grounding)
    return robust.solve(robust.interval_mdp(catalogue, run.mdp, uncertainty),
                        run.options.discount, start=run.solution.policy)


# ---------------------------------------------------------------- exactness


@pytest.mark.parametrize("path", [GOBOT, CHOOSE, ABA], ids=lambda p: p.stem)
def test_point_intervals_are_the_ordinary_solve(path: Path) -> None:
    run = solved_file(path)
    catalogue = Catalogue(run.grounding)
    found = robust_of(run, robust.points(catalogue)).solution
    assert np.abs(found.optimal_values - run.solution.optimal_values).max() < 1e-9
    assert found.optimal == run.solution.optimal
    assert (found.policy == run.solution.policy).all()


@pytest.mark.parametrize(("goal", "low", "high", "worst"),
                         [(10, 0.3, 0.7, 0.3), (10, 0.5, 0.5, 0.5), (-10, 0.2, 0.6, 0.2),
                          (-30, 0.2, 0.6, 0.6)])
def test_the_two_state_closed_form(goal: float, low: float, high: float,
                                   worst: float) -> None:
    run = solved(TRY.replace("GOAL", str(goal)))
    catalogue = Catalogue(run.grounding)
    intervals = robust.from_intervals(catalogue, {0: [(low, high), (1 - high, 1 - low)]})
    found = robust_of(run, intervals).solution
    gamma = run.options.discount
    closed = (worst * goal - 1) / (1 - gamma * (1 - worst))
    start = run.mdp.initial
    assert start is not None
    assert found.optimal_values[start] == pytest.approx(closed, abs=1e-12)
    assert found.values[start] == pytest.approx(closed, abs=1e-12)


def plain_robust_values(model: robust.IntervalMDP, gamma: float) -> np.ndarray:
    """Robust value iteration, one pair and one item at a time (the textbook's loops)."""
    S = model.mdp.n_states
    V = np.zeros(S)
    for _ in range(5000):
        W = np.zeros(S)
        best: dict[int, float] = {}
        for p in range(len(model.pair_action)):
            items = range(int(model.start[p]), int(model.start[p + 1]))
            value = {k: model.reward[k] + gamma * V[model.target[k]] for k in items}
            mass = 1.0 - sum(model.low[k] for k in items)
            q = 0.0
            for k in sorted(items, key=lambda k: (value[k], k)):
                extra = min(model.high[k] - model.low[k], max(mass, 0.0))
                mass -= extra
                q += (model.low[k] + extra) * value[k]
            s = int(model.pair_state[p])
            best[s] = max(best.get(s, -math.inf), q)
        for s, q in best.items():
            W[s] = q
        if np.abs(W - V).max() < 1e-13:
            return W
        V = W
    raise AssertionError("plain robust value iteration did not converge")


def widened(catalogue: Catalogue, width: float, rng: np.random.Generator
            ) -> robust.Uncertainty:
    """Every node's categories widened by up to `width` around the written numbers."""
    intervals = {}
    for node in catalogue.nodes:
        values = catalogue.values[node.index]
        intervals[node.index] = [(max(0.0, v - width * rng.random()),
                                  min(1.0, v + width * rng.random())) if v > 0 or node.rest
                                 else (0.0, 0.0) for v in values]
    return robust.from_intervals(catalogue, intervals, "widened")


@pytest.mark.parametrize("path", [GOBOT, CHOOSE], ids=lambda p: p.stem)
def test_robust_policy_iteration_matches_plain_value_iteration(path: Path) -> None:
    run = solved_file(path)
    catalogue = Catalogue(run.grounding)
    for seed in range(3):
        uncertainty = widened(catalogue, 0.2, np.random.default_rng(seed))
        found = robust_of(run, uncertainty)
        plain = plain_robust_values(found.model, run.options.discount)
        assert np.abs(found.solution.optimal_values - plain).max() < 1e-9


def sampled_model_value(run: Solved, catalogue: Catalogue, uncertainty: robust.Uncertainty,
                        policy: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The value of `policy` in one model with every node's numbers drawn inside its
    intervals, built from the labelled outcomes by hand.  A draw starts at the lows and
    gives the rest of the mass out in a random order, a random share of what each may take
    (then what is left, in the same order), so it is inside the set and reaches its vertices too."""
    values = {}
    for b in uncertainty.bounds:
        q = list(b.low)
        spare = 1.0 - sum(q)
        order = rng.permutation(len(q)).tolist()
        for k in order:
            room = min(b.high[k] - b.low[k], spare)
            take = room if rng.random() < 0.3 else room * rng.random()
            q[k] += take
            spare -= take
        for k in order:  # what the random shares left, in the same order
            take = min(b.high[k] - q[k], spare)
            q[k] += take
            spare -= take
        assert abs(spare) < 1e-9 and all(lo - 1e-12 <= v <= hi + 1e-12
                                        for v, lo, hi in zip(q, b.low, b.high))
        values[b.node.index] = tuple(q)
    mdp = run.mdp
    S, gamma = mdp.n_states, run.options.discount
    index = {s: i for i, s in enumerate(mdp.states)}
    goal = mdp.grounding.goal_reward if mdp.grounding.terminal_goal else 0.0
    P, R = np.zeros((S, S)), np.zeros(S)
    for i in range(S):
        if policy[i] < 0:
            continue
        for o in catalogue.outcomes(int(policy[i]), mdp.states[i]):
            p = catalogue.probability(o, values)
            j = index.get(o.successor(mdp.states[i]))
            if j is None:
                continue
            P[i, j] += p
            R[i] += p * (o.reward() + (goal if mdp.terminal[j] else 0.0))
    result: np.ndarray = np.linalg.solve(np.identity(S) - gamma * P, R)
    return result


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), width=st.sampled_from([0.05, 0.2, 0.5]),
       which=st.sampled_from(["gobot", "choose"]))
def test_every_model_in_the_set_is_worth_at_least_the_robust_value(
        seed: int, width: float, which: str) -> None:
    run = RUNS[which]
    catalogue = Catalogue(run.grounding)
    rng = np.random.default_rng(seed)
    uncertainty = widened(catalogue, width, rng)
    found = robust_of(run, uncertainty).solution
    for _ in range(3):
        value = sampled_model_value(run, catalogue, uncertainty, found.policy, rng)
        assert (value >= found.values - 1e-9).all()
        assert (found.values >= found.optimal_values - 1e-9 * max(
            1.0, float(np.abs(found.optimal_values).max()))).all()


RUNS = {"gobot": solved_file(GOBOT), "choose": solved_file(CHOOSE)}


# ---------------------------------------------------------------- refits from logs


ASK = FIXTURES / "ask.xml"


def fit_and_compile(tmp_path: Path, truth: Path, episodes: int,
                    capsys: pytest.CaptureFixture[str], trees: tuple[Path, ...] = (GAMBLE,)
                    ) -> tuple[dict[str, str | None], dict[str, str | None],
                               dict[str, object]]:
    """Logs of `trees` (by default the always-gamble tree) in `truth` (the model world:
    `simulate model`), `episodes` each, the fit of choose.ppddl to them; the robust tree's
    and the point refit's action by state, and the robust compile's report."""
    logs, report = [], tmp_path / "fit.json"
    fitted = tmp_path / "fitted.ppddl"
    for tree in trees:
        log = tmp_path / f"{tree.stem}.json"
        assert cli.main(["simulate", "model", str(tree), "--domain", str(truth),
                         "--episodes", str(episodes), "--seed", "7", "--json",
                         str(log)]) == 0
        logs.append(str(log))
    assert cli.main(["fit", str(CHOOSE), *logs, "-o", str(fitted), "--report",
                     str(report)]) == 0
    compiled, point = tmp_path / "robust.json", tmp_path / "point.json"
    assert cli.main(["compile", str(CHOOSE), "--robust", str(report), "-o",
                     str(tmp_path / "robust.xml"), "--report", str(compiled)]) == 0
    assert cli.main(["compile", str(fitted), "-o", str(tmp_path / "point.xml"), "--report",
                     str(point)]) == 0
    capsys.readouterr()
    return actions(compiled), actions(point), json.loads(compiled.read_text())


def actions(path: Path) -> dict[str, str | None]:
    """The action of a compile report's tree in every state that is not terminal."""
    return {" ".join(s["true_atoms"]) or "far": s["action"]
            for s in json.loads(path.read_text())["states"] if not s["terminal"]}


WRITTEN = {"far": "(ask)", "(near)": "(ask)"}
BOTH = (GAMBLE, ASK)
TRUTHS = [FIXTURES / "choose_truth_decisive.ppddl", FIXTURES / "choose_truth_straddle.ppddl",
          CHOOSE]


# An action no data tried gets the prior's interval (Beta(1, 1) for ask's "done": [0.025,
# 0.975]), so its worst case is bad: the robust tree prefers what the data measured.


def test_little_data_of_one_action_moves_only_to_the_measured_one(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    found, point, report = fit_and_compile(
        tmp_path, FIXTURES / "choose_truth_decisive.ppddl", 3, capsys)
    # near: gamble's data beat ask's prior; far: three episodes (from near) never gambled
    # far, both actions are at the prior there, and the tree keeps the written decision
    assert found == {"far": "(ask)", "(near)": "(gamble)"}
    assert point != WRITTEN
    data = report["robust"]
    assert isinstance(data, dict)
    assert data["observed"] == 2 and data["prior_interval"] == 5  # ask's three, gamble far
    assert data["taken_as_written"] == 0


def test_much_data_of_one_action_cannot_speak_for_the_other(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # In the written world ask (0.5) is better than gamble (0.3); logs of gamble alone say
    # nothing of ask, whose worst case stays the prior's: the robust tree gambles.  The price
    # of pessimism where no data are (the point refit keeps ask: its written guess).
    found, point, _ = fit_and_compile(tmp_path, CHOOSE, 300, capsys)
    assert found == {"far": "(gamble)", "(near)": "(gamble)"}
    assert point == WRITTEN


@pytest.mark.parametrize("truth", TRUTHS, ids=lambda p: p.stem)
def test_much_data_of_every_action_the_robust_tree_is_the_point_tree(
        tmp_path: Path, truth: Path, capsys: pytest.CaptureFixture[str]) -> None:
    found, point, report = fit_and_compile(tmp_path, truth, 300, capsys, BOTH)
    assert found == point
    data = report["robust"]
    assert isinstance(data, dict) and data["prior_interval"] == 0
    if truth == CHOOSE:
        assert found == WRITTEN and data["moved"] == []


def test_decisive_data_move_the_tree_where_they_are_decisive(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    found, point, report = fit_and_compile(tmp_path, FIXTURES / "choose_truth_decisive.ppddl",
                                           300, capsys, BOTH)
    assert found == {"far": "(ask)", "(near)": "(gamble)"}  # far: 0.35, not decisive
    assert point == found
    data = report["robust"]
    assert isinstance(data, dict)
    # The written model (gamble finishes 0.3 of the time near) lies outside the intervals:
    # there the moved tree earns less than the written optimum, everywhere in them more.
    assert data["tree_point_value"] < data["point_optimal"] < data["tree_worst_case"]
    assert data["tree_worst_case"] == pytest.approx(data["robust_value"], abs=1e-9)
    assert [m["action"] for m in data["moved"]] == ["(gamble)"]
    assert data["written_outside_interval"] >= 1  # near: 0.3 written, the data say 0.8


def test_straddling_intervals_keep_the_written_decision(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    found, point, _ = fit_and_compile(tmp_path, FIXTURES / "choose_truth_straddle.ppddl",
                                      3, capsys, BOTH)
    assert found == WRITTEN and point == WRITTEN
    found, point, _ = fit_and_compile(tmp_path, FIXTURES / "choose_truth_straddle.ppddl",
                                      30, capsys, BOTH)
    assert found == point == {"far": "(ask)", "(near)": "(gamble)"}


@pytest.fixture(scope="module")
def gobot_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("robust")
    log, report = folder / "log.json", folder / "fit.json"
    assert cli.main(["simulate", "model", str(ROOT / "docs" / "gobot.xml"), "--domain",
                     str(GOBOT), "--episodes", "5", "--horizon", "12", "--seed", "1",
                     "--json", str(log)]) == 0
    assert cli.main(["fit", str(GOBOT), str(log), "-o", str(folder / "fitted.ppddl"),
                     "--report", str(report)]) == 0
    return report


@pytest.mark.parametrize("alpha", [1.0, 0.5, 3.0])
def test_a_node_without_data_gets_the_priors_interval(gobot_report: Path,
                                                      alpha: float) -> None:
    from scipy.stats import beta
    data = json.loads(gobot_report.read_text())
    data["prior"] = alpha
    run = RUNS["gobot"]
    catalogue = Catalogue(run.grounding)
    found = robust.from_report(data, catalogue, "fit.json")
    unobserved = [i for i, n in enumerate(data["nodes"]) if n["observations"] == 0]
    assert unobserved and found.from_prior == len(unobserved)
    assert found.observed == len(data["nodes"]) - len(unobserved) and found.as_written == 0
    for i in unobserved:
        b, node = found.bounds[i], catalogue.nodes[i]
        K = len(node.probabilities) + node.rest
        low, high = beta.ppf([0.025, 0.975], alpha, (K - 1) * alpha)
        assert not b.observed and b.prior == alpha
        assert b.low[:K] == pytest.approx([low] * K, abs=1e-12)
        assert b.high[:K] == pytest.approx([high] * K, abs=1e-12)
        if not node.rest:
            assert b.low[K] == b.high[K] == 0.0
    # an observed node keeps the report's own intervals
    k = next(i for i, n in enumerate(data["nodes"]) if n["observations"] > 0)
    intervals = [tuple(b["interval"]) for b in data["nodes"][k]["branches"]]
    assert found.bounds[k].observed and found.bounds[k].prior is None
    assert all(lo - 1e-12 <= a and b <= hi + 1e-12 for (lo, hi), a, b in
               zip(intervals, found.bounds[k].low, found.bounds[k].high))


def test_a_report_without_data_uses_the_prior_everywhere(
        gobot_report: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """No data at all: every node at the prior's interval, which forgets the written
    numbers.  In choose.ppddl both actions are then alike (one two-way node each) and the
    tree keeps the written decisions (a tie); in gobot.ppddl the worst cases differ by the
    actions' structure and the robust tree leaves the written decisions."""
    def blank(report: Path, name: str) -> Path:
        data = json.loads(report.read_text())
        for n in data["nodes"]:
            for b in n["branches"]:
                b["interval"] = [None, None]
        path = tmp_path / name
        path.write_text(json.dumps(data))
        return path

    log, report = tmp_path / "log.json", tmp_path / "fit.json"
    assert cli.main(["simulate", "model", str(GAMBLE), "--domain", str(CHOOSE),
                     "--episodes", "3", "--seed", "7", "--json", str(log)]) == 0
    assert cli.main(["fit", str(CHOOSE), str(log), "-o", str(tmp_path / "f.ppddl"),
                     "--report", str(report)]) == 0
    for model, fit_report, keeps in [(CHOOSE, report, True), (GOBOT, gobot_report, False)]:
        out = tmp_path / f"{model.stem}.json"
        assert cli.main(["compile", str(model), "--robust",
                         str(blank(fit_report, f"blank_{model.stem}.json")), "-o",
                         str(tmp_path / "t.xml"), "--report", str(out)]) == 0
        written = tmp_path / f"{model.stem}_written.json"
        assert cli.main(["compile", str(model), "-o", str(tmp_path / "w.xml"), "--report",
                         str(written)]) == 0
        data = json.loads(out.read_text())
        assert data["verified"] is True and data["robust"]["observed"] == 0
        assert data["robust"]["prior_interval"] == len(data["robust"]["intervals"])
        assert (actions(out) == actions(written)) is keeps
    capsys.readouterr()


def test_a_report_without_its_prior(gobot_report: Path, tmp_path: Path,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    for prior, shown in [(None, "missing"), (0, "0"), ("1", "'1'")]:
        def edit(data: dict[str, object]) -> None:
            if prior is None:
                del data["prior"]
            else:
                data["prior"] = prior

        path = edited(gobot_report, tmp_path, edit)
        message = error_of(["compile", str(GOBOT), "--robust", str(path), "-o",
                            str(tmp_path / "t.xml")], capsys)
        assert message == (f"{path}: \"prior\" is {shown}, not the positive α of the "
                           "fit's Dirichlet prior (btsynth fit --report writes it): a "
                           "probabilistic without data gets the prior's interval")


def test_the_fitted_file_reads_its_own_report(gobot_report: Path, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    fitted = gobot_report.parent / "fitted.ppddl"
    assert cli.main(["compile", str(fitted), "--robust", str(gobot_report), "-o",
                     str(tmp_path / "t.xml")]) == 0
    out = capsys.readouterr().out
    assert "robust: under every model in those intervals the tree earns at least" in out


def test_same_input_byte_identical_output(gobot_report: Path, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    outputs = []
    for k in range(2):
        tree, report = tmp_path / f"t{k}.xml", tmp_path / f"r{k}.json"
        assert cli.main(["compile", str(GOBOT), "--robust", str(gobot_report), "-o",
                         str(tree), "--report", str(report)]) == 0
        outputs.append((tree.read_bytes(), report.read_bytes()))
    assert outputs[0] == outputs[1]
    data = json.loads(outputs[0][1])
    assert data["verified"] is True and "at least" in data["robust"]["guarantee"]


# ---------------------------------------------------------------- errors


def error_of(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    capsys.readouterr()
    assert cli.main(args) == 1
    return capsys.readouterr().err.strip()


def test_a_report_of_another_model(gobot_report: Path, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    message = error_of(["compile", str(CHOOSE), "--robust", str(gobot_report), "-o",
                        str(tmp_path / "t.xml")], capsys)
    assert message == (f"{gobot_report}: nodes[0]: the report's probabilistic at "
                       f"46:9 (follow) is not the model's at {CHOOSE}:16:18 (ask): is it "
                       "the report of another model?")


def edited(report: Path, tmp_path: Path, edit: object) -> Path:
    data = json.loads(report.read_text())
    assert callable(edit)
    edit(data)
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(data))
    return path


def test_a_number_the_model_lacks(gobot_report: Path, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    def extra_node(data: dict[str, list[dict[str, object]]]) -> None:
        data["nodes"].append(dict(data["nodes"][-1], line=999))

    path = edited(gobot_report, tmp_path, extra_node)
    message = error_of(["compile", str(GOBOT), "--robust", str(path), "-o",
                        str(tmp_path / "t.xml")], capsys)
    assert message == (f"{path}: nodes[24]: the report names a probabilistic at "
                       f"999:9 (bubbles-lights-sounds) that {GOBOT} does not have (it has 24): is it the "
                       "report of another model?")

    def extra_branch(data: dict[str, list[dict[str, list[object]]]]) -> None:
        data["nodes"][0]["branches"].insert(0, data["nodes"][0]["branches"][0])

    path = edited(gobot_report, tmp_path, extra_branch)
    message = error_of(["compile", str(GOBOT), "--robust", str(path), "-o",
                        str(tmp_path / "t.xml")], capsys)
    assert message == (f"{path}: nodes[0]: 4 branches where the model's "
                       f"probabilistic at {GOBOT}:46:9 has 3 (and no change): is it the "
                       "report of another model?")

    def other_number(data: dict[str, list[dict[str, list[dict[str, object]]]]]) -> None:
        data["nodes"][0]["branches"][0]["written"] = "0.25"

    path = edited(gobot_report, tmp_path, other_number)
    message = error_of(["compile", str(GOBOT), "--robust", str(path), "-o",
                        str(tmp_path / "t.xml")], capsys)
    assert message == (f"{path}: nodes[0]: {GOBOT}:46:24 is 0.3, where the report's "
                       "branch at 46:24 was written 0.25 and fitted None: is it the report "
                       "of another model?")


def test_low_above_high(gobot_report: Path, tmp_path: Path,
                        capsys: pytest.CaptureFixture[str]) -> None:
    data = json.loads(gobot_report.read_text())
    k = next(i for i, n in enumerate(data["nodes"]) if n["observations"] > 0)
    where = f"{data['nodes'][k]['line']}:{data['nodes'][k]['col']}"

    def swapped(d: dict[str, list[dict[str, list[dict[str, object]]]]]) -> None:
        d["nodes"][k]["branches"][1]["interval"] = [0.6, 0.4]

    path = edited(gobot_report, tmp_path, swapped)
    message = error_of(["compile", str(GOBOT), "--robust", str(path), "-o",
                        str(tmp_path / "t.xml")], capsys)
    assert message == (f"{path}: nodes[{k}] ({GOBOT}:{where}): branch 1: the "
                       "interval [0.6, 0.4] has low > high")


def test_malformed_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"nodes": [\n  {"line": 3,,}\n]}\n')
    message = error_of(["compile", str(GOBOT), "--robust", str(path), "-o",
                        str(tmp_path / "t.xml")], capsys)
    assert message == (f"{path}:2:14: not JSON: Expecting property name enclosed in "
                       "double quotes (--robust reads the report of btsynth fit ... "
                       "--report FILE.json)")
    path.write_text('{"prior": 1}')
    message = error_of(["compile", str(GOBOT), "--robust", str(path), "-o",
                        str(tmp_path / "t.xml")], capsys)
    assert message == (f"{path}: not a report of btsynth fit (no \"nodes\" list; "
                       "btsynth fit MODEL LOGS --report FILE.json writes one)")


def test_discount_one_is_refused(gobot_report: Path, tmp_path: Path,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    message = error_of(["compile", str(GOBOT), "--robust", str(gobot_report), "--discount",
                        "1", "-o", str(tmp_path / "t.xml")], capsys)
    assert "--robust solves the interval model with btsynth's semantics, a discount below 1" \
        in message
    assert not (tmp_path / "t.xml").exists()
