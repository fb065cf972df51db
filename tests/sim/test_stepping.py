"""`sim.stepping.Stepper`: a run cut at arbitrary communication points is the one exact run.

Against ``trajectory.run`` to the end (one run, its own event sequence) on switching networks
whose events fall between the steps (clutches, a diode clamp, stick-slip friction), and a
held input that never changes is the waveform it replaced (a constant)."""
from __future__ import annotations

import numpy as np
import pytest

from helpers import MODELS, NETLISTS
from regshock_net.core.errors import SimulationError
from regshock_net.io.netlist import load_netlist
from regshock_net.sim.model import Model
from regshock_net.sim.stepping import Stepper, hold_inputs
from regshock_net.sim.trajectory import run


def stepped(model: Model, times: np.ndarray, names: list[str], stepper: Stepper | None = None):
    st = stepper or Stepper(model)
    rows = []
    for t in times:
        st.advance(float(t))
        rows.append([st.values(names)[n] for n in names])
    return np.array(rows).T, st


@pytest.mark.parametrize("path", [MODELS / "mmr_rig_velocity.yaml", MODELS / "prototype_rig.yaml",
                                  NETLISTS / "switching" / "corpus" / "clamp.yaml"])
def test_steps_equal_one_run(path):
    nl = load_netlist(path)
    model = Model(nl.network)
    names = [f"{el.name}.power" for el in model.elements]
    times = np.sort(np.r_[0.0, np.random.default_rng(1).uniform(0, 0.6, 37), 0.6])
    got, st = stepped(Model(nl.network), times, names)
    traj = run(model, 0.6)
    want = traj.series(names, times)
    for row, n in zip(got, names):
        assert np.allclose(row, want[n], rtol=1e-10, atol=1e-10 * max(1.0, np.max(np.abs(want[n])))), n
    assert [e.element for e in st.events] == [e.element for e in traj.events]


def test_a_held_input_is_the_constant_it_holds():
    nl = load_netlist(NETLISTS / "export" / "rc_held_input.yaml")
    model = Model(nl.network)
    hold_inputs(model, {"drive": 0.8})
    times = np.linspace(0, 0.4, 9)
    got, st = stepped(model, times, ["a"], Stepper(model, held=["drive"]))
    R, C = 2.0, 0.05
    assert np.allclose(got[0], 0.8 * R * (1 - np.exp(-times / (R * C))), rtol=1e-10, atol=1e-13)
    with pytest.raises(SimulationError, match="not a held input"):
        st.set_level("load", 1.0)
    with pytest.raises(SimulationError, match="must end at or after"):
        st.advance(0.1)
