"""What one run of a tree may grow to (issue 26's budgets), in a module that imports
nothing, so that the command line can show the defaults without loading the engine.

Each limit is checked before what it counts grows, and its refusal names the `simulate`
option that lifts it (`--max-nodes`, `--max-ticks-per-tick`, `--max-steps`)."""

from __future__ import annotations

from dataclasses import dataclass

MAX_NODES = 100_000
"""Most runtime nodes a tree is built with, SubTrees expanded (each SubTree is a copy of
its tree, as in BT.CPP): a 3 KB file whose SubTrees double 30 times would be 2^31 nodes.
Real trees have hundreds; a node costs about 2 KB."""
MAX_TICKS_PER_TICK = 1_000_000
"""Most node ticks within one tick of the root: a `Repeat num_cycles="-1"` around a
child that succeeds at once loops inside one tick for ever (as in BT.CPP), and is refused
when it passes this count."""
MAX_KEPT_STEPS = 200_000
"""Most steps a run keeps in memory (a step with its trace costs about 1-4 KB): a longer
run is refused where its length is known before it starts (`bt_runtime.world.planned_ticks`),
and stopped with a message where it is not.  `bt_runtime.world.steps` streams a run of any
length instead."""


@dataclass(frozen=True)
class Limits:
    """The limits of one run: the runtime nodes of the tree with its SubTrees expanded,
    the node ticks within one tick of the root, and the steps a run keeps in memory."""

    nodes: int = MAX_NODES
    ticks_per_tick: int = MAX_TICKS_PER_TICK
    steps: int = MAX_KEPT_STEPS


LIMITS = Limits()
