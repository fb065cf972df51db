"""Measured records as CSV files: read (with file:line in every error), write atomically, and
plot a fit (measured against fitted over time).

A record file has a header row naming the columns, ``t`` [s] and quantities named as
``simulate`` names them (``load_cell.flow``, ``load.across``, ``x.x``; a unit after the name,
``load_cell.flow [N]``, as ``simulate --out`` writes it, is allowed), then one row of numbers
per sample, in SI units. Blank lines and lines starting with '#' are skipped.
"""
from __future__ import annotations

import csv
import os
import stat
from typing import Mapping, Sequence

import numpy as np

from ..analyses.identification_records import TIME, Record, RecordError
from ..core.errors import LimitError, RegshockError
from ..core.limits import MAX_RECORD_LINES
from ..core.names import check_label
from .files import atomic_output, is_number
from .quantity_units import split_header
from .yaml_reader import read_text_file

MAX_RECORD_BYTES = 256 * 1024 * 1024


def read_record(path: str | os.PathLike) -> Record:
    """A Record from a CSV file; RecordError at file:line for a missing 't' column, a row of
    the wrong length, a cell that is not a number, NaN, or unsorted times."""
    path = os.fspath(path)
    _check_lines(path)
    try:
        text = read_text_file(path, MAX_RECORD_BYTES, what="record")
    except RegshockError as exc:
        raise RecordError(exc.message) from None
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines()))
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not rows:
        raise RecordError(f"{path}: the record is empty; it needs a header row (t, quantities...) and samples")
    header_line, header = rows[0]
    names = [split_header(h.strip())[0] for h in header]        # 'load.flow [N]' is load.flow
    _check_header(path, header_line, names)
    data = np.empty((len(rows) - 1, len(names)))
    for k, (line, row) in enumerate(rows[1:]):
        if len(row) != len(names):
            raise RecordError(f"{len(row)} cells but the header has {len(names)} ({', '.join(names)})",
                              file=path, line=line)
        for j, cell in enumerate(row):
            try:
                data[k, j] = float(cell)
            except ValueError:
                raise RecordError(f"column '{names[j]}': {cell.strip()[:40]!r} is not a number",
                                  file=path, line=line) from None
    lines = np.array([line for line, _ in rows[1:]])
    cols = {n: data[:, j] for j, n in enumerate(names)}
    t = cols.pop(TIME)
    return Record(t, cols, source=path, lines=lines)


def _check_lines(path: str) -> None:
    """Refuse a record of more than MAX_RECORD_LINES lines, counted as a stream before it is
    read (a pipe or device is left to read_text_file, which refuses it unread)."""
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            return
        lines = 0
        with open(path, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                lines += chunk.count(b"\n")
                if lines > MAX_RECORD_LINES:
                    raise LimitError(f"{path}: the record has more than {MAX_RECORD_LINES:,} lines, the limit of a "
                                     f"record; cut it to the window to fit (docs/reference.md, Limits and safety)")
    except OSError:
        return                      # read_text_file says why


def _check_header(path: str, line: int, names: list[str]) -> None:
    for n in names:
        try:
            check_label(n, "column") if n else None
        except RegshockError as exc:
            raise RecordError(exc.message, file=path, line=line) from None
    if all(is_number(n) for n in names):
        raise RecordError("the first row holds numbers; a record starts with a header row naming the columns "
                          "(t, load_cell.flow, ...)", file=path, line=line)
    if TIME not in names:
        raise RecordError(f"no time column 't' in the header ({', '.join(names)}); name the time column 't' "
                          f"(seconds)", file=path, line=line)
    empty = [j + 1 for j, n in enumerate(names) if not n]
    if empty:
        raise RecordError(f"header column {empty[0]} has no name", file=path, line=line)
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise RecordError(f"column '{dup[0]}' appears twice in the header", file=path, line=line)



def write_record(path: str | os.PathLike, times: np.ndarray, columns: Mapping[str, np.ndarray]) -> None:
    """Write a record CSV (t first, then `columns`) atomically, 12 significant digits."""
    names = [TIME, *columns]
    data = np.column_stack([np.asarray(times, float), *[np.asarray(v, float) for v in columns.values()]])
    with atomic_output(path, ".csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in data:
            w.writerow([f"{v:.12g}" for v in row])


def plot_fit(result, path: str, title: str | None = None, dpi: float | None = None, units=None) -> None:
    """Measured (points) against fitted (line) over time, one panel per quantity, with the
    residual below each; written atomically (needs matplotlib)."""
    from .plotting import _pyplot, axis_label, save_figure
    plt = _pyplot()
    qs: Sequence[str] = result.quantities
    fig, axes = plt.subplots(2 * len(qs), 1, figsize=(9, 3.4 * len(qs) + 0.6), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": [3, 1] * len(qs)})
    t = result.times
    for k, q in enumerate(qs):
        ax, ax_r = axes[2 * k, 0], axes[2 * k + 1, 0]
        ax.plot(t, result.measured[q], ".", ms=2.5, color="0.45", label=f"measured {q}")
        ax.plot(t, result.fitted[q], "-", lw=1.3, color="C3", label="fitted")
        ax.set_ylabel(axis_label(q, (units or {}).get(q, "")))
        ax.legend(fontsize=8, loc="upper right")
        ax.grid(True, alpha=0.3)
        ax_r.plot(t, result.measured[q] - result.fitted[q], ".", ms=2, color="C0")
        ax_r.set_ylabel(axis_label("residual", (units or {}).get(q, "")))
        ax_r.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fitted = ", ".join(f"{n} = {e.value:.4g} ± {e.stderr:.2g}" for n, e in result.parameters.items())
    fig.suptitle(title or f"{result.model}: {fitted}", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi)
    plt.close(fig)
