"""`ppddl.lalr` parses as Lark does (issue 24: a parse that does not import Lark).

The oracle is Lark's own parser of the same grammar with the same transformer
(`ppddl.parser._parser()`).  The texts: the bundled domains, the reference's models, the
corpus, hand-made texts at the corners of the contextual lexer (keywords where only a name
fits, keywords in any case, letters whose case folds outside ASCII), and broken variants of
real models made by a seeded generator written here, apart from the code it tests.  Every
text must give the same AST, spans and token types included, or the same error; where
Lark raises an `UnexpectedInput`, `lalr` must refuse (and `parse` then asks Lark).
"""

from __future__ import annotations

import dataclasses
import marshal
import os
import random
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ppddl import lalr, parser
from ppddl.errors import PPDDLError
from ppddl.parser import parse

ROOT = Path(__file__).resolve().parents[3]
DOMAINS = sorted((ROOT / "domains").glob("*.ppddl"))


def outcome(text: str, lark: bool) -> tuple[Any, ...]:
    """("ok", value), ("refused", what the refusal says, its message), or ("error", type,
    message) for a callback's own error; by `lalr`'s tables or by Lark."""
    from lark.exceptions import UnexpectedInput
    try:
        if lark:
            try:
                return ("ok", parser._parser().parse(text))
            except UnexpectedInput as error:
                raise parser._refusal(error) from None
        tables = parser._tables()
        assert tables is not None, "lalr cannot read this Lark's tables"
        return ("ok", tables.parse(text))
    except lalr.Refused as refusal:
        token = refusal.token  # (at the end, only the end: Lark's own state is the same)
        said = ("end",) if refusal.kind == "end" else (
                refusal.kind, refusal.state, sorted(refusal.expected),
                None if token is None else (token.type, str(token), token.start_pos,
                                            token.line, token.column, token.end_line,
                                            token.end_column, token.end_pos))
        parser._TRANSFORMER.empty()
        return ("refused", said, str(parser._translate(refusal, text)))
    except Exception as error:  # noqa: BLE001 - the comparison is the test
        return ("error", type(error).__name__, str(error))
    finally:
        parser._TRANSFORMER.empty()


def both(text: str) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
    return outcome(text, lark=False), outcome(text, lark=True)


def same(a: Any, b: Any, where: str = "") -> None:
    """Equal, field by field: the fields kept out of equality (spans) and the exact types
    (a token where Lark leaves a token) included."""
    assert type(a) is type(b), f"{where}: {type(a).__name__} vs {type(b).__name__}"
    if dataclasses.is_dataclass(a):
        for field in dataclasses.fields(a):
            same(getattr(a, field.name), getattr(b, field.name), f"{where}.{field.name}")
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b), f"{where}: {len(a)} vs {len(b)} items"
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{i}]")
    else:
        assert a == b, f"{where}: {a!r} vs {b!r}"


def agree(text: str) -> str:
    """Assert `lalr` and Lark agree on `text`, its AST or what they refuse and why; say
    how ("ok", "refused", "error")."""
    ours, lark = both(text)
    assert ours[0] == lark[0], f"lalr: {ours[:2]!r}, Lark: {lark[:2]!r}"
    if ours[0] == "ok":
        same(ours[1], lark[1])
    else:
        assert ours == lark
    return ours[0]  # type: ignore[no-any-return]


def read(path: Path) -> str:
    return parser.decode(path.read_bytes()).removeprefix("\ufeff")


@pytest.mark.parametrize("path", [
    pytest.param(p, marks=pytest.mark.slow) if p.stat().st_size > 1_000_000 else p
    for p in DOMAINS], ids=lambda p: p.name)  # the 3.7 MB variant takes 8 s
def test_the_bundled_domains_parse_to_lark_s_ast_spans_included(path: Path) -> None:
    assert agree(read(path)) == "ok"


def ppddl_files(corpus: Path) -> list[Path]:
    return sorted(p for p in corpus.rglob("*") if p.suffix in (".pddl", ".ppddl"))


def test_a_sample_of_the_corpus_parses_as_lark_parses_it(corpus: Path) -> None:
    kinds = [agree(read(p)) for p in ppddl_files(corpus)[::8]]
    assert kinds.count("ok") > 90  # the sample is mostly good files ...
    assert set(kinds) <= {"ok", "refused", "error"}


@pytest.mark.slow
def test_the_whole_corpus_parses_as_lark_parses_it(corpus: Path) -> None:
    kinds = [agree(read(p)) for p in ppddl_files(corpus)]
    assert kinds.count("ok") > 780 and "refused" in kinds  # ... and some broken ones


CORNERS = [
    # names that are keywords elsewhere, where only a name fits
    ("(define (domain and) (:types or not - either) (:constants when - or)"
     " (:predicates (forall ?x - not) (exists)) (:action increase :parameters (?x - or)"
     " :effect (forall ?x)))"),
    ("(define (problem problem) (:domain domain) (:objects define domain - problem)"
     " (:init (and) (probabilistic)) (:goal (imply)))"),
    # keywords in any case
    ("(DEFINE (DOMAIN D) (:REQUIREMENTS :Probabilistic-Effects) (:Predicates (P))"
     " (:ACTION A :Effect (PROBABILISTIC 1/2 (P) .5 (AND (NOT (P)) (INCREASE (REWARD) 1)))))"),
    # a keyword that is only the start of a word
    "(define (domain d) (:actionx a))",
    "(definedomain d)",
    "(define (domain d) (:action a :effect (andx (p))))",
    "(define (domain d) (:action a :effect (probabilistic 0.5(p)0.5(q))))",
    # letters whose case folds to ASCII: Lark's expressions take them in keywords
    "(define (domain d) (:action a :effect (ſcale-up (reward) 2)))",
    "(define (domain d) (:action a :effect (probabiliſtic 1 (p))))",
    "(define (domain d) (:action a :effect (and (K))))",
    "(define (domain d) (:action a :precondition (\u0130mply (p) (q))))",
    "(define (domain d) (:actıon a))",
    # numbers, signs and operators
    ("(define (problem p) (:domain d) (:init (= (f) -3) (= (g) +.5e3) (= (h) 1/3))"
     " (:metric maximize (- (* 2 (f)) (/ (g) -1))) (:goal-reward 1e-3))"),
    "(define (problem p) (:domain d) (:goal (and (<= (f) 2) (> 1 (g)) (= ?x y))))",
    # comments, byte-order marks and other white space, also not ASCII
    "; café\n(define (domain d) ; ünïcode\n\t(:predicates (p)) \ufeff\r\n)",
    "(define (domain d)\n\n  (:predicates\n    (p ?x)   ; a comment\n    (q)))\n",
    # broken: characters and tokens no state takes, and an early end
    "(define (domain d) @)",
    "(define (domain d) (:predicates (p ?)))",
    "(define (domain d) (:action a :effect (probabilistic p (q))))",
    "(define (domain d) (:action a",
    "",
]


@pytest.mark.parametrize("text", CORNERS)
def test_the_corners_of_the_contextual_lexer(text: str) -> None:
    agree(text)


def test_the_corners_include_refusals_and_errors() -> None:
    kinds = {agree(t) for t in CORNERS}
    assert kinds == {"ok", "refused"}


PIECES = ["(", ")", " ", "\n", "and", "AND", "not", ":action", ":Effect", "-", "?x", "0.5",
          "1/3", "-2", "+", "ſ", "K", "İ", "ı", "é", "define", "domain", ":domain",
          "probabilistic", "oneof", "=", "<=", ";c\n", "\ufeff", ":goal-reward", "increase",
          "either", "x-y", "9", ".", "e5", "at-most-once", "or", ":parameters", "forall",
          " - t", "1/0", "9e99999"]


def broken(text: str, rng: random.Random) -> str:
    """`text` with one to three edits: a character dropped, a stretch upper-cased, or a
    piece inserted."""
    for _ in range(rng.randint(1, 3)):
        i = rng.randrange(len(text) + 1)
        edit = rng.random()
        if edit < 0.3:
            text = text[:i] + text[i + 1:]
        elif edit < 0.5:
            n = rng.randint(1, 8)
            text = text[:i] + text[i:i + n].upper() + text[i + n:]
        else:
            text = text[:i] + rng.choice(PIECES) + text[i:]
    return text


def test_broken_models_are_refused_exactly_where_lark_fails() -> None:
    rng = random.Random(2412)
    models = [read(p)[:3000] for p in DOMAINS] + CORNERS[:3]
    kinds = [agree(broken(rng.choice(models), rng)) for _ in range(1500)]
    assert kinds.count("ok") > 200 and kinds.count("refused") > 200
    assert "error" in kinds  # a callback's own error (a '-' with no names, …) also agrees


def test_a_refusal_says_what_lark_s_exception_says() -> None:
    tables = parser._tables()
    assert tables is not None
    text = "(define (domain d) (:action :parameters ()))"
    with pytest.raises(lalr.Refused) as caught:
        tables.parse(text)
    parser._TRANSFORMER.empty()
    refusal = caught.value
    assert refusal.kind == "token" and refusal.token is not None
    assert refusal.token.type == "PARAMETERS" and refusal.token.start_pos == 28
    assert isinstance(refusal.previous, str) and refusal.previous.type == "_ACTION"
    assert refusal.expected == frozenset({"NAME"})
    with pytest.raises(PPDDLError, match="1:29: error: an action needs a name"):
        parse(text, "x.ppddl")


def test_an_error_does_not_import_lark(tmp_path: Path) -> None:
    code = ("import sys\n"
            "from ppddl.parser import parse\n"
            "try:\n"
            "    parse('(define (domain d) (:action a :effect ((p))))')\n"
            "except Exception as error:\n"
            "    print(str(error).splitlines()[0], 'lark' in sys.modules)\n")
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    for _ in range(2):  # the first run builds the cache, from Lark
        done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env,
                              capture_output=True, text=True, check=True)
    assert done.stdout.strip() == ("<string>:1:39: error: a list of effects needs 'and': "
                                   "write (and (…) (…)) False")


# ---------------------------------------------------------------- the cache


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    parser._tables.cache_clear()
    key = (lalr.FORMAT, parser._grammar(), parser._lark_stamp(), sys.version)
    yield tmp_path / "btsynth" / parser._tables_name(key)
    parser._tables.cache_clear()


def test_the_tables_are_cached_for_their_grammar_lark_and_python(cache: Path) -> None:
    assert parser._tables() is not None
    key, data = marshal.loads(cache.read_bytes())
    assert key[0] == lalr.FORMAT and key[1] == parser._grammar() and key[3] == sys.version
    assert lalr.read(str(cache), key) == data
    assert lalr.read(str(cache), (key[0], key[1] + " ", *key[2:])) is None  # another grammar


@pytest.mark.parametrize("stored", [b"", b"not marshal", marshal.dumps(("other key", {}))])
def test_a_stale_or_broken_cache_is_rebuilt(cache: Path, stored: bytes) -> None:
    cache.parent.mkdir(parents=True)
    cache.write_bytes(stored)
    assert parser._tables() is not None
    key, _ = marshal.loads(cache.read_bytes())
    assert key[1] == parser._grammar()
    assert agree(read(DOMAINS[0])) == "ok"


def test_without_a_cache_folder_the_tables_come_from_lark(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    parser._tables.cache_clear()
    try:
        assert parser._tables() is not None
    finally:
        parser._tables.cache_clear()


def test_build_refuses_a_lark_it_does_not_reproduce() -> None:
    from lark import Lark
    grammar = parser._grammar()
    with pytest.raises(ValueError, match="placeholders"):
        lalr.build(Lark(grammar, parser="lalr", lexer="contextual", maybe_placeholders=True))
    with pytest.raises(ValueError, match="not one lalr reads"):
        lalr.build(Lark(grammar, parser="earley", maybe_placeholders=False))


def test_a_compile_with_the_tables_cached_does_not_import_lark(tmp_path: Path) -> None:
    code = ("import sys, cli\n"
            "status = cli.main(sys.argv[1:])\n"
            "print('LARK', 'lark' in sys.modules, file=sys.stderr)\n"
            "sys.exit(status)\n")
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    command = [sys.executable, "-c", code, "compile", str(ROOT / "domains" / "gobot.ppddl"),
               "-o", str(tmp_path / "tree.xml")]
    first = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True,
                           check=True)
    again = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True,
                           check=True)
    assert "LARK True" in first.stderr  # the cache is made from Lark's analysis ...
    assert "LARK False" in again.stderr  # ... and then Lark is not needed


def test_two_installs_keep_a_file_each(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert parser._tables() is not None
    monkeypatch.setattr(parser, "_lark_stamp", lambda: ("/another/lark/__init__.py", 1, 2))
    parser._tables.cache_clear()
    assert parser._tables() is not None
    files = sorted(cache.parent.glob("ppddl-grammar-*.tables"))
    assert cache in files and len(files) == 2


def test_a_long_list_grows_in_place() -> None:
    """`thing*` is a left-recursive `_rule`; each reduction must add its item to the list
    so far, not copy it (a 50 MB file's `:init` took quadratic time when it was copied)."""
    grow = lalr._callback(object(), "__init_star_0", 2, "__init_star_0", False,
                          [(0, True), (1, False)])
    items: list[Any] = ["a"]
    assert grow([items, "b"]) is items and items == ["a", "b"]
    # a rule that starts with a token starts a list of its own
    fresh = lalr._callback(object(), "__x", 2, "__x", False, [(0, False), (1, True)])
    assert fresh(["a", items]) == ["a", "a", "b"] and items == ["a", "b"]
