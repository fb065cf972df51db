"""analyses/exact_signals.py: exact window statistics of a signal y = row . z on a run's
trajectory, for the body velocity of a body on a damper over a sinusoidal base (steady
state): y = A sin(w t + phi), A = V c / |c + j w m|, phi = -atan(w m / c)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.exact_signals import (Piece, has_nan, mean, mean_square, peak, power_integrals,
                                                 signal_cache, window)
from regshock_net.analyses.results import steady_state
from regshock_net.components import Damper, Mass, VelocitySource

M, C, V, F = 2.0, 30.0, 0.1, 2.0
W = 2 * math.pi * F
A = V * C / abs(C + 1j * W * M)
PHI = -math.atan(W * M / C)


@pytest.fixture(scope="module")
def result():
    net = rn.Network("md")
    net.add(VelocitySource("base", ["r", "ground"], waveform=rn.Sine(amplitude=V, frequency=F)),
            Damper("s", ["r", "body"], c=C), Mass("bm", ["body"], m=M))
    return steady_state(net)


def test_window_and_pieces(result):
    t0, t1 = window(result)
    assert t0 == 0.0 and t1 == pytest.approx(1 / F, rel=1e-12)
    cache = signal_cache(result)
    assert signal_cache(result) is cache                    # kept on the result
    assert all(isinstance(p, Piece) for p, _ in cache.pieces)
    assert sum(p.T for p, _ in cache.pieces) == pytest.approx(t1 - t0, rel=1e-12)


def test_moments_peak_and_fourth_power_of_a_sine(result):
    sig = signal_cache(result).rows(lambda aug: aug.output("body"))
    assert not has_nan(sig)
    T = 1 / F
    assert mean_square(sig) == pytest.approx(A**2 / 2, rel=1e-12)
    top, at = peak(sig)
    assert top == pytest.approx(A, rel=1e-12)
    assert at == pytest.approx((math.pi / 2 - PHI) / W, rel=1e-9)     # sin(w t + phi) = 1
    assert peak(sig, offset=A)[0] == pytest.approx(2 * A, rel=1e-12)  # max |y - A| = 2 A at the trough
    i2, i4 = power_integrals(sig)
    assert i2 == pytest.approx(T * A**2 / 2, rel=1e-12) and i4 == pytest.approx(T * 3 * A**4 / 8, rel=1e-12)
    exo = result.model.exo

    def one(p: Piece) -> np.ndarray:                  # the constant 1 is in the exosystem's states
        r = np.zeros(p.z.size)
        r[-exo.size:] = exo.one_row()
        return r
    assert abs(mean(sig, one)) < 1e-12 * A              # a whole period of a sine
    assert mean(signal_cache(result).rows(lambda aug: aug.output("body") + one_row(aug, exo)), one) == \
        pytest.approx(1.0, rel=1e-12)


def one_row(aug, exo) -> np.ndarray:
    r = np.zeros(aug.dim)
    r[-exo.size:] = exo.one_row()
    return r


def test_taylor_rows_shared_by_models_with_the_same_mode_matrix(result):
    """A second Model of the same network shares the first one's propagators (the same mode
    matrix to the bit) but has its own copy of M: its pieces reuse the propagator's Taylor rows
    (one matrix balance per propagator, not one per piece) and give the same peak."""
    from regshock_net.analyses.exact_signals import _taylor
    again = steady_state(result.model.network)
    first, second = signal_cache(result).pieces[0][0], signal_cache(again).pieces[0][0]
    assert second.prop is first.prop and second.M is not first.M
    assert _taylor(second.prop, second.M) is _taylor(first.prop, first.M)
    row = lambda aug: aug.output("body")                                   # noqa: E731
    assert peak(signal_cache(again).rows(row)) == peak(signal_cache(result).rows(row))


def test_pruned_peak_search_equals_the_full_search_on_a_switching_run(monkeypatch):
    """The peak search skips the intervals whose Taylor bound cannot beat the peak found so far;
    on the clutch rig's steady state (several modes, pieces and zeros of the derivative) it gives
    the same peak and time as the search of every interval."""
    from pathlib import Path

    from regshock_net.analyses import exact_signals
    model_file = Path(__file__).resolve().parents[2] / "models" / "mmr_rig_velocity.yaml"
    res = steady_state(rn.load_netlist(model_file).network)
    cache = signal_cache(res)
    node = next(n for n in res.model.nodes if n != "ground")
    sig = cache.rows(lambda aug: aug.output(node))
    pruned = peak(sig)
    full = exact_signals._chunk_peak
    monkeypatch.setattr(exact_signals, "_chunk_peak", lambda *a: full(*a[:6]))     # no floor: every interval
    assert peak(sig) == pruned and pruned[0] > 0
