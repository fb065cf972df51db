"""sim/flux_balance.py: across impulses at a jump. Two coils in series (a cut-set of flow
stores) with different currents i1, i2 end at the common current (L1 i1 + L2 i2) / (L1 + L2):
the flux linkage around their loop is kept, as two capacitors in parallel keep their charge."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from regshock_net.core.elements import Branch, Kind
from regshock_net.sim.flux_balance import FluxBalance, across_row, flux_balance, flux_laws

L1, L2 = 2.0, 3.0
NODES = {"a": 0, "m": 1}


def coils_in_series():
    """L1 [a, m] and L2 [m, ground] in series, closed by a resistor R [a, ground]."""
    branches = [Branch("L1", "L1", "a", "m", Kind.FLOW_STORE, coef=L1),
                Branch("L2", "L2", "m", "ground", Kind.FLOW_STORE, coef=L2),
                Branch("R", "R", "a", "ground", Kind.CONDUCTANCE, coef=1.0)]
    return SimpleNamespace(branches=branches, couplings=[], by_name={b.name: b for b in branches})


def test_across_rows_and_laws():
    np.testing.assert_array_equal(across_row("a", "m", NODES), [1.0, -1.0])
    np.testing.assert_array_equal(across_row("m", "ground", NODES), [0.0, 1.0])      # ground is no unknown
    rows, stores, rates = flux_laws(coils_in_series(), NODES, float)
    # the resistor's across stays bounded (no impulse over it); each coil takes Lambda = L (y - x-)
    np.testing.assert_array_equal(rows, [[1.0, 0.0], [1.0, -1.0], [0.0, 1.0]])
    assert [b.name for b in stores] == ["L1", "L2"]
    np.testing.assert_array_equal(rates, [-L1, -L2])


@pytest.mark.parametrize("i1,i2", [(1.0, 6.0), (-2.0, 0.5), (4.0, 4.0)])
def test_coils_in_series_share_the_flux_weighted_current(i1, i2):
    # the series mode makes L2's current L1's: y_L2 = 1 * y_L1 (no other state or input)
    balance = flux_balance(coils_in_series(), NODES, float, [(1, np.array([1.0, 0.0]), np.zeros(0))])
    assert isinstance(balance, FluxBalance) and balance.n_laws == 3
    y = balance.after(np.array([i1, i2]), np.zeros(0))
    common = (L1 * i1 + L2 * i2) / (L1 + L2)
    np.testing.assert_allclose(y, [common, common], rtol=1e-13, atol=1e-15)
    # energy: the difference's share is lost, never gained
    assert 0.5 * (L1 + L2) * common**2 <= 0.5 * (L1 * i1**2 + L2 * i2**2) + 1e-12
