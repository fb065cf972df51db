"""Tables written to files: a result's time series as CSV."""
from __future__ import annotations

import csv
import os
from typing import Sequence

import numpy as np

from ..analyses.results import Result
from .files import atomic_output


def write_csv(result: Result, path: str | os.PathLike, names: Sequence[str] | None = None) -> None:
    """Write the time series of `result` (SI units, a column per quantity) to CSV
    atomically: no partial file is left on failure."""
    data = result.series(names)
    cols = list(data)
    with atomic_output(path, ".csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for row in np.column_stack([data[c] for c in cols]):
            w.writerow([f"{v:.12g}" for v in row])
