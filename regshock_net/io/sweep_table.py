"""The results file of a sweep: one row per point, resumable.

CSV: each finished row is appended and flushed at once, so an interrupted sweep leaves a valid
file of the finished points; at the end the file is rewritten in point order (atomically).
Parquet (pyarrow): rows are kept and the file is rewritten atomically every few seconds and at
the end. Floats are written exactly (repr), so a rerun recognises the points already done.
"""
from __future__ import annotations

import csv
import math
import os
import stat
import time
from typing import Mapping, Sequence

from ..core.errors import LimitError, RegshockError
from ..core.limits import MAX_LIST_ROWS, check_count
from ..core.names import check_label
from .files import atomic_output, write_error
from .tables import spreadsheet_safe

STATUS_COLUMNS = ("status", "error")
PARQUET_EVERY = 5.0            # s between parquet checkpoints


def _cell(value) -> str:
    if isinstance(value, float):
        return repr(value)
    return spreadsheet_safe(str(value))


def _parse(value: str, column: str):
    if column in STATUS_COLUMNS:
        return value[1:] if value[:1] == "'" else value
    try:
        return float(value)
    except ValueError:
        return math.nan


class SweepTable:
    """Rows of a sweep in `path` (.csv or .parquet) with `columns` (parameters, metrics, status,
    error); the rows already there (from an interrupted run) are read first."""

    def __init__(self, path: str | os.PathLike, columns: Sequence[str]):
        self.path = os.fspath(path)
        self.columns = list(columns)
        self.parquet = self.path.lower().endswith(".parquet")
        if self.parquet:
            _pyarrow()
        self.rows: list[dict] = self._read() if os.path.exists(self.path) else []
        self._fh = None
        self._last_flush = time.monotonic()

    # --- reading -----------------------------------------------------------------------------
    def _read(self) -> list[dict]:
        if self.parquet:
            pa = _pyarrow()
            try:
                table = pa.parquet.read_table(self.path)
            except Exception as exc:  # noqa: BLE001
                raise RegshockError(f"cannot read '{self.path}' to resume the sweep: {exc}") from None
            self._check_header(table.column_names)
            return table.to_pylist()
        self._drop_partial_line()
        with open(self.path, newline="") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            if header is None:
                return []
            self._check_header(header)
            return [{c: _parse(v, c) for c, v in zip(header, line)} for line in reader if len(line) == len(header)]

    def _check_header(self, header: Sequence[str]) -> None:
        if list(header) != self.columns:
            raise RegshockError(f"'{self.path}' holds another study (columns {', '.join(header)}); give another "
                                f"--out or delete it to start again")

    def _drop_partial_line(self) -> None:
        """A run killed while writing may leave half a row: cut it off."""
        with open(self.path, "rb+") as fh:
            data = fh.read()
            if data and not data.endswith(b"\n"):
                fh.truncate(data.rfind(b"\n") + 1)

    # --- writing -----------------------------------------------------------------------------
    def add(self, row: Mapping) -> None:
        """Record one finished row (written to disk at once for CSV)."""
        row = {c: row.get(c, "") for c in self.columns}
        self.rows.append(row)
        if self.parquet:
            if time.monotonic() - self._last_flush > PARQUET_EVERY:
                self._write_parquet(self.rows)
            return
        try:
            if self._fh is None:
                new = not os.path.exists(self.path) or os.path.getsize(self.path) == 0
                self._fh = open(self.path, "a", newline="")
                if new:
                    csv.writer(self._fh).writerow([spreadsheet_safe(c) for c in self.columns])
            csv.writer(self._fh).writerow([_cell(row[c]) for c in self.columns])
            self._fh.flush()
        except OSError as exc:            # a full disk, ulimit -f: one line, not a traceback
            raise write_error(self.path, exc) from None

    def close(self, ordered: Sequence[Mapping] | None = None) -> None:
        """Finish: rewrite in `ordered` order when given (a complete run), else keep what is there."""
        if self._fh is not None:
            fh, self._fh = self._fh, None
            try:
                fh.close()
            except OSError as exc:
                raise write_error(self.path, exc) from None
        rows = list(ordered) if ordered is not None else self.rows
        if self.parquet:
            self._write_parquet(rows)
        elif ordered is not None:
            with atomic_output(self.path, ".csv") as tmp, open(tmp, "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow([spreadsheet_safe(c) for c in self.columns])
                for r in rows:
                    w.writerow([_cell(r.get(c, "")) for c in self.columns])

    def _write_parquet(self, rows: Sequence[Mapping]) -> None:
        pa = _pyarrow()
        data = {c: [r.get(c) for r in rows] for c in self.columns}
        with atomic_output(self.path, ".parquet") as tmp:
            pa.parquet.write_table(pa.table(data), tmp)
        self._last_flush = time.monotonic()


def _pyarrow():
    try:
        import pyarrow
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise RegshockError("writing .parquet needs pyarrow: pip install 'regshock_net[tables]' (or use .csv)") from None
    return pyarrow


def read_points(path: str | os.PathLike) -> list[dict[str, float]]:
    """Points from a CSV with one column per parameter (a header row of names): a regular
    file (never a pipe or a device), read as a stream of at most MAX_LIST_ROWS rows."""
    path = os.fspath(path)
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode):
            raise RegshockError(f"cannot read '{path}': not a regular file (a points list is a CSV file)")
        fh = open(path, newline="", encoding="utf-8")
    except OSError as exc:
        raise RegshockError(f"cannot read '{path}': {exc.strerror}") from None
    try:
        with fh:
            _count_lines(path)
            return _read_points(path, csv.reader(fh))
    except UnicodeDecodeError:
        raise RegshockError(f"cannot read '{path}': it is not UTF-8 text") from None
    except csv.Error as exc:
        raise RegshockError(f"cannot read '{path}': {exc}") from None


def _count_lines(path: str) -> None:
    """Refuse a list of over MAX_LIST_ROWS rows, its lines counted as a stream before parsing."""
    lines = 0
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            lines += chunk.count(b"\n")
            if lines > MAX_LIST_ROWS + 1:
                raise LimitError(f"{path}: the points list has more than {MAX_LIST_ROWS:,} rows, the limit of a "
                                 f"study (docs/reference.md, Limits and safety)")


def _read_points(path: str, reader) -> list[dict[str, float]]:
    header = [h.strip() for h in next(reader, [])]
    if not header or not all(header):
        raise RegshockError(f"{path}:1: the first row must name the parameters, one per column")
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise RegshockError(f"{path}:1: column '{dup[0]}' appears twice in the header")
    for h in header:
        try:
            check_label(h, "column")
        except RegshockError as exc:
            raise RegshockError(exc.message, file=path, line=1) from None
    points = []
    for lineno, line in enumerate(reader, start=2):
        if not line or all(not c.strip() for c in line):
            continue
        if len(points) >= MAX_LIST_ROWS:
            check_count(len(points) + 1, MAX_LIST_ROWS, f"{path}:{lineno}: the number of points in the list")
        if len(line) != len(header):
            raise RegshockError(f"{path}:{lineno}: {len(line)} values for {len(header)} parameters")
        try:
            values = [float(c) for c in line]
        except ValueError:
            raise RegshockError(f"{path}:{lineno}: values must be numbers in SI units, got {line[:8]!r}"[:300]) from None
        if not all(math.isfinite(v) for v in values):
            raise RegshockError(f"{path}:{lineno}: values must be finite")
        points.append(dict(zip(header, values)))
    if not points:
        raise RegshockError(f"{path}: no points (one row per point after the header)")
    return points
