"""The start's impulse balance (sim/model.py ``Model.consistent_jump``) at rounding level: a
network at rest whose inputs move only behind springs takes no impulse, so every velocity after
the start is exactly zero, whatever rounding the least-squares solve leaves (it left 1e-44 m/s,
whose signs then chose the jump mode of the half car and no consistent mode was found)."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from helpers import MODELS
from regshock_net.sim.model import ROUNDING, _snap

HALF = MODELS / "half_car_mmr.yaml"


@pytest.mark.parametrize("m_b", [470.0, 560.0])
def test_a_half_car_at_rest_starts_with_no_velocity_at_all(m_b):
    net = rn.load_netlist(HALF, {"m_b": m_b}).network
    r = rn.simulate(net, 0.002)
    start = r.series(["body", "pitch", "wheel_f", "wheel_r", "wg_f", "wg_r"], np.array([0.0]))
    assert all(v[0] == 0.0 for v in start.values()), start
    assert r.energy_balance_residual < 1e-9


def test_snap_zeroes_only_what_lies_within_the_rounding_of_its_terms():
    terms = np.array([1.0, 1.0, 1e-30, 0.0])
    value = np.array([0.5 * ROUNDING, 2.0 * ROUNDING, 1e-30, 0.0])
    assert _snap(value, terms).tolist() == [0.0, 2.0 * ROUNDING, 1e-30, 0.0]
