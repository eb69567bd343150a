"""Large inputs: spans give the lines and columns Lark counts, the AST shares its names and
an atom's terms (and knows where they are), it takes a bounded number of bytes a character,
parsing reports progress, and the command line refuses a file over its size limit with a
message that says how to read it (issue 24; bench/check.py measures the time and memory)."""

from __future__ import annotations

import importlib.util
import tracemalloc
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cli
from ppddl import parse
from ppddl.ast import Atom, Problem, Span
from ppddl.parser import PROGRESS_EVERY, reporting

ROOT = Path(__file__).resolve().parents[3]


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 2**40 - 1), st.lists(st.integers(0, 2**40 - 1), min_size=5,
                                           max_size=5))
def test_a_span_keeps_its_six_numbers(line: int, parts: list[int]) -> None:
    column, end_line, end_column, start, end = parts
    span = Span(line, column, end_line, end_column, start, end)
    assert (span.line, span.column, span.end_line, span.end_column, span.start, span.end) \
        == (line, column, end_line, end_column, start, end)
    assert span and span == Span(line, column, end_line, end_column, start, end)
    assert span.to(span) == span


def test_spans_of_a_parse_are_where_the_text_is() -> None:
    text = "(define (domain d)\n  (:predicates (p ?x) (q)))\n"
    (domain,) = parse(text)
    predicate = domain.predicates[0]
    assert predicate.span is not None
    assert (predicate.span.line, predicate.span.column) == (2, 16)
    assert text[predicate.span.start:predicate.span.end] == "(p ?x)"


def test_repeated_names_are_one_string() -> None:
    text = ("(define (domain d) (:predicates (p ?x ?y)))\n(define (problem q) (:domain d) "
            "(:objects Alpha beta) (:init (p Alpha beta) (p beta Alpha)))")
    problem = parse(text)[1]
    assert isinstance(problem, Problem)
    first, second = (a for a in problem.init if isinstance(a, Atom))
    assert first.terms[1].name is second.terms[0].name  # beta
    assert first.terms[0].name == "alpha" and first.terms[0].spelling == "Alpha"


def test_parsing_reports_its_progress() -> None:
    atoms = " ".join(f"(p o{i % 7})" for i in range(2 * PROGRESS_EVERY + 5))
    text = (f"(define (domain d) (:predicates (p ?x)))(define (problem q) (:domain d) "
            f"(:objects {' '.join(f'o{i}' for i in range(7))}) (:init {atoms}))")
    heard: list[tuple[int, int]] = []
    with reporting(lambda done, total: heard.append((done, total))):
        parse(text)
    assert len(heard) == 2 and all(total == len(text) for _, total in heard)
    assert heard[0][0] < heard[1][0] <= len(text)
    parse(text)  # outside the block, no report
    assert len(heard) == 2


def generated(tmp_path: Path, megabytes: float) -> Path:
    spec = importlib.util.spec_from_file_location("generate_ppddl",
                                                  ROOT / "bench" / "generate_ppddl.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    path = tmp_path / "big.ppddl"
    path.write_text(module.generate(int(megabytes * 1_000_000), 1), encoding="utf-8")
    return path


def test_a_file_over_the_limit_is_refused_with_the_way_to_read_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = generated(tmp_path, 0.05)
    assert cli.main(["check", str(path), "--max-file-size", "0.01"]) == 1
    err = capsys.readouterr().err
    assert f"{path}: error: cannot read: the file is 0.1 MB, over the limit of 0.01 MB" in err
    assert "--max-file-size 0 lifts it" in err
    assert cli.main(["check", str(path), "--max-file-size", "0"]) == 0
    assert cli.main(["check", str(path)]) == 0  # the default limit is far above
    assert "1 passed" in capsys.readouterr().out


def test_an_atom_knows_where_its_shared_terms_are() -> None:
    far = " " * 5000
    text = ("(define (domain d) (:predicates (p ?x ?y) (q ?x))\n"
            "  (:action a :parameters (?x ?X ?y) :precondition (and (p ?x ?y) ( p\t?X  ?y)\n"
            "    (q?x)) :effect (and (p ?x\n ?y) (not (q ?X)))))\n"
            f"(define (problem r) (:domain d) (:objects a B) (:init (p a B) (p B{far}a)))\n")
    domain, problem = parse(text)
    atoms = [a for a in _atoms((domain, problem))]
    assert len(atoms) == 7
    for atom in atoms:
        for k, term in enumerate(atom.terms):
            span = atom.term_span(k)
            assert span is not None and text[span.start:span.end] == term.spelling
            line_start = text.rfind("\n", 0, span.start) + 1
            assert (span.line, span.column) == (text.count("\n", 0, span.start) + 1,
                                                span.start - line_start + 1)
            assert (span.end_line, span.end_column) == (span.line,
                                                        span.column + len(term.spelling))
    first, second = atoms[0], atoms[1]  # (p ?x ?y), ( p ?X ?y): the same names, not spellings
    assert first == second and first.terms[0].spelling == "?x"
    assert second.terms[0].spelling == "?X" and first.terms[1] is second.terms[1]
    assert first.places == 1  # one space between names: no offsets to keep
    on_two_lines, far_apart = atoms[3], atoms[6]
    assert not on_two_lines.places and on_two_lines.terms[1].span is not None
    assert not far_apart.places


def _atoms(x: object) -> Iterator[Atom]:
    if isinstance(x, Atom):
        yield x
    elif isinstance(x, tuple):
        for y in x:
            yield from _atoms(y)
    elif hasattr(x, "__dataclass_fields__"):
        for name in x.__dataclass_fields__:
            yield from _atoms(getattr(x, name))


def test_the_ast_of_a_large_file_is_small(tmp_path: Path) -> None:
    """Bytes the parsed AST holds per character of a generated file (bench/check.py
    measures the whole command): a node and a span an atom, its terms shared."""
    text = generated(tmp_path, 0.2).read_text(encoding="utf-8")
    # Parsed once before counting: the parser is built, and the table of interned strings
    # has grown (earlier tests may have filled it up to a resize).
    parse(text)
    tracemalloc.start()
    try:
        definitions = parse(text)
        held, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(definitions) == 2
    assert held / len(text) < 12.5
