"""A GoBot run as a JSON log (DESIGN §9) and as a picture: pure functions returning text.

`log_json(run)`: a header (the world's parameters, the child, the rate and duration, and
whatever the caller adds: seed, tree, condition) and one record per tick with `tick`,
`time`, `true_atoms`, `actions`, `status`, `robot {x, y, theta}`, `child {x, y}` (true
positions, m and rad), `tracked` (the overhead tracker's frame number and centroids, from
which the atoms were sensed), `cues` (bubbles / lights / sounds on), `drive`,
`child_state` (walking or resting, and toward what) and `steps_walked` (the child's step
count so far).  The table mock reads it back (`--states`), as it reads any simulate log.

`run_svg(run)`: the play space from above — walls, mats, toys, both paths coloured by the
action running at each tick (robot solid, child dashed), the interaction zones around the
robot's last position — above the timeline of `bt_runtime.timeline`.  Both are
byte-identical for the same run.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from xml.sax.saxutils import escape

from bt_runtime.mocks.gobot import GobotRun
from bt_runtime.timeline import timeline
from bt_runtime.world import Step
from btsynth.precision import json_text

PALETTE = {
    "(follow)": "#1e88e5", "(keep-away)": "#8e24aa", "(bubbles)": "#00acc1",
    "(lights)": "#fdd835", "(sounds)": "#fb8c00", "(keep-away-bubbles)": "#5e35b1",
    "(follow-sounds)": "#e53935", "(bubbles-lights-sounds)": "#43a047",
    "(drive-forward)": "#6d4c41", "(turn-away)": "#f06292",
}
EXTRA = ("#00897b", "#c0ca33", "#3949ab", "#d81b60", "#7cb342", "#546e7a")
IDLE_COLOUR = "#9e9e9e"
SCALE, MARGIN = 110.0, 28  # px per metre, px around the floor
Px = Callable[[float, float], str]  # floor (m) → SVG "x,y"


def log_json(run: GobotRun, meta: Mapping[str, object] | None = None) -> str:
    """The run as JSON text: a header, then one record per tick, one per line."""
    header: dict[str, object] = {"world": "gobot", "hz": run.hz, "seconds": run.seconds,
                                 "ticks": len(run.steps)}
    header.update(meta or {})
    header["child"] = run.child.as_json()
    header["params"] = run.world.as_json()
    head = json_text(header, indent=None)
    rows = ",\n".join(json_text(step.as_json(), indent=None) for step in run.steps)
    return f'{{"header": {head},\n"steps": [\n{rows}\n]}}\n'


def colours(steps: Sequence[Step]) -> dict[str, str]:
    """A colour per action that ran, the paper's eight and the baseline's fixed."""
    out: dict[str, str] = {}
    extra = iter(EXTRA * (1 + len(steps)))
    for step in steps:
        for action in step.actions:
            if action not in out:
                out[action] = PALETTE.get(action) or next(extra)
    return out


def run_svg(run: GobotRun, title: str = "", labels: Mapping[str, str] | None = None, *,
            start: float | None = None, end: float | None = None) -> str:
    """SVG text: the play space from above with both paths, above the timeline.
    `labels` (abbreviation → PPDDL form) shortens the legend to the paper's names."""
    world, steps = run.world, run.steps
    shown = {form: short for short, form in (labels or {}).items()}
    palette = colours(steps)
    width_m, height_m = world.space.width, world.space.height
    top = 34 if title else 10
    floor_w, floor_h = width_m * SCALE, height_m * SCALE
    legend_x = MARGIN * 2 + floor_w
    legend_w = 30 + 7 * max([len(shown.get(a, a)) for a in palette] + [18])
    plan_w = int(legend_x + legend_w)
    plan_h = int(top + floor_h + 2 * MARGIN)

    def px(x: float, y: float) -> str:  # y grows upward on the floor, downward in SVG
        return f"{MARGIN + x * SCALE:.1f},{top + MARGIN + (height_m - y) * SCALE:.1f}"

    out: list[str] = []
    if title:
        out.append(f'<text x="12" y="22" font-size="14">{escape(title)}</text>')
    x0, y0 = MARGIN, top + MARGIN
    out.append(f'<rect x="{x0}" y="{y0}" width="{floor_w:.1f}" height="{floor_h:.1f}" '
               f'fill="#fafafa" stroke="black" stroke-width="3"/>')
    mat = world.space.mat
    for i in range(1, world.space.mats_x):
        out.append(f'<line x1="{x0 + i * mat * SCALE:.1f}" y1="{y0}" '
                   f'x2="{x0 + i * mat * SCALE:.1f}" y2="{y0 + floor_h:.1f}" stroke="#e0e0e0"/>')
    for j in range(1, world.space.mats_y):
        out.append(f'<line x1="{x0}" y1="{y0 + j * mat * SCALE:.1f}" x2="{x0 + floor_w:.1f}" '
                   f'y2="{y0 + j * mat * SCALE:.1f}" stroke="#e0e0e0"/>')
    for toy in world.space.toys:
        bx0, by0, bx1, by1 = toy.box
        corner = px(bx0, by1).split(",")
        out.append(f'<rect x="{corner[0]}" y="{corner[1]}" width="{(bx1 - bx0) * SCALE:.1f}" '
                   f'height="{(by1 - by0) * SCALE:.1f}" fill="#d7ccc8" stroke="#8d6e63">'
                   f'<title>{escape(toy.name)}</title></rect>')
        cx, cy = px((bx0 + bx1) / 2, (by0 + by1) / 2).split(",")
        out.append(f'<text x="{cx}" y="{float(cy) + 4:.1f}" text-anchor="middle" '
                   f'font-size="10">{escape(toy.name)}</text>')
    if steps:
        last = steps[-1].state or {}
        robot = last.get("robot", {})
        if isinstance(robot, dict):
            cx, cy = px(float(robot["x"]), float(robot["y"])).split(",")
            out.append(f'<clipPath id="floor"><rect x="{x0}" y="{y0}" width="{floor_w:.1f}" '
                       f'height="{floor_h:.1f}"/></clipPath>')
            for radius, name in ((world.sensing.dsi, "DSI"), (world.sensing.sp, "SI")):
                out.append(f'<circle cx="{cx}" cy="{cy}" r="{radius * SCALE:.1f}" fill="none" '
                           f'stroke="#bdbdbd" stroke-dasharray="2,3" clip-path="url(#floor)">'
                           f'<title>{name} boundary around the robot at the end, {radius} m'
                           f'</title></circle>')
    for body, dash, stroke in (("robot", "", 3.0), ("child", ' stroke-dasharray="5,3"', 1.6)):
        out.extend(_path(steps, body, palette, px, dash, stroke))
    out.extend(_markers(steps, px, world.robot.radius, world.population.radius))
    y = top + MARGIN
    for text, style in (("robot", ""), ("child", ' stroke-dasharray="5,3"')):
        out.append(f'<line x1="{legend_x}" y1="{y + 6}" x2="{legend_x + 22}" y2="{y + 6}" '
                   f'stroke="black" stroke-width="2"{style}/>')
        out.append(f'<text x="{legend_x + 28}" y="{y + 10}">{text}</text>')
        y += 18
    for action, colour in list(palette.items()) + [("no action", IDLE_COLOUR)]:
        out.append(f'<rect x="{legend_x}" y="{y}" width="22" height="10" fill="{colour}"/>')
        out.append(f'<text x="{legend_x + 28}" y="{y + 10}">{escape(shown.get(action, action))}'
                   f'</text>')
        y += 18
    plan_h = max(plan_h, y + 10)
    below = timeline(steps, start=start, end=end)
    size = re.match(r'<svg [^>]*width="(\d+)" height="(\d+)"', below)
    tl_w, tl_h = (int(size.group(1)), int(size.group(2))) if size else (0, 0)
    width, height = max(plan_w, tl_w), plan_h + tl_h
    nested = below.replace("<svg ", f'<svg x="0" y="{plan_h}" ', 1)
    head = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
            f'viewBox="0 0 {width} {height}" font-family="Helvetica, Arial, sans-serif" '
            f'font-size="12">\n<rect width="{width}" height="{height}" fill="white"/>')
    return "\n".join([head, *out, nested.rstrip("\n"), "</svg>"]) + "\n"


def _path(steps: Sequence[Step], body: str, palette: Mapping[str, str], px: Px,
          dash: str, stroke: float) -> list[str]:
    """Polylines of `body`'s path, one per run of ticks with the same action."""
    out: list[str] = []
    points: list[str] = []
    colour = None
    for step in steps:
        where = (step.state or {}).get(body)
        if not isinstance(where, dict):
            continue
        point = px(float(where["x"]), float(where["y"]))
        now = palette[step.actions[-1]] if step.actions else IDLE_COLOUR
        if now != colour and points:
            points.append(point)  # join the runs
            out.append(_polyline(points, colour or IDLE_COLOUR, dash, stroke))
            points = []
        colour = now
        points.append(point)
    if len(points) > 1:
        out.append(_polyline(points, colour or IDLE_COLOUR, dash, stroke))
    return out


def _polyline(points: list[str], colour: str, dash: str, stroke: float) -> str:
    return (f'<polyline points="{" ".join(points)}" fill="none" stroke="{colour}" '
            f'stroke-width="{stroke}" stroke-linejoin="round"{dash}/>')


def _markers(steps: Sequence[Step], px: Px, robot_r: float, child_r: float) -> list[str]:
    """Open circles where the bodies started, filled where they ended (robot: heading)."""
    if not steps:
        return []
    out = []
    for step, fill in ((steps[0], "none"), (steps[-1], "black")):
        state = step.state or {}
        robot, child = state.get("robot"), state.get("child")
        if isinstance(robot, dict):
            x, y, theta = float(robot["x"]), float(robot["y"]), float(robot["theta"])
            cx, cy = px(x, y).split(",")
            hx, hy = px(x + robot_r * math.cos(theta), y + robot_r * math.sin(theta)).split(",")
            out.append(f'<circle cx="{cx}" cy="{cy}" r="{robot_r * SCALE:.1f}" fill="{fill}" '
                       f'fill-opacity="0.25" stroke="black"><title>robot '
                       f'{"start" if fill == "none" else "end"}</title></circle>')
            out.append(f'<line x1="{cx}" y1="{cy}" x2="{hx}" y2="{hy}" stroke="black" '
                       f'stroke-width="2"/>')
        if isinstance(child, dict):
            cx, cy = px(float(child["x"]), float(child["y"])).split(",")
            out.append(f'<circle cx="{cx}" cy="{cy}" r="{child_r * SCALE:.1f}" fill="{fill}" '
                       f'fill-opacity="0.25" stroke="black" stroke-dasharray="3,2"><title>child '
                       f'{"start" if fill == "none" else "end"}</title></circle>')
    return out
