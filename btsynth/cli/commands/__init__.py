"""The commands of `btsynth`, one module each (or a few that share their work).

Each module's `register` adds its subcommands to the parser, with `run` set to the function
that runs them; a module imports what its commands need only when they run, so that the
parser (and `btsynth --help`) is built without loading scipy.
"""

from __future__ import annotations

import argparse
from typing import TypeAlias

Commands: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"
