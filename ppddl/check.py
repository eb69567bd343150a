"""Semantic checks of a parsed domain and problem, in their own pass over the AST.

`check_domain` and `check_problem` return every finding as a located `Diagnostic`, errors
and warnings, sorted by position.  `load` is what later stages use: it raises the first
error as a `PPDDLError` and returns the warnings.

Undeclared or duplicate names, wrong arities, unbound variables, probabilities that are
negative or sum above 1, constructs btsynth cannot turn into an MDP (numeric fluents that
an effect changes, numeric comparisons, FOND's `oneof` unless read as uniform, durative
actions) are errors, each naming what it refuses.  A construct used without its
requirement flag is a warning (real files do this constantly), as is an action that can
never apply because it needs a predicate nothing makes true.  Functional groups that share
an atom, and an `:init` that makes (or can make) two members of one group true, are errors
(`ppddl.groups`), checked once every name is known to be right.

Numeric fluents other than reward and total-cost are read as constants: their values come
from `:init` (`(= (price g1 m1) 5)`) and they may appear in the amounts of rewards and
costs, `(increase (total-cost) (* 2 (price ?g ?m)))`, as in the IPC's action costs.  One
read but given no value in `:init` is an error where it is read.

`Dialect(lenient=True)` declares undeclared types and predicates where they are first used,
with a warning, as MDPSim does ("implicit declaration of type/predicate").
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from decimal import MAX_EMAX, MIN_EMIN, Context, Decimal
from fractions import Fraction

from ppddl.ast import (
    Action,
    And,
    Arithmetic,
    AtMostOnce,
    Atom,
    Comparison,
    Conjunction,
    Constant,
    Constraint,
    ConstraintAnd,
    ConstraintForall,
    Delete,
    Domain,
    Effect,
    Equals,
    Exists,
    Expression,
    FluentValue,
    Forall,
    ForallEffect,
    Formula,
    Function,
    FunctionTerm,
    Imply,
    InitElement,
    Not,
    OneOf,
    Or,
    Predicate,
    Probabilistic,
    Problem,
    Span,
    Term,
    Typed,
    Update,
    Variable,
    When,
)
from ppddl.dialect import STRICT, Dialect
from ppddl.errors import Diagnostic, PPDDLError
from ppddl.groups import findings
from ppddl.printer import number, print_expression

__all__ = ["Dialect", "Report", "arithmetic", "check_domain", "check_problem",
           "expand_requirements", "load"]

TOLERANCE = Fraction(1, 10**9)
"""How far above 1 a sum of probabilities may be (`0.30000000000000004`-style rounding)."""

REWARD_FLUENTS = ("reward", "total-cost")
MAX_AMOUNT = Fraction(10**12)
"""Largest reward or cost (in absolute value) a model may give: the solver's values reach
r / (1 - γ) and its tolerances are relative to them, and past about 1e12 the differences
between actions that decide a policy drown in the rounding of a float (a reward of 1e150
made `sensitivity` search for ever; 1e308 overflowed the solve)."""

# What each requirement flag stands for (PDDL 1.2, PDDL 2.1, PPDDL 1.0).
IMPLIED: dict[str, tuple[str, ...]] = {
    ":adl": (":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions",
             ":equality", ":quantified-preconditions", ":conditional-effects"),
    ":quantified-preconditions": (":existential-preconditions", ":universal-preconditions"),
    ":mdp": (":probabilistic-effects", ":rewards"),
    ":fluents": (":numeric-fluents", ":object-fluents"),
}
KNOWN_REQUIREMENTS = frozenset({
    ":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions",
    ":equality", ":existential-preconditions", ":universal-preconditions",
    ":quantified-preconditions", ":conditional-effects", ":fluents", ":numeric-fluents",
    ":object-fluents", ":adl", ":durative-actions", ":duration-inequalities",
    ":continuous-effects", ":derived-predicates", ":timed-initial-literals", ":preferences",
    ":constraints", ":action-costs", ":probabilistic-effects", ":rewards", ":mdp",
    ":non-deterministic",
})


def expand_requirements(flags: Iterable[str]) -> frozenset[str]:
    """Return `flags` with everything they imply (`:adl` → `:typing`, …)."""
    result: set[str] = set()
    todo = list(flags)
    while todo:
        flag = todo.pop()
        if flag not in result:
            result.add(flag)
            todo.extend(IMPLIED.get(flag, ()))
    return frozenset(result)


@dataclass
class Report:
    """What the checker found, and which requirement flags the text actually uses."""

    diagnostics: list[Diagnostic] = field(default_factory=list)
    used: dict[str, Span | None] = field(default_factory=dict)  # flag → first use

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "error"]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == "warning"]


def check_domain(domain: Domain, dialect: Dialect = STRICT) -> Report:
    """Check a domain on its own."""
    checker = _Checker(domain, dialect)
    checker.domain()
    checker.groups(None)
    return checker.finish(domain.requirements)


def check_problem(problem: Problem, domain: Domain, dialect: Dialect = STRICT) -> Report:
    """Check a problem against its domain (the domain's own findings are not repeated).

    A finding located in the domain (a numeric fluent read there that the problem gives no
    value) carries the domain's path when the two are in different files.
    """
    checker = _Checker(domain, dialect)
    checker.quiet = True
    checker.domain()
    checker.quiet = False
    checker.report = Report()
    checker.problem(problem)
    checker.groups(problem)
    return checker.finish(domain.requirements + problem.requirements)


def load(domain: Domain, problem: Problem | None = None, dialect: Dialect = STRICT
         ) -> list[Diagnostic]:
    """Raise the first error of `domain` (and `problem`) as a `PPDDLError`; return warnings."""
    reports = [(domain.path, check_domain(domain, dialect))]
    if problem is not None:
        reports.append((problem.path, check_problem(problem, domain, dialect)))
    warnings: list[Diagnostic] = []
    for path, report in reports:
        if report.errors:
            first = report.errors[0]
            raise PPDDLError(first.message, first.span, first.path or path)
        warnings.extend(report.warnings)
    return warnings


_Declared = Predicate | Function | Action | Typed

# ---------------------------------------------------------------- the checker


class _Checker:
    def __init__(self, domain: Domain, dialect: Dialect) -> None:
        self.report = Report()
        self.quiet = False
        self.dialect = dialect
        self.types: dict[str, set[str]] = {"object": set()}  # type → direct supertypes
        self.constants: dict[str, tuple[str, ...]] = {}
        self.predicates = {p.name: p for p in domain.predicates}
        self.functions: dict[str, Function] = {}
        for f in domain.functions:
            self.functions.setdefault(f.name, f)
        self.changed = _changed_fluents(domain)  # numeric fluent → the first effect on it
        self.reads: list[FunctionTerm] = []  # static fluents read in amounts, for :init
        self.domain_ast = domain
        self.objects: dict[str, tuple[str, ...]] = {}
        self.in_domain = True
        self.elsewhere: str | None = None  # the domain's path, when a problem is checked

    # -- reporting

    def error(self, message: str, span: Span | None, in_domain: bool = False) -> None:
        if not self.quiet:
            path = self.elsewhere if in_domain else None
            self.report.diagnostics.append(Diagnostic("error", message, span, path))

    def warning(self, message: str, span: Span | None, in_domain: bool = False) -> None:
        if not self.quiet:
            path = self.elsewhere if in_domain else None
            self.report.diagnostics.append(Diagnostic("warning", message, span, path))

    def uses(self, flag: str, span: Span | None) -> None:
        if not self.quiet:
            self.report.used.setdefault(flag, span)

    def finish(self, declared: Iterable[str]) -> Report:
        declared_flags = set(declared)
        for flag in sorted(declared_flags):
            if flag not in KNOWN_REQUIREMENTS:
                self.warning(f"unknown requirement {flag}", None)
        have = expand_requirements(declared_flags)
        for flag, span in self.report.used.items():
            if flag not in have and not (flag == ":rewards" and ":fluents" in have):
                self.warning(f"uses {_WHAT_NEEDS[flag]} without declaring {flag}", span)
        self.report.diagnostics.sort(
            key=lambda d: (d.span is None, d.span.start if d.span else 0))
        return self.report

    # -- domain

    def domain(self) -> None:
        d = self.domain_ast
        self.declare_types(d.types)
        self.constants = self.declare_objects(d.constants, "constant")
        seen: dict[str, _Declared] = {}
        for p in d.predicates:
            self.duplicate(seen, p, f"predicate '{p.spelling or p.name}'")
            self.parameters(p.parameters)
        seen = {}
        for f in d.functions:
            self.duplicate(seen, f, f"numeric fluent '{f.spelling or f.name}'")
            if f.name in REWARD_FLUENTS:
                if f.parameters:
                    self.error(f"'{f.name}' takes no parameters", f.span)
            else:
                self.parameters(f.parameters)
                if f.name in self.changed:
                    change = self.changed[f.name]
                    self.error(f"numeric fluent '{f.spelling or f.name}' is not supported: an "
                               f"effect changes it ({_op(change)} at line {_line(change.span)}), "
                               "and btsynth reads a numeric fluent only as a constant set in "
                               ":init", f.span)
            if f.name == "total-cost":
                self.uses(":action-costs", f.span)
        for c in d.constraints:
            self.uses(":constraints", c.span)
            self.constraint(c, {})
        seen = {}
        for a in d.actions:
            self.duplicate(seen, a, f"action '{a.spelling or a.name}'")
            self.action(a)
        for u in d.unsupported:
            self.error(f"{u.construct} is not supported: btsynth reads PPDDL actions "
                       "(:action) only", u.span)

    def declare_types(self, types: tuple[Typed, ...]) -> None:
        seen: dict[str, Typed] = {}
        for t in types:
            self.uses(":typing", t.span)
            if t.name in seen and t.name != "object":
                self.error(f"type '{t.spelling or t.name}' is declared twice (first at "
                           f"line {_line(seen[t.name].span)})", t.span)
            seen.setdefault(t.name, t)
            self.types.setdefault(t.name, set()).update(t.types)
            for parent in t.types:
                self.types.setdefault(parent, set())
        for t in types:  # a cycle makes every type in it its own ancestor
            if t.name != "object" and t.name in self.ancestors(t.name, strict=True):
                self.error(f"type '{t.spelling or t.name}' is its own supertype", t.span)
                self.types[t.name] = {"object"}

    def ancestors(self, name: str, strict: bool = False) -> set[str]:
        result: set[str] = set() if strict else {name}
        todo = list(self.types.get(name, ()))
        while todo:
            t = todo.pop()
            if t not in result:
                result.add(t)
                todo.extend(self.types.get(t, ()))
        if name != "object":
            result.add("object")
        return result

    def type_ref(self, types: tuple[str, ...], span: Span | None) -> None:
        for t in types:
            if t in self.types:
                self.uses(":typing", span)
                continue
            hint = _did_you_mean(t, [n for n in self.types if n != "object"])
            if self.dialect.lenient:  # MDPSim: a new subtype of object, with a warning
                self.types[t] = set()
                self.warning(f"implicit declaration of type '{t}' as a subtype of object "
                             f"(--lenient){hint}", span)
            else:
                self.error(f"undeclared type '{t}'{hint}; --lenient declares it implicitly, "
                           "as MDPSim does", span)

    def declare_objects(self, items: tuple[Typed, ...], kind: str) -> dict[str, tuple[str, ...]]:
        found: dict[str, tuple[str, ...]] = {}
        seen: dict[str, _Declared] = {}
        for item in items:
            self.type_ref(item.types, item.type_span or item.span)
            self.duplicate(seen, item, f"{kind} '{item.spelling or item.name}'")
            found.setdefault(item.name, item.types or ("object",))
        return found

    def duplicate(self, seen: dict[str, _Declared], node: _Declared, what: str) -> None:
        """Report `node` if `seen` has one of its name; else put it there.  (The nodes, not
        their spans: a span is made anew each time it is read.)"""
        first = seen.setdefault(node.name, node)
        if first is not node:
            self.error(f"{what} is declared twice (first at line {_line(first.span)})",
                       node.span)

    def parameters(self, parameters: tuple[Typed, ...]) -> dict[str, tuple[str, ...]]:
        scope: dict[str, tuple[str, ...]] = {}
        for p in parameters:
            self.type_ref(p.types, p.type_span or p.span)
            if p.name in scope:
                self.error(f"variable '?{p.name}' is declared twice", p.span)
            scope[p.name] = p.types or ("object",)
        return scope

    def action(self, a: Action) -> None:
        scope = self.parameters(a.parameters)
        if a.precondition is not None:
            self.formula(a.precondition, scope, positive=True)
        if a.effect is not None:
            self.effect(a.effect, scope)

    # -- names, atoms and terms

    def term(self, t: Term, scope: dict[str, tuple[str, ...]], atom: Atom | None = None,
             k: int = 0) -> tuple[str, ...] | None:
        """Check that `t` (the `k`-th term of `atom`, if given) is bound or declared;
        return its types."""
        if isinstance(t, Variable):
            if t.name not in scope:
                self.error(f"undeclared variable '?{t.spelling[1:] or t.name}'",
                           _where(t, atom, k))
                return None
            return scope[t.name]
        if t.name in self.objects:
            return self.objects[t.name]
        if t.name in self.constants:
            return self.constants[t.name]
        where = "constant" if self.in_domain else "object or constant"
        self.error(f"undeclared {where} '{t.spelling or t.name}'", _where(t, atom, k))
        return None

    def atom(self, atom: Atom, scope: dict[str, tuple[str, ...]]) -> None:
        predicate = self.predicates.get(atom.predicate)
        if predicate is None:
            name = atom.spelling or atom.predicate
            hint = _did_you_mean(atom.predicate, list(self.predicates))
            if not self.dialect.lenient:
                self.error(f"undeclared predicate '{name}'{hint}; --lenient declares it "
                           "implicitly, as MDPSim does", atom.span)
                for k, t in enumerate(atom.terms):
                    self.term(t, scope, atom, k)
                return
            # MDPSim: declared by its first use, with as many (untyped) parameters
            n = len(atom.terms)
            predicate = Predicate(atom.predicate,
                                  tuple(Typed(f"x{i + 1}") for i in range(n)), name, atom.span)
            self.predicates[atom.predicate] = predicate
            self.warning(f"implicit declaration of predicate '{name}' with {n} parameter"
                         f"{'s' if n != 1 else ''} (--lenient){hint}", atom.span)
        if len(atom.terms) != len(predicate.parameters):
            n = len(predicate.parameters)
            self.error(f"predicate '{atom.spelling or atom.predicate}' takes {n} "
                       f"argument{'s' if n != 1 else ''}, not {len(atom.terms)}", atom.span)
        for k, (t, p) in enumerate(zip(atom.terms, predicate.parameters, strict=False)):
            types = self.term(t, scope, atom, k)
            wanted = p.types or ("object",)
            if types is not None and not self.compatible(types, wanted, isinstance(t, Variable)):
                self.warning(f"'{_show(t)}' is {_a(types)}, but predicate '{predicate.name}' "
                             f"wants {_a(wanted)} there, so this atom is never true",
                             atom.term_span(k))
        for k in range(len(predicate.parameters), len(atom.terms)):
            self.term(atom.terms[k], scope, atom, k)

    def compatible(self, have: tuple[str, ...], want: tuple[str, ...], variable: bool) -> bool:
        """May an argument of types `have` fill a parameter of types `want`?

        An object must belong to a wanted type.  A variable may also be of a supertype:
        the atom then holds only for the objects that do, which is legal PDDL.
        """
        want_set = set(want)
        for h in have:
            if self.ancestors(h) & want_set:
                return True
            if variable and any(h in self.ancestors(w) for w in want):
                return True
        return False

    # -- conditions

    def formula(self, f: Formula, scope: dict[str, tuple[str, ...]], positive: bool) -> None:
        match f:
            case Atom():
                self.atom(f, scope)
            case Equals(left, right):
                self.uses(":equality", f.span)
                self.term(left, scope)
                self.term(right, scope)
            case Not(arg):
                self.uses(":negative-preconditions" if isinstance(arg, Atom)
                          else ":disjunctive-preconditions", f.span)
                self.formula(arg, scope, not positive)
            case And(args):
                for g in args:
                    self.formula(g, scope, positive)
            case Or(args):
                self.uses(":disjunctive-preconditions", f.span)
                for g in args:
                    self.formula(g, scope, positive)
            case Imply(antecedent, consequent):
                self.uses(":disjunctive-preconditions", f.span)
                self.formula(antecedent, scope, not positive)
                self.formula(consequent, scope, positive)
            case Forall(parameters, body) | Exists(parameters, body):
                universal = isinstance(f, Forall) == positive
                self.uses(":universal-preconditions" if universal
                          else ":existential-preconditions", f.span)
                self.formula(body, scope | self.parameters(parameters), positive)
            case Comparison(op):
                self.error(f"numeric comparisons such as ({op} …) are not supported: btsynth "
                           "reads numeric fluents only in the amounts of rewards and costs",
                           f.span)

    # -- effects

    def effect(self, e: Effect | FluentValue, scope: dict[str, tuple[str, ...]]) -> None:
        match e:
            case Atom():
                self.atom(e, scope)
            case Delete(atom):
                self.atom(atom, scope)
            case Conjunction(effects):
                for x in effects:
                    self.effect(x, scope)
            case When(condition, effect):
                self.uses(":conditional-effects", e.span)
                self.formula(condition, scope, positive=True)
                self.effect(effect, scope)
            case ForallEffect(parameters, effect):
                self.uses(":conditional-effects", e.span)
                self.effect(effect, scope | self.parameters(parameters))
            case Probabilistic(branches):
                if e.oneof:
                    self.uses(":non-deterministic", e.span)
                    n = len(branches)
                    self.warning(f"oneof read as a uniform probabilistic effect: each of its {n} "
                                 f"outcomes has probability 1/{n} (--oneof uniform)", e.span)
                else:
                    self.uses(":probabilistic-effects", e.span)
                self.probabilities(e)
                for b in branches:
                    self.effect(b.effect, scope)
            case OneOf(effects):
                if self.dialect.oneof is not None:  # a wiring mistake, not bad input
                    raise ValueError("a oneof reached the checker under Dialect(oneof="
                                     f"{self.dialect.oneof!r}): pass the same Dialect to "
                                     "ppddl.parser, which reads oneof")
                self.uses(":non-deterministic", e.span)
                self.error("oneof (a FOND non-deterministic effect) is not supported: its "
                           "outcomes have no probabilities; --oneof uniform reads it as "
                           "(probabilistic 1/n e1 … 1/n en)", e.span)
                for x in effects:
                    self.effect(x, scope)
            case Update():
                self.update(e, scope)
            case FluentValue():  # the grammar reads these in :init only
                self.error("(= …) sets a fluent in :init, not in an effect", e.span)

    def probabilities(self, e: Probabilistic) -> None:
        total = Fraction(0)
        for b in e.branches:
            if b.probability < 0:
                self.error(f"negative probability {_decimal(b.probability)}", b.span)
            total += b.probability
        if total > 1 + TOLERANCE:
            parts = " + ".join(_decimal(b.probability) for b in e.branches)
            self.error(f"probabilities sum to {_decimal(total)} ({parts}), more than 1",
                       e.span)

    def update(self, u: Update, scope: dict[str, tuple[str, ...]]) -> None:
        name = u.fluent.name
        if name not in REWARD_FLUENTS:
            if name not in self.functions:  # else its declaration carries the error
                self.error(f"numeric fluent '{u.fluent.spelling or name}' is not supported: "
                           f"this effect changes it ({u.op}), and btsynth reads a numeric "
                           "fluent only as a constant set in :init (nor is it declared in "
                           ":functions)", u.fluent.span or u.span)
            return
        if u.fluent.terms:
            self.error(f"'{name}' takes no arguments", u.fluent.span)
        if u.op not in ("increase", "decrease"):
            self.error(f"'{u.op}' on {name} is not supported; use increase or decrease",
                       u.span)
        value = self.expression(u.value, scope, name)
        if value is not None:
            self.amount_in_range(value, getattr(u.value, "span", None) or u.span,
                                 _decimal(value))
        self.uses(":rewards" if name == "reward" else ":action-costs", u.span)

    def expression(self, e: Expression, scope: dict[str, tuple[str, ...]],
                   target: str) -> Fraction | None:
        """Check the amount of a reward or cost; return its value if it reads no fluent.

        Constant parts are computed exactly, so that a division by zero or a result past
        the range of a float is an error here rather than in a later stage.
        """
        match e:
            case Fraction():
                return e
            case FunctionTerm():
                self.fluent_read(e, scope, target)
                return None
            case Arithmetic(op, args):
                values = [self.expression(a, scope, target) for a in args]
                wanted = _ARITY.get(op)
                if wanted is not None and not wanted[0] <= len(args) <= wanted[1]:
                    self.error(f"'{op}' takes {_ARITY_TEXT[op]}, not {len(args)}", e.span)
                    return None
                known = [v for v in values if v is not None]
                if len(known) < len(values):
                    if op == "/" and known and values[-1] == 0:
                        self.error(f"division by zero in {print_expression(e)}", e.span)
                    return None
                try:
                    value = arithmetic(op, known)
                except ZeroDivisionError:
                    self.error(f"division by zero in {print_expression(e)}", e.span)
                    return None
                try:
                    float(value)
                except OverflowError:
                    self.error(f"{print_expression(e)} is {_decimal(value)}, which does not "
                               "fit a float (the largest is about 1.8e308)", e.span)
                    return None
                return value
        return None

    def amount_in_range(self, value: Fraction, span: Span | None, shown: str
                        ) -> Fraction | None:
        """`value`, or an error where a reward or cost is beyond `MAX_AMOUNT`."""
        if abs(value) > MAX_AMOUNT:
            text = shown if len(shown) <= 40 else shown[:37] + "..."
            self.error(f"the amount {text} is beyond ±{float(MAX_AMOUNT):g}, more than a "
                       "float solve can tell apart from its neighbours (values reach "
                       "r / (1 - discount)); scale the model's rewards down", span)
            return None
        return value

    def fluent_read(self, f: FunctionTerm, scope: dict[str, tuple[str, ...]],
                    target: str) -> None:
        name = f.spelling or f.name
        if f.name in REWARD_FLUENTS:
            self.error(f"the {target} cannot change by ({f.name}): an amount reads numbers "
                       "and numeric fluents set in :init", f.span)
            return
        declared = self.functions.get(f.name)
        if declared is None:
            hint = _did_you_mean(f.name, list(self.functions))
            self.error(f"undeclared numeric fluent '{name}'{hint}", f.span)
            for t in f.terms:
                self.term(t, scope)
            return
        n = len(declared.parameters)
        if len(f.terms) != n:
            self.error(f"numeric fluent '{name}' takes {n} argument{'s' if n != 1 else ''}, "
                       f"not {len(f.terms)}", f.span)
        for t in f.terms:
            self.term(t, scope)
        if f.name not in self.changed:
            self.reads.append(f)
            self.uses(":action-costs" if target == "total-cost" else ":numeric-fluents",
                      f.span)

    # -- constraints

    def constraint(self, c: Constraint, scope: dict[str, tuple[str, ...]]) -> None:
        match c:
            case ConstraintAnd(args):
                for x in args:
                    self.constraint(x, scope)
            case ConstraintForall(parameters, body):
                self.constraint(body, scope | self.parameters(parameters))
            case AtMostOnce(args):
                for a in args:
                    if isinstance(a, Atom):
                        self.atom(a, scope)
                    else:
                        self.error("at-most-once takes atoms, such as "
                                   "(at-most-once (p a) (p b))", a.span)

    def groups(self, problem: Problem | None) -> None:
        """Groups that overlap, an `:init` that breaks one (`ppddl.groups`): once every name
        is known to be right, and for a problem only what its domain alone does not show."""
        if self.report.errors:
            return
        alone: set[tuple[Span | None, bool]] = set()
        if problem is not None:
            alone = {(f.span, f.in_problem) for f in findings(self.domain_ast, None)}
        for f in findings(self.domain_ast, problem):
            if (f.span, f.in_problem) not in alone:
                self.error(f.message, f.span, in_domain=not f.in_problem)

    # -- problem

    def problem(self, p: Problem) -> None:
        self.in_domain = False
        if self.domain_ast.path != p.path:
            self.elsewhere = self.domain_ast.path or None
        self.values: dict[tuple[str, ...], tuple[Fraction, Span | None]] = {}
        self.objects = self.declare_objects(p.objects, "object")
        for name, types in self.objects.items():
            if name in self.constants and self.constants[name] != types:
                span = next(o.span for o in p.objects if o.name == name)
                self.warning(f"object '{name}' re-declares a constant of the domain with "
                             f"another type", span)
        for element in p.init:
            self.init_element(element, top=True)
        self.values_of_reads(p)
        if p.goal is not None:
            self.formula(p.goal, {}, positive=True)
        if p.goal_reward is not None:
            self.uses(":rewards", p.span)
            self.amount_in_range(p.goal_reward, p.goal_reward_span or p.span,
                                 _decimal(p.goal_reward))
        if p.metric is not None:
            m = p.metric.expression
            if not (isinstance(m, FunctionTerm) and m.name in REWARD_FLUENTS and not m.terms):
                self.error("the metric must be (reward) or (total-cost)", p.metric.span)
        for c in p.constraints:
            self.uses(":constraints", c.span)
            self.constraint(c, {})
        self.never_applicable(p)

    def init_element(self, e: InitElement | Effect, top: bool) -> None:
        match e:
            case Atom():
                self.atom(e, {})
            case Delete(atom):
                self.atom(atom, {})
                self.warning("(not …) in :init changes nothing: :init lists what is true",
                             e.span)
            case FluentValue(fluent, value):
                self.initial_value(e, fluent, value, top)
            case Conjunction(effects):
                if top:
                    self.error(":init lists its atoms directly: remove this (and …)", e.span)
                for x in effects:
                    self.init_element(x, top=False)
            case Probabilistic(branches):
                self.uses(":probabilistic-effects", e.span)
                self.probabilities(e)
                for b in branches:
                    self.init_element(b.effect, top=False)
            case _:
                self.error("only atoms, (and …) and (probabilistic …) may appear in :init",
                           getattr(e, "span", None))

    def initial_value(self, e: FluentValue, fluent: FunctionTerm, value: Fraction,
                      top: bool) -> None:
        """`(= (f a …) v)`: a constant for the amounts that read `f`."""
        if fluent.name in REWARD_FLUENTS:  # where reward and cost start changes no policy
            return
        name = fluent.spelling or fluent.name
        declared = self.functions.get(fluent.name)
        if declared is None:
            hint = _did_you_mean(fluent.name, list(self.functions))
            self.error(f"undeclared numeric fluent '{name}'{hint}", fluent.span or e.span)
            return
        if not top:
            self.error(f"a value of numeric fluent '{name}' inside (probabilistic …) is not "
                       "supported: btsynth reads numeric fluents as constants", e.span)
            return
        n = len(declared.parameters)
        if len(fluent.terms) != n:
            self.error(f"numeric fluent '{name}' takes {n} argument{'s' if n != 1 else ''}, "
                       f"not {len(fluent.terms)}", fluent.span or e.span)
            return
        for t in fluent.terms:
            if isinstance(t, Variable):
                self.error(f"a value in :init is for objects, not variables such as "
                           f"'?{t.name}'", t.span)
                return
            self.term(t, {})
        key = (fluent.name, *(t.name for t in fluent.terms))
        if key in self.values and self.values[key][0] != value:
            first, span = self.values[key]
            self.error(f"{_term_text(key)} is {number(first)} at line {_line(span)} and "
                       f"{number(value)} here", e.span)
        self.values.setdefault(key, (value, e.span))

    def values_of_reads(self, p: Problem) -> None:
        """A static fluent read in an amount needs a value in :init (DESIGN.md §2)."""
        named = {key[0] for key in self.values}
        for f in self.reads:
            name = f.spelling or f.name
            if f.name not in named:
                self.error(f"numeric fluent '{name}' is read here, but :init of problem "
                           f"'{p.spelling or p.name}' gives it no value: add "
                           f"(= ({f.name}{' …' if f.terms else ''}) v)", f.span, in_domain=True)
                continue
            if all(isinstance(t, Constant) for t in f.terms):
                key = (f.name, *(t.name for t in f.terms))
                if key not in self.values:
                    self.error(f"{_term_text(key)} is read here, but :init of problem "
                               f"'{p.spelling or p.name}' gives it no value", f.span,
                               in_domain=True)

    def never_applicable(self, p: Problem) -> None:
        """Warn about actions that need a predicate that is never true."""
        added = {a.predicate for action in self.domain_ast.actions if action.effect
                 for a in _added_atoms(action.effect)}
        initial = {a.predicate for e in p.init for a in _init_atoms(e)}
        for action in self.domain_ast.actions:
            if action.precondition is None:
                continue
            for atom in _required_atoms(action.precondition):
                if atom.predicate not in added and atom.predicate not in initial:
                    self.warning(f"action '{action.name}' can never apply: it needs "
                                 f"({atom.predicate} …), which no effect adds and :init does "
                                 "not contain", atom.span, in_domain=True)
                    break


_WHAT_NEEDS = {
    ":typing": "types", ":equality": "'='", ":negative-preconditions": "negative conditions",
    ":disjunctive-preconditions": "disjunctive conditions (or, imply, negated formulas)",
    ":existential-preconditions": "existential conditions",
    ":universal-preconditions": "universal conditions",
    ":conditional-effects": "conditional or universal effects (when, forall)",
    ":probabilistic-effects": "probabilistic effects", ":rewards": "rewards",
    ":action-costs": "total-cost", ":constraints": "constraints",
    ":numeric-fluents": "numeric fluents in rewards", ":non-deterministic": "oneof",
}

# How many arguments each arithmetic operator takes (PDDL 2.1: + and * at least two).
_ARITY = {"+": (2, 1 << 30), "*": (2, 1 << 30), "-": (1, 2), "/": (2, 2)}
_ARITY_TEXT = {"+": "two or more arguments", "*": "two or more arguments",
               "-": "one or two arguments", "/": "two arguments"}


def arithmetic(op: str, values: Sequence[Fraction]) -> Fraction:
    """The exact value of `(op v1 … vn)`: `+`, `*`, `-` (unary or binary), `/`.

    Raises `ZeroDivisionError` for a division by zero; the checker has checked the arity.
    """
    if op == "-":
        return -values[0] if len(values) == 1 else values[0] - values[1]
    if op == "/":
        return values[0] / values[1]
    result = values[0]
    for v in values[1:]:
        result = result + v if op == "+" else result * v
    return result


def _changed_fluents(domain: Domain) -> dict[str, Update]:
    """The numeric fluents besides reward and total-cost that an effect changes."""
    found: dict[str, Update] = {}
    for action in domain.actions:
        if action.effect is not None:
            for u in _updates(action.effect):
                if u.fluent.name not in REWARD_FLUENTS:
                    found.setdefault(u.fluent.name, u)
    return found


def _updates(e: Effect | FluentValue) -> Iterator[Update]:
    match e:
        case Update():
            yield e
        case Conjunction(effects) | OneOf(effects):
            for x in effects:
                yield from _updates(x)
        case When(_, effect) | ForallEffect(_, effect):
            yield from _updates(effect)
        case Probabilistic(branches):
            for b in branches:
                yield from _updates(b.effect)


def _op(u: Update) -> str:
    return f"({u.op} ({u.fluent.spelling or u.fluent.name}{' …' if u.fluent.terms else ''}) …)"


def _term_text(key: tuple[str, ...]) -> str:
    return "(" + " ".join(key) + ")"


def _did_you_mean(name: str, known: list[str]) -> str:
    import difflib  # for an error only: a good model's check starts without it
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.75)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _added_atoms(e: Effect | FluentValue) -> Iterator[Atom]:
    match e:
        case Atom():
            yield e
        case Conjunction(effects) | OneOf(effects):
            for x in effects:
                yield from _added_atoms(x)
        case When(_, effect) | ForallEffect(_, effect):
            yield from _added_atoms(effect)
        case Probabilistic(branches):
            for b in branches:
                yield from _added_atoms(b.effect)


def _init_atoms(e: InitElement | Effect) -> Iterator[Atom]:
    return _added_atoms(e)


def _required_atoms(f: Formula) -> Iterator[Atom]:
    """The atoms that must be true for `f` to hold (its top-level positive conjuncts)."""
    match f:
        case Atom():
            yield f
        case And(args):
            for g in args:
                yield from _required_atoms(g)


def _line(span: Span | None) -> str:
    return str(span.line) if span else "?"


def _where(t: Term, atom: Atom | None, k: int) -> Span | None:
    """Where term `t` is written: the `k`-th term of `atom` knows, else `t` itself."""
    return atom.term_span(k) if atom is not None else t.span


def _show(t: Term) -> str:
    if isinstance(t, Variable):
        return t.spelling or f"?{t.name}"
    return t.spelling or t.name


def _a(types: tuple[str, ...]) -> str:
    if len(types) == 1:
        t = types[0]
        return ("an " if t[:1] in "aeiou" else "a ") + f"'{t}'"
    return "one of " + ", ".join(f"'{t}'" for t in types)


def _decimal(value: Fraction) -> str:
    try:
        return f"{float(value):.10g}"
    except OverflowError:  # beyond a float (1.8e308): divide as decimals, which have no limit
        context = Context(prec=10, Emax=MAX_EMAX, Emin=MIN_EMIN)
        quotient = context.divide(Decimal(value.numerator), Decimal(value.denominator))
        return f"{quotient.normalize(context):.10g}"


def _some(names: list[str], shown: int) -> str:
    """The first `shown` names, and how many more there are."""
    more = f" … ({len(names) - shown} more)" if len(names) > shown else ""
    return " ".join(names[:shown]) + more


def summary(domain: Domain, problem: Problem | None, dialect: Dialect = STRICT) -> str:
    """What a model declares and uses, as `btsynth check` prints it for one model (long
    lists cut short: a generated model declares thousands)."""
    checked = check_domain(domain, dialect)
    report = checked if problem is None else check_problem(problem, domain, dialect)
    used = sorted(set(checked.used) | set(report.used))
    declared = sorted(set(domain.requirements) | set(problem.requirements if problem else ()))
    lines = [f"domain {domain.name}: {len(domain.types)} types, {len(domain.constants)} "
             f"constants, {len(domain.predicates)} predicates, {len(domain.actions)} actions"]
    if domain.types:
        lines.append("  types:      " + _some([t.name for t in domain.types], 40))
    lines.append("  predicates: " + _some([f"{p.name}/{len(p.parameters)}"
                                           for p in domain.predicates], 40))
    lines.append("  actions:    " + _some([a.name for a in domain.actions], 40))
    if problem is not None:
        lines.append(f"problem {problem.name}: {len(problem.objects)} objects, "
                     f"{len(problem.init)} facts in :init, goal {'yes' if problem.goal else 'no'}")
        if problem.objects:
            lines.append("  objects:    " + _some([o.name for o in problem.objects], 12))
    lines.append("  requirements declared: " + (" ".join(declared) or "none"))
    have = expand_requirements(declared)
    lines.append("  requirements used:     " + (" ".join(
        u + ("" if u in have else " (undeclared)") for u in used) or "none"))
    return "\n".join(lines) + "\n"
