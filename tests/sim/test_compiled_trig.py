"""Issue 22: ``compiled_trig.sincos_of``, the compiled path's cos and sin of many phases at once,
against 40-digit mpmath: within an ulp of 1 (2.2e-16) from tiny phases to 1e7 rad (past the
reduction's range, where it hands over to libm), at the quadrant boundaries, negative and zero
phases; NaN and inf as libm gives them; and against libm on a road's phases (omega 0.6-140 rad/s
over 20 s), every value within an ulp of libm's.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from test_kernels import numba_installed

mpmath = pytest.importorskip("mpmath")
ULP = 2.0 ** -52


@pytest.fixture(scope="module")
def trig():
    from regshock_net.sim import kernels
    kernels.use("numba")
    kernels.walk_module()                          # numba's cache folder set first
    from regshock_net.sim import compiled_trig
    yield compiled_trig
    kernels.use(None)


def _exact(x: float) -> tuple[float, float]:
    with mpmath.workdps(40):
        v = mpmath.mpf(x)
        return float(mpmath.cos(v)), float(mpmath.sin(v))


@numba_installed
@pytest.mark.parametrize("top", [1e-8, 0.2, 3.0, 700.0, 1e4, 1.4e6, 1e7])
def test_sincos_of_is_within_an_ulp_of_the_exact_values(trig, top):
    rng = np.random.default_rng(int(math.log10(top) + 20))
    x = rng.uniform(-top, top, 400)
    co, si = np.empty_like(x), np.empty_like(x)
    trig.sincos_of(x, 1.0, co, si)
    exact = np.array([_exact(v) for v in x])
    assert np.abs(co - exact[:, 0]).max() <= ULP
    assert np.abs(si - exact[:, 1]).max() <= ULP


@numba_installed
def test_sincos_of_at_the_quadrant_boundaries_and_the_odd_inputs(trig):
    q = np.arange(-40, 41)
    x = np.concatenate([q * (math.pi / 4), np.nextafter(q * (math.pi / 4), np.inf), [0.0, -0.0, 1e-300],
                        [trig.LIBM_FROM * 0.999, trig.LIBM_FROM * 1.001]])
    co, si = np.empty_like(x), np.empty_like(x)
    trig.sincos_of(x, 1.0, co, si)
    exact = np.array([_exact(v) for v in x])
    assert np.abs(co - exact[:, 0]).max() <= ULP and np.abs(si - exact[:, 1]).max() <= ULP
    odd = np.array([np.nan, np.inf, -np.inf])
    co, si = np.empty(3), np.empty(3)
    trig.sincos_of(odd, 1.0, co, si)
    assert np.isnan(co).all() and np.isnan(si).all()


@numba_installed
def test_sincos_of_scales_by_t_as_one_product_and_stays_within_an_ulp_of_libm(trig):
    omega = np.linspace(0.6, 140.0, 400)
    for t in (0.0, 1e-9, 2.5, 19.99):
        co, si = np.empty(400), np.empty(400)
        trig.sincos_of(omega, t, co, si)
        phase = omega * t
        assert np.abs(co - np.cos(phase)).max() <= ULP and np.abs(si - np.sin(phase)).max() <= ULP
        exact = np.array([_exact(v) for v in phase[::37]])
        assert np.abs(co[::37] - exact[:, 0]).max() <= ULP and np.abs(si[::37] - exact[:, 1]).max() <= ULP
