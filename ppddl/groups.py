"""Functional groups: the atoms `:constraints` makes mutually exclusive (DESIGN.md §2, §3).

`(at-most-once a1 … an)` lists the members of a group.  The `forall`s around it make one
group per binding of their variables, with one exception, the reference's form: an
`at-most-once` of a single atom takes its members from the `forall` directly around it, so
`(forall (?x - t) (at-most-once (p ?x)))` is one group, `(p x)` for every `x` of type `t`
("?x has at most one value").  A `forall` further out makes one group per binding again;
`and` between them changes nothing:

    (forall (?s - skill) (at-most-once (streak ?s c0) (streak ?s c1)))  one group per skill
    (forall (?s - skill) (forall (?c - level) (at-most-once (streak ?s ?c))))   the same
    (forall (?s - skill ?c - level) (at-most-once (streak ?s ?c)))   one group of them all

The same member set declared twice is one group.  An atom in two different groups is an
error (`findings`): btsynth enumerates a group's values as one variable, so groups must
not overlap.  So is an `:init` that makes two members of a group true, or can (a
probabilistic `:init`).  Atoms with a variable nothing binds (an error the checks report)
are left out, so a model with errors still has groups.  No I/O.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator, Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass
from fractions import Fraction

from ppddl.ast import (
    AtMostOnce,
    Atom,
    Conjunction,
    Constraint,
    ConstraintAnd,
    ConstraintForall,
    Delete,
    Domain,
    Effect,
    InitElement,
    Probabilistic,
    Problem,
    Span,
    Typed,
    Variable,
)

GroundAtom = tuple[str, ...]  # (predicate, argument, …)
OfType = Callable[[tuple[str, ...]], list[str]]
SHOWN = 6
"""Members a message lists before it says how many more there are."""


@dataclass(frozen=True, slots=True)
class FunctionalGroup:
    """One group: its members in the order written (each once), the `at-most-once` that
    declares it, the values of the variables that make it one of several, and whether the
    problem (not the domain) declares it."""

    members: tuple[GroundAtom, ...]
    declared: AtMostOnce
    binding: tuple[tuple[str, str], ...]  # (variable, object), outermost first
    in_problem: bool = False

    def text(self) -> str:
        """`(streak talk c0) (streak talk c1) …`, the first `SHOWN` members."""
        shown = " ".join(atom_text(a) for a in self.members[:SHOWN])
        more = len(self.members) - SHOWN
        return shown + (f" … ({len(self.members)} in all)" if more > 0 else "")

    def which(self) -> str:
        """`for ?s = talk`, or "" for a group that no variable picks."""
        if not self.binding:
            return ""
        return "for " + ", ".join(f"?{v} = {o}" for v, o in self.binding)


@dataclass(frozen=True, slots=True)
class Finding:
    """An error in the groups: its message, and where (in the problem when `in_problem`)."""

    message: str
    span: Span | None
    in_problem: bool


def atom_text(atom: GroundAtom) -> str:
    return "(" + " ".join(atom) + ")"


def object_types(domain: Domain, problem: Problem | None) -> dict[str, AbstractSet[str]]:
    """Every object (the domain's constants, then the problem's objects) and its types,
    their supertypes included, in declaration order."""
    parents: dict[str, set[str]] = {}
    for declared in domain.types:
        parents.setdefault(declared.name, set()).update(declared.types)
    # One set for all the objects declared with the same types (a problem may have many
    # thousands of objects and a few types); a name declared twice gets a set of its own.
    shared: dict[tuple[str, ...], frozenset[str]] = {}
    result: dict[str, AbstractSet[str]] = {}
    for item in domain.constants + (problem.objects if problem else ()):
        types = shared.get(item.types)
        if types is None:
            types = frozenset().union(*(_ancestors(t, parents)
                                        for t in item.types or ("object",)))
            shared[item.types] = types
        result[item.name] = result[item.name] | types if item.name in result else types
    return result


def of_type(objects: Mapping[str, AbstractSet[str]], types: tuple[str, ...]) -> list[str]:
    """The objects of `object_types` that have one of `types` (none: `object`), in order."""
    wanted = set(types or ("object",))
    return [o for o, ts in objects.items() if ts & wanted]


def _ancestors(t: str, parents: dict[str, set[str]]) -> set[str]:
    result, todo = {"object"}, [t]
    while todo:
        x = todo.pop()
        if x not in result:
            result.add(x)
            todo.extend(parents.get(x, ()))
    return result | {t}


def functional_groups(domain: Domain, problem: Problem | None
                      ) -> tuple[FunctionalGroup, ...]:
    """The groups of the domain's and the problem's `:constraints`, in the order written,
    the same member set once; an atom whose variable nothing binds (an error the checks
    report) is left out."""
    if not domain.constraints and not (problem and problem.constraints):
        return ()
    objects = object_types(domain, problem)

    def typed(types: tuple[str, ...]) -> list[str]:
        return of_type(objects, types)

    found: list[FunctionalGroup] = []
    seen: set[frozenset[GroundAtom]] = set()
    declared = [(c, False) for c in domain.constraints]
    declared += [(c, True) for c in (problem.constraints if problem else ())]
    for constraint, in_problem in declared:
        for outer, inner, group in _shapes(constraint, ()):
            for binding in _bindings(outer, {}, typed):
                members: list[GroundAtom] = []
                for b in _bindings(inner, binding, typed):
                    members.extend(a for f in group.args if isinstance(f, Atom)
                                   if (a := _ground(f, b)) is not None)
                unique = tuple(dict.fromkeys(members))
                key = frozenset(unique)
                if key in seen and unique:
                    continue
                seen.add(key)
                found.append(FunctionalGroup(unique, group, tuple(binding.items()),
                                             in_problem))
    return tuple(found)


def _shapes(c: Constraint, around: tuple[tuple[Typed, ...], ...]
            ) -> Iterator[tuple[tuple[Typed, ...], tuple[Typed, ...], AtMostOnce]]:
    """Each `at-most-once` of `c`, with the variables that pick a group (`outer`) and
    those whose bindings are the group's members (`inner`: the reference's form only)."""
    match c:
        case AtMostOnce(args):
            if len(args) == 1 and around:
                yield tuple(p for ps in around[:-1] for p in ps), around[-1], c
            else:
                yield tuple(p for ps in around for p in ps), (), c
        case ConstraintForall(parameters, body):
            yield from _shapes(body, around + (parameters,))
        case ConstraintAnd(args):
            for x in args:
                yield from _shapes(x, around)


def _bindings(parameters: Sequence[Typed], outer: dict[str, str], of_type: OfType
              ) -> Iterator[dict[str, str]]:
    for values in itertools.product(*(of_type(p.types) for p in parameters)):
        yield outer | {p.name: v for p, v in zip(parameters, values, strict=True)}


def _ground(atom: Atom, binding: dict[str, str]) -> GroundAtom | None:
    values = []
    for t in atom.terms:
        if isinstance(t, Variable):
            if t.name not in binding:
                return None
            values.append(binding[t.name])
        else:
            values.append(t.name)
    return (atom.predicate, *values)


# ---------------------------------------------------------------- what is wrong with them


def findings(domain: Domain, problem: Problem | None) -> list[Finding]:
    """Groups that overlap, and an `:init` that makes (or can make) two members of one
    group true: each once, located where it is written."""
    groups = functional_groups(domain, problem)
    result = _overlaps(groups, domain, problem)
    if problem is not None and groups:
        result.extend(_init_conflicts(groups, domain, problem))
    return result


def _overlaps(groups: Sequence[FunctionalGroup], domain: Domain, problem: Problem | None
              ) -> list[Finding]:
    owner: dict[GroundAtom, FunctionalGroup] = {}
    result: list[Finding] = []
    for g in groups:
        shared = [a for a in g.members if a in owner]
        if shared:
            first = owner[shared[0]]
            here = "" if first.declared is g.declared else \
                f" from {_where(first, domain, problem)}"
            result.append(Finding(
                f"{atom_text(shared[0])} is in two functional groups, {_named(first)}{here} "
                f"and {_named(g)}: btsynth reads each atom as a member of one group at most",
                g.declared.span, g.in_problem))
        for a in g.members:
            owner.setdefault(a, g)
    return result


def _named(g: FunctionalGroup) -> str:
    """`(at-most-once (p a) (p b))`, and ` for ?s = x` when a variable picks it."""
    return f"(at-most-once {g.text()}){' ' + g.which() if g.binding else ''}"


def _where(g: FunctionalGroup, domain: Domain, problem: Problem | None) -> str:
    """`line 7`, or `domain.ppddl:7:5` when the group is declared in another file."""
    path = problem.path if g.in_problem and problem else domain.path
    span = g.declared.span
    if span is None:
        return path or "?"
    if problem is None or path == problem.path:
        return f"line {span.line}"
    return f"{path}:{span.line}:{span.column}"


@dataclass(frozen=True, slots=True)
class _Source:
    """Where `:init` makes an atom true: always, or in one outcome of a probabilistic."""

    atom: Atom
    element: int | None  # the index of the top-level (probabilistic …); None: always
    outcome: int


def _init_conflicts(groups: Sequence[FunctionalGroup], domain: Domain, problem: Problem
                    ) -> list[Finding]:
    sources: dict[GroundAtom, list[_Source]] = {}
    for i, element in enumerate(problem.init):
        outcomes = _outcomes(element)
        for k, outcome in enumerate(outcomes):
            for atom in outcome:
                _add(sources, _Source(atom, i if len(outcomes) > 1 else None, k))
    result: list[Finding] = []
    for g in groups:
        pair = _together([(m, s) for m in g.members for s in sources.get(m, ())])
        if pair is None:
            continue
        (a, first), (b, second) = sorted(pair, key=lambda x: _start(x[1].atom.span))
        certain = first.element is None and second.element is None
        result.append(Finding(
            f":init {'makes' if certain else 'can make'} two atoms of one functional group "
            f"true, {atom_text(a)} and {atom_text(b)}; the group is {_named(g)}, from "
            f"{_where(g, domain, problem)}",
            second.atom.span, True))
    return result


def _add(sources: dict[GroundAtom, list[_Source]], source: _Source) -> None:
    ground = _ground(source.atom, {})
    if ground is not None:
        sources.setdefault(ground, []).append(source)


def _together(found: list[tuple[GroundAtom, _Source]]
              ) -> tuple[tuple[GroundAtom, _Source], tuple[GroundAtom, _Source]] | None:
    """Two members that can be true at once: any two but two outcomes of one probabilistic."""
    for x, (a, s) in enumerate(found):
        for b, t in found[x + 1:]:
            exclusive = s.element is not None and s.element == t.element \
                and s.outcome != t.outcome
            if a != b and not exclusive:
                return (a, s), (b, t)
    return None


def _outcomes(e: InitElement | Effect) -> list[list[Atom]]:
    """The atoms of each outcome of an `:init` element (one outcome unless it is
    probabilistic; nested ones multiplied out, "nothing" included when it has mass)."""
    match e:
        case Atom():
            return [[e]]
        case Delete():
            return [[]]
        case Conjunction(effects):
            result: list[list[Atom]] = [[]]
            for x in effects:
                result = [r + o for r in result for o in _outcomes(x)]
            return result
        case Probabilistic(branches):
            result = [o for b in branches for o in _outcomes(b.effect)]
            if sum((b.probability for b in branches), Fraction(0)) < 1:
                result.append([])
            return result
    return [[]]


def _start(span: Span | None) -> int:
    return span.start if span else 0
