"""`regshock simulate --json` against the Python API and a closed form (eq 4-11)."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import MODELS, NETLISTS

MODEL = MODELS / "rectifier_bridge.yaml"


def test_json_node_means_give_the_rectifier_dc_voltage_of_eq_4_11():
    out = subprocess.run([sys.executable, "-m", "regshock_net", "simulate", str(MODEL), "--set", "f=6", "--json"],
                         capture_output=True, text=True, check=True).stdout
    doc = json.loads(out)
    V = 0.114 * 0.02 * 2 * math.pi / 0.025 / 10 * 2 * math.pi * 6     # V_max = 2 pi f k
    theta = math.asin(0.7 / V)
    mean = 2 / math.pi * (V * math.cos(theta) - 0.7 * (math.pi / 2 - theta))   # eq 4-11, V_D = 0.7 V
    assert doc["nodes"]["dc"]["mean"] == pytest.approx(mean, rel=1e-10)
    assert doc["nodes"]["p"]["mean"] is None          # the AC side floats while every diode is off
    # the load's mean power is the mean square over R_L = 1 ohm
    assert doc["elements"]["load"]["mean_power"] == pytest.approx(doc["nodes"]["dc"]["rms"] ** 2, rel=1e-10)
    assert doc["energy_balance_residual"] < 1e-10


def test_design_section_7_example_reproduces_the_design_json():
    """DESIGN sections 7 and 8: the displacement-driven MMR rig; numbers printed there."""
    path = NETLISTS / "design_example.yaml"
    doc = json.loads(subprocess.run([sys.executable, "-m", "regshock_net", "simulate", str(path), "--json"],
                                    capture_output=True, text=True, check=True).stdout)
    assert doc["window"] == [9.0, 10.0]
    assert doc["elements"]["load"]["mean_power"] == pytest.approx(1276.67, abs=0.005)
    assert doc["switches"]["rectifier.forward"]["on_fraction"] == pytest.approx(0.365, abs=5e-4)
    assert doc["initial_modes"] == {"rectifier.forward": "on", "rectifier.backward": "off"}
    assert doc["initial_jump_energy"] == pytest.approx(150.9, abs=0.05)
    # the generator starts at the screw speed 2 pi X w / lead: jump energy 1/2 J w0^2 exactly
    w0 = 2 * math.pi / 0.025 * 0.01 * 2 * math.pi
    assert doc["initial_jump_energy"] == pytest.approx(0.5 * 1.21 * w0**2, rel=1e-12)
    assert doc["events"][0] == {"t": pytest.approx(0.1465, abs=5e-5), "element": "rectifier.forward", "state": "off"}
    assert doc["energy_balance_residual"] < 1e-10


def test_points_below_two_are_a_usage_error_on_the_command_line_and_in_yaml(tmp_path):
    """A run has at least its two ends as samples: --points 1 used to pass the parser and then
    fail in the engine with another range ('from 2', exit 1)."""
    out = subprocess.run([sys.executable, "-m", "regshock_net", "simulate", str(MODEL), "--points", "1"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "must be from 2 to 10000000" in out.stderr
    path = tmp_path / "one.yaml"
    path.write_text(MODEL.read_text().replace("{type: steady_state}", "{type: steady_state, points: 1}"))
    out = subprocess.run([sys.executable, "-m", "regshock_net", "simulate", str(path)], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 1 and "analysis points must be a whole number from 2 to 10000000" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and f"{path}:" in out.stderr


HALF_WAVE = """regshock: 1
name: half-wave-harvester
parameters: {k_t: 160 kN/m, m: 36 kg, k_m: 40 V*s/m, R: 10 ohm}
road: {class: C, speed: 20 m/s, seed: 2, source: road, n_frequencies: 8}
elements:
  - {name: road, type: displacement_source, nodes: [r, ground]}
  - {name: tyre, type: spring, nodes: [r, wheel], k: k_t}
  - {name: wheel_mass, type: mass, nodes: [wheel], m: m}
  - {name: machine, type: linear_machine, nodes: [wheel, ground, e, ground], k: k_m}
  - {name: rectifier, type: diode, nodes: [e, out]}
  - {name: load, type: resistor, nodes: [out, ground], R: R}
"""


def test_no_quadrature_drops_exactly_the_second_runs_term(tmp_path):
    """A switching harvester on a road: `--no-quadrature` skips the run on N/2 sines, so each
    interval is the batch-means half width alone; with the term, it is wider by the quadrature
    error the JSON reports (road_statistics: h = t95 se + q), and the mean is the same run's."""
    path = tmp_path / "harvester.yaml"
    path.write_text(HALF_WAVE)

    def run(*extra):
        cmd = [sys.executable, "-m", "regshock_net", "simulate", str(path), "--t-end", "10", "--average-from", "2",
               "--json", *extra]
        return json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)

    full, bare = run(), run("--no-quadrature")
    q = full["road"]["quadrature"]["load"]
    assert q is not None and q > 0 and bare["road"]["quadrature"]["load"] is None
    assert bare["road"]["convergence"] == {}
    lo, hi = full["elements"]["load"]["mean_power_ci95"]
    blo, bhi = bare["elements"]["load"]["mean_power_ci95"]
    assert 0.5 * (lo + hi) == pytest.approx(0.5 * (blo + bhi), rel=1e-12)
    assert 0.5 * (hi - lo) - 0.5 * (bhi - blo) == pytest.approx(q, rel=1e-9)
