"""Tables written to files: a result's time series as CSV, Parquet or JSON, chosen by the file's
suffix (``TABLE_SUFFIXES``; any other is an error). Units travel with the data: ``name [unit]``
CSV headers, a ``unit`` (and ``quantity``) entry in each Parquet field's metadata, a ``units``
map in JSON. Every file is written atomically: no partial file is left on failure."""
from __future__ import annotations

import csv
import json
import math
import os
from typing import Mapping, Sequence

import numpy as np

from ..analyses.results import Result
from ..core.errors import RegshockError
from .files import atomic_output
from .quantity_units import header, quantity_unit

TABLE_SUFFIXES = (".csv", ".parquet", ".json")
UNIT_KEY, QUANTITY_KEY, TABLE_KEY = b"unit", b"quantity", b"regshock"


def spreadsheet_safe(cell: str) -> str:
    """A text cell a spreadsheet will not run as a formula: one that starts with =, +, -, @
    (or a tab or carriage return) gets a leading apostrophe."""
    return "'" + cell if cell[:1] in ("=", "+", "-", "@", "\t", "\r") else cell


def table_format(path: str | os.PathLike, suffixes: Sequence[str] = TABLE_SUFFIXES) -> str:
    """'csv', 'parquet' or 'json' from the suffix of `path` (case aside); a RegshockError naming
    the formats for any other."""
    suffix = os.path.splitext(os.fspath(path))[1].lower()
    if suffix not in suffixes:
        raise RegshockError(f"cannot write '{os.fspath(path)}': "
                            f"{'unknown suffix ' + repr(suffix) if suffix else 'no suffix'}; a table is "
                            f"{' or '.join(suffixes)}")
    return suffix[1:]


def write_table(path: str | os.PathLike, columns: Mapping[str, Sequence], units: Mapping[str, str],
                quantities: Mapping[str, str] | None = None, about: Mapping | None = None) -> None:
    """Write `columns` {name: values} in the format `path`'s suffix names, with each column's
    unit (`units`; a column without one has none) and, in Parquet and JSON, `about` (what the
    table is: the model, the analysis)."""
    fmt = table_format(path)
    quantities = quantities or {}
    if fmt == "csv":
        _write_csv(path, columns, units)
    elif fmt == "parquet":
        _write_parquet(path, columns, units, quantities, about or {})
    else:
        doc = {**(about or {}), "columns": list(columns), "units": {n: units[n] for n in columns if units.get(n)},
               "data": {n: [_json_number(v) for v in np.asarray(col, float)] for n, col in columns.items()}}
        with atomic_output(path, ".json") as tmp, open(tmp, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, allow_nan=False)
            fh.write("\n")


def _json_number(v: float) -> float | None:
    """A finite float as is; NaN (a floating node) and infinities as null (JSON has none)."""
    return float(v) if math.isfinite(v) else None


def _write_csv(path, columns: Mapping[str, Sequence], units: Mapping[str, str]) -> None:
    names = list(columns)
    with atomic_output(path, ".csv") as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([spreadsheet_safe(header(c, units.get(c, ""))) for c in names])
        for row in np.column_stack([np.asarray(columns[c], float) for c in names]):
            w.writerow([f"{v:.12g}" for v in row])


def _write_parquet(path, columns: Mapping[str, Sequence], units: Mapping[str, str], quantities: Mapping[str, str],
                   about: Mapping) -> None:
    pa = pyarrow()
    fields = [pa.field(n, pa.float64(), metadata={UNIT_KEY: units.get(n, "").encode(),
                                                  QUANTITY_KEY: quantities.get(n, "").encode()}) for n in columns]
    table = pa.table([pa.array(np.asarray(c, float)) for c in columns.values()],
                     schema=pa.schema(fields, metadata={TABLE_KEY: json.dumps(dict(about)).encode()}))
    with atomic_output(path, ".parquet") as tmp:
        pa.parquet.write_table(table, tmp)


def pyarrow():
    """pyarrow with its parquet module, or a RegshockError saying how to install it."""
    try:
        import pyarrow as pa
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise RegshockError("writing .parquet needs pyarrow: pip install 'regshock_net[tables]' (or use .csv)") from None
    return pa


def write_result(result: Result, path: str | os.PathLike, names: Sequence[str] | None = None) -> None:
    """Write the time series of `result` (SI units, a column per quantity, `t` first) as the
    suffix of `path` says: .csv, .parquet or .json."""
    table_format(path)
    data = result.series(names)
    model = result.model
    labels = {n: quantity_unit(model, n) for n in data}
    w = result.window
    about = {"model": model.network.name, "analysis": result.analysis, "t_end": result.t_end, "window": [w.t0, w.t1]}
    write_table(path, data, {n: u for n, (_, u) in labels.items()}, {n: q for n, (q, _) in labels.items()}, about)


def write_csv(result: Result, path: str | os.PathLike, names: Sequence[str] | None = None) -> None:
    """Write the time series of `result` to CSV (``write_result`` for a .csv name): headers
    ``name [unit]``, spreadsheet-safe; the cells are numbers."""
    data = result.series(names)
    _write_csv(path, data, {n: quantity_unit(result.model, n)[1] for n in data})
