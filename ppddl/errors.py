"""Errors and diagnostics: one root exception, located messages with a caret."""

from __future__ import annotations

from dataclasses import dataclass

from btsynth.errors import BtsynthError
from ppddl.ast import Span

__all__ = ["BtsynthError", "Diagnostic", "PPDDLError", "excerpt"]


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """A located finding of the parser or checker.

    `path` is set when the span lies in another file than the one checked: a problem's
    finding at the place in its domain's file that reads a value the problem lacks.
    """

    severity: str  # "error" | "warning"
    message: str
    span: Span | None
    path: str | None = None

    def render(self, path: str, source: str | None = None) -> str:
        """Return `path:line:col: severity: message`, the source line and a caret.

        `source` is the text of `path`; for a diagnostic of another file (`self.path`) it is
        not shown, since it is not the text the span points into.
        """
        if self.path is not None and self.path != path:
            path, source = self.path, None
        if self.span is None:
            return f"{path}: {self.severity}: {self.message}"
        head = f"{path}:{self.span.line}:{self.span.column}: {self.severity}: {self.message}"
        if source is None:
            return head
        return head + "\n" + excerpt(source, self.span)


def excerpt(source: str, span: Span) -> str:
    """Return the line of `span` and a caret under it, as a compiler shows them (reading
    that line only: a file may be large)."""
    if not 0 <= span.start <= len(source):
        return ""
    first = source.rfind("\n", 0, span.start) + 1  # Lark counts lines by "\n" only
    last = source.find("\n", span.start)
    text = source[first:last if last >= 0 else len(source)]
    column = span.start - first
    if len(text) > 160:  # machine-written files have very long lines
        start = max(0, column - 60)
        text = text[start:start + 160]
        column -= start
    line = "".join(c if c.isprintable() or c == "\t" else "?" for c in text.rstrip())
    column = min(column, len(line))
    width = 1
    if span.end > span.start and (last < 0 or span.end <= last):
        width = max(1, min(span.end - span.start, len(line) - column))
    pad = "".join("\t" if c == "\t" else " " for c in line[:column])
    return f"    {line}\n    {pad}{'^' * width}"


class PPDDLError(BtsynthError):
    """A located error in a PPDDL file: `path:line:col: error: message`."""

    def __init__(self, message: str, span: Span | None = None, path: str = "",
                 source: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.span = span
        self.path = path
        self.source = source

    def located(self, path: str, source: str | None) -> PPDDLError:
        """Return this error with its file and text filled in where they are missing."""
        return PPDDLError(self.message, self.span, self.path or path,
                          self.source if self.source is not None else source)

    def __str__(self) -> str:
        return Diagnostic("error", self.message, self.span).render(
            self.path or "<input>", self.source)
