"""`btsynth check` over the whole corpus of real PPDDL files (../shared/corpus).

Every file passes except those pinned below, each with the location and message of its
fault: the files the corpus README lists as wrong, the files with faults of their own that
the README does not list, and problems whose domain is one of the broken files.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import cli

REF = "REFERENCE__scheidere__policy_to_behavior_tree/"
PDDL = REF + "pypddl_parser/src/pypddl_parser/pddl/"
GYM = "tomsilver__pddlgym/pddlgym/"

# The README's list of wrong files, and where the fault is.
LISTED = {
    **{f"{GYM}pddl/navigation{n}.pddl": "2:1: error: this '(' is never closed"
       for n in range(2, 11)},
    f"{GYM}tests/pddl/test_probabilistic_domain_alt.pddl":
        "12:2: error: unexpected 'and'; expected one of :action",  # a stray '(and'
    f"{GYM}tests/pddl/test_probabilistic_domain_alt_2.pddl":
        "12:2: error: unexpected 'and'; expected one of :action",
    # The README's `alt*.pddl` glob: the unbalanced file is the problem beside alt_3.pddl.
    f"{GYM}tests/pddl/test_probabilistic_domain_alt_3/test_problem.pddl":
        "10:21: error: this ')' closes nothing",
    f"{PDDL}marine/old_testing/domain8.ppddl":
        "75:20: error: a list of effects needs 'and'",  # `(and ((increase reward -1))`
    "KCL-Planning__ROSPlan/rosplan_demos/common/stochastic_domain_turtlebot.pddl":
        "33:10: error: probabilities sum to 1.6 (0.9 + 0.7), more than 1",
    f"{PDDL}vacuum_ppddl/vacuum_domain_old.pddl":
        "8:10: error: a list of effects needs 'and'",
    f"{PDDL}infant_mobility/domain.ppddl": "22:11: error: a list of effects needs 'and'",
    f"{REF}mdp_to_bt/src/input/block_problem0.pddl":
        "4:8: error: :init lists its atoms directly",
}

# Faults the README does not list.
UNLISTED = {
    # `(:init (and …))`, the fault the README lists for block_problem0.pddl.
    **{f"{PDDL}satellite/problems/pfile{n:02}.pddl": ":8: error: :init lists its atoms"
       for n in range(1, 11)},
    f"{PDDL}blocksworld/problems/probBLOCKS-04-0.pddl": "4:8: error: :init lists its atoms",
    # `(:goal (and (has-object)))` for the unary has-object.
    f"{PDDL}AURO/marine/problem.ppddl":
        "14:14: error: predicate 'has-object' takes 1 argument, not 0",
    f"{PDDL}AURO/marine_sensitivity/problem.ppddl":
        "14:14: error: predicate 'has-object' takes 1 argument, not 0",
    f"{PDDL}marine/problems/problem1.ppddl":
        "14:14: error: predicate 'has-object' takes 1 argument, not 0",
    # The comment says "added ?x - None to parameters", but the parameters are ().
    f"{PDDL}AURO/infant_sensitivity/added_wrong_precond/all.ppddl":
        "88:105: error: undeclared variable '?x'",
    f"{PDDL}NRI_infant/cdrc_domain2.ppddl": "38:74: error: undeclared constant 'solitary'",
    # `has-bubbles` is used, `has-bubble-juice` declared.
    f"{PDDL}infant_mobility/both_false_probability/domain_deterministic.ppddl":
        "45:50: error: undeclared predicate 'has-bubbles'",
    **{f"{PDDL}infant_mobility/both_false_probability/p{n}.ppddl":
       ":50: error: undeclared predicate 'has-bubbles'" for n in (10, 20, 30, 40, 50)},
    f"{PDDL}infant_mobility/probability2/p30_constraints.ppddl":
        "24:23: error: undeclared predicate 'social-interaction'",
    # The problems name 'logistics-strips'; the domain beside them is 'logistics'.
    **{f"{PDDL}logistics/problems/strips-log-x-{n}.pddl":
       "2:13: error: domain 'logistics-strips' not found" for n in (1, 2, 5)},
    f"{PDDL}triangle-tireworld/problems/p03.ppddl":
        "35:9: error: undeclared object or constant 'x02y012'",
    f"{PDDL}vacuum_ppddl/numeric_domain.ppddl": "15:17: error: unexpected 'TODO'",
    f"{PDDL}vacuum_ppddl/problems/numeric_problem.ppddl":
        "7:3: error: unexpected '1'",  # objects named 1 and 2
    f"{PDDL}vacuum_ppddl/problems/vacuum_problem_old.pddl":
        "9:36: error: 'not' takes one formula",
    "hlsyounes__mdpsim/examples/test.pddl":
        "6:15: error: numeric fluent 'fuel-level' is not supported",
    "luisenp__mdp-lib/data/ppddl/ippc2006/elevators/p07.pddl":
        "33:4: error: unexpected '07'",  # stray text after the last ')'
}

# Problems that are fine themselves but whose domain is one of the broken files above.
COLLATERAL = {
    **{f"{GYM}pddl/navigation{n}/problem.pddl": "its domain 'navigation" for n in range(2, 11)},
    f"{GYM}tests/pddl/test_probabilistic_domain_alt/test_problem.pddl": "its domain",
    f"{GYM}tests/pddl/test_probabilistic_domain_alt_2/test_problem.pddl": "its domain",
    **{f"{PDDL}infant_mobility/problems/problem{n}.ppddl":
       "its domain 'infant-mobility-domain'" for n in (1, 2, 3)},
    f"{REF}pypddl_parser/src/pypddl_parser/problem2_constraint.ppddl":
        "its domain 'infant-mobility-domain'",
}

# Text files of the reference, checked when named explicitly.
TEXT_FILES = {
    f"{REF}mdp_to_bt/src/input/infant_ppddl_domain.txt":
        "7:2: error: unexpected 'action'; expected one of :action",
    f"{REF}mdp_to_bt/src/input/infant_ppddl_problem.txt":
        "3:10: error: its domain 'infant-mobility'",
    f"{REF}mdp_to_bt/src/input/vacuum_ppddl_domain.txt": "ok",
}

PROGRESS = re.compile(r"^(checking \d+/\d+|reading: [\d.,]+ of [\d.,]+ million characters)$")
LINE = re.compile(r"^(?P<path>.+?)(?::(?P<where>\d+:\d+: error: .*)|: ok|: (?P<bare>error: .*))$")


def run_check(corpus: Path, paths: list[str], capsys: pytest.CaptureFixture[str]
              ) -> dict[str, str]:
    status = cli.main(["check", *paths])
    captured = capsys.readouterr()
    out = captured.out.splitlines()
    assert out[-1].endswith("failed")
    results: dict[str, str] = {}
    for line in captured.err.splitlines() + out[:-1]:
        if PROGRESS.match(line):  # the meter's line on stderr past a couple of seconds
            continue
        match = LINE.match(line)
        assert match, line
        relative = str(Path(match["path"]).relative_to(corpus))
        results[relative] = match["where"] or match["bare"] or "ok"
    assert status == (1 if any(v != "ok" for v in results.values()) else 0)
    return results


@pytest.mark.slow
def test_every_corpus_file(corpus: Path, capsys: pytest.CaptureFixture[str]) -> None:
    results = run_check(corpus, [str(corpus)], capsys)
    files = {str(p.relative_to(corpus)) for p in corpus.rglob("*")
             if p.suffix in (".pddl", ".ppddl")}
    assert set(results) == files
    expected = {**LISTED, **UNLISTED, **COLLATERAL}
    failed = {path: result for path, result in results.items() if result != "ok"}
    assert set(failed) == set(expected)
    for path, fault in expected.items():
        assert fault in failed[path], path
    passing = len(files) - len(failed)
    assert passing == len(files) - len(expected) > 0


@pytest.mark.slow
def test_reference_text_files(corpus: Path, capsys: pytest.CaptureFixture[str]) -> None:
    results = run_check(corpus, [str(corpus / p) for p in TEXT_FILES], capsys)
    for path, fault in TEXT_FILES.items():
        assert fault in results[path], path


def test_a_broken_domain_fails_with_the_fault_s_location(corpus: Path,
                                                           capsys: pytest.CaptureFixture[str]
                                                           ) -> None:
    path = f"{PDDL}marine/old_testing/domain8.ppddl"
    status = cli.main(["check", str(corpus / path)])
    out = capsys.readouterr().err
    assert status == 1
    assert out.splitlines()[:3] == [
        f"{corpus / path}:75:20: error: a list of effects needs 'and': write (and (…) (…))",
        "    \t\t\t\t\t\t\t   0.4 (and ((increase reward -1))",
        "    \t\t\t\t\t\t\t            ^",
    ]


def test_the_gobot_reference_model_passes(corpus: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    folder = corpus / PDDL / "NRI_infant"
    status = cli.main(["check", str(folder / "domain6.ppddl"), str(folder / "problem.ppddl")])
    out = capsys.readouterr().out
    assert status == 0
    assert "2 passed, 0 failed" in out
    assert "domain nri: 3 types, 6 constants, 2 predicates, 6 actions" in out
