"""Which domain a problem means: one lookup rule for every command (DESIGN.md §2).

A problem names its domain.  The domain is looked up, in order, in the problem's own file,
among the files the user gave, and in the problem's folder, the first place that has one
of that name winning; a problem that names no domain takes the one domain of its file or of
the files given.  `check` checks a problem against the first candidate it agrees with;
`model` (what `compile`, `solve` and every other command that takes a model use) also
refuses a choice it would have to make silently: two files beside the problem that define
its domain, or a domain given without the problem it needs.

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

    def candidates(self, problem: Problem, own: SourceFile) -> list[tuple[Domain, SourceFile]]:
        """The domains `problem` may mean: in its own file, the files given, its folder."""
        local = [(d, own) for d in own.domains]
        if problem.domain is None:
            if local:
                return local
            every = [(d, f) for f in self.given for d in f.domains]
            return every if len(every) == 1 else []
        named = [c for c in local if c[0].name == problem.domain]
        if named:
            return named
        given = [(d, f) for f in self.given for d in f.domains if d.name == problem.domain]
        if given:
            return given
        self._search(own.path)
        return self.domains.get(problem.domain, [])

    def _search(self, path: str) -> None:
        for sibling in self.sources.siblings(path):
            folder_key = self.sources.identity(sibling)
            if folder_key not in self.searched:
                self.searched.add(folder_key)
                self.add(sibling, given=False)

    def names_beside(self, path: str) -> list[str]:
        """The domains defined in the folder of `path`."""
        keys = {self.sources.identity(s) for s in self.sources.siblings(path)}
        return sorted({d.name for cs in self.domains.values() for d, f in cs
                       if self.sources.identity(f.path) in keys})

    # -- `btsynth check`

    def check(self, f: SourceFile) -> None:
        """Fill `f.diagnostics`: each domain on its own, each problem against its domain."""
        if f.error:
            return
        for d in f.definitions:
            if isinstance(d, Domain):
                f.diagnostics.extend(check_domain(d, self.dialect).diagnostics)
                continue
            report = self._check_problem(d, f)
            if isinstance(report, Diagnostic):
                f.diagnostics.append(report)
            else:
                f.diagnostics.extend(report.diagnostics)

    def _check_problem(self, problem: Problem, f: SourceFile) -> Report | Diagnostic:
        """Check `problem` against the first domain of its name it agrees with."""
        where = problem.domain_span or problem.span
        name = f"'{problem.domain}'" if problem.domain else "for this problem"
        first: Report | None = None
        broken: list[str] = []
        for domain, domain_file in self.candidates(problem, f):
            if any(x.severity == "error" for x in check_domain(domain, self.dialect).diagnostics):
                broken.append(domain_file.path)
                continue
            report = check_problem(problem, domain, self.dialect)
            if not report.errors:
                return report
            first = first or report
        if first is not None:
            return first
        broken += [b.path for b in self.broken.get(problem.domain or "", [])]
        if broken:
            return Diagnostic("error", f"its domain {name} ({broken[0]}) has errors", where)
        return Diagnostic("error", f"domain {name} not found in this file, the files given "
                          f"or the problem's folder{self._hint(f.path)}", where)

    def _hint(self, path: str) -> str:
        others = self.names_beside(path)
        return f"; this folder defines {', '.join(repr(o) for o in others)}" if others else ""

    # -- every command that takes a model

    def model(self, domain_path: str, problem_path: str | None = None) -> Resolved:
        """The domain and problem of DOMAIN [PROBLEM]: the problem may sit in the domain's
        file, and a problem file alone finds its domain by the lookup rule."""
        files = [self.add(domain_path)] + ([self.add(problem_path)] if problem_path else [])
        for f in files:
            if f.error is not None:
                if f.error.span is None:
                    raise BtsynthError(f"{f.path}: {f.error.message}")
                raise PPDDLError(f.error.message, f.error.span, f.path, f.text)
        domains = [d for f in files for d in f.domains]
        problems = [(p, f) for f in files for p in f.problems]
        if len(problems) > 1:
            raise BtsynthError(f"{len(problems)} problems given; name one file with one "
                               "problem")
        problem, own = problems[0] if problems else (None, None)
        notes: list[str] = []
        warnings: list[str] = []
        if problem is not None and own is not None and not domains:
            domain = self._beside(problem, own)
        elif not domains:
            raise BtsynthError(f"{domain_path}: no (define (domain …)) here")
        elif problem is None:
            domain = self._alone(domains, domain_path, notes)
        else:
            domain = self._paired(problem, domains, warnings)
        return Resolved(domain, problem, tuple(notes), tuple(warnings))

    def _beside(self, problem: Problem, own: SourceFile) -> Domain:
        """The one domain of the problem's name in its folder."""
        if problem.domain is None:
            raise PPDDLError("this problem names no domain; give the domain file too",
                             problem.span, own.path, own.text)
        self._search(own.path)
        found = [(d, f) for d, f in self.domains.get(problem.domain, []) if f is not own]
        files = list(dict.fromkeys(f.path for _, f in found))
        if len(files) > 1:
            raise PPDDLError(f"domain '{problem.domain}' is defined in {len(files)} files "
                             f"beside this problem ({', '.join(files)}); give the one to use "
                             "as DOMAIN", problem.domain_span, own.path, own.text)
        if not found:
            broken = [b.path for b in self.broken.get(problem.domain, [])]
            if broken:
                raise PPDDLError(f"its domain '{problem.domain}' ({broken[0]}) has errors",
                                 problem.domain_span, own.path, own.text)
            raise PPDDLError(f"domain '{problem.domain}' not found in this file or the "
                             f"problem's folder{self._hint(own.path)}",
                             problem.domain_span, own.path, own.text)
        return found[0][0]

    def _paired(self, problem: Problem, domains: list[Domain], warnings: list[str]) -> Domain:
        if problem.domain is None:
            if len(domains) > 1:
                raise PPDDLError(f"{len(domains)} domains given and this problem names none",
                                 problem.span, problem.path)
            return domains[0]
        named = [d for d in domains if d.name == problem.domain]
        if named:
            return named[0]
        if len(domains) > 1:
            raise PPDDLError(f"domain '{problem.domain}' not found among the files given",
                             problem.domain_span, problem.path)
        domain = domains[0]  # the user paired them explicitly, as the reference does
        warnings.append(f"{problem.path}: the problem names domain '{problem.domain}'; "
                        f"using domain '{domain.name}' from {domain.path}")
        return domain

    def _alone(self, domains: list[Domain], path: str, notes: list[str]) -> Domain:
        """A domain without a problem: fine when it needs neither objects nor `:init`."""
        if len(domains) > 1:
            raise BtsynthError(f"{path}: {len(domains)} domains and no problem; give the "
                               "problem that says which")
        domain = domains[0]
        reason = needs_problem(domain)
        if reason is not None:
            raise PPDDLError(f"domain '{domain.name}' has no problem here, and it needs one: "
                             f"{reason}; give DOMAIN PROBLEM", domain.span, domain.path)
        notes.append(f"{path}: no problem: the model is domain '{domain.name}' over its "
                     "constants, with no :init and no goal")
        return domain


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
