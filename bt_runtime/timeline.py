"""A simulation as a picture: what was true, and what the robot did, tick by tick.

`timeline(steps)` returns SVG text: one row per atom that was ever true (grey while true),
one row per action ticked, coloured by the tree's status that tick (green: finished, blue:
RUNNING, red: failed, light grey: skipped), and the root's status along the bottom, over a
time axis in seconds, with a legend.  Plain SVG, no scripts, byte-identical for the same
steps.  A window (`start`, `end`, in seconds) draws part of a run; a run too long for
`max_width` is drawn in columns of several ticks each (an action shown where it ran in any
of them, an atom where it held for most), so that an hour-long session fits a page and
stays small.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from xml.sax.saxutils import escape

from bt_runtime.spec import TreeError
from bt_runtime.world import Step

COLOURS = {"SUCCESS": "#4caf50", "RUNNING": "#2196f3", "FAILURE": "#e53935", "IDLE": "#bdbdbd",
           "SKIPPED": "#e0e0e0"}
TRUE = "#9e9e9e"
ROW, GAP, CHAR = 18, 10, 7  # row height, section gap, label width per character (px)
MAX_WIDTH = 2000  # px: a longer run is drawn in columns of several ticks


def timeline(steps: Sequence[Step], title: str = "", *, start: float | None = None,
             end: float | None = None, max_width: int = MAX_WIDTH) -> str:
    """The SVG text of a timeline of `steps` (as `bt_runtime.world.run` returns them),
    from `start` to `end` seconds (the whole run by default), at most `max_width` px wide."""
    steps = [s for s in steps if (start is None or s.time >= start - 1e-9)
             and (end is None or s.time <= end + 1e-9)]
    if not steps:
        raise TreeError(f"no tick between {start if start is not None else 0:g} s and "
                        f"{end if end is not None else 0:g} s")
    atoms = sorted({a for step in steps for a in step.true_atoms})
    actions = list(dict.fromkeys(a for step in steps for a in step.actions))
    labels = atoms + actions + ["tree"]
    left = 12 + CHAR * max((len(label) for label in labels), default=4)
    cell = max(2, min(24, 1200 // max(1, len(steps))))
    if left + cell * len(steps) + 16 > max_width:
        return _columns(steps, title, atoms, actions, left, max_width)
    out, rows_top, status_top = _frame(title, atoms, actions, left + cell * len(steps) + 16)

    def label(y: int, text: str) -> None:
        out.append(f'<text x="{left - 8}" y="{y + ROW - 5}" text-anchor="end">'
                   f'{escape(text)}</text>')

    def cells(y: int, colours: list[str | None], what: list[str]) -> None:
        for i, colour in enumerate(colours):
            if colour is not None:
                out.append(f'<rect x="{left + i * cell}" y="{y + 2}" width="{cell}" '
                           f'height="{ROW - 4}" fill="{colour}"><title>tick {steps[i].tick}: '
                           f'{escape(what[i])}</title></rect>')

    for r, atom in enumerate(atoms):
        y = rows_top["atoms"] + r * ROW
        label(y, atom)
        cells(y, [TRUE if atom in step.true_atoms else None for step in steps],
              [f"{atom} true" for _ in steps])
    for r, action in enumerate(actions):
        y = rows_top["actions"] + r * ROW
        label(y, action)
        cells(y, [COLOURS[str(step.status)] if action in step.actions else None
                  for step in steps], [f"{action}, tree {step.status}" for step in steps])
    label(status_top, "tree")
    cells(status_top, [COLOURS[str(step.status)] for step in steps],
          [str(step.status) for step in steps])
    axis = status_top + ROW + 6
    out.append(f'<line x1="{left}" y1="{axis}" x2="{left + cell * len(steps)}" y2="{axis}" '
               f'stroke="black"/>')
    every = max(1, -(-48 // cell))  # a time label at most every 48 px
    for i in range(0, len(steps), every):
        x = left + i * cell
        out.append(f'<line x1="{x}" y1="{axis}" x2="{x}" y2="{axis + 4}" stroke="black"/>')
        out.append(f'<text x="{x}" y="{axis + 16}" text-anchor="middle">'
                   f'{steps[i].time:.1f} s</text>')
    x, y = 12, axis + 30
    for text, colour in (("true", TRUE), ("action finished", COLOURS["SUCCESS"]),
                         ("running", COLOURS["RUNNING"]), ("failed", COLOURS["FAILURE"])):
        out.append(f'<rect x="{x}" y="{y}" width="12" height="12" fill="{colour}"/>')
        out.append(f'<text x="{x + 16}" y="{y + 10}">{text}</text>')
        x += 28 + CHAR * len(text)
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _frame(title: str, atoms: list[str], actions: list[str], drawn: int
           ) -> tuple[list[str], dict[str, int], int]:
    """The picture's opening (size, background, title) and where its rows start."""
    top = 34 if title else 12
    rows_top = {"atoms": top, "actions": top + len(atoms) * ROW + (GAP if atoms else 0)}
    status_top = rows_top["actions"] + len(actions) * ROW + (GAP if actions else 0)
    height = status_top + ROW + 58
    width = max(drawn, 24 + CHAR * len(title), 420)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="Helvetica, Arial, sans-serif" '
           f'font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>']
    if title:
        out.append(f'<text x="12" y="20" font-size="14">{escape(title)}</text>')
    return out, rows_top, status_top


def _columns(steps: Sequence[Step], title: str, atoms: list[str], actions: list[str],
             left: int, max_width: int) -> str:
    """A long run: 2-px columns of `per` ticks each; equal neighbouring columns drawn as
    one rectangle."""
    columns = max(1, (max_width - left - 16) // 2)
    per = -(-len(steps) // columns)
    groups = [steps[i:i + per] for i in range(0, len(steps), per)]
    out, rows_top, status_top = _frame(title, atoms, actions, left + 2 * len(groups) + 16)
    period = steps[1].time - steps[0].time if len(steps) > 1 else 0.1

    def label(y: int, text: str) -> None:
        out.append(f'<text x="{left - 8}" y="{y + ROW - 5}" text-anchor="end">'
                   f'{escape(text)}</text>')

    def row(y: int, what: str, colour_of: list[str | None]) -> None:
        i = 0
        while i < len(colour_of):
            j = i
            while j + 1 < len(colour_of) and colour_of[j + 1] == colour_of[i]:
                j += 1
            if colour_of[i] is not None:
                first, last = groups[i][0], groups[j][-1]
                out.append(f'<rect x="{left + 2 * i}" y="{y + 2}" width="{2 * (j - i + 1)}" '
                           f'height="{ROW - 4}" fill="{colour_of[i]}"><title>{escape(what)}, '
                           f'{first.time:.1f}–{last.time + period:.1f} s</title></rect>')
            i = j + 1

    def most(values: list[str | None]) -> str | None:
        counted = Counter(values).most_common()
        best = max(n for _, n in counted)
        return next(v for v, n in counted if n == best)

    for r, atom in enumerate(atoms):
        y = rows_top["atoms"] + r * ROW
        label(y, atom)
        row(y, f"{atom} true", [most([TRUE if atom in s.true_atoms else None for s in g])
                                for g in groups])
    for r, action in enumerate(actions):
        y = rows_top["actions"] + r * ROW
        label(y, action)
        row(y, action, [most([COLOURS[str(s.status)] for s in g if action in s.actions]
                             or [None]) for g in groups])
    label(status_top, "tree")
    row(status_top, "tree", [most([COLOURS[str(s.status)] for s in g]) for g in groups])
    axis = status_top + ROW + 6
    out.append(f'<line x1="{left}" y1="{axis}" x2="{left + 2 * len(groups)}" y2="{axis}" '
               f'stroke="black"/>')
    every = 40  # a time label every 80 px
    for i in range(0, len(groups), every):
        x = left + 2 * i
        out.append(f'<line x1="{x}" y1="{axis}" x2="{x}" y2="{axis + 4}" stroke="black"/>')
        out.append(f'<text x="{x}" y="{axis + 16}" text-anchor="middle">'
                   f'{groups[i][0].time:.0f} s</text>')
    x, y = 12, axis + 30
    legend = (("true", TRUE), ("action finished", COLOURS["SUCCESS"]),
              ("running", COLOURS["RUNNING"]), ("failed", COLOURS["FAILURE"]),
              (f"each column: {per} ticks (an action: when it ran in any; an atom, the tree: "
               "what held for most)", None))
    for text, colour in legend:
        if colour is not None:
            out.append(f'<rect x="{x}" y="{y}" width="12" height="12" fill="{colour}"/>')
            x += 16
        out.append(f'<text x="{x}" y="{y + 10}">{escape(text)}</text>')
        x += 12 + CHAR * len(text)
    out.append("</svg>")
    return "\n".join(out) + "\n"
