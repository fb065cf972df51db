"""A grid step from the guard's own dynamics, certified (issue 22, item 1; ``sim/guard_bounds``,
``event_location._guard_step`` and ``EventLocator._search``): the derivative bounds hold
against the exact exponential, and a guard that dips below zero between two grid points,
with its slopes at both ends of the same sign (the walk's dip test cannot see it), is found
at its crossing; the ladder's grid without the certificate misses it."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from regshock_net.sim import event_location, kernels, propagator
from regshock_net.sim.event_location import EventLocator
from regshock_net.sim.guard_bounds import SplitBounds, scalar_floor, step_floor


class _Mode:
    """The parts of an AugmentedMode the event locator uses, for a given M."""

    def __init__(self, M, sine_states, omegas):
        self.M, self.dim = M, M.shape[0]
        self.propagator = propagator.Propagator(M, np.asarray(sine_states), np.asarray(omegas, float))
        self.eigenvalues = self.propagator.eigenvalues
        self.grid_ladder = (float(np.abs(self.eigenvalues).max()), float(self.eigenvalues.real.min()))

    def steps(self, h, k, z):
        return self.propagator.steps(h, k, z)

    def propagate(self, h, z):
        return self.propagator.propagate(h, z)


DELTA, DEPTH = 0.02, 2.3e-6


def _dipping_guard():
    """g(t) = c + p sin(s) + q sin(2 s), s = t - t_c, near s = 0 the cubic c - DELTA^2 s + s^3 / 3:
    a local maximum at s = -DELTA and a minimum DEPTH below zero at s = +DELTA. States
    [sin t, cos t, sin 2t, cos 2t, 1]; the walk starts at s = -1.2 DELTA, where g' > 0, and the
    next grid point (0.1 s on: 0.2 / omega_max) is past the dip with g' > 0 again."""
    M = np.zeros((5, 5))
    for k, w in enumerate((1.0, 2.0)):
        M[2 * k, 2 * k + 1], M[2 * k + 1, 2 * k] = w, -w
    q = (-2.0 + DELTA ** 2) / 6.0
    p = -DELTA ** 2 - 2.0 * q
    c = 2.0 * DELTA ** 3 / 3.0 - DEPTH
    t_c = 1.2 * DELTA
    G = np.array([[p * math.cos(t_c), -p * math.sin(t_c), q * math.cos(2 * t_c), -q * math.sin(2 * t_c), c]])
    z0 = np.array([0.0, 1.0, 0.0, 1.0, 1.0])
    return _Mode(M, [0, 1, 2, 3], [1.0, 2.0]), G, z0, lambda t: c + p * math.sin(t - t_c) + q * math.sin(2 * (t - t_c))


def test_the_adversarial_guard_hides_its_dip_between_grid_points():
    aug, G, z0, g = _dipping_guard()
    h = event_location.grid_step(aug, 0.0)
    assert h == pytest.approx(0.1)
    slope = lambda t: (g(t + 1e-7) - g(t - 1e-7)) / 2e-7  # noqa: E731
    assert g(0.0) > 0 and g(h) > 0 and slope(0.0) > 0 and slope(h) > 0
    assert min(g(t) for t in np.linspace(0, h, 2001)) < -0.5 * DEPTH


@pytest.mark.parametrize("modal", [True, False])
def test_a_dip_between_grid_points_is_found(modal, monkeypatch):
    """On the numpy walk, whose step the test patches (the compiled walks have their own
    certificate, tested in test_compiled_walk.py), also under REGSHOCK_KERNELS=numba."""
    monkeypatch.setenv("REGSHOCK_KERNELS", "numpy")
    kernels.use(None)
    aug, G, z0, g = _dipping_guard()
    first = brentq(g, 0.0, 1.2 * DELTA + DELTA, xtol=1e-15)
    found = EventLocator(modal=modal).next_event(("dip", modal), aug, G, z0, 0.0, 1.0)
    assert found is not None and abs(found[0] - first) <= 1e-12
    assert abs(g(found[0])) <= 1e-12
    with monkeypatch.context() as m:                  # the ladder alone, no certificate: missed
        m.setattr(event_location, "_guard_step", lambda aug, walker, z: (0.0, np.inf))
        assert EventLocator(modal=modal).next_event(("dip", modal), aug, G, z0, 0.0, 1.0) is None


@pytest.mark.parametrize("eigen_cond", [propagator.EIGEN_COND, 0.0])
def test_the_third_derivative_bound_holds(eigen_cond, monkeypatch):
    """Against g''' = G M^3 expm(M t) z sampled over the chunk, from the eigenbasis and (no
    eigenbasis trusted) from the logarithmic norm, on a split mode with 20 sines."""
    monkeypatch.setattr(propagator, "EIGEN_COND", eigen_cond)
    rng = np.random.default_rng(4)
    n, K = 5, 20
    omega = rng.uniform(1, 50, K)
    M = np.zeros((n + 2 * K, n + 2 * K))
    M[:n, :n] = -np.eye(n) + 0.5 * rng.normal(size=(n, n))
    M[:n, n:] = rng.normal(size=(n, 2 * K))
    for k, w in enumerate(omega):
        M[n + 2 * k, n + 2 * k + 1], M[n + 2 * k + 1, n + 2 * k] = w, -w
    prop = propagator.Propagator(M, np.arange(n, n + 2 * K), omega)
    assert prop.split and (prop.eigenbasis is None) == (eigen_cond == 0.0)
    G = rng.normal(size=(3, n + 2 * K))
    z = rng.normal(size=n + 2 * K)
    L = 0.7
    terms = SplitBounds(prop, G).terms(z)
    bound0, bound3 = terms.at(0, L), terms.at(3, L)
    M3 = G @ np.linalg.matrix_power(M, 3)
    for t in np.linspace(0.0, L, 57):
        zt = expm(M * t) @ z
        assert np.all(np.abs(G @ zt) <= bound0 * (1 + 1e-12))
        assert np.all(np.abs(M3 @ zt) <= bound3 * (1 + 1e-12))


def test_the_step_floor_is_below_the_cubic_it_bounds():
    """On cubics with |g'''| = B exactly (the worst case the floor allows) the floor is at or
    below the true minimum over the step, and within rounding of it for the worst sign."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        c = rng.normal(size=4)
        B, h = abs(c[3]) * 6.0, rng.uniform(0.1, 2.0)
        f = lambda s: c[0] + s * (c[1] + s * (c[2] - s * c[3]))  # noqa: E731
        d = lambda s: c[1] + s * (2 * c[2] - 3 * s * c[3])  # noqa: E731
        e = lambda s: 2 * c[2] - 6 * s * c[3]  # noqa: E731
        true_min = float(f(np.linspace(0, h, 4001)).min())
        ends = (f(0.0), d(0.0), e(0.0)), (f(h), d(h), e(h))
        floor = scalar_floor(*ends, h, B)
        assert floor <= true_min + 1e-12
        vec = step_floor(*(np.array([[v]]) for v in ends[0]), *(np.array([[v]]) for v in ends[1]), h, np.array([B]))
        assert vec[0, 0] <= true_min + 1e-12
