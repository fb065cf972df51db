"""`regshock export` (issue 24): the ngspice decks of the two shipped models the issue names,
run with their default windows, give the mean powers `regshock simulate --json` reports for
their steady state; the Modelica text and an FMU are written; refusals (a rigid contact) and usage
errors are one line."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys

import pytest
from helpers import MODELS

from regshock_net.cli import main
from regshock_net.cli.export_commands import FORMATS, add_export_commands, cmd_draw, cmd_export

NGSPICE = os.environ.get("NGSPICE") or shutil.which("ngspice")
TOLERANCE = 1e-4         # of the largest |mean power| (measured: 3e-6 and 5e-6)


def regshock(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "regshock_net", *args], capture_output=True, text=True)


@pytest.mark.skipif(NGSPICE is None, reason="ngspice is not installed (apt-get install ngspice, or NGSPICE=/path)")
@pytest.mark.parametrize("model", ["rectifier_bridge", "mmr_rig_torque"])
def test_exported_deck_gives_the_steady_state_of_simulate(model, tmp_path):
    deck = tmp_path / "deck.cir"
    done = regshock("export", str(MODELS / f"{model}.yaml"), "--to", "spice", "--out", str(deck))
    assert done.returncode == 0, done.stderr
    out = subprocess.run([NGSPICE, "-b", str(deck)], capture_output=True, text=True, timeout=300).stdout
    got = {m.group(1): float(m.group(2)) for m in re.finditer(r"^(\S+)\.mean_power = (\S+)$", out, re.M)}
    doc = json.loads(regshock("simulate", str(MODELS / f"{model}.yaml"), "--json").stdout)
    expected = {k: v["mean_power"] for k, v in doc["elements"].items()}
    assert set(got) == set(expected)
    scale = max(abs(v) for v in expected.values())
    worst = max(abs(got[k] - v) for k, v in expected.items())
    assert worst <= TOLERANCE * scale, f"worst {worst:.3e} of {scale:.4g} W"


def test_modelica_export_to_stdout_and_file(tmp_path, capsys):
    model = MODELS / "mmr_rig_velocity.yaml"
    assert main(["export", str(model), "--to", "modelica"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("// mmr-rig-velocity") and "model mmr_rig_velocity" in text
    out = tmp_path / "Rig.mo"
    assert main(["export", str(model), "--to", "modelica", "--out", str(out)]) == 0
    assert out.read_text() == text


def test_export_registers_its_command_and_suffixes():
    import argparse
    sub = argparse.ArgumentParser(prog="regshock").add_subparsers(dest="command")
    add_export_commands(sub)
    assert set(sub.choices) == {"export", "draw"} and sub.choices["export"].get_default("func") is cmd_export
    assert sub.choices["draw"].get_default("func") is cmd_draw
    assert FORMATS["spice"][0] == ".cir" and FORMATS["modelica"] == (".mo",)


def test_export_refuses_a_rigid_contact_in_one_line(tmp_path):
    net = tmp_path / "stop.yaml"
    net.write_text("regshock: 1\nname: stop\nelements:\n"
                   "  - {name: push, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}\n"
                   "  - {name: body, type: mass, nodes: [x], m: 1}\n"
                   "  - {name: bump, type: end_stop, nodes: [x, ground], gap: 1 cm, restitution: 0.5}\n"
                   "analyses: [{type: transient, t_end: 1}]\n")
    deck = tmp_path / "deck.cir"
    done = regshock("export", str(net), "--to", "spice", "--out", str(deck))
    assert done.returncode == 1 and not deck.exists()
    assert done.stderr.count("\n") == 1 and "bump" in done.stderr and "end_stop" in done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize("args, says", [
    (["--to", "fmu"], "give --out model.fmu"),
    (["--to", "fmu", "--out", "m.fmu", "--t-end", "1"], "an FMU's master chooses its own"),
    (["--to", "spice", "--out", "deck.txt"], "--out deck.txt: unknown suffix"),
    (["--to", "spice", "--average-from", "1"], "--average-from goes with --t-end"),
])
def test_export_usage_errors(args, says, tmp_path, capsys):
    assert main(["export", str(MODELS / "mmr_rig_torque.yaml"), *args]) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1


def test_export_writes_an_fmu(tmp_path, capsys):
    pytest.importorskip("pythonfmu", reason="pythonfmu is not installed (pip install 'regshock_net[fmu]')")
    import zipfile
    out = tmp_path / "bridge.fmu"
    assert main(["export", str(MODELS / "rectifier_bridge.yaml"), "--to", "fmu", "--out", str(out),
                 "--set", "R_L=2 ohm"]) == 0
    assert "FMU rectifier_bridge (FMI 2.0 co-simulation) written" in capsys.readouterr().err
    with zipfile.ZipFile(out) as z:
        xml = z.read("modelDescription.xml").decode()
        assert "resources/regshock_netlist/rectifier_bridge.yaml" in z.namelist()
        spec = json.loads(z.read("resources/regshock_fmu.json"))
    assert spec["overrides"] == {"R_L": "2 ohm"} and spec["parameters"]["R_L"] == 2.0   # --set travels
    for name, causality in [("R_L", "parameter"), ("shaft", "input"), ("shaft.from_input", "parameter"),
                            ("load.power", "output")]:
        assert re.search(rf'name="{re.escape(name)}"[^>]*causality="{causality}"', xml), name


def test_draw_writes_the_schematic(tmp_path, capsys):
    pytest.importorskip("schemdraw", reason="schemdraw is not installed (pip install 'regshock_net[draw]')")
    out = tmp_path / "net.svg"
    assert main(["draw", str(MODELS / "rectifier_bridge.yaml"), "--out", str(out), "--expand"]) == 0
    assert "7 elements drawn" in capsys.readouterr().err and "bridge.d4" in out.read_text()
    assert main(["draw", str(MODELS / "rectifier_bridge.yaml"), "--out", str(tmp_path / "net.gif")]) == 2
