"""The command line's small outputs of issue 23: --version, simulate's power rows (--all),
comfort --axis, a sweep over three parameters is plotted (not a blank figure), Bode plots in dB
or magnitude, NODE.v in random-response."""
from __future__ import annotations

import json
import subprocess
import sys

from regshock_net import __version__
from regshock_net.cli import main

from helpers import MODELS, ROOT

RIG = str(MODELS / "mmr_rig_velocity.yaml")


def test_version_prints_and_exits_zero():
    done = subprocess.run([sys.executable, "-m", "regshock_net", "--version"], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == f"regshock {__version__}"


def test_simulate_lists_the_elements_that_carry_power_unless_all(capsys):
    assert main(["simulate", RIG, "--t-end", "1"]) == 0
    rows = [line.split()[0] for line in capsys.readouterr().out.splitlines()[2:] if not line.strip().startswith(
        ("switch", "energy", "initial"))]
    assert rows == ["shaft", "generator", "load"]
    assert main(["simulate", RIG, "--t-end", "1", "--all"]) == 0
    listed = capsys.readouterr().out
    assert "rectifier.forward" in listed and "rectifier.direct" in listed


def test_comfort_axis_moves_the_band(capsys):
    car = str(MODELS / "quarter_car_mmr.yaml")
    assert main(["comfort", car, "--node", "body", "--json"]) == 0
    vertical = json.loads(capsys.readouterr().out)
    assert main(["comfort", car, "--node", "body", "--axis", "horizontal", "--json"]) == 0
    horizontal = json.loads(capsys.readouterr().out)
    assert vertical["wk_band"] and vertical["wd_band"] is None
    assert horizontal["wd_band"] and horizontal["wk_band"] is None and horizontal["axis"] == "horizontal"


def test_a_sweep_over_three_parameters_is_a_scatter_matrix(tmp_path, capsys):
    out = tmp_path / "three.svg"
    assert main(["sweep", RIG, "--grid", "c_e=1,5", "--grid", "J_g=0.1,1", "--grid", "W=0.5,1", "--workers", "1",
                 "--metric", "load.mean_power", "--plot", str(out)]) == 0
    import re
    svg = out.read_text()
    assert len(re.findall(r'<g id="axes_\d+">', svg)) == 4          # three parameter pairs and a colour bar
    assert len(re.findall(r'<g id="PathCollection_\d+">', svg)) == 3  # a scatter of the 8 points in each pair


def test_check_equations_and_sweep_print_json(capsys):
    import sympy as sp
    assert main(["check", RIG, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["switches"] == {"rectifier.forward": ["on", "off"], "rectifier.backward": ["on", "off"]}
    assert doc["mode_combinations"] == 4 and doc["initial_mode"]["rectifier.forward"] == "on"
    assert doc["nodes"]["w_g"] == "rotational" and doc["elements"]["gear"] == 2
    car = str(MODELS / "quarter_car_2dof.yaml")
    assert main(["equations", car, "--json"]) == 0
    eqs = json.loads(capsys.readouterr().out)
    A = sp.Matrix([[sp.sympify(c) for c in row] for row in eqs["A"]])
    values = {"m_s": 240, "m_us": 36, "k_s": 16000, "k_t": 160000, "c": 980, "b": 500}
    lam = [complex(v) for v in A.subs(values).evalf().eigenvals()]        # the undamped-car check below
    assert eqs["state_names"] == ["unsprung.across", "sprung.across", "tyre.flow", "suspension.flow"]
    assert len(lam) == 4 and all(v.real < 0 for v in lam)
    assert main(["sweep", RIG, "--grid", "c_e=1,2", "--workers", "1", "--metric", "load.mean_power", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert (summary["points"], summary["ok"], summary["failed"]) == (2, 2, 0)
    assert summary["units"]["load.mean_power"] == "W" and summary["data"]["c_e"] == [1.0, 2.0]


def test_bode_in_db_or_magnitude_with_units_and_phase_in_degrees(tmp_path, capsys):
    """--db plots 20 log10 |H| re 1 of the response's unit; without it |H| in that unit on a log
    axis; the phase in degrees either way (the axis labels, as matplotlib records them in the SVG)."""
    net = tmp_path / "mass.yaml"
    net.write_text("regshock: 1\nname: mass\nelements:\n"
                   "  - {name: road, type: displacement_source, nodes: [r, ground], waveform: {shape: sine, amplitude: 1}}\n"
                   "  - {name: k, type: spring, nodes: [r, body], k: 100}\n"
                   "  - {name: m, type: mass, nodes: [body], m: 1}\n")
    db, mag = tmp_path / "db.svg", tmp_path / "mag.svg"
    assert main(["transfer", str(net), "--input", "road", "--output", "body.v", "--plot", str(db), "--db"]) == 0
    assert main(["transfer", str(net), "--input", "road", "--output", "body.v", "--plot", str(mag)]) == 0
    capsys.readouterr()
    db_svg, mag_svg = db.read_text(), mag.read_text()
    assert "[dB re 1 (m/s)/m]" in db_svg and "[deg]" in db_svg
    assert "dB" not in mag_svg and "(m/s)/m]" in mag_svg and "[deg]" in mag_svg


def test_random_response_reads_node_v_as_the_node(capsys):
    """NODE.v is the node's across in random-response too: the same RMS as NODE."""
    assert main(["random-response", str(MODELS / "quarter_car_2dof.yaml"), "--class", "C", "--speed", "20",
                 "--source", "road", "--quantity", "body.v", "--quantity", "body", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["rms"]["body.v"] == doc["rms"]["body"] > 0
