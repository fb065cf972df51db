"""Window integrals of sine products summed over many pieces (``sim/sine_products``): against
40-digit quadrature-free closed forms, and, through a switching run on a many-sine road,
against the monolithic block exponential (every sine kept in the mode's core)."""
from __future__ import annotations


import mpmath as mp
import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import propagator
from regshock_net.sim.sine_products import SineProducts

from helpers import ROOT


def _exact(omega, xi0, pieces):
    """sum over pieces [a, b] of int xi xi^T dt, xi the sine states rotated from xi0 at t = 0,
    in 40 digits: int sin(p t + f) sin(q t + g) dt and friends in closed form."""
    mp.mp.dps = 40
    K = len(omega)
    amp = [mp.sqrt(mp.mpf(xi0[2 * k]) ** 2 + mp.mpf(xi0[2 * k + 1]) ** 2) for k in range(K)]
    ph = [mp.atan2(mp.mpf(xi0[2 * k + 1]), mp.mpf(xi0[2 * k])) for k in range(K)]

    def state(k, c):           # (frequency, phase) of xi_sin = A sin(w t - th + pi/2), xi_cos = A sin(w t - th + pi)
        return mp.mpf(omega[k]), -ph[k] + (mp.pi / 2 if c == 0 else mp.pi)

    def prim(p, f, q, g, t):   # antiderivative of sin(p t + f) sin(q t + g)
        d, s = p - q, p + q
        first = (t / 2) * mp.cos(f - g) if d == 0 else mp.sin(d * t + f - g) / (2 * d)
        return first - mp.sin(s * t + f + g) / (2 * s)
    P = np.zeros((2 * K, 2 * K))
    for i in range(2 * K):
        for j in range(2 * K):
            (p, f), (q, g) = state(i // 2, i % 2), state(j // 2, j % 2)
            total = mp.mpf(0)
            for a, b in pieces:
                total += prim(p, f, q, g, mp.mpf(b)) - prim(p, f, q, g, mp.mpf(a))
            P[i, j] = float(amp[i // 2] * amp[j // 2] * total)
    return P


def _amplitudes(omega, xi0, t):
    """a_k = xi_sin - j xi_cos at time t (xi rotated from xi0, as the propagator rotates)."""
    xi = propagator._rotate(np.asarray(omega), np.asarray(xi0), t)
    return xi[0::2] - 1j * xi[1::2]


def test_sine_state_convention():
    """xi_sin(t) = s cos(w t) + c sin(w t), xi_cos(t) = c cos(w t) - s sin(w t): with
    s + j c = A e^(j th), xi_sin = A sin(w t - th + pi/2) and xi_cos = A sin(w t - th + pi),
    the phases _exact integrates."""
    w, s, c, t = 3.0, 0.3, -0.7, 1.9
    xi = propagator._rotate(np.array([w]), np.array([s, c]), t)
    A, th = np.hypot(s, c), np.arctan2(c, s)
    assert xi[0] == pytest.approx(A * np.sin(w * t - th + np.pi / 2), abs=1e-15)
    assert xi[1] == pytest.approx(A * np.sin(w * t - th + np.pi), abs=1e-15)


@pytest.mark.parametrize("omega", [
    [2.0],                                            # one sine
    [0.3, 1.7, 42.0, 600.0],                          # spread over three decades
    [5.0, 5.0, 9.0],                                  # two blocks at the same frequency
    [100.0, 100.0 * (1 + 1e-7), 100.0 * (1 + 3e-3), 250.0],   # near pairs: piece by piece
])
def test_products_over_pieces_equal_the_closed_form(omega):
    rng = np.random.default_rng(len(omega))
    xi0 = rng.uniform(-1, 1, 2 * len(omega))
    edges = np.sort(rng.uniform(0.0, 20.0, 13))       # pieces late in a run, of uneven length
    pieces = list(zip(edges[:-1:2], edges[1::2]))
    acc = SineProducts(np.array(omega))
    for a, b in pieces:
        acc.add(_amplitudes(omega, xi0, a), _amplitudes(omega, xi0, b), b - a)
    got, exact = acc.total(), _exact(omega, xi0, pieces)
    assert np.max(np.abs(got - exact)) <= 1e-13 * np.max(np.abs(exact))


def test_a_switching_run_on_a_many_sine_road_equals_the_monolithic_exponential():
    """The quarter car with MMR on a 40-sine road, 1 s from rest (dozens of clutch events):
    every element's energy with the sine products summed per mode, against the same run with
    every sine inside the mode's exponential (Van Loan of the whole block matrix per piece)."""
    text = (ROOT / "models" / "quarter_car_mmr.yaml").read_text().replace(
        "waveform: {shape: sine, amplitude: X, frequency: f}",
        "waveform: {shape: iso8608, road_class: C, speed: 20, n_frequencies: 40}")
    split = rn.simulate(rn.loads_netlist(text).network, 1.0, average_from=0.3)
    saved = propagator.RESONANCE_COND
    propagator.RESONANCE_COND = 0.0
    try:
        whole = rn.simulate(rn.loads_netlist(text).network, 1.0, average_from=0.3)
    finally:
        propagator.RESONANCE_COND = saved
    assert len(split.events) >= 10 and [e.t for e in split.events] == pytest.approx([e.t for e in whole.events],
                                                                                    abs=1e-12)
    names = [el.name for el in split.model.elements]
    scale = max(abs(whole.mean_power(n)) for n in names)
    for n in names:
        assert split.mean_power(n) == pytest.approx(whole.mean_power(n), abs=1e-11 * scale), n
    assert split.energy_balance_residual <= 1e-12


def test_window_totals_telescope_over_the_modes_of_a_window():
    """Pieces that tile a window, alternating over three modes (as the car's overrunning mode
    between its two engaged ones): each mode's total with the busiest mode's sums taken by
    telescoping equals its own total."""
    from regshock_net.sim.sine_products import SineProducts, window_totals
    rng = np.random.default_rng(4)
    w = np.sort(rng.uniform(1.0, 300.0, 70))                # past TELESCOPE
    a0 = rng.normal(size=w.size) + 1j * rng.normal(size=w.size)
    modes = [SineProducts(w) for _ in range(3)]
    t, start = 0.0, a0
    for k, T in enumerate(rng.uniform(0.005, 0.08, 17)):
        end = a0 * np.exp(1j * w * (t + T))
        modes[[0, 1, 0, 2][k % 4]].add(start, end, T)
        t, start = t + T, end
    separate = [m.total() for m in modes]
    telescoped = window_totals(modes, a0, start)
    for ref, got in zip(separate, telescoped):
        assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()
    few = [SineProducts(w[:10]) for _ in range(2)]            # fewer sines: each mode on its own
    few[0].add(a0[:10], a0[:10] * np.exp(1j * w[:10] * 0.01), 0.01)
    few[1].add(a0[:10] * np.exp(1j * w[:10] * 0.01), a0[:10] * np.exp(1j * w[:10] * 0.03), 0.02)
    assert all(np.array_equal(f.total(), t) for f, t in zip(few, window_totals(few, a0[:10], None)))
    assert all(np.array_equal(f.total(), t) for f, t in
               zip(few, window_totals(few, a0[:10], a0[:10] * np.exp(1j * w[:10] * 0.03))))


def test_sine_pairs_are_the_rowwise_quadratic_forms_of_the_total():
    """``SinePairs`` (the quadratic forms from the two complex integrals, P never formed) equals
    left_i P right_i with P = ``total`` (a near pair of frequencies included, which takes the
    per-piece closed form)."""
    from regshock_net.sim.sine_products import SinePairs, SineProducts
    rng = np.random.default_rng(7)
    w = np.sort(rng.uniform(1.0, 300.0, 40))
    w[5] = w[4] * (1 + 1e-4)                                  # a near pair
    a0 = rng.normal(size=w.size) + 1j * rng.normal(size=w.size)
    acc = SineProducts(w)
    for t, T in ((0.0, 0.03), (0.05, 0.02), (0.11, 0.07)):
        acc.add(a0 * np.exp(1j * w * t), a0 * np.exp(1j * w * (t + T)), T)
    left, right = rng.normal(size=(6, 2 * w.size)), rng.normal(size=(6, 2 * w.size))
    P = acc.total()
    want = np.einsum("ij,ij->i", left @ P, right)
    got = SinePairs(acc)(left, right)
    assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()
    assert np.array_equal(SinePairs(SineProducts(w))(left, right), np.zeros(6))
    # a row zero on the sines (a quantity the road does not reach) skips the products: its form
    # is exactly 0, the other rows' are as before
    left[1], right[4] = 0.0, 0.0
    want = np.einsum("ij,ij->i", left @ P, right)
    got = SinePairs(acc)(left, right)
    assert got[1] == 0.0 and got[4] == 0.0
    assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()


def _tiled_modes(w: np.ndarray, seed: int):
    """Three modes' products over pieces that tile a window (as the car's), and its ends."""
    from regshock_net.sim.sine_products import SineProducts
    rng = np.random.default_rng(seed)
    a0 = rng.normal(size=w.size) + 1j * rng.normal(size=w.size)
    modes = [SineProducts(w) for _ in range(3)]
    t, start = 0.0, a0
    for k, T in enumerate(rng.uniform(0.005, 0.08, 13)):
        end = a0 * np.exp(1j * w * (t + T))
        modes[[0, 1, 0, 2][k % 4]].add(start, end, T)
        t, start = t + T, end
    return modes, a0, start


@pytest.mark.parametrize("upper", [False, True])
def test_a_warm_window_reuses_its_threads_scratch_buffers(upper):
    """``window_sums`` and ``SinePairs`` take their K-square arrays from the thread's free
    buffers and give them back with the SinePairs: a second window of the same K takes the same
    buffers (no fresh memory), another thread its own; the forms are those of fresh arrays (to
    the bit on the full path; the upper triangles' within rounding of ``total``'s forms)."""
    import threading
    from regshock_net.sim import sine_products as sp
    w = np.sort(np.random.default_rng(1).uniform(1.0, 300.0, 70))        # past TELESCOPE
    w[9] = w[8] * (1 + 1e-4)                                               # a near pair
    rng = np.random.default_rng(2)
    left, right = rng.normal(size=(5, 2 * w.size)), rng.normal(size=(5, 2 * w.size))
    right[3] = right[1]                                                    # rows repeat, as the car's

    def window() -> tuple[list[np.ndarray], list[np.ndarray]]:
        """(forms, the buffers used): the buffers are returned so that they stay alive and their
        ids cannot be taken by fresh arrays meanwhile."""
        modes, first, last = _tiled_modes(w, 3)
        pairs = [sp.SinePairs(m, s, owned=True, upper=upper)
                 for m, s in zip(modes, sp.window_sums(modes, first, last, upper=upper))]
        forms = [p(left, right) for p in pairs]
        return forms, [a for p in pairs for a in (*p.sums[:2], *p._integrals)]

    def ids(buffers: list[np.ndarray]) -> set[int]:
        return {id(a) for a in buffers}
    first_forms, first_buffers = window()
    again_forms, again_buffers = window()
    first_used = ids(first_buffers)
    assert len(first_used) == 6 and ids(again_buffers) == first_used
    modes, first, last = _tiled_modes(w, 3)
    fresh = [sp.SinePairs(m, (s[0].copy(), s[1].copy()))(left, right)
             for m, s in zip(modes, sp.window_sums(modes, first, last))]
    totals = [np.einsum("ij,ij->i", left @ m.total(), right) for m in modes]
    for got, again, ref, total in zip(first_forms, again_forms, fresh, totals):
        assert np.array_equal(got, again)
        if upper:
            assert np.abs(got - total).max() <= 1e-13 * np.abs(total).max()
        else:
            assert np.array_equal(got, ref)
    other: list = []
    thread = threading.Thread(target=lambda: other.append(window()))
    thread.start()
    thread.join()
    assert not ids(other[0][1]) & first_used and all(np.array_equal(a, b) for a, b in zip(other[0][0], first_forms))
    assert all(len(stack) <= sp.SCRATCH_FREE for stack in sp._SCRATCH.free.values())


def test_upper_triangle_forms_equal_the_total_on_their_own_sums():
    """A mode that sums its own pieces on the upper-triangle path (a window whose pieces are
    not all split, or of one mode) gives ``total``'s forms, with rows repeated, swapped sides
    (fewer distinct left rows than right) and rows zero on the sines."""
    from regshock_net.sim import sine_products as sp
    rng = np.random.default_rng(5)
    w = np.sort(rng.uniform(1.0, 300.0, 80))
    w[20] = w[19] * (1 + 3e-3)
    modes, _, _ = _tiled_modes(w, 6)
    left, right = rng.normal(size=(6, 2 * w.size)), rng.normal(size=(6, 2 * w.size))
    left[2] = left[4] = left[0]
    left[5], right[1] = 0.0, 0.0
    for m in modes:
        want = np.einsum("ij,ij->i", left @ m.total(), right)
        got = sp.SinePairs(m, upper=True)(left, right)
        assert got[5] == 0.0 and got[1] == 0.0
        assert np.abs(got - want).max() <= 1e-13 * np.abs(want).max()
