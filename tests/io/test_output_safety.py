"""Output files (issue 9): atomic, permissions kept on replace, no temporary file left by
SIGTERM, spreadsheet-safe headers; and no text given to the library is ever evaluated."""
from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import sympy

import regshock_net as rn
from regshock_net.core.errors import RegshockError
from regshock_net.io.files import atomic_output, is_number
from regshock_net.io.tables import spreadsheet_safe

from helpers import ROOT
MODEL = ROOT / "models" / "mmr_rig_torque.yaml"


def test_replacing_a_file_keeps_its_permissions(tmp_path):
    out = tmp_path / "run.csv"
    out.write_text("old")
    os.chmod(out, 0o600)
    subprocess.run([sys.executable, "-m", "regshock_net", "simulate", str(MODEL), "--t-end", "0.05", "--out",
                    str(out)], check=True, capture_output=True)
    assert stat.S_IMODE(out.stat().st_mode) == 0o600
    assert out.read_text().startswith("t [s],")


def test_atomic_output_writes_nothing_on_failure_and_replaces_on_success(tmp_path):
    out = tmp_path / "r.csv"
    out.write_text("old")
    with pytest.raises(ZeroDivisionError):
        with atomic_output(out, ".csv") as tmp:
            assert os.path.dirname(tmp) == str(tmp_path) and tmp.endswith(".csv")
            Path(tmp).write_text("partial")
            1 / 0
    assert out.read_text() == "old" and os.listdir(tmp_path) == ["r.csv"]      # no temporary file left
    with atomic_output(out) as tmp:
        Path(tmp).write_text("new")
    assert out.read_text() == "new" and os.listdir(tmp_path) == ["r.csv"]
    fresh = tmp_path / "fresh.csv"
    with pytest.raises(RuntimeError):
        with atomic_output(fresh) as tmp:
            Path(tmp).write_text("partial")
            raise RuntimeError
    assert not fresh.exists()
    umask = os.umask(0o022)
    try:
        with atomic_output(fresh) as tmp:
            Path(tmp).write_text("x")
    finally:
        os.umask(umask)
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o644                 # 0666 less the umask
    with pytest.raises(RegshockError, match="cannot write"):
        with atomic_output(tmp_path / "no_such_folder" / "x.csv"):
            pass


def test_is_number_tells_a_header_from_data():
    assert all(is_number(t) for t in ("1", "-2.5e-3", " 7 ", "nan", "inf"))
    assert not any(is_number(t) for t in ("t", "load.flow", "", "1,5"))


def test_sigterm_during_a_write_leaves_no_temporary_file(tmp_path):
    """A writer killed by SIGTERM while the temporary file is open removes it."""
    script = textwrap.dedent(f"""
        import time
        from regshock_net.io.files import atomic_output
        with atomic_output({str(tmp_path / 'x.csv')!r}, '.csv') as tmp:
            open(tmp, 'w').write('partial')
            print('writing', flush=True)
            time.sleep(30)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "writing"
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=10)
    assert proc.returncode != 0
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("cell, safe", [("=cmd|' /C calc'!A0", "'=cmd|' /C calc'!A0"), ("+1", "'+1"),
                                        ("-x", "'-x"), ("@SUM(A1)", "'@SUM(A1)"), ("body.x", "body.x")])
def test_spreadsheet_formulas_are_escaped(cell, safe):
    assert spreadsheet_safe(cell) == safe


def test_no_text_reaching_the_library_is_evaluated(monkeypatch):
    """sympify of text evaluates it; the library must never call it with a string, on any
    path a user's text takes (YAML, Python API values, --set)."""
    calls = []
    real = sympy.sympify

    def guard(a, *args, **kw):
        if isinstance(a, str):
            calls.append(a)
        return real(a, *args, **kw)
    for mod in list(sys.modules.values()):
        if getattr(mod, "__name__", "").startswith("regshock_net") and getattr(mod, "sympify", None) is real:
            monkeypatch.setattr(mod, "sympify", guard)
    monkeypatch.setattr(sympy, "sympify", guard)
    from regshock_net.components import Damper, ForceSource, Mass
    net = rn.Network("api").add(ForceSource("F", ["x", "ground"], waveform=rn.Sine(amplitude=2.0)),
                                Mass("m", ["x"], m="2*m0"), Damper("c", ["x", "ground"], c="c0 + 1"))
    net.set_parameter("m0", 1.5)
    net.set_parameter("c0", 0.5)
    rn.steady_state(net)
    nl = rn.load_netlist(MODEL, {"c_e": "2 N*m*s/rad"})
    rn.simulate(nl, 0.05)
    rn.mobility(rn.load_netlist(ROOT / "models" / "quarter_car_2dof.yaml"), "body")
    assert calls == []


def test_runs_hold_blas_to_one_thread_and_give_the_setting_back():
    """Small-matrix kernels run single-threaded inside a run, whatever the environment says
    (issue 10, item 6); outside a run the user's own setting is untouched."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from regshock_net.sim import threads
    seen = []

    @threads.small_matrices
    def probe():
        seen.append([i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"])
    before = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    probe()
    after = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    assert seen and all(n == 1 for n in seen[0])
    assert after == before
