"""analyses/signal_moments.py (issue 22, item 3): the comfort report's window sums over the
states the rows need, the sine products summed per mode, equal the per-piece second moment
of the whole augmented state (``Piece.P``, one Van Loan exponential of [z; filter] per piece,
the implementation before) on the MMR car on its 100-sine road; and the peaks, located by
guarded Newton steps on the Taylor series, are the signal's value at the time reported and
no sample of the exact solution exceeds them."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.comfort import comfort_report
from regshock_net.analyses.exact_signals import mean, mean_square, mean_squares, peak, peaks, signal_cache
from regshock_net.analyses.signal_moments import product_integrals
from regshock_net.analyses.weighting import weighting_filter

from helpers import MODELS


@pytest.fixture(scope="module")
def car():
    """The 2-DOF MMR car on its ISO 8608 road (100 sines), 4 s, window [2, 4] s: events in it."""
    model = rn.Model(rn.load_netlist(MODELS / "quarter_car_2dof_mmr.yaml").network)
    result = rn.simulate(model, 4.0, average_from=2.0)
    assert len(result.trajectory.events) > 4 and model.exo.omegas.size == 100
    return result


def _signals(result):
    cache = signal_cache(result)
    out = {f"d{k}": cache.rows(lambda aug, k=k: aug.output("body") @ np.linalg.matrix_power(aug.M, k))
           for k in (0, 1, 2)}
    for name in ("Wk", "Wd"):
        out[name] = cache.filtered_acceleration("body", name, weighting_filter(name))
    return out


def _full_van_loan(sig, other=None) -> float:
    """sum over pieces of row P o, P = int z z^T dt of the whole state (Piece.P)."""
    return sum(float(row @ p.P @ (row if other is None else other(p))) for p, row in sig)


@pytest.mark.parametrize("name", ["d0", "d1", "d2", "Wk", "Wd"])
def test_mean_square_equals_the_whole_state_second_moment(car, name):
    sig = _signals(car)[name]
    T = sum(p.T for p, _ in sig)
    expected = _full_van_loan(sig) / T
    assert mean_square(sig) == pytest.approx(expected, rel=1e-10)
    assert product_integrals(sig) == pytest.approx(expected * T, rel=1e-10)


def test_cross_products_and_mean_equal_the_whole_state_moment(car):
    """A product of two different rows (velocity times acceleration) and the window mean of
    the body velocity, through the row of the constant 1."""
    sigs = _signals(car)
    accel = {id(p): row for p, row in sigs["d1"]}
    exo = car.model.exo

    def one(p):
        r = np.zeros(p.z.size)
        r[-exo.size:] = exo.one_row()
        return r
    cross = product_integrals(sigs["d0"], lambda p: accel[id(p)])
    assert cross == pytest.approx(_full_van_loan(sigs["d0"], lambda p: accel[id(p)]), rel=1e-10)
    T = sum(p.T for p, _ in sigs["d0"])
    assert mean(sigs["d0"], one) == pytest.approx(_full_van_loan(sigs["d0"], one) / T, rel=1e-9, abs=1e-14)


@pytest.mark.parametrize("name", ["d1", "d2", "Wk"])
def test_peak_is_the_value_at_its_time_and_no_sample_exceeds_it(car, name):
    sig = _signals(car)[name]
    top, at = peak(sig)
    piece, row = next((p, r) for p, r in sig if p.t0 <= at <= p.t0 + p.T)
    assert abs(float(row @ piece.prop.propagate(at - piece.t0, piece.z))) == pytest.approx(top, rel=1e-12)
    sampled = 0.0
    for p, r in sig:
        n = max(2, math.ceil(p.T / 2e-4))
        Z = p.prop.steps(p.T / n, n, p.z)
        sampled = max(sampled, float(np.max(np.abs(Z @ r))), abs(float(r @ p.z)))
    assert sampled <= top * (1 + 1e-12)
    assert sampled >= top * (1 - 1e-3)          # a 0.2 ms grid comes close to the exact peak


def test_report_progress_runs_from_zero_to_one(car):
    seen = []
    rep = comfort_report(car, "body", element="suspension", tyre="tyre", progress=seen.append)
    assert seen[0] >= 0 and seen[-1] == 1.0 and seen == sorted(seen) and len(seen) >= 4
    assert math.isfinite(rep.wk_rms) and math.isfinite(rep.vdv)


def test_several_signals_at_once_equal_each_alone(car):
    sigs = _signals(car)
    pair = [sigs["d1"], sigs["d2"]]
    together = mean_squares(pair)
    assert together == pytest.approx([mean_square(s) for s in pair], rel=1e-13)
    assert peaks(pair) == [peak(s) for s in pair]
