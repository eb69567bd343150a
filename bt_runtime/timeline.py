"""A simulation as a picture: what was true, and what the robot did, tick by tick.

`timeline(steps)` returns SVG text: one row per atom that was ever true (grey while true),
one row per action ticked, coloured by the tree's status that tick (green: finished, blue:
RUNNING, red: failed), and the root's status along the bottom, over a time axis in seconds,
with a legend.  Plain
SVG, no scripts, byte-identical for the same steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from xml.sax.saxutils import escape

from bt_runtime.world import Step

COLOURS = {"SUCCESS": "#4caf50", "RUNNING": "#2196f3", "FAILURE": "#e53935", "IDLE": "#bdbdbd"}
TRUE = "#9e9e9e"
ROW, GAP, CHAR = 18, 10, 7  # row height, section gap, label width per character (px)


def timeline(steps: Sequence[Step], title: str = "") -> str:
    """The SVG text of a timeline of `steps` (as `bt_runtime.mocks.run` returns them)."""
    atoms = sorted({a for step in steps for a in step.true_atoms})
    actions = list(dict.fromkeys(a for step in steps for a in step.actions))
    labels = atoms + actions + ["tree"]
    left = 12 + CHAR * max((len(label) for label in labels), default=4)
    cell = max(2, min(24, 1200 // max(1, len(steps))))
    top = 34 if title else 12
    rows_top = {"atoms": top, "actions": top + len(atoms) * ROW + (GAP if atoms else 0)}
    status_top = rows_top["actions"] + len(actions) * ROW + (GAP if actions else 0)
    height = status_top + ROW + 58
    width = max(left + cell * len(steps) + 16, 24 + CHAR * len(title), 420)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="Helvetica, Arial, sans-serif" '
           f'font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>']
    if title:
        out.append(f'<text x="12" y="20" font-size="14">{escape(title)}</text>')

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
