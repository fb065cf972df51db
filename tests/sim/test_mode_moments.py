"""Issue 22: a mode's split pieces summed before their quadratic forms (``mode_moments``): the
summed core and core-sine blocks (one solve per sine and mode) give the per-piece blocks' sums
and forms (``Propagator.moment_parts`` with its core-sine block, as before), on a random split
mode with and without a core eigenbasis, on both kernel paths; and the car's window energies
equal a Gauss-Legendre quadrature of its sampled powers."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import kernels, propagator
from regshock_net.sim.mode_moments import ModeMoments
from regshock_net.sim.trajectory import run

from helpers import MODELS
from test_kernels import numba_installed

PATHS = ["numpy", pytest.param("numba", marks=numba_installed)]


@pytest.fixture(params=PATHS)
def path(request):
    kernels.use(request.param)
    yield request.param
    kernels.use(None)


def _split_mode_with_a_position(rng, n=5, K=24):
    """A core of n states driven by K sines, and one more state (a node displacement) that
    integrates the first core state and feeds nothing: the states but it form a restriction
    without an eigenbasis, all of them a propagator with one."""
    omega = rng.uniform(1, 300, K)
    d = n + 2 * K + 1
    M = np.zeros((d, d))
    M[:n, :n] = -np.eye(n) + 0.3 * rng.normal(size=(n, n))
    M[:n, n:n + 2 * K] = rng.normal(size=(n, 2 * K))
    for k, w in enumerate(omega):
        M[n + 2 * k, n + 2 * k + 1], M[n + 2 * k + 1, n + 2 * k] = w, -w
    M[d - 1, 0] = 1.0
    return propagator.Propagator(M, np.arange(n, n + 2 * K), omega), np.arange(d - 1)


@pytest.mark.parametrize("restricted", [False, True])
def test_summed_pieces_are_the_sum_of_the_pieces(path, restricted):
    rng = np.random.default_rng(3)
    prop, keep = _split_mode_with_a_position(rng)
    keep = keep if restricted else None
    assert (prop._part(keep).eigenbasis is None) == restricted
    mode, whole = ModeMoments(), []
    for T in rng.uniform(0.002, 0.09, 9):
        z0 = rng.normal(size=prop.dim)
        piece = prop.moment_parts(z0, T, keep)
        if piece.basis is None:                   # its split form cancels: taken unsplit, per piece
            continue
        whole.append(piece)
        deferred = prop.moment_parts(z0, T, keep, cross=False)
        assert deferred.cross is None and deferred.deferred is not None
        np.testing.assert_array_equal(deferred.core, whole[-1].core)
        mode.add(deferred)
    assert len(whole) >= 6
    width = whole[0].core.shape[0] + whole[0].cross.shape[1]
    left, right = rng.normal(size=(6, width)), rng.normal(size=(6, width))
    cross = sum(p.cross for p in whole)
    assert np.abs(mode.cross() - cross).max() <= 1e-13 * np.abs(cross).max()
    forms = sum(p.pairs(left, right) for p in whole)
    assert np.abs(mode.pairs(left, right) - forms).max() <= 1e-13 * np.abs(forms).max()
    with pytest.raises(ValueError):
        prop.moment_parts(rng.normal(size=prop.dim), 0.01, keep, cross=False).pairs(left, right)


def test_the_cars_window_energies_equal_a_quadrature_of_its_powers(path):
    """Every element's energy over a window of the car on a 20-sine road (several modes, each
    of many pieces) against 16-point Gauss-Legendre on stretches of at most 10 ms of each piece
    (3 rad of the road's top sine) of its sampled power (the states by propagation, no moment):
    smooth within a piece, converged to 5e-15 (24 points on whole pieces of up to 0.11 s: 3e-8)."""
    text = (MODELS / "quarter_car_2dof_mmr.yaml").read_text().replace("n_frequencies: 100", "n_frequencies: 20")
    model = rn.Model(rn.loads_netlist(text).network)
    traj = run(model, 1.0)
    t0, t1 = 0.4, 1.0
    pieces = [(max(s.t0, t0), min(s.t1, t1)) for s in traj.segments if min(s.t1, t1) > max(s.t0, t0)]
    assert len(pieces) >= 12 and len({s.key for s in traj.segments if s.t1 > t0}) >= 2
    nodes, weights = np.polynomial.legendre.leggauss(16)
    names = [f"{el.name}.power" for el in model.elements]
    quadrature = dict.fromkeys(names, 0.0)
    for a, b in pieces:
        edges = np.linspace(a, b, int(np.ceil((b - a) / 0.01)) + 1)
        half = 0.5 * np.diff(edges)
        times = (half[:, None] * nodes[None, :] + 0.5 * (edges[:-1] + edges[1:])[:, None]).ravel()
        powers = traj.series(names, times)
        for n in names:
            quadrature[n] += float(np.sum(half * (powers[n].reshape(half.size, nodes.size) @ weights)))
    energy = traj.window(t0, t1).energy
    got = np.array([energy[n[:-len(".power")]] for n in names])
    want = np.array([quadrature[n] for n in names])
    assert np.abs(got - want).max() <= 1e-13 * np.abs(want).max()
