"""Tables written to files: a result's time series as CSV."""
from __future__ import annotations

import csv
import os
from typing import Sequence

import numpy as np

from ..analyses.results import Result
from .files import atomic_output


def spreadsheet_safe(cell: str) -> str:
    """A text cell a spreadsheet will not run as a formula: one that starts with =, +, -, @
    (or a tab or carriage return) gets a leading apostrophe."""
    return "'" + cell if cell[:1] in ("=", "+", "-", "@", "\t", "\r") else cell


def write_csv(result: Result, path: str | os.PathLike, names: Sequence[str] | None = None) -> None:
    """Write the time series of `result` (SI units, a column per quantity) to CSV
    atomically: no partial file is left on failure. Headers are spreadsheet-safe; the
    cells are numbers."""
    data = result.series(names)
    cols = list(data)
    with atomic_output(path, ".csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([spreadsheet_safe(c) for c in cols])
        for row in np.column_stack([data[c] for c in cols]):
            w.writerow([f"{v:.12g}" for v in row])
