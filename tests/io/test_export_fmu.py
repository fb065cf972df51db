"""The FMU of `io.export_fmu` (issue 24 item 2), simulated with fmpy.

Sources as written: the FMU's outputs at every communication point equal the engine's exact run
(``sim.trajectory.run``, one run to the end) to 1e-9 of each output's scale, on a linear model
and on a switching one (a diode bridge, with a parameter set in the FMU: it equals the netlist
loaded with that value; clutches and friction step as one run in tests/sim/test_stepping.py).
Held inputs: a current source driven from an FMU input into R || C follows the closed form of a
zero-order-held input. Needs pythonfmu and fmpy (the test extra).
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from helpers import MODELS, NETLISTS

pytest.importorskip("pythonfmu")
pytest.importorskip("fmpy")

from regshock_net.io.export_fmu import fmu_identifier, write_fmu  # noqa: E402
from regshock_net.io.fmu_slave import RegshockSlave  # noqa: E402,F401  (the slave the FMU runs)
from regshock_net.io.netlist import load_netlist  # noqa: E402
from regshock_net.sim.model import Model  # noqa: E402
from regshock_net.sim.trajectory import run  # noqa: E402

RC = NETLISTS / "export" / "rc_held_input.yaml"
# pythonfmu's binary embeds the Python it is loaded into, and a second FMU instance in one Python
# process fails to instantiate (its first one finalizes state it needs): each fmpy run gets its
# own process, as an importing tool's would
# The child leaves by os._exit once its result is on disk: pythonfmu's embedded interpreter can
# abort in the teardown after a finished simulation ("corrupted double-linked list", seen once
# under load here; NTNU-IHB/PythonFMU issue 228), and nothing is left to do by then
FMPY_RUN = """
import json, os, sys
import numpy as np
from fmpy import simulate_fmu
fmu, out, stop, step, start, signal = json.loads(sys.argv[1])
if signal is not None:
    signal = np.array([tuple(r) for r in signal["rows"]], dtype=[(n, float) for n in signal["names"]])
res = simulate_fmu(fmu, stop_time=stop, output_interval=step, start_values=start, input=signal)
np.save(out, res)
sys.stdout.flush()
sys.stderr.flush()
os._exit(0)
"""


def simulate_fmu(fmu: str, tmp_path, stop: float, step: float, start_values=None, signal=None):
    """fmpy's simulate_fmu of `fmu` in a fresh Python process; its structured result array."""
    out = str(tmp_path / "result.npy")
    arg = json.dumps([fmu, out, stop, step, start_values or {}, signal])
    subprocess.run([sys.executable, "-c", FMPY_RUN, arg], check=True, timeout=300)
    return np.load(out)


def fmu_and_engine(path, tmp_path, t_end, step, overrides=None, start_values=None):
    """(fmpy's result, the engine's outputs at the same times) of one netlist."""
    nl = load_netlist(path)
    fmu = str(tmp_path / "model.fmu")
    write_fmu(nl, fmu)
    res = simulate_fmu(fmu, tmp_path, t_end, step, start_values)
    ref_nl = load_netlist(path, overrides or {})
    names = [n for n in res.dtype.names if n != "time"]
    ref = run(Model(ref_nl.network), t_end).series(names, res["time"])
    return res, ref


def worst_error(res, ref) -> float:
    """Largest |FMU - engine| over every output, each in units of its own largest |value|."""
    worst = 0.0
    for name, want in ref.items():
        got = res[name]
        assert np.array_equal(np.isnan(got), np.isnan(want)), name     # a floating node is NaN in both
        scale = max(np.nanmax(np.abs(want)), 1e-300)
        worst = max(worst, float(np.nanmax(np.abs(got - want))) / scale)
    return worst


@pytest.mark.parametrize("model, t_end, values", [
    ("mmr_rig_velocity_linear", 1.0, {}),
    ("rectifier_bridge", 0.2, {"R_L": 3.0}),         # a parameter set in the FMU: the netlist loaded with it
])
def test_fmu_equals_engine(model, t_end, values, tmp_path):
    path = MODELS / f"{model}.yaml"
    res, ref = fmu_and_engine(path, tmp_path, t_end, t_end / 200, values, values)
    assert res["time"][-1] == pytest.approx(t_end)
    worst = worst_error(res, ref)
    print(f"{model}: worst FMU - engine {worst:.1e} of the output's scale")
    assert worst < 1e-9
    if values:                                       # and the parameter acted
        default = run(Model(load_netlist(path).network), t_end).series(["load.power"], res["time"])
        assert np.max(np.abs(default["load.power"] - res["load.power"])) > 0.1


def test_fmu_held_input_follows_the_zero_order_hold_closed_form(tmp_path):
    fmu = str(tmp_path / "rc.fmu")
    write_fmu(load_netlist(RC), fmu)
    h, R, C = 0.01, 2.0, 0.05
    grid = np.arange(0, 0.5 + h / 2, h)
    levels = np.cos(7 * grid) + 0.3
    signal = {"names": ["time", "drive"], "rows": [[float(t), float(u)] for t, u in zip(grid, levels)]}
    res = simulate_fmu(fmu, tmp_path, 0.5, h, {"drive.from_input": True}, signal)
    decay = math.exp(-h / (R * C))
    v = [0.0]
    for i in levels[:-1]:
        v.append(v[-1] * decay + R * i * (1 - decay))
    assert np.allclose(res["time"], grid)
    assert np.max(np.abs(res["a"] - v)) < 1e-9 * np.max(np.abs(v))
    assert np.allclose(res["load.power"], np.array(v) ** 2 / R, rtol=1e-9, atol=1e-12)


def test_fmu_identifier_is_a_c_name():
    assert fmu_identifier("mmr-rig velocity") == "mmr_rig_velocity"
    assert fmu_identifier("2dof") == "net_2dof"
