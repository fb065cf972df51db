"""The window energies of chosen elements alone (sim/element_energies.py): equal to the whole
window's, to a quadrature of the element's power, and a steady state's pending window
integrates only what is asked until one of its other fields is read."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

import regshock_net as rn
from helpers import MODELS
from regshock_net.sim.element_energies import PendingWindow, element_energies
from regshock_net.sim.model import Model

RIG = MODELS / "mmr_rig_velocity.yaml"


@pytest.fixture(scope="module")
def orbit():
    return rn.steady_state(Model(rn.load_netlist(RIG).network, {"c_e": 3.0, "J_g": 0.4}))


def test_each_element_alone_is_the_window_and_the_quadrature_of_its_power(orbit):
    traj, T = orbit.trajectory, orbit.period
    full = traj.window(0.0, T)
    cuts = sorted({0.0, T, *(e.t for e in traj.events if 0.0 < e.t < T)})   # smooth between events
    for name in full.energy:
        alone = element_energies(traj, [name], 0.0, T)[name]
        assert alone == pytest.approx(full.energy[name], rel=1e-13, abs=1e-15)
        quadrature = 0.0
        for a, b in zip(cuts[:-1], cuts[1:]):
            t = np.linspace(a + 1e-12, b - 1e-12, 2001)        # inside the piece: one mode
            quadrature += simpson(traj.series([f"{name}.power"], t)[f"{name}.power"], x=t)
        assert abs(alone - quadrature) <= 1e-10 * abs(full.energy["load"]), name


def test_a_pending_window_integrates_what_is_asked_then_the_whole_on_reading(orbit):
    traj, T = orbit.trajectory, orbit.period
    w = PendingWindow(traj, 0.0, T)
    load = w.energies(["load"])["load"]
    assert w._report is None                                  # nothing else integrated
    assert w.energy_balance_residual < 1e-9 and w._report is not None
    assert w.energies(["load"])["load"] == load               # given again as first given
    assert w.energy["generator"] == w.energies(["generator"])["generator"]


def test_a_results_energies_sum_a_macros_members_as_element_energies_does(orbit):
    fresh = rn.steady_state(orbit.model)
    asked = fresh.energies(["rectifier", "load"])
    totals = fresh.element_energies()
    assert asked["rectifier"] == pytest.approx(totals["rectifier"], abs=1e-15)
    assert asked["load"] == pytest.approx(totals["load"], rel=1e-13)
    with pytest.raises(rn.RegshockError, match="no element 'nothing'"):
        fresh.energy("nothing")
