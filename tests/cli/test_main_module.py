"""regshock_net/__main__.py: `python -m regshock_net` is the regshock command line: it exits
with cli.main's code."""
from __future__ import annotations

import subprocess
import sys

import pytest


def test_python_m_regshock_net_help():
    out = subprocess.run([sys.executable, "-m", "regshock_net", "--help"], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0 and out.stdout.startswith("usage: regshock")
    for command in ("check", "simulate", "equations", "mobility", "sweep", "comfort", "random-response", "fit",
                    "design"):
        assert command in out.stdout
    bad = subprocess.run([sys.executable, "-m", "regshock_net", "no-such-command"], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode == 2 and "invalid choice" in bad.stderr


def test_the_module_exits_with_cli_main_s_code(monkeypatch):
    """Importing the module runs it: under a stand-in cli.main it ends through cli.exit_now with that
    code (exit_now stood in for too: the real one would end this process)."""
    calls, ended = [], []

    def stand_in_exit(code):
        ended.append(code)
        raise SystemExit(code)

    monkeypatch.setattr("regshock_net.cli.main", lambda argv=None: calls.append(argv) or 7)
    monkeypatch.setattr("regshock_net.cli.exit_now", stand_in_exit)
    monkeypatch.delitem(sys.modules, "regshock_net.__main__", raising=False)
    with pytest.raises(SystemExit) as exc:
        import regshock_net.__main__  # noqa: F401
    assert exc.value.code == 7 and calls == [None] and ended == [7]


def test_the_fast_exit_delivers_all_output_and_files(tmp_path):
    """`python -m regshock_net simulate --out FILE --json` ends by os._exit (cli.exit_now): its JSON
    on stdout is whole and the table it wrote is complete, and a failing command still exits 1 with
    its one-line message on stderr."""
    import csv
    import json

    from helpers import MODELS
    out = tmp_path / "run.csv"
    ran = subprocess.run([sys.executable, "-m", "regshock_net", "simulate", str(MODELS / "mmr_rig_torque.yaml"),
                          "--t-end", "0.2", "--points", "401", "--out", str(out), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert ran.returncode == 0, ran.stderr
    assert json.loads(ran.stdout)["t_end"] == 0.2
    with open(out, newline="") as fh:
        rows = list(csv.reader(fh))
    assert len(rows) == 1 + 401 and float(rows[-1][0]) == pytest.approx(0.2)
    bad = subprocess.run([sys.executable, "-m", "regshock_net", "check", str(tmp_path / "missing.yaml")],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 1 and bad.stderr.count("\n") == 1 and "missing.yaml" in bad.stderr


def test_teardown_is_kept_while_a_thread_runs():
    """exit_now skips the teardown only when nothing needs it: a running thread keeps it."""
    import threading

    from regshock_net.cli import teardown_needed
    assert teardown_needed() in (None, "threads", "finalizers", "worker processes")
    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    try:
        assert teardown_needed() == "threads"
    finally:
        stop.set()
        worker.join()
