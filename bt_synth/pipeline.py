"""The compiler's stages in order, from one `Options`: the one place that sequences them.

    check → ground → MDP → solve → synthesize (minimize, build, verify) → report

`run` takes a parsed domain and problem (finding a problem's domain is `ppddl.resolve`'s
job) and runs the stages up to `until`, returning each stage's value in a `Run`.  Every
command that compiles, solves or analyses a model calls it, so that none can build a
different MDP than another from the same options (DESIGN.md §1).  `report` is the data of
`btsynth compile --report`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Protocol

from bt_runtime.spec import model_id
from bt_synth import build, ground, mdp, solve
from bt_synth.build import Synthesis
from bt_synth.ground import Grounding
from bt_synth.mdp import MDP
from bt_synth.options import Options
from bt_synth.solve import Solution
from ppddl.ast import Domain, Problem
from ppddl.check import load
from ppddl.errors import Diagnostic


class Stage(Enum):
    """The stages, in order; `run(…, until=…)` stops after the one named."""

    CHECK = 0
    GROUND = 1
    MDP = 2
    SOLVE = 3
    TREE = 4


class Progress(Protocol):
    """What a long stage reports while it works (the command line draws it)."""

    def states(self, count: int) -> None:
        """States found or built so far."""

    def sweep(self, iteration: int, residual: float) -> None:
        """A Bellman backup of the solver, and its sup-norm residual."""

    def orders(self, tried: int, budget: int) -> None:
        """Children of the root priced by the tree search (a condition minimized, or looked
        up), of `budget`."""

    def done(self) -> None:
        """The stage is over: clear what was drawn."""


@dataclass(frozen=True)
class Model:
    """A checked model: the domain and problem the later stages read, and the warnings."""

    domain: Domain
    problem: Problem | None
    warnings: tuple[Diagnostic, ...]


@dataclass(frozen=True)
class Run:
    """The value of every stage that ran, and the wall time of each (for the summaries;
    never in a file, so that the same input gives the same output)."""

    options: Options
    model: Model
    grounding: Grounding | None = None
    mdp: MDP | None = None
    solution: Solution | None = None
    synthesis: Synthesis | None = None
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def tree_id(self) -> str:
        """The BehaviorTree ID of the synthesized tree: the domain's name, as a model ID."""
        return model_id(self.model.domain.name)


def check(domain: Domain, problem: Problem | None, options: Options) -> Model:
    """Check the model as the options' semantics read it; raise its first error."""
    if problem is not None and problem.goal is not None and options.semantics.ignores_goal:
        problem = replace(problem, goal=None)  # by the checks too, as the reference does
    return Model(domain, problem, tuple(load(domain, problem, options.dialect)))


def run(domain: Domain, problem: Problem | None, options: Options = Options(), *,
        until: Stage = Stage.TREE, progress: Progress | None = None) -> Run:
    """Run the stages from the check up to `until` (inclusive)."""
    clock = _Clock()
    model = check(domain, problem, options)
    result = Run(options, model, seconds=clock.seconds)
    clock.lap("check")
    if until is Stage.CHECK:
        return result
    grounding = ground.ground(model.domain, model.problem, options)
    clock.lap("ground")
    result = replace(result, grounding=grounding)
    if until is Stage.GROUND:
        return result
    built = mdp.build(grounding, options.states, options.max_states,
                      progress.states if progress else None)
    _done(progress)
    clock.lap("mdp")
    result = replace(result, mdp=built)
    if until is Stage.MDP:
        return result
    solution = solve.solve(built, options.discount, options.epsilon, options.solver,
                           progress.sweep if progress else None)
    _done(progress)
    clock.lap("solve")
    result = replace(result, solution=solution)
    if until is Stage.SOLVE:
        return result
    synthesis = build.synthesize(built, solution, ties=options.ties, reorder=options.reorder,
                                 tree_id=result.tree_id, budget=options.orders,
                                 reactive=options.reactive, terminal=options.terminal,
                                 groups=options.groups,
                                 progress=progress.orders if progress else None)
    _done(progress)
    clock.seconds["simplify+tree"] = synthesis.seconds["search"]
    clock.seconds["verify"] = synthesis.seconds["verify"]
    return replace(result, synthesis=synthesis)


def report(result: Run) -> dict[str, object]:
    """The compile report: the policy table (`solve --json`), the tree's size and shape,
    the states whose tie was used, what the tree assumes and which goal mode applied.
    No timings: the same input gives a byte-identical report."""
    if result.mdp is None or result.solution is None or result.synthesis is None:
        raise ValueError("report() needs a run up to Stage.TREE")
    built, synthesis = result.mdp, result.synthesis
    data = solve.policy_table(built, result.solution)
    data.update({
        "nodes": synthesis.nodes,
        "node_counts": synthesis.tree.counts(),
        "children": [built.grounding.actions[c.action].text for c in synthesis.children],
        "ties_used": [built.true_atoms(s) for s in synthesis.ties_used],
        "verified": True,
        "objective": "total" if result.solution.discount == 1 else "discounted",
        "terminal": result.options.terminal.value,
        "stop_states": synthesis.stop_states,
        "assumes": assumption(synthesis),
        "goal": goal_mode(built.grounding),
    })
    return data


def assumption(synthesis: Synthesis) -> str:
    """What the tree takes for granted about its actions, in words."""
    if synthesis.tree.root.tag.startswith("Reactive"):
        return ("the tree assumes its actions report RUNNING or SUCCESS, never FAILURE; it "
                "re-checks its conditions every tick and halts a RUNNING action that no "
                "longer applies")
    return ("the tree assumes its actions report RUNNING or SUCCESS, never FAILURE; a "
            "RUNNING action runs until it finishes before the tree decides again "
            "(--reactive re-decides every tick)")


def goal_mode(g: Grounding) -> str:
    """none | ignored | terminal | continuing: how the problem's goal was read."""
    if g.goal is None:
        return "none" if g.problem is None or g.problem.goal is None else "ignored"
    return "terminal" if g.terminal_goal else "continuing"


@dataclass
class _Clock:
    seconds: dict[str, float] = field(default_factory=dict)
    last: float = field(default_factory=time.perf_counter)

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.seconds[stage] = now - self.last
        self.last = now


def _done(progress: Progress | None) -> None:
    if progress is not None:
        progress.done()
