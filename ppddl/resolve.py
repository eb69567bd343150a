"""Which domain a problem means, and which problem a domain: one rule for every command
(DESIGN.md §2).

A problem's domain.  A problem that names its domain, `(:domain N)`, gets the domain N of
the first of these places that defines one: the problem's own file, the files given, the
PPDDL files in the problem's folder.  N defined in two files of that place is ambiguous,
and no place defining N is an error that says which domains the folder does define: a
domain is never taken under another name.  A problem that names no domain takes the one
domain of its own file, else the one domain of the files given.

A domain's problem.  Given a domain without a problem, a command that takes a model
(`compile`, `solve`, `simulate model`, `diff --domain`, `fit`, `sensitivity`, …)
uses the problem in the domain's file; else the problem in a file beside it (its folder)
that names the domain (in a file without its own copy of the domain), if there is exactly
one, and says so in a note; two or more are ambiguous, and the files are named.  Only a
domain with no problem anywhere there is the model on its own, and only when it needs no
objects or `:init` (`needs_problem`).  (`--semantics reference` pairs a DOMAIN and a
PROBLEM given together as the reference does, whatever domain the problem names.)

`model` (every command that takes a model) refuses every choice it would otherwise make
silently: two definitions in the first place that has one, or a DOMAIN and a PROBLEM given
together when the problem's domain is not the one in DOMAIN's file.  `check`, which checks
files rather than building a model, checks a problem against the first domain of that
place it agrees with, and warns when the place has more than one.

This module does no I/O: the command line hands it a `Sources`, which reads files and lists
folders.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Protocol

from ppddl.ast import (
    AtMostOnce,
    Atom,
    Conjunction,
    Constraint,
    ConstraintAnd,
    ConstraintForall,
    Definition,
    Delete,
    Domain,
    Effect,
    FluentValue,
    ForallEffect,
    Probabilistic,
    Problem,
    When,
)
from ppddl.check import Report, check_domain, check_problem
from ppddl.dialect import STRICT, Dialect
from ppddl.errors import BtsynthError, Diagnostic, PPDDLError
from ppddl.parser import decode, parse

SUFFIXES = (".pddl", ".ppddl")


class Sources(Protocol):
    """Files as the command line sees them; paths are strings in the user's spelling."""

    def read(self, path: str) -> bytes:
        """The file's bytes; raise `OSError` when it cannot be read."""

    def identity(self, path: str) -> str:
        """A canonical form of `path`: two paths to one file have the same identity."""

    def siblings(self, path: str) -> list[str]:
        """The PPDDL files (`SUFFIXES`) in the folder of `path`, sorted, itself included."""


@dataclass
class SourceFile:
    """One file read: its text and definitions, or the error that stopped its parse."""

    path: str
    text: str = ""
    definitions: tuple[Definition, ...] = ()
    error: Diagnostic | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def domains(self) -> list[Domain]:
        return [d for d in self.definitions if isinstance(d, Domain)]

    @property
    def problems(self) -> list[Problem]:
        return [d for d in self.definitions if isinstance(d, Problem)]


@dataclass(frozen=True)
class Resolved:
    """The domain and problem a command works on, and what the user should know."""

    domain: Domain
    problem: Problem | None
    notes: tuple[str, ...] = ()  # printed as `note: …`
    warnings: tuple[str, ...] = ()  # printed as `warning: …`


_DOMAIN_NAME = re.compile(r"\(\s*define\s*\(\s*domain\s+([^\s()]+)", re.IGNORECASE)


class Library:
    """The files of one command, and the domains they and their folders define."""

    def __init__(self, sources: Sources, dialect: Dialect = STRICT) -> None:
        self.sources = sources
        self.dialect = dialect
        self.files: dict[str, SourceFile] = {}  # by identity
        self.given: list[SourceFile] = []
        self.domains: dict[str, list[tuple[Domain, SourceFile]]] = {}
        self.broken: dict[str, list[SourceFile]] = {}  # domain name → files that fail to parse
        self.searched: set[str] = set()

    # -- reading

    def add(self, path: str, given: bool = True) -> SourceFile:
        """Read and parse `path` (once); a failure is kept as the file's `error`."""
        key = self.sources.identity(path)
        if key in self.files:
            found = self.files[key]
        else:
            found = self._read(path)
            self.files[key] = found
            for d in found.domains:
                self.domains.setdefault(d.name, []).append((d, found))
            if found.error is not None:
                for name in _DOMAIN_NAME.findall(found.text):
                    self.broken.setdefault(name.casefold(), []).append(found)
        if given and found not in self.given:
            self.given.append(found)
        return found

    def _read(self, path: str) -> SourceFile:
        f = SourceFile(path)
        try:
            f.text = decode(self.sources.read(path))
        except OSError as error:
            f.error = Diagnostic("error", f"cannot read: {error.strerror}", None)
            return f
        try:
            f.definitions = parse(f.text, path, self.dialect)
        except PPDDLError as error:
            f.error = Diagnostic("error", error.message, error.span)
        return f

    def locate(self, error: PPDDLError) -> PPDDLError:
        """`error` with the text of its file, for the caret under its line."""
        found = self.files.get(self.sources.identity(error.path)) if error.path else None
        return error.located(error.path, found.text if found else None)

    # -- the lookup rule

    def candidates(self, problem: Problem, own: SourceFile) -> tuple[str, list[Candidate]]:
        """The domains `problem` may mean, from the first place that has one: its own file,
        the files given, its folder; and where that place is (for messages)."""
        local = [(d, own) for d in own.domains]
        if problem.domain is None:
            if local:
                return "in this file", local
            every = [(d, f) for f in self.given for d in f.domains]
            return "among the files given", every
        named = [c for c in local if c[0].name == problem.domain]
        if named:
            return "in this file", named
        given = [(d, f) for f in self.given for d in f.domains if d.name == problem.domain]
        if given:
            return "among the files given", given
        beside = self._search(own.path)
        return "beside this problem", [(d, f) for d, f in self.domains.get(problem.domain, [])
                                       if self.sources.identity(f.path) in beside]

    def _search(self, path: str) -> set[str]:
        """Read the PPDDL files in the folder of `path`; return their identities."""
        found = set()
        for sibling in self.sources.siblings(path):
            key = self.sources.identity(sibling)
            found.add(key)
            if key not in self.searched:
                self.searched.add(key)
                self.add(sibling, given=False)
        return found

    def names_beside(self, path: str) -> list[str]:
        """The domains defined in the folder of `path`."""
        keys = {self.sources.identity(s) for s in self.sources.siblings(path)}
        return sorted({d.name for cs in self.domains.values() for d, f in cs
                       if self.sources.identity(f.path) in keys})

    def missing(self, problem: Problem, own: SourceFile) -> Diagnostic:
        """No place defines the domain `problem` names (or, naming none, one domain)."""
        where = problem.domain_span or problem.span
        if problem.domain is None:
            count = len([d for f in self.given for d in f.domains])
            return Diagnostic("error", f"this problem names no domain, and {count} domains "
                              "are given; name one with (:domain …)" if count else
                              "this problem names no domain; give the domain file too", where)
        broken = [b.path for b in self.broken.get(problem.domain, [])]
        if broken:
            return Diagnostic("error", f"its domain '{problem.domain}' ({broken[0]}) has "
                              "errors", where)
        return Diagnostic("error", f"domain '{problem.domain}' not found in this file, the "
                          f"files given or the problem's folder{self._hint(own.path)}", where)

    def _hint(self, path: str) -> str:
        others = self.names_beside(path)
        return f"; this folder defines {', '.join(repr(o) for o in others)}" if others else ""

    # -- `btsynth check`

    def check(self, f: SourceFile) -> None:
        """Fill `f.diagnostics`: each domain on its own, each problem against its domain."""
        if f.error:
            return
        first: dict[tuple[str, str], Domain | Problem] = {}
        for d in f.definitions:
            kind = "domain" if isinstance(d, Domain) else "problem"
            earlier = first.setdefault((kind, d.name), d)
            if earlier is not d:  # which one a command would take is not the file's to say
                line = f" (first at line {earlier.span.line})" if earlier.span else ""
                f.diagnostics.append(Diagnostic(
                    "error", f"{kind} '{d.name}' is defined twice in this file{line}", d.span))
                continue
            if isinstance(d, Domain):
                f.diagnostics.extend(check_domain(d, self.dialect).diagnostics)
                continue
            report = self._check_problem(d, f)
            if isinstance(report, Diagnostic):
                f.diagnostics.append(report)
            else:
                f.diagnostics.extend(report.diagnostics)

    def _check_problem(self, problem: Problem, f: SourceFile) -> Report | Diagnostic:
        """Check `problem` against the first domain of its place it agrees with."""
        where, found = self.candidates(problem, f)
        if problem.domain is None and len(found) > 1 and where != "in this file":
            found = []  # several domains given and none named: the problem means none
        first: Report | None = None
        broken: list[str] = []
        for domain, domain_file in found:
            if any(x.severity == "error" for x in check_domain(domain, self.dialect).diagnostics):
                broken.append(domain_file.path)
                continue
            report = check_problem(problem, domain, self.dialect)
            if not report.errors:
                files = _files(found)
                if len(files) > 1:
                    report.diagnostics.append(Diagnostic(
                        "warning", f"{_ambiguous(problem, where, files)}; checked against "
                        f"{domain_file.path} (compile, solve and every command that takes a "
                        "model refuse to choose)", problem.domain_span or problem.span))
                return report
            first = first or report
        if first is not None:
            return first
        if broken:
            return Diagnostic("error", f"its domain {_name(problem)} ({broken[0]}) has errors",
                              problem.domain_span or problem.span)
        return self.missing(problem, f)

    # -- every command that takes a model

    def model(self, domain_path: str, problem_path: str | None = None, *,
              as_given: bool = False) -> Resolved:
        """The domain and problem of DOMAIN [PROBLEM] by the rule above: a problem in
        DOMAIN's file or in PROBLEM, else the one problem beside DOMAIN that names it; a
        problem file alone as DOMAIN finds its domain by the lookup rule.

        `as_given` (the reference's reading, `--semantics reference`) pairs DOMAIN's one
        domain with PROBLEM, given as two files, whatever domain the problem names, and
        warns where the name differs: the reference's published cases are paired so."""
        files = [self.add(domain_path)] + ([self.add(problem_path)] if problem_path else [])
        for f in files:
            _raise_parse_error(f)
        problems = [(p, f) for f in files for p in f.problems]
        if len(problems) > 1:
            raise BtsynthError(f"{len(problems)} problems given ("
                               + ", ".join(f"'{p.name}' in {f.path}" for p, f in problems[:3])
                               + (", …" if len(problems) > 3 else "")
                               + "); name one file with one problem")
        if problems:
            problem, own = problems[0]
            first = files[0]
            if as_given and first is not own and len(first.domains) == 1:
                domain = first.domains[0]
                if domain.name == problem.domain:
                    return Resolved(domain, problem)
                paired = (f"{own.path}: the problem names domain {_name(problem)}; paired "
                          f"as given with domain '{domain.name}' of {first.path}, as the "
                          "reference does (--semantics reference)")
                return Resolved(domain, problem, warnings=(paired,))
            return Resolved(self._domain_of(problem, own, first), problem)
        domains = files[0].domains
        if problem_path is not None:
            raise BtsynthError(f"{problem_path}: no (define (problem …)) here")
        if not domains:
            raise BtsynthError(f"{domain_path}: no (define (domain …)) here")
        if len(domains) > 1:
            raise BtsynthError(f"{domain_path}: {len(domains)} domains and no problem; give "
                               "the problem that says which")
        return self._problem_of(domains[0], files[0])

    def _domain_of(self, problem: Problem, own: SourceFile, first: SourceFile) -> Domain:
        """The one domain `problem` means; when DOMAIN is another file than the problem's,
        the domain must be DOMAIN's."""
        where, found = self.candidates(problem, own)
        files = _files(found)
        span = problem.domain_span or problem.span
        if not found:
            missing = self.missing(problem, own)
            raise PPDDLError(missing.message, missing.span, own.path, own.text)
        if len(found) > 1:
            raise PPDDLError(_ambiguous(problem, where, files) + "; give the one to use as "
                             "DOMAIN", span, own.path, own.text)
        domain, domain_file = found[0]
        if first is own or domain_file is first:
            return domain
        if domain_file is own:
            raise PPDDLError(f"this file defines the problem's domain {_name(problem)} itself, "
                             f"and DOMAIN {first.path} is another file; give this file alone",
                             span, own.path, own.text)
        given = ", ".join(repr(d.name) for d in first.domains) or "none"
        raise PPDDLError(f"this problem names domain {_name(problem)}, which DOMAIN "
                         f"{first.path} does not define (it defines {given}); "
                         f"{domain_file.path} beside the problem does: give that file as "
                         "DOMAIN, or the problem alone", span, own.path, own.text)

    def _problem_of(self, domain: Domain, own: SourceFile) -> Resolved:
        """`domain` with the one problem beside it that names it, or alone."""
        found, broken = self._problems_beside(domain, own)
        if len(found) + len(broken) > 1:
            files = list(dict.fromkeys([f.path for _, f in found] + [f.path for f in broken]))
            raise PPDDLError(f"domain '{domain.name}' has no problem in its file, and "
                             f"{len(found) + len(broken)} problems beside it name it "
                             f"({_listed(files)}); give DOMAIN PROBLEM to choose",
                             domain.span, own.path, own.text)
        for f in broken:  # the problem meant, with the error that stops its parse
            _raise_parse_error(f)
        if found:
            problem, beside = found[0]
            note = (f"{own.path}: the problem is '{problem.name}' from {beside.path}, the "
                    "one problem beside this domain that names it")
            return Resolved(domain, problem, notes=(note,))
        reason = needs_problem(domain)
        if reason is not None:
            raise PPDDLError(f"domain '{domain.name}' has no problem here, and it needs one: "
                             f"{reason}; give DOMAIN PROBLEM", domain.span, own.path, own.text)
        alone = (f"{own.path}: no problem: the model is domain '{domain.name}' over its "
                 "constants, with no :init and no goal")
        return Resolved(domain, None, notes=(alone,))

    def _problems_beside(self, domain: Domain, own: SourceFile
                         ) -> tuple[list[tuple[Problem, SourceFile]], list[SourceFile]]:
        """The problems beside `own` that name `domain` (in files that do not define it
        themselves), and the files beside it that name it but fail to parse."""
        named = re.compile(r"\(\s*:domain\s+" + re.escape(domain.name) + r"\s*\)",
                           re.IGNORECASE)
        found: list[tuple[Problem, SourceFile]] = []
        broken: list[SourceFile] = []
        mine = self.sources.identity(own.path)
        for sibling in self.sources.siblings(own.path):
            try:  # only a file that names the domain is parsed
                if self.sources.identity(sibling) == mine or not named.search(
                        decode(self.sources.read(sibling))):
                    continue
            except OSError:
                continue
            f = self.add(sibling, given=False)
            if f.error is not None:
                broken.append(f)
            elif not any(d.name == domain.name for d in f.domains):
                found.extend((p, f) for p in f.problems if p.domain == domain.name)
        return found, broken


Candidate = tuple[Domain, SourceFile]


def _files(found: list[Candidate]) -> list[str]:
    return list(dict.fromkeys(f.path for _, f in found))


def _name(problem: Problem) -> str:
    return f"'{problem.domain}'" if problem.domain else "for this problem"


def _ambiguous(problem: Problem, where: str, files: list[str]) -> str:
    if problem.domain is None:
        return f"this problem names no domain, and several are defined {where} " \
               f"({_listed(files)})"
    if len(files) == 1:
        return f"domain '{problem.domain}' is defined twice {where}"
    return (f"domain '{problem.domain}' is defined in {len(files)} files {where} "
            f"({_listed(files)})")


def _listed(files: list[str], shown: int = 3) -> str:
    """`a, b, c`, or the first `shown` and how many more."""
    more = len(files) - shown
    return ", ".join(files[:shown]) + (f" and {more} more" if more > 1 else
                                       f", {files[-1]}" if more == 1 else "")


def _raise_parse_error(f: SourceFile) -> None:
    if f.error is not None:
        if f.error.span is None:
            raise BtsynthError(f"{f.path}: {f.error.message}")
        raise PPDDLError(f.error.message, f.error.span, f.path, f.text)


def needs_problem(domain: Domain) -> str | None:
    """Why `domain` means nothing without a problem (None when it does not need one).

    It needs one when an action has a parameter of a type no constant has (the objects come
    from a problem), or when a predicate is static — no effect changes it and no functional
    group holds it — since only `:init` can make it true."""
    typed = {t for c in domain.constants for t in (c.types or ("object",))}
    for action in domain.actions:
        for parameter in action.parameters:
            if not set(parameter.types or ("object",)) & (typed | _subtypes(domain, typed)):
                return (f"action '{action.name}' has a parameter ?{parameter.name} of type "
                        f"{' or '.join(parameter.types or ('object',))}, and no constant "
                        "has it")
    changed = {a.predicate for action in domain.actions if action.effect is not None
               for a in _effect_atoms(action.effect)}
    grouped = set(_constrained(domain))
    for p in domain.predicates:
        if p.name not in changed and p.name not in grouped:
            return f"predicate '{p.name}' is static: only :init can make it true"
    return None


def _subtypes(domain: Domain, have: set[str]) -> set[str]:
    """The supertypes of the types in `have` (a constant of a subtype is one of those)."""
    parents = {t.name: set(t.types) for t in domain.types}
    result, todo = set(), list(have)
    while todo:
        for parent in parents.get(todo.pop(), ()):
            if parent not in result:
                result.add(parent)
                todo.append(parent)
    return result | {"object"}


def _effect_atoms(e: Effect | FluentValue) -> Iterator[Atom]:
    match e:
        case Atom():
            yield e
        case Delete(atom):
            yield atom
        case Conjunction(effects):
            for x in effects:
                yield from _effect_atoms(x)
        case When(_, inner) | ForallEffect(_, inner):
            yield from _effect_atoms(inner)
        case Probabilistic(branches):
            for b in branches:
                yield from _effect_atoms(b.effect)


def _constrained(domain: Domain) -> Iterator[str]:
    """The predicates whose atoms `:constraints` puts in a functional group."""
    todo: list[Constraint] = list(domain.constraints)
    while todo:
        match todo.pop():
            case AtMostOnce(args):
                yield from (f.predicate for f in args if isinstance(f, Atom))
            case ConstraintAnd(args):
                todo.extend(args)
            case ConstraintForall(_, body):
                todo.append(body)
