"""The exact monodromy of a switched period (sim/monodromy.py) against differences of the
period map, and the shooting that uses it."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import shooting
from regshock_net.sim.model import Model
from regshock_net.sim.monodromy import monodromy
from regshock_net.sim.trajectory import run

ROOT = Path(__file__).resolve().parents[1]


def _on_orbit(model: Model):
    T = model.exo.period()
    names = list(model.store_names)
    traj, _ = shooting.periodic_orbit(model, T)
    s = shooting._store_vector(model, traj, 0.0, names)
    return T, names, s, run(model, T, stores=dict(zip(names, s)))


def _differences(model, T, names, s, sides):
    """d s(T)/d s by differences of the period map: central (sides = 0) or one-sided."""
    scale = max(np.linalg.norm(s), 1e-12)
    J = np.empty((len(s), len(s)))
    for j in range(len(s)):
        h = 1e-6 * max(abs(s[j]), scale * 1e-3)
        up, down = s.copy(), s.copy()
        up[j] += h if sides >= 0 else 0.0
        down[j] -= h if sides <= 0 else 0.0
        J[:, j] = (shooting._period_map(model, T, names, up)[0] -
                   shooting._period_map(model, T, names, down)[0]) / (up[j] - down[j])
    return J


@pytest.mark.parametrize("model, values", [("mmr_rig_torque.yaml", {}), ("mmr_rig_torque.yaml", {"c_e": 10.0}),
                                           ("mmr_rig_torque.yaml", {"J_g": 0.02, "c_m": 2.0})])
def test_monodromy_of_the_torque_rig_equals_central_differences(model, values):
    m = Model(rn.load_netlist(ROOT / "models" / model, values).network)
    T, names, s, traj = _on_orbit(m)
    assert len(traj.events) >= 2
    mono = monodromy(m, traj, names)
    J = _differences(m, T, names, s, 0)
    assert np.abs(mono - J).max() <= 1e-6 * np.abs(J).max()


def test_monodromy_of_the_quarter_car_is_the_locked_side_derivative():
    """The orbit starts engaged, so the generator's store is dependent at t = 0 and the
    period map has a kink there (raised, it overruns; lowered, the clutch takes an impulse):
    the monodromy is the derivative on the locked side, the backward difference."""
    m = Model(rn.load_netlist(ROOT / "models" / "quarter_car_mmr.yaml").network)
    T, names, s, traj = _on_orbit(m)
    mono = monodromy(m, traj, names)
    J = _differences(m, T, names, s, -1)
    assert np.abs(mono - J).max() <= 1e-5 * np.abs(J).max()


def test_only_a_single_transversal_crossing_has_a_saltation_matrix():
    """The event's guard: the one row at zero going down; two rows at zero at once (clutches
    switching together) or a grazing touch leave the monodromy undefined (None: the shooting
    then differentiates numerically)."""
    from regshock_net.sim.monodromy import _fired
    G = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, -1.0]])
    z = np.array([0.0, 2.0, 1.0])
    assert _fired(G, z, np.array([-1.0, 0.0, 0.0]), 0.1) == 0
    assert _fired(G, np.array([0.0, 1.0, 1.0]), np.array([-1.0, -1.0, 0.0]), 0.1) is None     # both at zero
    assert _fired(G, z, np.array([1e-13, 0.0, 0.0]), 0.1) is None                             # not going down
    z = np.array([1.0, 0.0, 0.0])
    assert _fired(G, z, np.array([0.0, 1.0, 1.0 + 1e-15]), 0.1) is None                       # grazing
    assert _fired(G, z, np.array([0.0, 1.0, 1.5]), 0.1) == 1
