"""The command line's small outputs of issue 23: --version, simulate's power rows (--all),
comfort --axis, a sweep over three parameters is plotted (not a blank figure)."""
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
