"""Issue 22, item 3: comfort's Taylor parts on the compiled path (``compiled_taylor`` through
``modal_signals``): peaks and the VDV's power integrals of a sine against their closed forms,
and on the road car against the numpy path (its pruned and its full peak search) to 1e-12;
pieces without the modal form are left to the numpy search; comfort on the numpy path never
imports numba."""
from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses import exact_signals
from regshock_net.analyses.comfort import _derivative, _travel, _weighted
from regshock_net.components import Damper, ForceSource, Mass, VelocitySource
from regshock_net.sim import kernels, modal_signals
from helpers import MODELS, ROOT
from test_kernels import numba_installed

M, C, V, F = 2.0, 30.0, 0.1, 2.0
W = 2 * math.pi * F
A = V * C / abs(C + 1j * W * M)
PHI = -math.atan(W * M / C)


@pytest.fixture
def numba_path():
    kernels.use("numba")
    yield
    kernels.use(None)


def on_path(path: str, compute):
    kernels.use(path)
    try:
        return compute()
    finally:
        kernels.use(None)


@pytest.fixture(scope="module")
def sine():
    """A body on a damper over a sinusoidal base, steady state: y = A sin(w t + phi)."""
    net = rn.Network("md")
    net.add(VelocitySource("base", ["r", "ground"], waveform=rn.Sine(amplitude=V, frequency=F)),
            Damper("s", ["r", "body"], c=C), Mass("bm", ["body"], m=M))
    res = rn.steady_state(net)
    return exact_signals.signal_cache(res).rows(lambda aug: aug.output("body"))


@pytest.fixture(scope="module")
def car():
    """The road car, 1.5 s, window [0.5, 1.5] s (numpy path: the same run for both)."""
    kernels.use("numpy")
    res = rn.simulate(rn.Model(rn.load_netlist(MODELS / "quarter_car_2dof_mmr.yaml").network), 1.5, average_from=0.5)
    kernels.use(None)
    return res


@numba_installed
def test_a_sine_s_peak_and_fourth_power_on_the_compiled_path(sine, numba_path, monkeypatch):
    assert all(modal_signals.has_modal_form(p.prop) for p, _ in sine)
    monkeypatch.setattr(exact_signals, "_chunk_peak", None)          # no piece left to the numpy search
    monkeypatch.setattr(exact_signals.Piece, "expansions", None)
    top, at = exact_signals.peak(sine)
    assert top == pytest.approx(A, rel=1e-12) and at == pytest.approx((math.pi / 2 - PHI) / W, rel=1e-9)
    assert exact_signals.peak(sine, offset=A)[0] == pytest.approx(2 * A, rel=1e-12)
    i2, i4 = exact_signals.power_integrals(sine)
    assert i2 == pytest.approx(A**2 / 2 / F, rel=1e-12) and i4 == pytest.approx(3 * A**4 / 8 / F, rel=1e-12)


def car_signals(res):
    return [_derivative(res, "body", 1), _derivative(res, "body", 2)], _travel(res, "suspension")[0], \
        _weighted(res, "body", "Wk")


def taylor_parts(res, full: bool = False, monkeypatch=None) -> list[float]:
    """Peaks (values and instants) of acceleration and jerk (one pass), of the travel about an
    offset, and the Wk signal's power integrals; `full`: every interval searched (no floor)."""
    if full:
        whole = exact_signals._chunk_peak
        monkeypatch.setattr(exact_signals, "_chunk_peak", lambda *a: whole(*a[:6]))
    derivs, travel, wk = car_signals(res)
    out = [x for top in exact_signals.peaks(derivs) for x in top]
    out += list(exact_signals.peak(travel, offset=0.01)) + list(exact_signals.power_integrals(wk))
    return out


@numba_installed
def test_compiled_peaks_and_vdv_equal_the_numpy_ones_on_the_car(car, monkeypatch):
    compiled = on_path("numba", lambda: taylor_parts(car))
    pruned = on_path("numpy", lambda: taylor_parts(car))
    full = on_path("numpy", lambda: taylor_parts(car, True, monkeypatch))
    assert pruned[:6] == full[:6]
    values, instants = [0, 2, 4, 6, 7], [1, 3, 5]
    for ref in (pruned, full):
        assert max(abs(compiled[i] - ref[i]) / abs(ref[i]) for i in values) <= 1e-12
        assert max(abs(compiled[i] - ref[i]) for i in instants) <= 1e-12
    assert all(modal_signals.has_modal_form(p.prop) for p, _ in car_signals(car)[2])


@numba_installed
def test_pieces_without_a_modal_form_are_left_to_the_numpy_search(car, sine):
    """A free mass under a sine force (a Jordan block: no eigenbasis) beside the car's pieces in
    one signal: the compiled groups and the numpy rest give the numpy path's peak and powers."""
    net = rn.Network("free")
    net.add(ForceSource("push", ["x", "ground"], waveform=rn.Sine(amplitude=50.0, frequency=3.0)), Mass("m", ["x"], m=2.0))
    free = rn.simulate(net, 0.4)
    free_sig = exact_signals.signal_cache(free).rows(lambda aug: aug.output("x"))
    assert not any(modal_signals.has_modal_form(p.prop) for p, _ in free_sig)
    travel = car_signals(car)[1]
    mixed = travel[: len(travel) // 2] + free_sig + travel[len(travel) // 2:]

    def parts():
        return list(exact_signals.peak(mixed)) + list(exact_signals.power_integrals(free_sig + sine))
    compiled, ref = on_path("numba", parts), on_path("numpy", parts)
    assert abs(compiled[1] - ref[1]) <= 1e-12
    assert max(abs(compiled[i] - ref[i]) / abs(ref[i]) for i in (0, 2, 3)) <= 1e-12


def test_comfort_on_the_numpy_path_never_imports_numba():
    code = ("import sys\nimport regshock_net as rn\nfrom regshock_net.analyses.comfort import comfort_report\n"
            f"res = rn.simulate(rn.load_netlist({str(MODELS / 'quarter_car_2dof_mmr.yaml')!r}).network, 0.3)\n"
            "rep = comfort_report(res, 'body', element='suspension')\n"
            "assert rep.vdv > 0 and rep.travel_peak > 0\n"
            "print('numba' in sys.modules, file=sys.stderr)\n")
    env = {**os.environ, "REGSHOCK_KERNELS": "numpy"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stderr.strip().splitlines()[-1] == "False"


@numba_installed
def test_the_compiled_newton_finds_the_numpy_bracketed_zero(numba_path):
    """``compiled_taylor._zero`` (one series, Horner) against ``exact_signals._bracketed_zeros``
    (columns, powers) on series of decaying random coefficients whose derivative changes sign."""
    from regshock_net.sim import compiled_taylor
    rng = np.random.default_rng(7)
    found = 0
    for _ in range(40):
        C = rng.normal(size=exact_signals.TAYLOR_ORDER + 1) / np.array([math.factorial(p) for p in range(31)], dtype=float)
        dC = C[1:] * np.arange(1, C.size)
        d0, d1 = dC[0], float(np.sum(dC))
        if d0 * d1 >= 0:
            continue
        ref = exact_signals._bracketed_zeros(dC[:, None], np.array([d0]), 1.0)[0]
        u = compiled_taylor._zero(C, d0, d1, exact_signals.BISECTIONS)
        assert abs(u - ref) <= 1e-14 and abs(np.polynomial.polynomial.polyval(u, dC)) <= 1e-14 * np.abs(dC).sum()
        found += 1
    assert found >= 5


@numba_installed
def test_the_acceleration_steps_compiled_equal_the_numpy_ones(car):
    """``comfort.accel_steps`` takes each segment's end state from the compiled sampling there
    (``kernels.sample``): the same jumps to 1e-12 of the largest."""
    from regshock_net.analyses.comfort import accel_steps
    compiled, ref = on_path("numba", lambda: accel_steps(car, "body")), on_path("numpy", lambda: accel_steps(car, "body"))
    assert len(compiled) == len(ref) >= 10 and [t for t, _ in compiled] == [t for t, _ in ref]
    scale = max(abs(s) for _, s in ref)
    assert max(abs(a - b) for (_, a), (_, b) in zip(compiled, ref)) <= 1e-12 * scale
