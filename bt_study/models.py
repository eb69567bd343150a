"""A study's model, compiled: its text, the pipeline's run, its tree; refits of it.

The learning studies (the ABA trial, GoBot's loop) compile a written model once and then
versions of it with other numbers (`btsynth fit`'s rewrite).  `Compiler` does both through
the one pipeline function (`bt_synth.pipeline.compile_text`), and caches: a refit whose
optimal action sets are the written model's keeps the written model's tree (the tree search
depends on nothing else), so it is solved, not searched again.  `refit` is fit → rewrite in
place → compile.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from bt_runtime.spec import Tree, to_xml
from bt_synth import fit as fitting
from bt_synth import pipeline
from bt_synth.fit import Fit, Transition
from bt_synth.options import Options
from bt_synth.pipeline import Stage


@dataclass(frozen=True)
class Model:
    """A model's text and its compile: the run (up to the tree, or up to the solve where the
    tree is the written model's) and the tree."""

    text: str
    run: pipeline.Solved
    tree: Tree
    reused: bool = False  # the written model's tree: the optimal action sets are the same

    @property
    def xml(self) -> str:
        return to_xml(self.tree)

    @property
    def nodes(self) -> int:
        return self.tree.counts()["total"]


@dataclass
class Compiler:
    """Compiles the written model once and refit versions of it (mutable: a cache)."""

    text: str
    path: str
    options: Options = field(default_factory=Options)
    progress: pipeline.Progress | None = None
    base: Model | None = None
    _cache: dict[str, Model] = field(default_factory=dict)

    def written(self) -> Model:
        if self.base is None:
            result = pipeline.compile_text(self.text, self.path, self.options,
                                           progress=self.progress)
            self.base = Model(self.text, result, result.synthesis.tree)
        return self.base

    def compile(self, text: str) -> Model:
        """The model of `text` (the written one with other numbers), compiled."""
        if text == self.text:
            return self.written()
        if text not in self._cache:
            base = self.written()
            solved = pipeline.compile_text(text, self.path, self.options, until=Stage.SOLVE)
            if solved.solution.optimal == base.run.solution.optimal:
                model = Model(text, solved, base.tree, True)
            else:
                result = pipeline.compile_text(text, self.path, self.options,
                                               progress=self.progress)
                model = Model(text, result, result.synthesis.tree)
            self._cache[text] = model
        return self._cache[text]

    def robust(self, text: str, report: object, source: str) -> Model:
        """The tree of `text` (the written model or a refit of it) optimal for the worst
        case over a fit report's intervals (`compile --robust`); its run is the
        `pipeline.RobustCompiled` (the robust solution, the guarantee)."""
        from bt_synth.robust import Report
        result = pipeline.compile_text(text, self.path, self.options, progress=self.progress,
                                       robust=Report(report, source))
        return Model(text, result, result.synthesis.tree)

    def refit(self, transitions: Sequence[Transition], prior: float) -> tuple[Fit, Model]:
        """Fit the written model's numbers to `transitions`, rewrite them in place (the
        file's comments and layout kept), and compile the fitted text."""
        found = fitting.fit(self.written().run.grounding, transitions, prior,
                            {self.path: self.text})
        return found, self.compile(fitting.rewrite(self.text, self.path, found))
