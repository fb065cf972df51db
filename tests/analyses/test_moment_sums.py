"""analyses/moment_sums.py (issue 22 item 3): a mode's window sums in closed form from its
core eigenbasis equal the per-piece Van Loan moments of ``Propagator.moment_parts`` and the
whole state's second moment (``Piece.P``), also with a zero eigenvalue (the series of
(e^(x T) - 1) / x) and a short piece; the comfort report's numbers on the numpy and compiled
paths agree to 1e-12."""
from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.analyses import moment_sums
from regshock_net.analyses.comfort import comfort_report
from regshock_net.analyses.exact_signals import Piece
from regshock_net.analyses.signal_moments import product_integrals
from regshock_net.sim import kernels
from regshock_net.sim.propagator import Propagator
from helpers import MODELS


def _integrator_with_sines(T: float):
    """dz/dt = M z: a damped oscillator (x, v) driven by two sines, and an integrator q of v
    (a zero eigenvalue of the core), in one mode; a few pieces from one state."""
    M = np.zeros((7, 7))
    M[0, 1] = 1.0
    M[1, 0], M[1, 1], M[1, 3], M[1, 6] = -40.0, -0.8, 2.0, -1.5      # the sines feed v
    M[2, 1] = 1.0                                                     # q' = v: eigenvalue 0
    for k, w in enumerate((3.0, 11.0)):                               # (sin, cos) blocks
        i = 3 + 2 * k
        M[i, i + 1], M[i + 1, i] = w, -w
    prop = Propagator(M, np.arange(3, 7), np.array([3.0, 11.0]))
    z = np.array([0.1, -0.3, 0.05, 0.7, 0.2, -0.4, 0.9])
    pieces = []
    t = 0.0
    for length in (T, 0.4 * T, 1e-5, 2.5 * T):
        pieces.append(Piece(t, length, z, M, prop))
        z = prop.propagate(length, z)
        t += length
    return prop, pieces


@pytest.mark.parametrize("T", [0.05, 0.7])
def test_closed_form_with_a_zero_eigenvalue_equals_the_whole_state_van_loan(T):
    prop, pieces = _integrator_with_sines(T)
    assert moment_sums.eligible(prop) and np.min(np.abs(prop.eigenvalues[:3])) < 1e-12
    rows = np.array([[0.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0], [2.0, 0.0, -1.0, 0.0, 0.3, 0.0, 0.0]])
    for row in rows:
        sig = [(p, row) for p in pieces]
        whole = sum(float(row @ p.P @ row) for p in pieces)
        assert product_integrals(sig) == pytest.approx(whole, rel=1e-12)


def test_batch_equals_moment_parts_piece_by_piece():
    prop, pieces = _integrator_with_sines(0.3)
    left, right = np.eye(7)[[0, 2]], np.array([[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]] * 2)
    batch = moment_sums.Batch(prop, left, right, False)
    batch.pieces = pieces
    sums, split = batch.run(np.arange(7))
    expected = np.zeros(2)
    for p in pieces:
        parts = prop.moment_parts(p.z, p.T)
        expected += parts.pairs(batch.left, batch.right)
    assert len(split) == len(pieces)
    assert np.allclose(sums, expected, rtol=1e-12, atol=1e-14 * np.abs(expected).max())


@pytest.fixture(scope="module")
def car_result():
    model = rn.Model(rn.load_netlist(MODELS / "quarter_car_2dof_mmr.yaml").network)
    return rn.simulate(model, 2.0, average_from=1.0)


@pytest.mark.skipif(not kernels.numba_available(), reason="numba is not installed")
def test_comfort_report_is_the_same_on_both_paths(car_result):
    reports = {}
    for path in ("numpy", "numba"):
        kernels.use(path)
        car_result._signal_cache = None
        try:
            reports[path] = comfort_report(car_result, "body", element="suspension").to_json()
        finally:
            kernels.use(None)
    numbers = [k for k, v in reports["numpy"].items() if isinstance(v, float) and math.isfinite(v)]
    assert {"wk_rms", "wd_rms", "accel_rms", "jerk_rms", "vdv", "travel_rms"} <= set(numbers)
    for k in numbers:
        assert reports["numba"][k] == pytest.approx(reports["numpy"][k], rel=1e-12), k


def test_comfort_on_the_numpy_path_does_not_import_numba():
    code = ("import sys, regshock_net as rn\n"
            "from regshock_net.analyses.comfort import comfort_report\n"
            f"m = rn.Model(rn.load_netlist({str(MODELS / 'quarter_car_2dof_mmr.yaml')!r}).network)\n"
            "rep = comfort_report(rn.simulate(m, 0.3, average_from=0.1), 'body')\n"
            "assert rep.wk_rms > 0 and 'numba' not in sys.modules, sorted(sys.modules)\n")
    env = dict(os.environ, REGSHOCK_KERNELS="numpy")
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
