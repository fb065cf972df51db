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
    """Importing the module runs it: under a stand-in cli.main it exits with that code."""
    calls = []
    monkeypatch.setattr("regshock_net.cli.main", lambda argv=None: calls.append(argv) or 7)
    monkeypatch.delitem(sys.modules, "regshock_net.__main__", raising=False)
    with pytest.raises(SystemExit) as exc:
        import regshock_net.__main__  # noqa: F401
    assert exc.value.code == 7 and calls == [None]
