"""A results directory as a table."""

from __future__ import annotations

import os

import pandas as pd

from . import _islands

COLUMNS = [
    "arm",
    "run",
    "position",
    "fitness",
    "trials",
    "protocol",
    "births",
    "episodes",
    "final_episodes",
]


def load(dir: str | os.PathLike[str]) -> pd.DataFrame:
    """The finished runs of a results directory (from ``run`` or ``islands run``), one row
    per (arm, run, position): the final best's ``fitness`` there (a mean over ``trials``
    fresh trials), with the run's ``protocol``, ``births`` and ``episodes`` (of evolution;
    ``final_episodes`` of the final evaluation on top)."""
    rows = _islands.results(os.fspath(dir))
    return pd.DataFrame(rows, columns=COLUMNS)
