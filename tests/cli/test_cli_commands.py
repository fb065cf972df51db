"""The command modules of cli/ (`*_commands.py`): each `add_*_commands` registers the sub-commands
docs/reference.md lists, with their handlers, and one command of each runs through
`regshock_net.cli.main` with the documented exit code (0 done, 1 model error, 2 usage error)
on a small input checked against a closed form or the module's own message."""
from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest

from regshock_net.cli import main
from regshock_net.cli.comfort_commands import add_comfort_commands, cmd_comfort
from regshock_net.cli.design_commands import add_design_commands, cmd_design
from regshock_net.cli.fit_commands import add_fit_commands, cmd_fit
from regshock_net.cli.model_commands import add_model_commands, cmd_cache, cmd_check, cmd_equations, cmd_simulate
from regshock_net.cli.road_commands import add_road_commands, cmd_random_response
from regshock_net.cli.study_commands import add_study_commands, cmd_sweep, parse_grid, parse_range
from regshock_net.cli.common import UsageError

from helpers import MODELS

# a body on a damper over a sinusoidal base velocity: v_body = V c / (c + j w m) (phasor)
M, C, V, F = 2.0, 30.0, 0.1, 2.0
MASS_DAMPER = f"""regshock: 1
name: mass-damper
parameters: {{m: {M} kg, c: {C} N*s/m, V: {V} m/s, f: {F} Hz}}
elements:
  - {{name: base, type: velocity_source, nodes: [r, ground], waveform: {{shape: sine, amplitude: V, frequency: f}}}}
  - {{name: suspension, type: damper, nodes: [r, body], c: c}}
  - {{name: body_mass, type: mass, nodes: [body], m: m}}
analyses:
  - {{type: steady_state}}
"""


@pytest.fixture
def mass_damper(tmp_path):
    path = tmp_path / "mass_damper.yaml"
    path.write_text(MASS_DAMPER)
    return str(path)


def registered(add) -> dict:
    """{command: its parser} that `add` registers on a fresh subparsers object."""
    sub = argparse.ArgumentParser(prog="regshock").add_subparsers(dest="command")
    add(sub)
    return dict(sub.choices)


@pytest.mark.parametrize("add,commands", [
    (add_model_commands, {"check": cmd_check, "simulate": cmd_simulate, "equations": cmd_equations,
                          "cache": cmd_cache}),
    (add_comfort_commands, {"comfort": cmd_comfort}),
    (add_road_commands, {"random-response": cmd_random_response}),
    (add_fit_commands, {"fit": cmd_fit}),
    (add_study_commands, {"sweep": cmd_sweep}),
    (add_design_commands, {"design": cmd_design}),
], ids=["model", "comfort", "road", "fit", "study", "design"])
def test_each_module_registers_its_commands_and_handlers(add, commands):
    parsers = registered(add)
    assert set(parsers) == set(commands)
    for name, handler in commands.items():
        assert parsers[name].get_default("func") is handler


def test_model_commands_options():
    p = registered(add_model_commands)
    a = p["simulate"].parse_args(["n.yaml", "--t-end", "2 s", "--json", "--points", "11"])
    assert (a.file, a.t_end, a.json, a.points, a.out) == ("n.yaml", "2 s", True, 11, None)
    a = p["equations"].parse_args(["n.yaml", "--mode", "d=on", "--latex"])
    assert (a.mode, a.latex) == ("d=on", True)


def test_check_and_equations_run(capsys):
    model = str(MODELS / "clamped_rig_linear.yaml")
    assert main(["check", model]) == 0
    out = capsys.readouterr().out
    assert out.startswith("clamped-rig-linear: ok") and "switches: none (one linear mode)" in out
    assert "2 state(s) (inertance.across, spring.flow)" in out
    assert main(["equations", model]) == 0
    out = capsys.readouterr().out
    assert "d/dt F_{spring} = k*v_{inertance}" in out


def test_comfort_on_a_mass_damper_is_the_phasor_closed_form(mass_damper, capsys):
    w = 2 * math.pi * F
    body = abs(C / (C + 1j * w * M)) * V                    # body velocity amplitude
    travel = abs(1j * w * M / (C + 1j * w * M)) * V / w      # relative displacement amplitude
    assert main(["comfort", mass_damper, "--node", "body", "--element", "suspension", "--stroke", "10 mm",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert (doc["model"], doc["analysis"], doc["node"]) == ("mass-damper", "steady_state", "body")
    assert doc["accel_rms"] == pytest.approx(w * body / math.sqrt(2), rel=1e-9)
    assert doc["accel_peak"] == pytest.approx(w * body, rel=1e-9)
    assert doc["travel_rms"] == pytest.approx(travel / math.sqrt(2), rel=1e-9)
    assert doc["stroke"] == pytest.approx(0.01) and doc["stroke_exceeded"] is False
    # --stroke limits an element's travel: without --element it is a usage error
    assert main(["comfort", mass_damper, "--node", "body", "--stroke", "0.1"]) == 2
    assert "--stroke needs --element" in capsys.readouterr().err


def test_random_response_usage_errors(mass_damper, capsys):
    assert main(["random-response", mass_damper, "--speed", "-3"]) == 2
    assert "the vehicle speed must be > 0 m/s" in capsys.readouterr().err
    assert main(["random-response", mass_damper, "--band", "0.5 Hz:50 Hz"]) == 2
    assert "a band in Hz needs --speed" in capsys.readouterr().err
    assert main(["random-response", mass_damper, "--band", "0.5 Hz:2"]) == 2
    assert "give both ends in cycles/m or both in Hz" in capsys.readouterr().err
    # a netlist without a road: a model error, exit 1
    assert main(["random-response", mass_damper]) == 1
    assert "error:" in capsys.readouterr().err


def test_fit_fourier_recovers_the_damper_inerter_coulomb_force(tmp_path, capsys):
    """Thesis eq 5-1 data F = b a + c v + f_c sgn(v) under the netlist's displacement
    X sin(2 pi f t): the Fourier route gives b, c and f_c back."""
    net = tmp_path / "rig.yaml"
    net.write_text("regshock: 1\nname: rig\nelements:\n"
                   "  - {name: drive, type: displacement_source, nodes: [x, ground], "
                   "waveform: {shape: sine, amplitude: 0.01, frequency: 2}}\n"
                   "  - {name: d, type: damper, nodes: [x, ground], c: 1}\n")
    b, c, fc, X, w = 3.0, 40.0, 5.0, 0.01, 4 * math.pi
    t = np.arange(0, 2.0, 1 / 400)
    v, a = X * w * np.cos(w * t), -X * w * w * np.sin(w * t)
    rec = tmp_path / "record.csv"
    rec.write_text("t,force\n" + "".join(f"{ti!r},{fi!r}\n" for ti, fi in zip(t.tolist(), (b * a + c * v + fc * np.sign(v)).tolist())))
    assert main(["fit", str(net), "--data", str(rec), "--fourier", "force", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["method"] == "fourier" and doc["frequency"] == pytest.approx(2.0)
    assert doc["velocity_amplitude"] == pytest.approx(X * w, rel=1e-12)
    assert (doc["inertance"], doc["damping"], doc["friction"]) == (pytest.approx(b, rel=1e-6), pytest.approx(c, rel=1e-6),
                                                                  pytest.approx(fc, rel=1e-6))
    # --steady-state and --from-rest exclude each other (before anything is read)
    assert main(["fit", str(net), "--data", str(rec), "--params", "c", "--steady-state", "--from-rest"]) == 2
    assert "exclude each other" in capsys.readouterr().err


def test_sweep_grid_and_range_specs():
    assert parse_grid("k=1:3:3").values == pytest.approx([1, 2, 3])
    assert parse_grid("k=1:100:3:log").values == pytest.approx([1, 10, 100])
    assert parse_grid("c=5,7.5").values == (5.0, 7.5)
    assert parse_range("c=10:20:log") == ("c", (10.0, 20.0), True)
    for bad, words in (("k=1:2", "expected START:STOP:N"), ("k=1:2:0", "at least 1"), ("k", "--grid expects"),
                       ("k=a,1", "is not a number")):
        with pytest.raises(UsageError, match=words):
            parse_grid(bad)
    with pytest.raises(UsageError, match="LO must be below HI"):
        parse_range("c=2:1")


def test_sweep_runs_a_two_point_grid(mass_damper, capsys):
    assert main(["sweep", mass_damper, "--grid", "c=30,60", "--metric", "suspension.mean_power",
                 "--workers", "1"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "c,suspension.mean_power,status,error"
    w = 2 * math.pi * F
    for line, c in zip(lines[1:], (30.0, 60.0)):
        cells = line.split(",")
        rel = abs(1j * w * M / (c + 1j * w * M)) * V            # relative velocity amplitude
        assert float(cells[0]) == c and cells[2] == "ok"
        assert float(cells[1]) == pytest.approx(c * rel ** 2 / 2, rel=1e-9)     # mean of c v_rel^2
    assert len(lines) == 3
    assert main(["sweep", mass_damper]) == 2
    assert "give the points one way" in capsys.readouterr().err


def test_design_refuses_to_overwrite_its_inputs(tmp_path, capsys):
    spec = str(MODELS / "design_spec_example.yaml")
    catalogue = tmp_path / "catalogue.yaml"
    catalogue.write_text((MODELS / "catalogue_ch7.yaml").read_text())
    assert main(["design", spec, "--catalogue", str(catalogue), "--out", str(catalogue)]) == 2
    assert "is the catalogue (--catalogue) " in capsys.readouterr().err
    assert main(["design", spec, "--out", spec]) == 2
    assert "is the design spec" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:                 # --verify is 0 to 1000 (argparse: exit 2)
        main(["design", spec, "--verify", "1001"])
    assert exc.value.code == 2 and "must be from 0 to 1000" in capsys.readouterr().err
