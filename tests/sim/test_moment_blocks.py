"""The many-sine path in the exosystem's block structure (issue 22, item 1): the rates at an
event (``Exosystem.rate``, ``AugmentedMode.rate``) and a piece's window moment taken block by
block (``moment_blocks``) are the dense products they replace, on a random split mode with a
core, a constant and 30 sines, and on the 2-DOF MMR car's modes."""
from __future__ import annotations

import numpy as np

import regshock_net as rn
from regshock_net.sim import propagator
from regshock_net.sim.moment_blocks import block_pairs

from helpers import MODELS


def _random_split_mode(rng, n=6, K=30):
    omega = rng.uniform(1, 300, K)
    M = np.zeros((n + 2 * K, n + 2 * K))
    M[:n, :n] = -np.eye(n) + 0.2 * rng.normal(size=(n, n))
    M[:n, n:] = rng.normal(size=(n, 2 * K))
    for k, w in enumerate(omega):
        M[n + 2 * k, n + 2 * k + 1], M[n + 2 * k + 1, n + 2 * k] = w, -w
    return propagator.Propagator(M, np.arange(n, n + 2 * K), omega)


def test_a_piece_moment_in_blocks_is_the_dense_quadratic_form():
    rng = np.random.default_rng(5)
    prop = _random_split_mode(rng)
    assert prop.split
    parts = prop.moment_parts(rng.normal(size=prop.dim), 0.37)
    L, R = rng.normal(size=(7, prop.dim)), rng.normal(size=(7, prop.dim))
    nc = parts.n_core
    P = np.zeros((prop.dim, prop.dim))                 # the blocks assembled by hand
    P[:nc, :nc], P[:nc, nc:], P[nc:, :nc] = parts.core, parts.cross, parts.cross.T
    dense = np.einsum("ij,ij->i", L @ P, R)
    assert np.allclose(parts.pairs(L, R), dense, rtol=1e-13, atol=1e-13 * np.abs(dense).max())
    S = rng.normal(size=(prop.dim - nc, prop.dim - nc))
    P_s = np.zeros_like(P)
    P_s[nc:, nc:] = S
    expected = np.einsum("ij,ij->i", L @ P_s, R)
    assert np.allclose(block_pairs(L, R, nc, sines=S), expected, rtol=1e-13, atol=1e-13 * np.abs(expected).max())


def test_the_rates_at_an_event_are_the_dense_products():
    text = (MODELS / "quarter_car_2dof_mmr.yaml").read_text().replace("n_frequencies: 100", "n_frequencies: 12")
    model = rn.Model(rn.loads_netlist(text).network)
    run = rn.simulate(model, 0.3)
    rng = np.random.default_rng(1)
    keys = {seg.key for seg in run.trajectory.segments}
    assert len(keys) >= 2
    for key in keys:
        aug = model.augmented(key)
        z = rng.normal(size=aug.dim)
        assert np.array_equal(model.exo.rate(z[aug.xis]), model.exo.S @ z[aug.xis])
        assert np.array_equal(aug.rate(z), aug.M @ z)


def test_rows_into_the_split_basis_by_blocks_are_the_dense_product():
    """``MomentParts.in_basis``: rows over z taken into u = [w; xi] from the basis' blocks."""
    rng = np.random.default_rng(11)
    prop = _random_split_mode(rng)
    parts = prop.moment_parts(rng.normal(size=prop.dim), 0.2)
    rows = rng.normal(size=(9, prop.dim))
    dense = rows @ parts.basis
    assert np.allclose(parts.in_basis(rows), dense, rtol=1e-14, atol=1e-14 * np.abs(dense).max())
