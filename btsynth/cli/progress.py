"""Progress of long work on stderr, for people watching and for logs."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Meter:
    """Progress of long work on stderr: a line redrawn on a terminal; elsewhere (a log
    file, CI) a plain line now and then, once the work has taken a couple of seconds."""

    def __init__(self, stream: TextIO | None = None, quiet_for: float = 2.0) -> None:
        self.stream = sys.stderr if stream is None else stream  # the one of now, not of import
        self.live = self.stream.isatty()
        self.shown = False
        self.started = time.monotonic()
        self.quiet_for = quiet_for
        self.last_line = 0.0

    def states(self, count: int) -> None:
        self._show(f"states: {count:,}")

    def sweep(self, iteration: int, residual: float) -> None:
        if iteration % 5 == 0:
            self._show(f"solving: iteration {iteration}, residual {residual:.3g}")

    def orders(self, tried: int, budget: int) -> None:
        if tried % 10 == 0:
            self._show(f"searching the tree: {tried} of at most {budget} children priced")

    def reading(self, done: int, total: int) -> None:
        """Characters of a PPDDL file parsed, of `total` (a file under a million characters
        is read in well under a second, and said no more than "0.0 of 0.0 million")."""
        if total < 1_000_000:
            return
        self._show(f"reading: {done / 1e6:,.1f} of {total / 1e6:,.1f} million characters")

    def files(self, count: int, total: int) -> None:
        if count % 10 == 0:
            self._show(f"checking {count}/{total}")

    def progress(self, done: int, total: int, label: str) -> None:
        """`done` of `total` units of a study (`bt_study.design.Progress`): a bar on a
        terminal, a plain line now and then elsewhere."""
        from bt_study.design import progress_line
        self._show(progress_line(done, total, label, 30 if self.live else None))

    def _show(self, text: str) -> None:
        now = time.monotonic()
        if self.live:
            self.stream.write(f"\r\033[K{text}")
            self.shown = True
        elif now - self.started >= self.quiet_for and now - self.last_line >= self.quiet_for:
            self.stream.write(text + "\n")
            self.last_line = now
        else:
            return
        self.stream.flush()

    def done(self) -> None:
        if self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self.shown = False
