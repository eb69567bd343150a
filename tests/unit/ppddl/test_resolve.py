"""One rule for a problem's domain and a domain's problem (ppddl/resolve.py), on files held
in memory: `check` and the commands that take a model find the same domain, and a model
command refuses what it would otherwise choose silently, naming the files."""

from __future__ import annotations

import posixpath

import pytest

from ppddl.errors import PPDDLError
from ppddl.resolve import Library

LAMP = "(define (domain lamp) (:predicates (on)) (:action switch :effect (on)))\n"
NIGHT = "(define (problem night) (:domain lamp) (:init))\n"
DAY = "(define (problem day) (:domain lamp) (:init (on)))\n"


class Memory:
    """Files by path, in folders by `posixpath.dirname`."""

    def __init__(self, files: dict[str, str]) -> None:
        self.files = files

    def read(self, path: str) -> bytes:
        if path not in self.files:
            raise FileNotFoundError(2, "No such file or directory")
        return self.files[path].encode()

    def identity(self, path: str) -> str:
        return posixpath.normpath(path)

    def siblings(self, path: str) -> list[str]:
        folder = posixpath.dirname(path)
        return sorted(p for p in self.files if posixpath.dirname(p) == folder)


def model(files: dict[str, str], *paths: str) -> tuple[str, str | None, tuple[str, ...]]:
    """The domain's name, the problem's (or None) and the notes of `model(*paths)`."""
    resolved = Library(Memory(files)).model(*paths)
    return (resolved.domain.name, resolved.problem.name if resolved.problem else None,
            resolved.notes)


def refused(files: dict[str, str], *paths: str) -> str:
    with pytest.raises(PPDDLError) as error:
        Library(Memory(files)).model(*paths)
    return error.value.message


def checked(files: dict[str, str], *paths: str) -> list[str]:
    """Every finding of `check PATHS`, as `path: severity: message`."""
    library = Library(Memory(files))
    found = [library.add(p) for p in paths]
    for f in found:
        library.check(f)
    return [f"{f.path}: {d.severity}: {d.message}" for f in found
            for d in ([f.error] if f.error else f.diagnostics)]


def test_a_domain_takes_the_one_problem_beside_it_and_says_so() -> None:
    files = {"a/lamp.pddl": LAMP, "a/night.pddl": NIGHT}
    assert model(files, "a/lamp.pddl") == ("lamp", "night", ((
        "a/lamp.pddl: the problem is 'night' from a/night.pddl, the one problem beside this "
        "domain that names it"),))


def test_a_domain_with_two_problems_beside_it_is_ambiguous() -> None:
    files = {"a/lamp.pddl": LAMP, "a/day.pddl": DAY, "a/night.pddl": NIGHT}
    assert refused(files, "a/lamp.pddl") == (
        "domain 'lamp' has no problem in its file, and 2 problems beside it name it "
        "(a/day.pddl, a/night.pddl); give DOMAIN PROBLEM to choose")
    assert model(files, "a/lamp.pddl", "a/day.pddl")[:2] == ("lamp", "day")


def test_a_broken_problem_beside_the_domain_is_reported_not_skipped() -> None:
    files = {"a/lamp.pddl": LAMP, "a/night.pddl": "(define (problem night) (:domain lamp)"}
    assert "never closed" in refused(files, "a/lamp.pddl")


def test_problems_of_other_domains_or_with_their_own_copy_are_not_the_domain_s() -> None:
    files = {"a/lamp.pddl": LAMP,
             "a/other.pddl": "(define (problem p) (:domain fan) (:init))",
             "a/copy.pddl": LAMP + NIGHT}
    assert model(files, "a/lamp.pddl")[:2] == ("lamp", None)


def test_an_unknown_domain_fails_as_in_check() -> None:
    files = {"a/lamp.pddl": LAMP, "a/night.pddl": NIGHT.replace(":domain lamp", ":domain lam")}
    message = ("domain 'lam' not found in this file, the files given or the problem's folder; "
               "this folder defines 'lamp'")
    assert refused(files, "a/lamp.pddl", "a/night.pddl") == message
    assert refused(files, "a/night.pddl") == message
    assert checked(files, "a/lamp.pddl", "a/night.pddl")[0] == f"a/night.pddl: error: {message}"


def test_a_domain_given_must_be_the_problem_s() -> None:
    files = {"a/fan.pddl": LAMP.replace("lamp", "fan"), "a/lamp.pddl": LAMP,
             "a/night.pddl": NIGHT}
    assert refused(files, "a/fan.pddl", "a/night.pddl") == (
        "this problem names domain 'lamp', which DOMAIN a/fan.pddl does not define (it "
        "defines 'fan'); a/lamp.pddl beside the problem does: give that file as DOMAIN, or "
        "the problem alone")
    files["b/both.pddl"] = LAMP + NIGHT
    assert refused(files, "a/lamp.pddl", "b/both.pddl").startswith(
        "this file defines the problem's domain 'lamp' itself, and DOMAIN a/lamp.pddl is "
        "another file")


def test_two_definitions_beside_a_problem_are_refused_and_check_warns() -> None:
    files = {"a/lamp.pddl": LAMP, "a/old.pddl": LAMP, "a/night.pddl": NIGHT}
    ambiguous = ("domain 'lamp' is defined in 2 files beside this problem (a/lamp.pddl, "
                 "a/old.pddl)")
    assert refused(files, "a/night.pddl") == f"{ambiguous}; give the one to use as DOMAIN"
    assert model(files, "a/lamp.pddl", "a/night.pddl")[:2] == ("lamp", "night")
    (warning,) = checked(files, "a/night.pddl")
    assert warning.startswith(f"a/night.pddl: warning: {ambiguous}; checked against a/lamp.pddl")


def test_the_folder_searched_is_the_problem_s_own() -> None:
    files = {"a/lamp.pddl": LAMP, "a/night.pddl": NIGHT, "b/night.pddl": NIGHT}
    assert checked(files, "a/night.pddl", "b/night.pddl") == [(
        "b/night.pddl: error: domain 'lamp' not found in this file, the files given or the "
        "problem's folder")]


def test_the_reference_s_reading_pairs_domain_and_problem_as_given() -> None:
    files = {"a/fan.pddl": LAMP.replace("lamp", "fan"), "a/night.pddl": NIGHT}
    resolved = Library(Memory(files)).model("a/fan.pddl", "a/night.pddl", as_given=True)
    assert resolved.domain.name == "fan"
    assert resolved.warnings == ((
        "a/night.pddl: the problem names domain 'lamp'; paired as given with domain 'fan' of "
        "a/fan.pddl, as the reference does (--semantics reference)"),)
    assert "not found" in refused(files, "a/fan.pddl", "a/night.pddl")


def test_a_long_list_of_files_is_cut_short() -> None:
    files = {"a/lamp.pddl": LAMP, **{f"a/p{k}.pddl": NIGHT for k in range(5)}}
    assert refused(files, "a/lamp.pddl") == (
        "domain 'lamp' has no problem in its file, and 5 problems beside it name it "
        "(a/p0.pddl, a/p1.pddl, a/p2.pddl and 2 more); give DOMAIN PROBLEM to choose")
