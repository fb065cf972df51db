"""Loops of symbolic links are one clear line wherever a file is named (issue 20: they were
'internal error: RuntimeError: Symlink loop' for include: and table file:)."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

import regshock_net as rn
from regshock_net.core.errors import NetlistError

BODY = ("regshock: 1\nname: x\n{include}elements:\n  - {{name: m, type: mass, nodes: [x], m: 1}}\n"
        "  - {{name: d, type: damper, nodes: [x, ground], c: 1}}\n{extra}")


@pytest.fixture
def folder(tmp_path):
    os.symlink("loop.yaml", tmp_path / "loop.yaml")
    os.symlink("b.csv", tmp_path / "a.csv")
    os.symlink("a.csv", tmp_path / "b.csv")
    (tmp_path / "inc.yaml").write_text(BODY.format(include="include: [loop.yaml]\n", extra=""))
    (tmp_path / "table.yaml").write_text(BODY.format(include="", extra="  - {name: s, type: force_source, nodes: "
                                                     "[x, ground], waveform: {shape: table, file: a.csv}}\n"))
    return tmp_path


@pytest.mark.parametrize("name, line, words", [("inc.yaml", 3, "include 'loop.yaml' cannot be resolved"),
                                               ("table.yaml", 6, "table file 'a.csv' cannot be resolved")])
def test_a_loop_named_in_a_netlist_is_a_netlist_error_with_its_line(folder, name, line, words):
    with pytest.raises(NetlistError) as info:
        rn.load_netlist(folder / name)
    assert info.value.line == line and words in info.value.message


@pytest.mark.parametrize("argv", [["check", "{d}/inc.yaml"], ["check", "{d}/table.yaml"], ["check", "{d}/loop.yaml"],
                                  ["sweep", "{d}/table.yaml", "--list", "{d}/a.csv"]])
def test_every_command_says_it_in_one_line(folder, argv):
    out = subprocess.run([sys.executable, "-m", "regshock_net", *[a.format(d=folder) for a in argv]],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1 and len(out.stderr.strip().splitlines()) == 1
    assert "internal error" not in out.stderr and "Traceback" not in out.stderr
