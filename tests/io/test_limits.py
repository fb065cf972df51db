"""Bounded work, refused up front (issue 20 item 4, and item 6 where it touches these options):
a hostile corpus of study, design, record and netlist inputs, generated here (too big to commit,
or pipes), beside tests/netlists/hostile/.

Each case runs as ``python -m regshock_net ...`` in a fresh folder, all at once in one session
fixture, under an address-space cap of 2 GB and a 20 s kill (a hang fails), and must exit
non-zero with exactly one printable line on stderr (no traceback, no "internal error") that
names the limit or the culprit, print nothing on stdout, and leave the folder as it was. The
library's side: the same checks raise a typed RegshockError (LimitError where it is a limit)."""
from __future__ import annotations

import hashlib
import os
import resource
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pytest

from regshock_net.core import limits
from regshock_net.core.errors import AnalysisError, LimitError, ParameterError, RegshockError
from regshock_net.core.limits import check_road_size, check_workers
from regshock_net.io.netlist_checks import check_size

from helpers import NETLISTS, ROOT

BASE = (NETLISTS / "hostile" / "base_valid.yaml").read_text()
ADDRESS_SPACE = 2 * 1024 ** 3
KILL_AFTER = 20.0
ENV = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
SWEEP = ("sweep", "base.yaml", "--metric", "drag.mean_power")


# --- generated inputs -----------------------------------------------------------------------------

def _bomb_text() -> str:
    """A 3 KB netlist whose 40 subcircuits each use the next twice: 2^40 springs."""
    lines = ["regshock: 1", "subcircuits:",
             "  s0: {ports: [a], elements: [{name: k, type: spring, nodes: [a, ground], k: 1}]}"]
    lines += [f"  s{i}: {{ports: [a], elements: [{{name: u1, type: s{i - 1}, nodes: [a]}}, "
              f"{{name: u2, type: s{i - 1}, nodes: [a]}}]}}" for i in range(1, 41)]
    lines += ["elements:", "  - {name: body, type: mass, nodes: [x], m: 1}", "  - {name: bomb, type: s40, nodes: [x]}"]
    return "\n".join(lines) + "\n"


def _bomb(folder: Path) -> None:
    (folder / "bomb.yaml").write_text(_bomb_text())


def _chain(n: int) -> Callable[[Path], None]:
    def gen(folder: Path) -> None:
        lines = ["regshock: 1", "elements:",
                 "  - {name: push, type: force_source, nodes: [n0, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}"]
        for i in range(n // 2):
            lines.append(f"  - {{name: m{i}, type: mass, nodes: [n{i}], m: 1}}")
            lines.append(f"  - {{name: k{i}, type: spring, nodes: [n{i}, n{i + 1}], k: 100}}")
        (folder / f"chain{n}.yaml").write_text("\n".join(lines) + "\n")
    return gen


def _lines(name: str, header: str, rows: int, row: str) -> Callable[[Path], None]:
    def gen(folder: Path) -> None:
        with open(folder / name, "w") as fh:
            fh.write(header + "\n")
            fh.write((row + "\n") * rows)
    return gen


def _fifo(name: str) -> Callable[[Path], None]:
    return lambda folder: os.mkfifo(folder / name)


def _bytes(name: str, data: bytes) -> Callable[[Path], None]:
    return lambda folder: (folder / name).write_bytes(data)


def _catalogue(per_kind: int) -> Callable[[Path], None]:
    """The shipped catalogue with each kind of part repeated to `per_kind` entries."""
    def gen(folder: Path) -> None:
        import yaml
        from regshock_net.design.vehicle_design import DEFAULT_CATALOGUE
        data = yaml.safe_load(DEFAULT_CATALOGUE.read_text())
        for kind in ("lead_screws", "mmr_modules", "generators", "flywheels"):
            parts = data[kind]
            data[kind] = [{**parts[i % len(parts)], "name": f"{kind}-{i}"} for i in range(per_kind)]
        (folder / "big_catalogue.yaml").write_text(yaml.safe_dump(data))
        _spec(100.0)(folder)
    return gen


def _spec(length: float) -> Callable[[Path], None]:
    """The chapter 7 spec (models/design_spec_ch7.yaml) on an ISO 8608 road of `length` m."""
    def gen(folder: Path) -> None:
        text = (ROOT / "models" / "design_spec_ch7.yaml").read_text()
        road = "road:\n  amplitude: 100 mm\n  frequency: 1 Hz\n"
        assert road in text
        iso = f"road:\n  iso8608: {{class: C, speed: 20 m/s, length: {length:g} m}}\n"
        (folder / "spec.yaml").write_text(text.replace(road, iso))
    return gen


def _netlist(name: str, text: str) -> Callable[[Path], None]:
    return lambda folder: (folder / name).write_text(text)


ROAD_NETLIST = BASE.replace("  - {name: drag,", "  - {name: tyre, type: displacement_source, nodes: [y, ground], waveform: "
          "{shape: iso8608, road_class: C, speed: 20 m/s, length: 1e9 m}}\n"
          "  - {name: link, type: spring, nodes: [x, y], k: 1000}\n  - {name: drag,")

PARAMS = {"nfkc": "  ｃ0: 5 N*s/m\n", "cyrillic": "  с0: 5 N*s/m\n", "status": "  status: 1\n"}


@dataclass(frozen=True)
class Case:
    id: str
    args: tuple[str, ...]
    must: tuple[str, ...]                   # each must appear in the message
    setup: Callable[[Path], None] | None = None
    codes: tuple[int, ...] = (1,)


CASES = [
    Case("subcircuit_bomb", ("check", "bomb.yaml"), ("bomb.yaml:", "500", "1,099,511,627,777"), _bomb),
    Case("chain_1000", ("check", "chain1000.yaml"), ("chain1000.yaml:2", "1,001", "500"), _chain(1000)),
    Case("grid_axis_1e12", (*SWEEP, "--grid", "c0=1:2:1000000000000"), ("--grid c0", "1,000,000")),
    Case("grid_product", (*SWEEP, "--grid", "c0=1:2:1001", "--grid", "m0=1:2:1000"), ("axes multiplied",)),
    Case("grid_overflow_span", (*SWEEP, "--grid", "c0=-1e308:1e308:3"), ("c0", "overflows")),
    Case("random_1e7", (*SWEEP, "--random", "10000000", "--range", "c0=1:2"), ("--random", "1,000,000")),
    Case("random_zero", (*SWEEP, "--random", "0", "--range", "c0=1:2"), ("--random",), codes=(2,)),
    Case("seed_negative", (*SWEEP, "--random", "3", "--range", "c0=1:2", "--seed", "-1"), ("--seed",), codes=(2,)),
    Case("seed_huge", (*SWEEP, "--random", "3", "--range", "c0=1:2", "--seed", "1" + "0" * 30), ("--seed",),
         codes=(2,)),
    Case("workers_over_cpus", (*SWEEP, "--grid", "c0=1,2", "--workers", "100000"), ("--workers", "--force-workers")),
    Case("list_fifo", (*SWEEP, "--list", "pipe.csv"), ("pipe.csv", "regular file"), _fifo("pipe.csv")),
    Case("list_dev_zero", (*SWEEP, "--list", "/dev/zero"), ("/dev/zero", "regular file")),
    Case("list_not_utf8", (*SWEEP, "--list", "latin.csv"), ("latin.csv", "UTF-8"), _bytes("latin.csv", b"c0\n\xff\xfe\n")),
    Case("list_1e6_rows", (*SWEEP, "--list", "rows.csv"), ("rows.csv", "1,000,000"),
         _lines("rows.csv", "c0", 1_100_000, "1.5")),
    Case("list_escape_header", (*SWEEP, "--list", "esc.csv"), ("esc.csv:1", "U+001B"), _bytes("esc.csv", b"c\x1b[0m\n1\n")),
    Case("record_fifo", ("fit", "base.yaml", "--data", "rec.csv", "--params", "c0"), ("rec.csv", "regular file"),
         _fifo("rec.csv")),
    Case("record_1e6_lines", ("fit", "base.yaml", "--data", "big.csv", "--params", "c0"), ("big.csv", "1,000,000"),
         _lines("big.csv", "t,body.across", 1_100_000, "0,0")),
    Case("record_bidi_header", ("fit", "base.yaml", "--data", "bidi.csv", "--params", "c0"), ("bidi.csv:1", "U+202E"),
         _netlist("bidi.csv", "t,body\u202e.across\n0,0\n1,1\n")),
    Case("design_60_per_kind", ("design", "spec.yaml", "--catalogue", "big_catalogue.yaml"),
         ("big_catalogue.yaml", "combinations", "100,000"), _catalogue(60)),
    Case("design_road_1e9_m", ("design", "spec.yaml"), ("spec.yaml:16", "length", "10,000,000"), _spec(1e9)),
    Case("netlist_road_1e9_m", ("check", "road.yaml"), ("road.yaml:", "length", "10,000,000"), _netlist("road.yaml", ROAD_NETLIST)),
    *[Case(f"parameter_{k}", ("check", f"p_{k}.yaml"), (f"p_{k}.yaml:9", word),
           _netlist(f"p_{k}.yaml", BASE.replace("  f0: 1 Hz\n", "  f0: 1 Hz\n" + v)))
      for (k, v), word in zip(PARAMS.items(), ("NFKC", "looks like", "column"))],
]
IDS = [c.id for c in CASES]


def _limits() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def _snapshot(root: Path) -> dict:
    out = {}
    for p in sorted(root.iterdir()):
        st = p.lstat()
        out[p.name] = (st.st_mode, st.st_size, hashlib.sha256(p.read_bytes()).hexdigest()
                       if p.is_file() and not p.is_symlink() else None)
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Every case at once (two at a time per CPU), each in its own folder and session."""
    jobs, out = [], {}
    for c in CASES:
        folder = tmp_path_factory.mktemp(c.id)
        (folder / "base.yaml").write_text(BASE)
        if c.setup:
            c.setup(folder)
        jobs.append((c, folder, _snapshot(folder)))
    pending, running = list(jobs), {}
    width = max(2, 2 * (os.cpu_count() or 1))
    while pending or running:
        while pending and len(running) < width:
            c, folder, before = pending.pop(0)
            p = subprocess.Popen([sys.executable, "-m", "regshock_net", *c.args], cwd=folder, env=ENV,
                                 stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 preexec_fn=_limits, start_new_session=True)
            running[c.id] = (c, p, time.monotonic(), folder, before)
        time.sleep(0.02)
        for cid, (c, p, t0, folder, before) in list(running.items()):
            if p.poll() is None and time.monotonic() - t0 < KILL_AFTER:
                continue
            killed = p.poll() is None
            if killed:
                os.killpg(p.pid, signal.SIGKILL)
            so, se = p.communicate()
            del running[cid]
            out[cid] = dict(code=None if killed else p.returncode, stdout=so, stderr=se.decode("utf-8", "replace"),
                            changed=_snapshot(folder) != before, wall=time.monotonic() - t0)
    return out


@pytest.mark.slow          # one shared run of every case, ~25 s on two cores
@pytest.mark.parametrize("c", CASES, ids=IDS)
def test_limit_case(c: Case, runs):
    r = runs[c.id]
    line = r["stderr"].strip()
    assert r["code"] is not None, f"{c.id}: no answer within {KILL_AFTER:g} s"
    assert r["code"] in c.codes, f"{c.id}: exit {r['code']}: {line[-500:]}"
    assert "\n" not in line and line, f"{c.id}: not one line: {line[-800:]!r}"
    assert "Traceback" not in line and "internal error" not in line, line
    assert line.isprintable() and len(line) <= 1000, repr(line)
    assert not r["stdout"], r["stdout"][:200]
    for want in c.must:
        assert want in line, f"{c.id}: {want!r} not in {line!r}"
    assert not r["changed"], f"{c.id}: the folder changed"


# --- the library's side ------------------------------------------------------------------------------

def test_limits_are_limit_errors_naming_the_reference():
    with pytest.raises(LimitError, match="over the limit of 1,000,000 .*Limits and safety"):
        limits.check_count(2_000_000, limits.MAX_POINTS, "points")
    with pytest.raises(LimitError, match="--force-workers"):
        check_workers(limits.cpu_count() + 1)
    assert check_workers(limits.cpu_count() + 1, force=True) == limits.cpu_count() + 1
    assert check_workers(None) is None
    check_road_size(100.0, 200)
    with pytest.raises(LimitError, match="length x sines"):
        check_road_size(1e9, 200)


def test_sweep_points_are_counted_before_they_are_built():
    from regshock_net.analyses.sweep_points import grid, latin_hypercube, linear_axis
    with pytest.raises(LimitError):
        linear_axis("c", 1, 2, 10 ** 12)
    axis = linear_axis("c", 1, 2, 1001)
    with pytest.raises(LimitError, match="axes multiplied"):
        grid([axis, linear_axis("m", 1, 2, 1000)])
    with pytest.raises(LimitError):
        latin_hypercube({"c": (1, 2)}, 10 ** 7)
    with pytest.raises(AnalysisError, match="seed"):
        latin_hypercube({"c": (1, 2)}, 3, seed=-1)
    assert len(latin_hypercube({"c": (1, 2)}, 3, seed=0)) == 3


def test_iso8608_road_size_is_a_limit_error():
    from regshock_net.core.waveforms import iso8608
    with pytest.raises(LimitError):
        iso8608("C", 20.0, length=1e9)
    with pytest.raises(ParameterError):          # the other checks are unchanged
        iso8608("C", 20.0, length=0)
    assert iso8608("C", 20.0, length=100.0).n_frequencies == 200


def test_expansion_is_counted_not_done():
    from regshock_net.io.netlist import loads_netlist
    from regshock_net.io.netlist_context import Context
    ctx = Context("x.yaml", {})
    assert check_size(ctx, [{"type": "spring"}, {"type": "mass"}, "junk"], {}) == 3
    t0 = time.monotonic()
    with pytest.raises(LimitError, match="1,099,511,627,777") as info:
        loads_netlist(_bomb_text(), path="bomb.yaml")
    assert time.monotonic() - t0 < 5 and info.value.file == "bomb.yaml" and info.value.line == 44


def test_design_combinations_are_counted_first(tmp_path):
    from regshock_net.design.vehicle_design import design
    _catalogue(20)(tmp_path)         # 20 parts per kind
    with pytest.raises(LimitError, match="over the limit of 100,000"):
        design(tmp_path / "spec.yaml", tmp_path / "big_catalogue.yaml", verify=0)


def test_lists_and_records_refuse_pipes(tmp_path):
    from regshock_net.io.records import read_record
    from regshock_net.io.sweep_table import read_points
    os.mkfifo(tmp_path / "p")
    for read in (read_points, read_record):
        with pytest.raises(RegshockError, match="regular file"):
            read(tmp_path / "p")
