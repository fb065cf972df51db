"""io/sweep_table.py: a sweep's results file, one row per point. CSV rows are on disk as soon as
they are added, floats exactly (repr), status text kept apart from numbers; a rerun reads the
rows back, cuts a half-written last line, refuses a file of another study; `read_points`
reads a points CSV with file:line errors."""
from __future__ import annotations

import math

import pytest

from regshock_net.core.errors import RegshockError
from regshock_net.io.sweep_table import SweepTable, read_points

COLUMNS = ["c", "load.mean_power", "status", "error"]


def test_rows_are_written_at_once_exactly_and_read_back(tmp_path):
    path = tmp_path / "r.csv"
    t = SweepTable(path, COLUMNS)
    assert t.rows == [] and not t.parquet
    third = 1 / 3
    t.add({"c": 10.0, "load.mean_power": third, "status": "ok"})
    assert path.read_text().splitlines() == ["c,load.mean_power,status,error", f"10.0,{third!r},ok,"]
    t.add({"c": 20.0, "load.mean_power": math.nan, "status": "error", "error": "=bad"})
    t.close()
    back = SweepTable(path, COLUMNS).rows
    assert back[0] == {"c": 10.0, "load.mean_power": third, "status": "ok", "error": ""}
    assert back[1]["c"] == 20.0 and math.isnan(back[1]["load.mean_power"])
    assert back[1]["error"] == "=bad"                     # escaped for spreadsheets on disk, read back as is
    assert "'=bad" in path.read_text()


def test_close_rewrites_in_point_order_and_a_partial_line_is_dropped(tmp_path):
    path = tmp_path / "r.csv"
    t = SweepTable(path, COLUMNS)
    rows = [{"c": float(c), "load.mean_power": 2.0 * c, "status": "ok", "error": ""} for c in (1, 2, 3)]
    for r in (rows[2], rows[0], rows[1]):
        t.add(r)
    t.close(ordered=rows)
    assert [line.split(",")[0] for line in path.read_text().splitlines()[1:]] == ["1.0", "2.0", "3.0"]
    with open(path, "a") as fh:
        fh.write("4.0,8.")                                   # killed mid-row
    assert [r["c"] for r in SweepTable(path, COLUMNS).rows] == [1.0, 2.0, 3.0]
    assert path.read_text().endswith("\n")
    with pytest.raises(RegshockError, match="holds another study"):
        SweepTable(path, ["k", "status", "error"])


def test_read_points(tmp_path):
    path = tmp_path / "points.csv"
    path.write_text("c, k\n10,1e3\n\n20,2000\n")
    assert read_points(path) == [{"c": 10.0, "k": 1000.0}, {"c": 20.0, "k": 2000.0}]
    for text, words in (("c,k\n1\n", ":2: 1 values for 2 parameters"), ("c\nx\n", ":2: values must be numbers"),
                        ("c\ninf\n", ":2: values must be finite"), ("c\n", "no points"),
                        (",k\n1,2\n", ":1: the first row must name the parameters")):
        path.write_text(text)
        with pytest.raises(RegshockError, match=words):
            read_points(path)
