"""issue 22 item 5: on a cache hit, `regshock check` and `regshock simulate` (with --set, --t-end,
--json) import neither sympy nor pint, and print what the cold run printed, the JSON field by
field (numbers to 1e-12 of their size). One process runs every command cold (an empty cache),
a second one runs them again on what the first left in the cache."""
from __future__ import annotations

import json
import math
import os
import random
import subprocess
import sys

import pytest

from regshock_net.cli.common import plain_seconds
from regshock_net.core.errors import RegshockError
from regshock_net.core.units import to_si

from helpers import MODELS, ROOT

COMMANDS = [["check", "mmr_rig_torque.yaml", "--json"],
            ["simulate", "mmr_rig_torque.yaml", "--t-end", "2", "--average-from", "1", "--json"],
            ["simulate", "mmr_rig_torque.yaml", "--set", "c_e=2 N*m*s/rad", "--t-end", "1"],
            ["check", "quarter_car_2dof_mmr.yaml"],
            ["simulate", "quarter_car_2dof_mmr.yaml", "--t-end", "0.2 s", "--json"],
            ["simulate", "rectifier_bridge.yaml", "--set", "R_L=2", "--json"]]
RUN = """import contextlib, io, json, sys
from regshock_net.cli import main
out = []
for argv in json.loads(sys.argv[1]):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(argv)
    out.append([code, buf.getvalue()])
print(json.dumps({"out": out, "heavy": sorted(m for m in ("sympy", "pint", "numba") if m in sys.modules)}))
"""


def _run(commands, cache) -> dict:
    env = dict(os.environ, REGSHOCK_CACHE_DIR=str(cache))
    done = subprocess.run([sys.executable, "-c", RUN, json.dumps(commands)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout)


def _same(a, b, where="") -> None:
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            _same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert a == b or (math.isnan(a) and math.isnan(b)) or abs(a - b) <= 1e-12 * max(abs(a), abs(b)), where
    else:
        assert a == b, where


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    cache = tmp_path_factory.mktemp("lean_cache")
    commands = [[argv[0], str(MODELS / argv[1]), *argv[2:]] for argv in COMMANDS]
    return _run(commands, cache), _run(commands, cache)


def test_a_cached_run_imports_neither_sympy_nor_pint(runs):
    cold, cached = runs
    assert "sympy" in cold["heavy"] and "pint" in cold["heavy"]          # the cold run needs them (mm, the road)
    assert cached["heavy"] == []


@pytest.mark.parametrize("i", range(len(COMMANDS)), ids=[" ".join(c[:2]) for c in COMMANDS])
def test_a_cached_run_prints_what_the_cold_run_printed(runs, i):
    (code, cold), (code2, cached) = runs[0]["out"][i], runs[1]["out"][i]
    assert code == code2 == 0
    if "--json" in COMMANDS[i]:
        _same(json.loads(cold), json.loads(cached))
    else:
        assert cold == cached and cold.strip()


def test_plain_times_read_as_to_si_reads_them():
    rng = random.Random(22)
    texts = ["10", "9.5", " 2 ", "0.25 s", "0.1 s", "0.3", "1e3", "3.0e-1 s", "20 s", "0", "0.0 s", "1e-300",
             "123456789012345678901234567890"]
    for _ in range(3000):
        digits = "".join(rng.choice("0123456789") for _ in range(rng.randint(1, 20)))
        cut = rng.randint(1, len(digits))
        text = digits[:cut] + ("." + digits[cut:] if cut < len(digits) else "")
        texts.append(text + (f"e{rng.randint(-40, 40)}" if rng.random() < 0.4 else "") + rng.choice(["", "", " s"]))
    read = 0
    for text in texts:
        try:
            expected = to_si(text, "s")
        except RegshockError:
            expected = None                          # the full path words the error
        got = plain_seconds(text)
        assert got is None and expected is None or got == expected, text
        read += got is not None
    assert read > 0.9 * len(texts)
    for text in ("200 ms", "1 min", "-1", "1e999 s", "1e999", "ten", ".5", "1.", "2*3"):
        assert plain_seconds(text) is None, text
