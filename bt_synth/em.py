"""Expected branch counts by EM, and what the data cannot tell apart (for `fit`).

`EM` takes the distinct observed (action, state, next state) of a model with their counts.
A transition with one explanation (one outcome of the action leads there, its branch
choices `model_numbers.Outcome.choices`) adds its choices' counts directly; one with
several is latent, and expectation maximization (Dempster, Laird & Rubin 1977) shares its
count among its explanations by their probability under the current numbers (E), then
takes the numbers as the posterior mean of Dirichlet(α + expected counts) (M), to a fixed
point.  Parameters are numbered globally: node k's category c is `offset[k] + c`; a
category is free unless it is the "no change" of a node whose branches sum to 1.

`confounded` notes each pair of a node's branches that the data never tell apart, and
each combination of several nodes' numbers that changes no observed outcome; `kept` says
how much of each number's information the latent choices leave (Louis 1982), which
`fit` turns into its credible intervals.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from bt_synth.model_numbers import Catalogue, Node

TOLERANCE = 1e-10
"""EM stops when no probability moves by more than this in an iteration…"""
MAX_ITERATIONS = 10_000
"""…or after this many iterations (`Fit.converged` says which)."""


class EM:
    """Expected branch counts and posterior means, to a fixed point (`run`)."""

    def __init__(self, catalogue: Catalogue, observed: Mapping[tuple[int, int, int], int],
                 prior: float) -> None:
        self.catalogue = catalogue
        self.prior = prior
        nodes = catalogue.nodes
        self.offset = np.cumsum([0] + [n.categories for n in nodes])
        free = np.ones(int(self.offset[-1]), dtype=bool)
        for n in nodes:
            free[self.offset[n.index] + n.categories - 1] = n.rest
        self.free = free
        self.owner = np.repeat(np.arange(len(nodes)), [n.categories for n in nodes])
        fixed = np.zeros(len(free))
        explanation_transition: list[int] = []  # per explanation of an ambiguous transition
        choice_explanation: list[int] = []  # per choice of those explanations
        choice_param: list[int] = []
        weights: list[float] = []
        # For the confounding notes: per node and category pair, seen / told apart.
        self.seen: set[tuple[int, int, int]] = set()
        self.apart: set[tuple[int, int, int]] = set()
        self.contexts = sorted({(a, s) for a, s, _ in observed})
        for (a, s, s2), w in sorted(observed.items()):
            outcomes = catalogue.outcomes(a, s)
            possible: dict[tuple[int, int], set[int]] = {}  # (node, instance) → categories
            told: dict[tuple[int, int], set[int]] = {}  # … → categories that explain s2
            explaining: list[list[int]] = []
            for o in outcomes:
                if not all(free[self.offset[k] + c] for k, c in o.choices):
                    continue
                leads = o.successor(s) == s2
                for (k, c), instance in zip(o.choices, o.instances):
                    possible.setdefault((k, instance), set()).add(c)
                    if leads:
                        told.setdefault((k, instance), set()).add(c)
                if leads:
                    explaining.append([int(self.offset[k] + c) for k, c in o.choices])
            if not explaining:
                continue  # a mismatch, counted by the reader
            self._pairs(possible, told)
            if len(explaining) == 1:
                for param in explaining[0]:
                    fixed[param] += w
                continue
            t = len(weights)
            weights.append(w)
            for params in explaining:
                e = len(explanation_transition)
                explanation_transition.append(t)
                for param in params:
                    choice_explanation.append(e)
                    choice_param.append(param)
        self.fixed = fixed
        self.explanation_transition = np.asarray(explanation_transition, dtype=np.int64)
        self.choice_explanation = np.asarray(choice_explanation, dtype=np.int64)
        self.choice_param = np.asarray(choice_param, dtype=np.int64)
        self.weights = np.asarray(weights)

    def _pairs(self, possible: Mapping[tuple[int, int], set[int]],
               told: Mapping[tuple[int, int], set[int]]) -> None:
        """Note, per instance of a node, which pairs of its categories were both possible
        and which of those the transition told apart (one explains it, the other not)."""
        for (k, instance), categories in possible.items():
            explained = told.get((k, instance), set())
            ordered = sorted(categories)
            for x, i in enumerate(ordered):
                for j in ordered[x + 1:]:
                    self.seen.add((k, i, j))
                    if (i in explained) != (j in explained):
                        self.apart.add((k, i, j))

    def confounded(self) -> tuple[str, ...]:
        notes = []
        for k, i, j in sorted(self.seen - self.apart):
            node = self.catalogue.nodes[k]
            first, second = label(self.catalogue, node, i), label(self.catalogue, node, j)
            notes.append(f"{first} and {second}"
                         f" (action {node.action}) led to the same successor wherever they "
                         "were observed: the data fix their sum, not how it splits")
        return tuple(notes)

    def unidentified(self, theta: np.ndarray, counts: np.ndarray) -> tuple[str, ...]:
        """Notes on numbers of several nodes that the data cannot separate.

        The Jacobian of the successor distributions of every observed (action, state) with
        respect to the free numbers (moved along the simplex of each node) has a null
        space exactly where some combination of numbers changes no observed outcome's
        probability (local identifiability, Rothenberg 1971).  A null direction within one
        node is a confounded pair, noted by `confounded`; here the ones across nodes.
        """
        nodes = self.catalogue.nodes
        columns: list[tuple[int, int, int]] = []  # (node, category, the node's last free)
        for node in nodes:
            free = [c for c in range(node.categories) if self.free[self.offset[node.index] + c]]
            if len(free) < 2 or counts[self.offset[node.index] + np.array(free)].sum() <= 0:
                continue
            columns += [(node.index, c, free[-1]) for c in free[:-1]]
        if len(columns) < 2:
            return ()
        column_of = {(k, c): i for i, (k, c, _) in enumerate(columns)}
        last_of: dict[tuple[int, int], list[int]] = {}
        for i, (k, _, last) in enumerate(columns):
            last_of.setdefault((k, last), []).append(i)
        rows: list[dict[int, float]] = []  # the Jacobian's rows, sparse: column → value
        for a, s in self.contexts:
            by_successor: dict[int, dict[int, float]] = {}
            for o in self.catalogue.outcomes(a, s):
                params = [int(self.offset[k] + c) for k, c in o.choices]
                if not all(self.free[p] for p in params):
                    continue
                p_o = float(np.prod(theta[params])) if params else 1.0
                row = by_successor.setdefault(o.successor(s), {})
                for (k, c), param in zip(o.choices, params):
                    if theta[param] <= 0:
                        continue
                    d = p_o / theta[param]
                    if (k, c) in column_of:
                        i = column_of[(k, c)]
                        row[i] = row.get(i, 0.0) + d
                    for i in last_of.get((k, c), ()):
                        row[i] = row.get(i, 0.0) - d
            rows += by_successor.values()
        # JᵀJ is block diagonal over the nodes that share a row (a null direction never
        # leaves its block), so each block of two or more nodes is solved on its own: a
        # model with one probabilistic per (state, action) has no block to solve, and its
        # 10⁴ columns never make a 10⁴ × 10⁴ matrix.
        parent = list(range(len(nodes)))

        def root(k: int) -> int:
            while parent[k] != k:
                parent[k] = parent[parent[k]]
                k = parent[k]
            return k

        for row in rows:
            ks = {columns[i][0] for i in row}
            first = min(ks, default=None)
            for k in ks:
                if first is not None:
                    parent[root(k)] = root(first)
        blocks: dict[int, list[int]] = {}
        for i, (k, _, _) in enumerate(columns):
            blocks.setdefault(root(k), []).append(i)
        spans: list[frozenset[int]] = []
        for block in blocks.values():
            if len({columns[i][0] for i in block}) < 2:
                continue
            at = {i: j for j, i in enumerate(block)}
            gram = np.zeros((len(block), len(block)))  # JᵀJ, summed row by row
            for row in rows:
                if not row or next(iter(row)) not in at:
                    continue
                dense = np.zeros(len(block))
                for i, v in row.items():
                    dense[at[i]] = v
                gram += np.outer(dense, dense)
            eigenvalues, vectors = np.linalg.eigh(gram)  # ascending
            null = eigenvalues <= 1e-12 * max(float(eigenvalues.max(initial=0.0)), 1e-300)
            for vector in vectors[:, null].T:
                involved = frozenset(columns[block[i]][0]
                                     for i in np.flatnonzero(np.abs(vector) > 1e-6))
                if len(involved) > 1 and involved not in spans:
                    spans.append(involved)
        notes = []
        for involved in spans:
            where = ", ".join(f"{nodes[k].span.line}:{nodes[k].span.column}"
                              for k in sorted(involved))
            notes.append(f"the probabilistic effects at {where} are not identified by these "
                         "data: some combination of their numbers changes no observed "
                         "outcome (their split leans on the prior)")
        return tuple(notes)

    def _means(self, counts: np.ndarray) -> np.ndarray:
        alpha = np.where(self.free, self.prior + counts, 0.0)
        totals = np.bincount(self.owner, weights=alpha, minlength=len(self.catalogue.nodes))
        return np.asarray(alpha / totals[self.owner])

    def run(self) -> tuple[list[np.ndarray], list[np.ndarray], int, bool]:
        """(expected counts, posterior means) per node, iterations, converged."""
        theta = np.where(self.free, 1.0, 0.0)
        theta = theta / np.bincount(self.owner, weights=theta)[self.owner]  # uniform start
        counts = self.fixed.copy()
        iterations, converged = 0, True
        if len(self.weights):
            converged = False
            for iterations in range(1, MAX_ITERATIONS + 1):
                with np.errstate(divide="ignore"):
                    log_theta = np.log(theta)
                log_p = np.bincount(self.choice_explanation, weights=log_theta[self.choice_param],
                                    minlength=len(self.explanation_transition))
                p = np.exp(log_p)
                total = np.bincount(self.explanation_transition, weights=p,
                                    minlength=len(self.weights))
                share = self.weights[self.explanation_transition] * np.divide(
                    p, total[self.explanation_transition],
                    out=np.zeros_like(p), where=total[self.explanation_transition] > 0)
                counts = self.fixed + np.bincount(self.choice_param,
                                                  weights=share[self.choice_explanation],
                                                  minlength=len(theta))
                new = self._means(counts)
                step = float(np.abs(new - theta).max(initial=0.0))
                theta = new
                if step < TOLERANCE:
                    converged = True
                    break
        else:
            theta = self._means(counts)
        per_counts = [counts[self.offset[k]:self.offset[k + 1]]
                      for k in range(len(self.catalogue.nodes))]
        per_theta = [theta[self.offset[k]:self.offset[k + 1]]
                     for k in range(len(self.catalogue.nodes))]
        self.theta, self.counts = theta, counts
        return per_counts, per_theta, iterations, converged

    def kept(self) -> np.ndarray:
        """Per parameter, the share of its information that the latent choices leave:
        complete-data variance over observed-data variance (Louis 1982: the observed
        information is the complete one less the variance of the complete-data score given
        the data), 1 where every transition has one explanation.  In the tangent space of
        each node's simplex, at the fitted numbers."""
        share = np.ones(len(self.free))
        if not len(self.weights):
            return share
        theta, counts = self.theta, self.counts
        columns: list[int] = []  # a free parameter per column, each node's last one left out
        last_of: dict[int, list[int]] = {}  # a node's last free parameter → its columns
        for node in self.catalogue.nodes:
            params = [int(self.offset[node.index] + c) for c in range(node.categories)
                      if self.free[self.offset[node.index] + c]]
            if len(params) < 2 or counts[params].sum() <= 0:
                continue
            last_of[params[-1]] = list(range(len(columns), len(columns) + len(params) - 1))
            columns += params[:-1]
        if not columns:
            return share
        column_of = {p: j for j, p in enumerate(columns)}
        a = self.prior + counts
        complete = np.diag([a[p] / theta[p] ** 2 for p in columns])
        for last, js in last_of.items():
            complete[np.ix_(js, js)] += a[last] / theta[last] ** 2
        # The complete-data score of each explanation, and its posterior weight.
        scores = np.zeros((len(self.explanation_transition), len(columns)))
        for e, param in zip(self.choice_explanation.tolist(), self.choice_param.tolist()):
            if param in column_of:
                scores[e, column_of[param]] += 1 / theta[param]
            for j in last_of.get(param, ()):
                scores[e, j] -= 1 / theta[param]
        log_p = np.bincount(self.choice_explanation, weights=np.log(theta[self.choice_param]),
                            minlength=len(self.explanation_transition))
        p = np.exp(log_p)
        total = np.bincount(self.explanation_transition, weights=p, minlength=len(self.weights))
        r = p / total[self.explanation_transition]
        w = self.weights[self.explanation_transition]
        mean = np.zeros((len(self.weights), len(columns)))
        np.add.at(mean, self.explanation_transition, r[:, None] * scores)
        missing = (scores * (w * r)[:, None]).T @ scores - (mean * self.weights[:, None]).T @ mean
        observed = complete - missing
        v_complete = np.linalg.inv(complete)
        values, vectors = np.linalg.eigh(observed)
        flat = values <= 1e-10 * max(float(values.max(initial=0.0)), 1e-300)
        inverse = np.where(flat, 0.0, 1 / np.where(flat, 1.0, values))
        for last, js in last_of.items():
            for j in js + [-1]:
                g = np.zeros(len(columns))
                if j >= 0:
                    g[j] = 1.0
                else:
                    g[js] = -1.0
                param = columns[j] if j >= 0 else last
                along = vectors.T @ g
                if np.abs(along[flat]).max(initial=0.0) > 1e-8 * np.abs(g).sum():
                    share[param] = 0.0  # the data do not fix it: the prior's width
                    continue
                observed_v = float(along @ (inverse * along))
                kept = float(g @ v_complete @ g) / observed_v if observed_v > 0 else 0.0
                share[param] = min(1.0, max(0.0, kept))
        return share


def label(catalogue: Catalogue, node: Node, category: int) -> str:
    number = catalogue.branch_number(node.index, category)
    if number is not None:
        return f"the branch at {number.line}:{number.col}"
    if category == len(node.probabilities):
        return f"no change of the probabilistic at {node.span.line}:{node.span.column}"
    return f"branch {category + 1} of the oneof at {node.span.line}:{node.span.column}"
