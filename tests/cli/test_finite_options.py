"""Finite or refused (issue 20 item 6): every numeric option finite and within its physical
range, windows no shorter than the engine's time resolution, and no option given twice; each
refusal one line, no traceback, the right exit code, named by its field."""
from __future__ import annotations

import math
import subprocess
import sys

import pytest

import regshock_net as rn
from regshock_net.analyses.sir import SourceIsolatorReceiver
from regshock_net.components import Damper, Mass
from regshock_net.core.errors import AnalysisError, NetlistError, SimulationError
from regshock_net.core.limits import MAX_FREQUENCY, MIN_DURATION, time_window_problem

from helpers import MODELS

RIG = str(MODELS / "mmr_rig_velocity.yaml")
CAR = str(MODELS / "quarter_car_2dof.yaml")
CAR_MMR = str(MODELS / "quarter_car_2dof_mmr.yaml")


def regshock(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "regshock_net", *argv], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("argv, code, words", [
    (["comfort", CAR_MMR, "--node", "body", "--t-end", "1e-12"], 2, "--t-end 1e-12: the run must last at least 1e-09 s"),
    (["simulate", RIG, "--t-end", "1e-300"], 2, "--t-end"),
    (["simulate", RIG, "--t-end", "nan"], 2, "--t-end"),
    (["mobility", CAR, "--port", "body,ground", "--at", "1e200"], 2, "--at: frequency 1e200 must be from 0 to 1e+12 Hz"),
    (["mobility", CAR, "--port", "body,ground", "--at", "inf"], 2, "--at"),
    (["sir", CAR, "--isolator", "suspension,damper,inerter", "--amplitude", "nan"], 2, "--amplitude"),
    (["sir", CAR, "--isolator", "suspension,damper,inerter", "--amplitude", "-1"], 2, "--amplitude"),
    (["sweep", RIG, "--grid", "c_e=1,2", "--metric", "load.mean_power", "--metric", "load.mean_power"], 2,
     "--metric load.mean_power is given twice"),
    (["sweep", RIG, "--random", "3", "--range", "c_e=1:2", "--range", "c_e=1:3"], 2, "--range c_e is given twice"),
    (["sweep", RIG, "--grid", "c_e=1,2", "--grid", "c_e=3,4"], 1, "'c_e' is swept twice"),
])
def test_out_of_range_options_are_one_line_errors(argv, code, words):
    out = regshock(*argv)
    assert out.returncode == code, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr and words in lines[0], out.stderr


def test_a_netlist_time_below_the_resolution_names_its_field_and_line(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text("regshock: 1\nname: tiny\nelements:\n  - {name: m, type: mass, nodes: [x], m: 1}\n"
                    "  - {name: d, type: damper, nodes: [x, ground], c: 1}\n"
                    "analyses:\n  - {type: transient, t_end: 1 s, average_from: 0.9999999999999 s}\n")
    with pytest.raises(NetlistError) as info:
        rn.load_netlist(path)
    assert info.value.line == 7 and "averaging window" in info.value.message
    path.write_text(path.read_text().replace("t_end: 1 s, average_from: 0.9999999999999 s", "t_end: 1e-300 s"))
    with pytest.raises(NetlistError, match="t_end must be a time from 1e-09 s"):
        rn.load_netlist(path)


def test_the_library_refuses_the_same_windows():
    net = rn.Network("md").add(Mass("m", ["x"], m=1.0), Damper("d", ["x", "ground"], c=1.0))
    with pytest.raises(SimulationError, match="t_end must be a time from"):
        rn.simulate(net, t_end=1e-12)
    with pytest.raises(SimulationError, match="averaging window"):
        rn.simulate(net, t_end=1.0, average_from=1.0 - 1e-12)
    assert rn.simulate(net, t_end=MIN_DURATION).t_end == MIN_DURATION          # the shortest run runs
    assert time_window_problem(math.nan) and time_window_problem(1.0, math.inf) and not time_window_problem(1.0, 0.5)
    assert MAX_FREQUENCY == 1e12


def test_a_non_finite_source_amplitude_is_refused_by_the_library():
    sir = SourceIsolatorReceiver(rn.load_netlist(CAR), "suspension,damper,inerter")
    assert sir.harvested_power([1.0], amplitude=2.0)[0] == pytest.approx(4 * sir.harvested_power([1.0])[0], rel=1e-12)
    for bad in (math.nan, math.inf, 0.0, -1.0):
        with pytest.raises(AnalysisError, match="amplitude must be a finite peak value > 0"):
            sir.harvested_power([1.0], amplitude=bad)
