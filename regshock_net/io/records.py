"""Measured records as CSV files: read (with file:line in every error), write atomically, and
plot a fit (measured against fitted over time).

A record file has a header row naming the columns, ``t`` [s] and quantities named as
``simulate`` names them (``load_cell.flow``, ``load.across``, ``x.x``; a unit after the name,
``load_cell.flow [N]``, as ``simulate --out`` writes it, is allowed), then one row of numbers
per sample, in SI units. Blank lines and lines starting with '#' are skipped.
"""
from __future__ import annotations

import csv
import io
import os
from typing import Mapping, Sequence

import numpy as np

from ..analyses.identification_records import TIME, Record, RecordError
from ..core.errors import LimitError, RegshockError
from ..core.limits import MAX_RECORD_LINES
from ..core.names import check_label
from .files import atomic_output, is_number
from .quantity_units import split_header
from .yaml_reader import decode_text, read_file_bytes

MAX_RECORD_BYTES = 256 * 1024 * 1024


def read_record(path: str | os.PathLike) -> Record:
    """A Record from a CSV file; RecordError at file:line for a missing 't' column, a row of
    the wrong length, a cell that is not a number, NaN, or unsorted times.

    The samples are parsed in C (``_parse_fast``: pandas for a large body where it is
    installed, else numpy) when the body after the header holds only rows of numbers; any
    other body (comments, blank lines, a bad cell) is read row by row (``_parse_rows``), which
    names the line at fault."""
    path = os.fspath(path)
    try:
        raw = read_file_bytes(path, MAX_RECORD_BYTES, what="record")
    except RegshockError as exc:
        raise RecordError(exc.message) from None
    head = _header(raw)
    if head is not None:
        header_line, header, start = head
        names = [split_header(h.strip())[0] for h in header]        # 'load.flow [N]' is load.flow
        _check_header(path, header_line, names)
        data = _parse_fast(raw, start, len(names))
        if data is not None:          # one sample a line: the line count follows from the rows
            _check_lines(path, header_line + data.shape[0] - (0 if raw.endswith(b"\n") else 1))
            return _record(path, names, data, header_line + 1 + np.arange(data.shape[0]))
    _check_lines(path, raw.count(b"\n"))
    try:
        text = decode_text(raw, path, what="record")
    except RegshockError as exc:
        raise RecordError(exc.message) from None
    return _record(path, *_parse_rows(path, text))


def _record(path: str, names: list[str], data: np.ndarray, lines: np.ndarray) -> Record:
    cols = {n: data[:, j] for j, n in enumerate(names)}
    t = cols.pop(TIME)
    return Record(t, cols, source=path, lines=lines)


def _kept(row: list[str]) -> bool:
    """A CSV row that holds something: not blank, not a '#' comment."""
    return bool(row) and any(c.strip() for c in row) and not row[0].lstrip().startswith("#")


_OTHER_BREAKS = "\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"     # line breaks for str.splitlines, not for a CSV parser
PANDAS_BYTES = 4 << 20      # a body this long is parsed by pandas where installed (its import costs ~0.3 s)


def _header(raw: bytes) -> tuple[int, list[str], int] | None:
    """(line number, cells, offset of the next line) of the first kept row, for a file whose
    lines end in '\n' or '\r\n' only (as ``str.splitlines`` numbers them); None otherwise (or
    without a kept row, or where it is not UTF-8)."""
    if b"\r" in raw and raw.count(b"\r") != raw.count(b"\r\n"):
        return None
    pos, number = 0, 0
    while pos < len(raw):
        end = raw.find(b"\n", pos)
        end = len(raw) if end < 0 else end
        number += 1
        try:
            line = raw[pos:end].decode("utf-8").rstrip("\r")
        except UnicodeDecodeError:
            return None
        if any(ch in line for ch in _OTHER_BREAKS):
            return None
        row = next(csv.reader([line]), [])
        if _kept(row):
            return number, row, end + 1
        pos = end + 1
    return None


def _parse_fast(raw: bytes, start: int, n_columns: int) -> np.ndarray | None:
    """The samples of a body, raw[start:], made only of rows of n_columns numbers, one per
    line (ASCII, no blank or comment line, no quote, no other line break), parsed in C:
    (rows, n_columns) floats equal to float() of each cell; None for any other body (then
    ``_parse_rows`` says where). Both parsers refuse a row of another length; pandas (na_filter
    off) refuses a blank line too, numpy skips it, so its rows are counted against the lines.
    The body is not copied for pandas (a 57 MB copy costs a tenth of the parse)."""
    if start >= len(raw) or not (raw.isascii() or raw[start:].isascii()):
        return None
    if any(raw.find(ch.encode(), start) >= 0 for ch in '#"' + _OTHER_BREAKS[:5]):
        return None
    try:
        data = _pandas_parse(raw, start) if len(raw) - start >= PANDAS_BYTES else None
        if data is None:
            body = raw[start:]
            data = np.loadtxt(io.StringIO(body.decode("ascii")), delimiter=",", comments=None, ndmin=2, dtype=float)
            if data.shape[0] != body.count(b"\n") + (0 if body.endswith(b"\n") else 1):
                return None         # a blank line numpy skipped
    except ValueError:
        return None
    if data.shape[0] == 0 or data.shape[1] != n_columns or np.isnan(data).any():
        return None                 # no sample, a short row, a NaN: read row by row
    return data


def _pandas_parse(raw: bytes, start: int) -> np.ndarray | None:
    """pandas' C parser on raw[start:] (every cell a float, none missing), or None without
    pandas."""
    try:
        import pandas as pd
    except ImportError:
        return None
    stream = io.BytesIO(raw)              # shares raw's buffer
    stream.seek(start)
    try:
        frame = pd.read_csv(stream, header=None, dtype=float, na_filter=False, skip_blank_lines=False, engine="c")
    except (ValueError, pd.errors.ParserError, pd.errors.EmptyDataError):
        raise ValueError("not a table of numbers") from None
    return frame.to_numpy(dtype=float)


def _parse_rows(path: str, text: str) -> tuple[list[str], np.ndarray, np.ndarray]:
    """(names, samples, their line numbers) row by row; RecordError at the first row at fault."""
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines())) if _kept(r)]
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
    return names, data, np.array([line for line, _ in rows[1:]], dtype=int)


def _check_lines(path: str, newlines: int) -> None:
    """LimitError for a record of more than MAX_RECORD_LINES line ends (its bytes are bounded
    by MAX_RECORD_BYTES before they are read)."""
    if newlines > MAX_RECORD_LINES:
        raise LimitError(f"{path}: the record has more than {MAX_RECORD_LINES:,} lines, the limit of a "
                         f"record; cut it to the window to fit (docs/reference.md, Limits and safety)")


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
