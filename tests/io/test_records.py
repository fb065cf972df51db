"""io/records.py, read_record (issue 22, item 6): the samples parsed in C (pandas for a large
body, numpy otherwise) equal the csv module's cells through float(), line numbers included,
and every refused record still names its file and line, whichever parser read it."""
from __future__ import annotations

import csv

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.identification_records import RecordError
from regshock_net.io import records

pytest.importorskip("pandas")


def _expected(text: str) -> tuple[list[str], np.ndarray, list[int]]:
    """(names, samples, line numbers) by the csv module and float(): the reference."""
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines()))
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    names = [c.strip() for c in rows[0][1]]
    return names, np.array([[float(c) for c in r] for _, r in rows[1:]]), [n for n, _ in rows[1:]]


def _check(path, text: str) -> None:
    rec = rn.read_record(path)
    names, data, lines = _expected(text)
    got = np.column_stack([rec.times] + [rec.columns[n] for n in names if n != "t"])
    want = np.column_stack([data[:, names.index("t")]] + [data[:, j] for j, n in enumerate(names) if n != "t"])
    assert np.array_equal(got, want)                      # bit for bit
    assert rec.lines.tolist() == lines


def _samples(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([np.arange(n) * 1e-3, rng.normal(size=n) * 10.0 ** rng.integers(-8, 8, n),
                            rng.normal(size=n)])


def _csv(data: np.ndarray, header: str = "t,load_cell.flow,load.across", head: str = "", sep: str = "\n",
         fmt: str = "{:.17g}") -> str:
    body = sep.join(",".join(fmt.format(v) for v in row) for row in data)
    return head + header + sep + body + sep


SMALL = {
    "plain": _csv(_samples(50)),
    "crlf and a comment block before the header": _csv(_samples(30), head="# rig 3\n# 2026-12-24\n\n", sep="\r\n"),
    "spaces around cells, short digits": _csv(_samples(20), header=" t , load_cell.flow , load.across ",
                                               fmt=" {:.6g} "),
    "two samples": _csv(_samples(2)),
    "no newline at the end": _csv(_samples(5)).rstrip("\n"),
    "comments and blank lines among the samples": _csv(_samples(6)).replace("\n", "\n# note\n\n", 2),
    "quoted cells": '"t","load_cell.flow","load.across"\n"0","1.5","2"\n"0.1",2.5,3\n',
}


@pytest.mark.parametrize("case", list(SMALL))
def test_small_records_equal_the_csv_module_through_float(tmp_path, case):
    path = tmp_path / "r.csv"
    path.write_text(SMALL[case], newline="")
    _check(path, SMALL[case])


@pytest.mark.parametrize("parser", ["pandas", "numpy"])
def test_a_large_record_equals_the_csv_module_bit_for_bit(tmp_path, monkeypatch, parser):
    text = _csv(_samples(120_000, seed=3))
    assert len(text) > records.PANDAS_BYTES
    if parser == "numpy":
        monkeypatch.setattr(records, "_pandas_parse", lambda raw, start: None)
    path = tmp_path / "big.csv"
    path.write_text(text)
    _check(path, text)


def _broken(lines: list[str], k: int, cell: str | None = None, row: str | None = None) -> str:
    out = list(lines)
    if row is not None:
        out[k] = row
    else:
        parts = out[k].split(",")
        parts[1] = cell
        out[k] = ",".join(parts)
    return "\n".join(out) + "\n"


FAULTS = {                                     # (change to line 1 + k, words of the message)
    "not a number": (dict(cell="1.2.3"), "is not a number"),
    "empty cell": (dict(cell=""), "is not a number"),
    "short row": (dict(row="0.5,1"), "2 cells but the header has 3"),
    "long row": (dict(row="0.5,1,2,3"), "4 cells but the header has 3"),
    "NaN": (dict(cell="nan"), "is nan (not a finite number)"),
    "time out of order": (dict(row="-1,0,0"), "t"),
}


@pytest.mark.parametrize("size", [200, 120_000])
@pytest.mark.parametrize("fault", list(FAULTS))
def test_a_refused_record_names_its_line(tmp_path, size, fault):
    lines = _csv(_samples(size, seed=5)).splitlines()
    k = size * 3 // 4
    change, words = FAULTS[fault]
    path = tmp_path / "bad.csv"
    path.write_text(_broken(lines, k, **change))
    with pytest.raises(RecordError) as err:
        rn.read_record(path)
    assert err.value.one_line().startswith(f"{path}:{k + 1}: "), err.value.one_line()
    assert words in err.value.one_line()


def test_blank_and_comment_lines_in_a_large_body_keep_the_line_numbers(tmp_path):
    lines = _csv(_samples(120_000, seed=7)).splitlines()
    lines[100:100] = ["", "# pause"]
    text = "\n".join(lines) + "\n"
    path = tmp_path / "gaps.csv"
    path.write_text(text)
    _check(path, text)
