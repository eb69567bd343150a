"""The worlds of `btsynth simulate --mock NAME`, one module each (`add_arguments`, `simulate`)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
"""The repository: the bundled models, trees and world files are under ROOT/domains."""


def shown(path: Path) -> str:
    """A bundled file by its place in the repository (the same in any checkout), any other
    file as given."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)
