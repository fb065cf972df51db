"""Small helpers and paths shared by the tests (importable from every test folder: tests/conftest.py
puts tests/ on sys.path)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

import regshock_net as rn
from regshock_net.components import Gear, SpragClutch

TESTS = Path(__file__).resolve().parent        # tests/
ROOT = TESTS.parent                            # the repository
MODELS = ROOT / "models"                       # the shipped netlists
THESIS_CASES = TESTS / "reference" / "thesis_cases.json"   # the independent values of the thesis cases
NETLISTS = TESTS / "netlists"                  # the tests' own netlists (hostile/, switching/, ...)


def close(got, expected, rel, scale=None):
    """|got - expected| <= rel * scale elementwise (scale: max |expected| by default)."""
    got, expected = np.asarray(got, float), np.asarray(expected, float)
    assert np.all(np.isfinite(got)), f"non-finite values: {got}"
    s = np.max(np.abs(expected)) if scale is None else scale
    err = np.max(np.abs(got - expected))
    assert err <= rel * s, f"max error {err:.3e} > {rel:.1e} * {s:.3e}"


def add_mmr(net: rn.Network, w_in: str, w_out: str, primitives: bool) -> None:
    """An MMR from w_in to w_out: the shipped macro, or built from gears and sprag clutches."""
    from regshock_net.components import Mmr
    if primitives:
        net.add(Gear("plus", [w_in, "ground", "a", "ground"], r=1),
                SpragClutch("c_plus", ["a", w_out]),
                Gear("minus", [w_in, "ground", "b", "ground"], r=-1),
                SpragClutch("c_minus", ["b", w_out]))
    else:
        net.add(Mmr("rectifier", [w_in, "ground", w_out, "ground"]))


def csv_rows(text: str) -> list[dict]:
    """The rows of a CSV text (a header, then rows) keyed by column name, each header's
    ' [unit]' (as regshock writes them) taken off: written here, not with regshock's reader."""
    import csv
    import re
    lines = text.splitlines()
    header = [re.sub(r"\s*\[[^\[\]]*\]\Z", "", h) for h in next(csv.reader(lines[:1]), [])]
    return [dict(zip(header, row)) for row in csv.reader(lines[1:])]
