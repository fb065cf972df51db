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
