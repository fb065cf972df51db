"""The results file of a sweep: one row per point, resumable.

CSV: each finished row is appended at once, a whole line or nothing (a write that fails, for a
full disk, a file size limit or a lost permission, is cut back to the last complete row), so an
interrupted or failed sweep leaves a valid file of the finished points; at the end the file is
rewritten in order (atomically), unless it already is. Parquet (pyarrow): rows are kept and
the file is rewritten atomically every few seconds and at the end; JSON the same, one
document {"provenance", "columns", "units", "data": {column: values}} (NaN as null). Floats
are written exactly (repr), so a rerun recognises the points already done. Units travel with
the data (io.tables): ``name [unit]`` CSV headers, Parquet field metadata, the JSON ``units``. What the file holds (its provenance,
io.study_files) is checked before a row is read: the sidecar FILE.meta.json of a CSV, the
schema metadata of a Parquet file.
"""
from __future__ import annotations

import contextlib
import csv
import io
import math
import os
import stat
import time
from typing import Mapping, Sequence

from ..core.errors import LimitError, RegshockError
from ..core.limits import MAX_LIST_ROWS, check_count
from ..core.names import check_label
from .files import atomic_output, write_error
from .quantity_units import header as unit_header, split_header
from .tables import UNIT_KEY, pyarrow as _pyarrow, spreadsheet_safe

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
    error); the rows already there (from an interrupted or earlier run) are read first.

    With `provenance` (io.study_files) the file must hold the same study to be resumed: a file
    of another study, or one without a provenance record, is refused (RegshockError, one line)
    unless `overwrite`, which starts empty and replaces the file only at a complete ``close``.
    A CSV's provenance is the sidecar FILE.meta.json, written before the table's first row."""

    def __init__(self, path: str | os.PathLike, columns: Sequence[str], provenance: Mapping | None = None,
                 overwrite: bool = False, units: Mapping[str, str] | None = None):
        self.path = os.fspath(path)
        self.columns = list(columns)
        self.units = {c: u for c, u in (units or {}).items() if c in self.columns and u}
        self.provenance = dict(provenance) if provenance is not None else None
        self.json = self.path.lower().endswith(".json")
        self.parquet = self.path.lower().endswith(".parquet")
        self.csv = not (self.json or self.parquet)
        if self.parquet:
            _pyarrow()
        exists = os.path.exists(self.path) and (not self.csv or os.path.getsize(self.path) > 0)
        self.overwrite = overwrite and exists       # a new file is written as it goes, as always
        self.rows: list[dict] = []
        if exists and not overwrite:
            if self.provenance is not None:
                self._check_provenance()
            self.rows = self._read()
        self.existing = len(self.rows)          # rows read from the file
        self._fd = None
        self._size = 0
        self._dirty = False
        self._last_flush = time.monotonic()
        if self.provenance is not None and self.csv and not exists and not overwrite:
            from .study_files import write_sidecar
            write_sidecar(self.path, self.provenance)       # before the table has a row

    # --- reading -----------------------------------------------------------------------------
    def _check_provenance(self) -> None:
        from .study_files import PARQUET_KEY, difference, loads, read_sidecar
        if self.parquet:
            pa = _pyarrow()
            try:
                meta = pa.parquet.read_schema(self.path).metadata or {}
            except Exception as exc:  # noqa: BLE001
                raise RegshockError(f"cannot read '{self.path}' to resume the sweep: {exc}") from None
            old = loads(meta.get(PARQUET_KEY))
        elif self.json:
            old = self._json_document().get("provenance")
        else:
            old = read_sidecar(self.path)
        why = difference(self.path, old, self.provenance)
        if why:
            raise RegshockError(why)

    def _json_document(self) -> dict:
        """The JSON file's document (a RegshockError when it is not one of a sweep)."""
        import json
        try:
            with open(self.path, encoding="utf-8") as fh:
                doc = json.load(fh)
        except OSError as exc:
            raise RegshockError(f"cannot resume '{self.path}': {exc.strerror}") from None
        except (ValueError, UnicodeDecodeError):
            raise RegshockError(f"cannot resume '{self.path}': it is not a JSON file of a sweep") from None
        if not isinstance(doc, dict) or not isinstance(doc.get("data"), dict):
            raise RegshockError(f"cannot resume '{self.path}': it is not a JSON file of a sweep (no \"data\")")
        return doc

    def _read(self) -> list[dict]:
        if self.json:
            doc = self._json_document()
            self._check_header(list(doc["data"]))
            data = doc["data"]
            n = min((len(v) for v in data.values() if isinstance(v, list)), default=0)
            return [{c: _from_json(data[c][i], c) for c in self.columns} for i in range(n)]
        if self.parquet:
            pa = _pyarrow()
            try:
                table = pa.parquet.read_table(self.path)
            except Exception as exc:  # noqa: BLE001
                raise RegshockError(f"cannot read '{self.path}' to resume the sweep: {exc}") from None
            self._check_header(table.column_names)
            return table.to_pylist()
        try:
            self._drop_partial_line()
            with open(self.path, newline="", encoding="utf-8") as fh:
                reader = csv.reader(fh)
                header = next(reader, None)
                if header is None:
                    return []
                self._check_header(header)
                names = [split_header(h)[0] for h in header]
                return [{c: _parse(v, c) for c, v in zip(names, line)} for line in reader if len(line) == len(header)]
        except OSError as exc:
            raise RegshockError(f"cannot resume '{self.path}': {exc.strerror}") from None
        except (UnicodeDecodeError, csv.Error):
            raise RegshockError(f"cannot resume '{self.path}': it is not a CSV file of a sweep") from None

    def _check_header(self, header: Sequence[str]) -> None:
        if [split_header(h)[0] for h in header] != self.columns:
            raise RegshockError(f"'{self.path}' holds another study (columns {', '.join(header)}); give another "
                                f"--out or --overwrite to start again")

    def _drop_partial_line(self) -> None:
        """A run killed while writing may leave half a row: cut it off (a file that is
        complete is only read, so a read-only one of a finished study can be read)."""
        with open(self.path, "rb") as fh:
            data = fh.read()
        if data and not data.endswith(b"\n"):
            with open(self.path, "rb+") as fh:
                fh.truncate(data.rfind(b"\n") + 1)

    def writable(self) -> None:
        """RegshockError (one line) now, before anything is computed, when rows cannot be added."""
        if self.overwrite or self.parquet or self.json or not os.path.exists(self.path):
            return
        try:
            os.close(os.open(self.path, os.O_WRONLY | os.O_APPEND))
        except OSError as exc:
            raise RegshockError(f"cannot add rows to '{self.path}': {exc.strerror}; its {self.existing} rows are "
                                f"unchanged (make it writable, or give another --out)") from None

    # --- writing -----------------------------------------------------------------------------
    def add(self, row: Mapping) -> None:
        """Record one finished row (written to disk at once for CSV, unless overwriting)."""
        row = {c: row.get(c, "") for c in self.columns}
        self.rows.append(row)
        self._dirty = True
        if self.overwrite:
            return
        if self.parquet or self.json:
            if time.monotonic() - self._last_flush > PARQUET_EVERY:
                self._write_whole(self.rows)
            return
        if self._fd is None:
            self._open()
        self._append([_cell(row[c]) for c in self.columns], len(self.rows) - 1)

    def _open(self) -> None:
        try:
            self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
            self._size = os.fstat(self._fd).st_size
        except OSError as exc:
            raise self._fault(exc, len(self.rows) - 1) from None
        if self._size == 0:
            self._append(self._header(), 0)

    def _append(self, cells: Sequence[str], complete: int) -> None:
        """One line, whole or not at all: a failed write is cut back to the last complete row."""
        buf = io.StringIO()
        csv.writer(buf).writerow(cells)
        data = buf.getvalue().encode("utf-8")
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._fd, view):]
        except OSError as exc:
            with contextlib.suppress(OSError):
                os.ftruncate(self._fd, self._size)
            raise self._fault(exc, complete) from None
        self._size += len(data)

    def _fault(self, exc: OSError, complete: int) -> RegshockError:
        """io.files.write_error's line, and what is kept: the rows written whole."""
        return RegshockError(f"{write_error(self.path, exc).message}; its {complete} complete rows are kept: "
                             f"rerun the same command to resume")

    def close(self, ordered: Sequence[Mapping] | None = None) -> None:
        """Finish: rewrite in `ordered` order when given (a complete run), else keep what is there
        (overwriting: the old file is left as it was)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        if ordered is None:
            if (self.parquet or self.json) and not self.overwrite and self._dirty:
                self._write_whole(self.rows)
            return
        rows = list(ordered)
        if not self.overwrite and not self._dirty and _same_rows(rows, self.rows):
            return                              # nothing new, already in order: the file is left alone
        if self.overwrite and self.csv and self.provenance is not None:
            from .study_files import remove_sidecar
            remove_sidecar(self.path)           # the old table is never left beside the new sidecar
        if self.parquet or self.json:
            self._write_whole(rows)
        else:
            try:
                with atomic_output(self.path, ".csv") as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
                    w = csv.writer(fh)
                    w.writerow(self._header())
                    for r in rows:
                        w.writerow([_cell(r.get(c, "")) for c in self.columns])
            except RegshockError as exc:
                if not self._dirty:
                    return              # only to sort rows all there (a read-only file): left as it is
                kept = "the old file is unchanged" if self.overwrite else \
                    f"its {len(self.rows)} rows are kept in the order they finished"
                raise RegshockError(f"{exc.message}; {kept}: rerun the same command to finish") from None
        if self.overwrite and self.csv and self.provenance is not None:
            from .study_files import write_sidecar
            write_sidecar(self.path, self.provenance)

    def _header(self) -> list[str]:
        """The CSV header: ``name [unit]`` where the unit is known, spreadsheet-safe."""
        return [spreadsheet_safe(unit_header(c, self.units.get(c, ""))) for c in self.columns]

    def _write_whole(self, rows: Sequence[Mapping]) -> None:
        if self.parquet:
            self._write_parquet(rows)
            return
        import json
        doc = {"provenance": self.provenance, "columns": self.columns, "units": self.units,
               "data": {c: [_to_json(r.get(c)) for r in rows] for c in self.columns}}
        with atomic_output(self.path, ".json") as tmp, open(tmp, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, allow_nan=False)
            fh.write("\n")
        self._last_flush = time.monotonic()

    def _write_parquet(self, rows: Sequence[Mapping]) -> None:
        pa = _pyarrow()
        data = {c: [r.get(c) for r in rows] for c in self.columns}
        table = pa.table(data)
        table = table.cast(pa.schema([f.with_metadata({UNIT_KEY: self.units[f.name].encode()})
                                      if f.name in self.units else f for f in table.schema],
                                     metadata=table.schema.metadata))
        if self.provenance is not None:
            from .study_files import PARQUET_KEY, dumps
            table = table.replace_schema_metadata({**(table.schema.metadata or {}), PARQUET_KEY: dumps(self.provenance)})
        with atomic_output(self.path, ".parquet") as tmp:
            pa.parquet.write_table(table, tmp)
        self._last_flush = time.monotonic()


def _same_rows(a: Sequence[Mapping], b: Sequence[Mapping]) -> bool:
    """Equal rows in equal order (nan equal to nan)."""
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        for k in set(x) | set(y):
            u, v = x.get(k), y.get(k)
            if u != v and not (isinstance(u, float) and isinstance(v, float) and math.isnan(u) and math.isnan(v)):
                return False
    return True


def _to_json(value):
    """A cell as JSON: a finite float as is, NaN and infinities as null, text as text."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _from_json(value, column: str):
    if column in STATUS_COLUMNS:
        return "" if value is None else str(value)
    return math.nan if value is None else float(value)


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
