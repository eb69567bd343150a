"""`bt_synth.fit` and `btsynth fit`: estimates from transitions sampled from known numbers."""

from __future__ import annotations

import json
import math
import re
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import cli
from bt_synth import fit, pipeline
from bt_synth.ground import Grounding, atom_text
from bt_synth.model_numbers import Catalogue
from bt_synth.options import Options
from btsynth.cli.commands.learn import encode_like, read_log
from btsynth.cli.files import Files
from ppddl.ast import Domain, Probabilistic
from ppddl.parser import parse
from ppddl.resolve import Library

ROOT = Path(__file__).resolve().parents[3]
GOBOT = ROOT / "domains" / "gobot.ppddl"
NAO = ROOT / "domains" / "nao_prompting.ppddl"

EM_MODEL = """\
; (a) and (b) reach the same successor where both already hold, and nowhere else
(define (domain em)
  (:requirements :probabilistic-effects)
  (:predicates (a) (b) (c) (d))
  (:action act
    :effect (probabilistic 0.5 (a) 0.3 (b) 0.2 (c)))
  (:action twice ; two independent chances of the same atom
    :effect (and (probabilistic 0.6 (d)) (probabilistic 0.3 (d)))))
"""


def model(path: Path) -> tuple[pipeline.Run, dict[str, str]]:
    library = Library(Files())
    resolved = library.model(str(path), None)
    run = pipeline.run(resolved.domain, resolved.problem, Options(), until=pipeline.Stage.MDP)
    return run, {f.path: f.text for f in library.files.values()}


def text_model(text: str, path: str = "em.ppddl") -> tuple[pipeline.Run, dict[str, str]]:
    definitions = parse(text, path)
    domain = next(d for d in definitions if isinstance(d, Domain))
    return pipeline.run(domain, None, Options(), until=pipeline.Stage.MDP), {path: text}


def atoms(g: Grounding, s: int) -> tuple[str, ...]:
    return tuple(atom_text(a) for v, a in enumerate(g.atoms) if s >> v & 1)


def sample(run: pipeline.Run, n: int, rng: np.random.Generator,
           states: list[int] | None = None, actions: list[int] | None = None
           ) -> list[fit.Transition]:
    """`n` transitions from the model's own numbers: a random selectable (action, state),
    then an outcome drawn with the written probabilities."""
    g, m = run.grounding, run.mdp
    assert g is not None and m is not None
    catalogue = Catalogue(g)
    pairs = [(int(a), int(i)) for a, i in np.argwhere(m.selectable & ~m.terminal)
             if (states is None or i in states) and (actions is None or a in actions)]
    result = []
    for k in range(n):
        a, i = pairs[int(rng.integers(len(pairs)))]
        s = m.states[i]
        outcomes = catalogue.outcomes(a, s)
        p = np.array([catalogue.probability(o) for o in outcomes])
        o = outcomes[int(rng.choice(len(outcomes), p=p / p.sum()))]
        result.append(fit.Transition(atoms(g, s), g.actions[a].text, atoms(g, o.successor(s)),
                                     f"sample {k}"))
    return result


def errors(result: fit.Fit) -> list[float]:
    """Estimate minus written value of every branch of every node with data."""
    out = []
    for n in result.nodes:
        for c in n.categories:
            if n.has_data and c.number is not None:
                out.append(c.estimate - float(c.number.value))
    return out


# ---------------------------------------------------------------- recovery


KNOWN = """\
(define (domain known)
  (:requirements :probabilistic-effects :negative-preconditions)
  (:predicates (p) (q) (r) (hit))
  (:action choose
    :effect (probabilistic 0.6 (and (p) (not (q)) (not (r)))
                           0.3 (and (q) (not (p)) (not (r)))
                           0.1 (and (r) (not (p)) (not (q)))))
  (:action try
    :precondition (not (hit))
    :effect (probabilistic 0.25 (hit))))
"""


def known_transitions(n: int, rng: np.random.Generator) -> list[fit.Transition]:
    """`n` transitions of each action of KNOWN from the empty state, drawn with its numbers."""
    choose = rng.choice(3, size=n, p=[0.6, 0.3, 0.1])
    hits = rng.random(n) < 0.25
    return [fit.Transition((), "(choose)", (("(p)",), ("(q)",), ("(r)",))[c]) for c in choose] \
        + [fit.Transition((), "(try)", ("(hit)",) if h else ()) for h in hits]


def test_error_shrinks_like_one_over_root_n() -> None:
    run, texts = text_model(KNOWN, "known.ppddl")
    assert run.grounding is not None
    rms = {}
    for n in (100, 1_000, 10_000):
        squares = [np.square(errors(fit.fit(run.grounding, known_transitions(
            n, np.random.default_rng(seed)), 1.0, texts))) for seed in range(5)]
        rms[n] = math.sqrt(np.mean(squares))
    # √n · error stays about the posterior's standard deviation, ~√(p(1 − p)).
    scaled = [rms[n] * math.sqrt(n) for n in rms]
    assert all(0.25 < x < 0.55 for x in scaled), scaled
    assert 2.2 < rms[100] / rms[1_000] < 4.5 and 2.2 < rms[1_000] / rms[10_000] < 4.5


def test_error_shrinks_on_gobot() -> None:
    run, texts = model(GOBOT)
    assert run.grounding is not None
    rms = {}
    for n in (1_000, 10_000):
        result = fit.fit(run.grounding, sample(run, n, np.random.default_rng(7)), 1.0, texts)
        assert result.explained == n and not result.mismatch_counts
        rms[n] = math.sqrt(np.mean(np.square(errors(result))))
    # 24 nodes share the data: at 1,000 the prior still holds the error below √10 times.
    assert 2.0 < rms[1_000] / rms[10_000] < 4.5 and rms[10_000] < 0.03


@pytest.mark.slow
def test_intervals_cover_the_truth_at_their_nominal_rate() -> None:
    run, texts = text_model(KNOWN, "known.ppddl")
    assert run.grounding is not None
    covered = total = 0
    rng = np.random.default_rng(11)
    for _ in range(400):
        result = fit.fit(run.grounding, known_transitions(150, rng), 1.0, texts)
        for n in result.nodes:
            for c in n.categories:
                total += 1
                covered += c.low <= truth(c) <= c.high
    rate = covered / total  # 2,000 intervals: the binomial SD of the rate is ~0.5 %
    assert total == 2000 and 0.93 < rate < 0.97, rate


def truth(c: fit.Category) -> float:
    """What KNOWN's transitions were drawn with: the written number (for "no change" of
    the lone branch 0.25, 0.75)."""
    return float(c.number.value) if c.number is not None else 0.75


def test_intervals_are_beta_marginals_of_the_dirichlet() -> None:
    from scipy.stats import beta
    run, texts = text_model(EM_MODEL)
    assert run.grounding is not None
    g = run.grounding
    # Only from the empty state: every branch of `act` reaches its own successor.
    result = fit.fit(g, [fit.Transition((), "(act)", ("(a)",))] * 7
                     + [fit.Transition((), "(act)", ("(b)",))] * 2, 1.0, texts)
    node = result.nodes[0]
    counts = [c.count for c in node.categories]
    assert counts == [7, 2, 0] and result.iterations == 0
    alpha = np.array(counts) + 1.0
    assert [c.estimate for c in node.categories] == pytest.approx(alpha / alpha.sum())
    assert node.categories[0].low == pytest.approx(beta.ppf(0.025, 8, 4))
    assert node.categories[0].high == pytest.approx(beta.ppf(0.975, 8, 4))
    # A stronger prior pulls towards uniform; a node without data keeps its numbers.
    flat = fit.fit(g, [fit.Transition((), "(act)", ("(a)",))] * 7, 10.0, texts)
    assert flat.nodes[0].categories[0].estimate == pytest.approx(17 / 37)
    assert not flat.nodes[1].has_data
    assert [c.estimate for c in flat.nodes[1].categories] == pytest.approx([0.6, 0.4])
    assert all(c.text is None for c in flat.nodes[1].categories)


# ---------------------------------------------------------------- EM


def test_em_separates_branches_that_meet_only_in_some_states() -> None:
    run, texts = text_model(EM_MODEL)
    assert run.grounding is not None
    result = fit.fit(run.grounding, sample(run, 6000, np.random.default_rng(3), actions=[0]),
                     1.0, texts)
    act = result.nodes[0]
    assert result.iterations > 0 and result.converged  # (a) and (b) meet where a, b hold
    for c, truth in zip(act.categories, (0.5, 0.3, 0.2)):
        assert abs(c.estimate - truth) < 0.025
        assert c.low < truth < c.high
    assert not any("6:" in note for note in result.confounded)


def test_em_says_what_the_data_cannot_tell_apart() -> None:
    run, texts = text_model(EM_MODEL)
    g, m = run.grounding, run.mdp
    assert g is not None and m is not None
    both = [i for i, s in enumerate(m.states) if s & 0b11 == 0b11]  # (a) and (b) hold
    result = fit.fit(g, sample(run, 4000, np.random.default_rng(5), states=both), 1.0, texts)
    act, first, second = result.nodes
    # Only the sum of (a) and (b) is learnt (0.8); the symmetric prior splits it evenly.
    estimates = [c.estimate for c in act.categories]
    assert estimates[0] + estimates[1] == pytest.approx(0.8, abs=0.03)
    assert estimates[0] == pytest.approx(estimates[1], abs=1e-6)
    assert any("6:28" in n and "6:36" in n and "sum" in n for n in result.confounded)
    # The two chances of (d) are seen only through 1 − (1 − p)(1 − q) = 0.72.
    p, q = first.categories[0].estimate, second.categories[0].estimate
    assert 1 - (1 - p) * (1 - q) == pytest.approx(0.72, abs=0.03)
    assert any("8:18" in n and "8:42" in n and "not identified" in n
               for n in result.confounded)


def em_transitions(n: int, rng: np.random.Generator) -> list[fit.Transition]:
    """`n` transitions of EM_MODEL's `act` from uniformly random states."""
    names = ("(a)", "(b)", "(c)", "(d)")
    states = rng.integers(16, size=n)
    branches = rng.choice(3, size=n, p=[0.5, 0.3, 0.2])
    return [fit.Transition(tuple(x for v, x in enumerate(names) if s >> v & 1), "(act)",
                           tuple(x for v, x in enumerate(names) if (s | 1 << b) >> v & 1))
            for s, b in zip(states.tolist(), branches.tolist())]


@pytest.mark.slow
def test_intervals_under_em_cover_the_truth() -> None:
    # A quarter of the states confound (a) and (b): the expected counts there carry no
    # information on the split, and the intervals must widen by what they lose.
    run, texts = text_model(EM_MODEL)
    assert run.grounding is not None
    rng = np.random.default_rng(4)
    covered = total = 0
    for _ in range(300):
        result = fit.fit(run.grounding, em_transitions(300, rng), 1.0, texts)
        assert result.iterations > 0
        for c, value in zip(result.nodes[0].categories, (0.5, 0.3, 0.2)):
            total += 1
            covered += c.low <= value <= c.high
    assert 0.93 < covered / total < 0.975, covered / total


def test_mismatches_are_counted_not_dropped() -> None:
    run, texts = model(NAO)
    assert run.grounding is not None
    exploit = ("(mode exploit)", "(profile f1)", "(presses n0)")
    transitions = [
        fit.Transition(exploit, "(press p1)", exploit[:2] + ("(presses n1)", "(hit)")),
        fit.Transition(exploit, "(press p1)", exploit[:2] + ("(presses n3)",), "log:2"),
        fit.Transition(exploit, "(jump)", exploit, "log:3"),
        fit.Transition(exploit + ("(hit)",), "(press p1)", exploit, "log:4"),
        fit.Transition(exploit + ("(presses n2)",), "(press p1)", exploit, "log:5"),
        fit.Transition(exploit + ("(mood happy)",), "Press_P1",
                       exploit[:2] + ("(presses n1)",), "log:6"),
    ]
    with pytest.raises(fit.LogError, match=r"log:3: error: the logs name what the model does not "
                       r"have: \(jump\) is no ground action"):
        fit.fit(run.grounding, transitions, 1.0, texts)
    result = fit.fit(run.grounding, transitions, 1.0, texts, skip_unknown=True)
    assert result.transitions == 6 and result.explained == 1
    assert result.mismatch_counts == {"unexplained": 1, "unknown action": 1,
                                      "not applicable": 1, "invalid state": 1,
                                      "unknown atom": 1}
    assert [m.where for m in result.mismatches] == ["log:2", "log:3", "log:4", "log:5",
                                                    "log:6"]
    assert "+(presses n3)" in result.mismatches[0].detail
    assert result.unknown_atoms == ("(mood happy)",)
    text = fit.describe(result)
    assert "model mismatch: 1 unexplained" in text and "log:2" in text


# ---------------------------------------------------------------- the file


TOKEN = re.compile(r";[^\n]*|\s+|[()]|[^\s()]+")
NUMBER = re.compile(r"[0-9]*\.?[0-9]+(/[0-9]+)?")


def test_fitted_file_differs_only_inside_numbers() -> None:
    run, texts = model(NAO)
    assert run.grounding is not None
    result = fit.fit(run.grounding, sample(run, 2000, np.random.default_rng(1)), 1.0, texts)
    original = texts[str(NAO)]
    fitted = fit.rewrite(original, str(NAO), result)
    before, after = TOKEN.findall(original), TOKEN.findall(fitted)
    assert len(before) == len(after)
    changed = [(x, y) for x, y in zip(before, after) if x != y]
    assert len(changed) == len(fit.replacements(result, str(NAO))) > 10
    assert all(NUMBER.fullmatch(x) and NUMBER.fullmatch(y) for x, y in changed)
    # Each new number is short and each probabilistic still sums to at most 1 (to 1
    # exactly where it did).
    assert all(len(y) <= 6 for _, y in changed)
    for old, new in zip(_probabilistics(original), _probabilistics(fitted)):
        total = sum(b.probability for b in new.branches)
        assert total == 1 if sum(b.probability for b in old.branches) == 1 else total <= 1


def _probabilistics(text: str) -> list[Probabilistic]:
    domain = next(d for d in parse(text) if isinstance(d, Domain))
    found: list[Probabilistic] = []

    def visit(node: object) -> None:
        if isinstance(node, Probabilistic):
            found.append(node)
        if isinstance(node, tuple):
            for x in node:
                visit(x)
        elif hasattr(node, "__dataclass_fields__"):
            for name in node.__dataclass_fields__:
                visit(getattr(node, name))

    visit(domain.actions)
    return found


def test_decimals_sum_exactly_and_keep_small_estimates() -> None:
    values = np.array([1 / 3, 1 / 3, 1 / 3])
    texts = fit._decimals(values)
    assert texts == ["0.3334", "0.3333", "0.3333"]
    assert sum(Fraction(t) for t in texts) == 1
    tiny = fit._decimals(np.array([0.99998, 0.00002]))
    assert tiny == ["0.99998", "0.00002"] and sum(Fraction(t) for t in tiny) == 1
    assert fit._decimals(np.array([1.0, 0.0])) == ["1", "0"]


def test_encoding_and_bom_survive_the_rewrite() -> None:
    text = "; é\n(define (domain d))\n"
    for data in (text.encode("utf-8"), b"\xef\xbb\xbf" + text.encode("utf-8"),
                 text.encode("latin-1"), b"\xff\xfe" + text.encode("utf-16-le")):
        from ppddl.text import decode
        assert encode_like(data, decode(data)) == data


# ---------------------------------------------------------------- logs and the command


def test_simulate_logs_make_one_transition_per_decision() -> None:
    steps = [
        {"true_atoms": ["(a)"], "actions": ["(act)"], "status": "RUNNING"},
        {"true_atoms": ["(a)", "(b)"], "actions": ["(act)"], "status": "SUCCESS"},
        {"true_atoms": ["(c)"], "actions": [], "status": "FAILURE"},
        {"true_atoms": ["(c)"], "actions": ["(act)", "(twice)"], "status": "SUCCESS"},
        {"true_atoms": ["(d)"], "actions": ["(twice)"], "status": "SUCCESS"},
        {"true_atoms": [], "actions": ["(act)"], "status": "SUCCESS"},
    ]
    skipped: dict[str, int] = {}
    found = read_log(json.dumps({"steps": steps}), "run.json", skipped)
    assert [(t.true_atoms, t.action, t.next_true_atoms) for t in found] == [
        (("(a)",), "(act)", ("(c)",)), (("(d)",), "(twice)", ())]
    assert skipped == {"idle": 1, "several actions at once": 1,
                       "unfinished at the end of the log": 1}
    lines = "\n".join(json.dumps({"true_atoms": ["(a)"], "action": "(act)",
                                  "next_true_atoms": []}) for _ in range(3))
    assert len(read_log(lines, "t.jsonl", {})) == 3


def test_fit_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model_path = tmp_path / "em.ppddl"
    model_path.write_text(EM_MODEL, encoding="utf-8")
    log = tmp_path / "log.jsonl"
    rows = [{"true_atoms": [], "action": "(act)", "next_true_atoms": ["(a)"]}] * 3 \
        + [{"true_atoms": [], "action": "(act)", "next_true_atoms": ["(c)"]}]
    log.write_text("\n".join(json.dumps(r) for r in rows) + "\n", encoding="utf-8")
    out, report = tmp_path / "fitted.ppddl", tmp_path / "report.json"
    assert cli.main(["fit", str(model_path), str(log), "-o", str(out),
                     "--report", str(report)]) == 0
    printed = capsys.readouterr().out
    assert "read 4 transitions" in printed and "no data" in printed
    assert "(probabilistic 0.5714 (a) 0.1429 (b) 0.2857 (c))" in out.read_text("utf-8")
    data = json.loads(report.read_text("utf-8"))
    assert data["explained"] == 4 and data["nodes"][0]["branches"][0]["count"] == 3
    assert data["no_data"] == [f"{model_path}:8:18", f"{model_path}:8:42"]
    assert cli.main(["fit", str(model_path), str(model_path), "-o", str(out)]) == 1
