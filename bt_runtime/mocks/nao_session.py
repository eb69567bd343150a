"""The NAO storytelling session's rules: profile estimation, screens, and the session tree.

From Baraka et al. (../shared/papers/nao_prompting.txt): eq. (1) of §2.3, the screen rules
of §4.2, and Fig. 3's timeline, which `domains/nao_prompting_session.xml` writes as a
BT.CPP tree that runs the compiled prompting tree as its `Prompting` SubTree.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from bt_runtime.spec import Node, Tree, TreeError, rename

SCREENS = ("left", "right")
PROMPTING = "Prompting"  # the SubTree ID the session runs the compiled tree under


def _round(x: Fraction) -> int:
    """Round to the nearest integer, halves up (only eq. 1's rnd() of a mean of 1..5)."""
    return int((x + Fraction(1, 2)) // 1)


def estimate_level(samples: Sequence[int]) -> int:
    """Eq. (1): the rounded mean of the samples f_1..f_N; when that mean lies exactly
    half-way between two levels, the rounded mean of f_2..f_N, "given that [the first
    sample] is more prone to novelty factors" (§2.3).

    The paper writes the condition as "mean mod 2 = 0.5"; its prose ("an estimate lying
    exactly in the middle of two levels") and its example (3, 3, 2, 2 -> 2) read it as
    "mean mod 1 = 0.5", which is what is done here.  The mean of f_2..f_N is then never
    half-way itself (N is even, N - 1 odd), so rnd() never meets a tie."""
    if not samples:
        raise ValueError("eq. (1) needs at least one sample")
    if any(not isinstance(f, int) or not 1 <= f <= 5 for f in samples):
        raise ValueError(f"samples are levels 1-5, not {list(samples)}")
    mean = Fraction(sum(samples), len(samples))
    if len(samples) > 1 and mean - mean.numerator // mean.denominator == Fraction(1, 2):
        return _round(Fraction(sum(samples[1:]), len(samples) - 1))
    return _round(mean)


def main_screens(rng: np.random.Generator, n: int = 8) -> tuple[str, ...]:
    """The main phase's target screens: drawn uniformly among the sequences of `n` with
    as many left as right and never more than two in a row on the same screen (§4.2)."""
    valid = [s for s in itertools.product(SCREENS, repeat=n)
             if s.count("left") == n // 2 and s.count("right") == n - n // 2
             and not any(s[i] == s[i + 1] == s[i + 2] for i in range(n - 2))]
    return valid[int(rng.integers(len(valid)))]


def assessment_screens(first: str, n: int = 4) -> tuple[str, ...]:
    """The assessment's target screens: alternating, from the counterbalanced first."""
    other = SCREENS[1 - SCREENS.index(first)]
    return tuple(first if i % 2 == 0 else other for i in range(n))


def session_tree(session: Tree, prompting: Tree, path: str = "") -> Tree:
    """The session tree with `prompting`'s main tree as its `Prompting` SubTree (and the
    prompting document's other trees alongside); an error names `path`, the session's
    file."""
    used = {n.name for _, root in session.trees for n in root.walk() if n.kind == "SubTree"}
    if PROMPTING not in used:
        raise TreeError(f'the session tree has no <SubTree ID="{PROMPTING}"/> to run the '
                        f"prompting tree in", path)
    inner = rename(prompting, PROMPTING)
    own = [(i, r) for i, r in session.trees if i != PROMPTING]  # a placeholder is replaced
    clash = {i for i, _ in own} & {i for i, _ in inner.trees}
    if clash:
        raise TreeError(f"the session and the prompting tree both define "
                        f"{', '.join(sorted(clash))}", path)
    return Tree(tuple(own) + inner.trees, session.main,
                tuple(sorted(set(session.models) | set(inner.models))))


def leaves(tree: Tree) -> list[Node]:
    """Every leaf of every tree of the document, once per model ID and name."""
    seen: dict[tuple[str, str], Node] = {}
    for _, root in tree.trees:
        for node in root.walk():
            if node.is_leaf:
                seen.setdefault((node.tag, node.name), node)
    return list(seen.values())
