"""Issue 22 item 1-2: the 2-DOF MMR car's walk from one event to the next as one compiled call
(``compiled_walk`` and its searches ``compiled_search``, numba) against the numpy walk it mirrors: the same events to 1e-14 s and the
same mean powers to 1e-13 on the car's road at K = 10 and K = 100 sines (short runs), with the
compiled walk shown to have run; the window's compiled core-sine integral (``compiled_window``)
against the numpy path's batched solves.
"""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import event_location, kernels, propagator
from helpers import MODELS
from test_kernels import assert_same_run, both_paths, numba_installed

CAR = (MODELS / "quarter_car_2dof_mmr.yaml").read_text()


@pytest.fixture(scope="module")
def walk_module():
    """``compiled_walk`` and ``compiled_window``, loaded (compiled the first time on a machine)."""
    kernels.use("numba")
    kernels.walk_module()                          # numba's cache folder set first
    from regshock_net.sim import compiled_search, compiled_walk, compiled_window
    assert compiled_walk.walk is not None and compiled_search.SEARCH_BUDGET == event_location.SEARCH_BUDGET
    yield compiled_walk, compiled_window
    kernels.use(None)


@numba_installed
@pytest.mark.parametrize("n_sines", [10, 100])
def test_the_compiled_walk_equals_the_numpy_walk_on_the_road_car(n_sines, walk_module, monkeypatch):
    calls = []
    walk = kernels.ModeWalk.next_event

    def counted(self, module, z, t0, span):
        calls.append(t0)
        return walk(self, module, z, t0, span)
    monkeypatch.setattr(kernels.ModeWalk, "next_event", counted)
    network = rn.loads_netlist(CAR.replace("n_frequencies: 100", f"n_frequencies: {n_sines}")).network
    ref, fast = both_paths(network, 1.2, 0.6)
    assert len(ref.events) >= 10
    # the compiled walk ran: at K = 100 on every mode; at K = 10 the modes whose guards see few
    # states take the modal walk (``guard_curves``), which stays numpy
    assert len(calls) >= (len(fast.events) if n_sines == 100 else 1)
    assert_same_run(ref, fast)


@numba_installed
def test_the_compiled_core_sine_integral_is_the_numpy_solve(walk_module, monkeypatch):
    """Without an eigenbasis: int_0^T expm(Mc t) w0 xi(t)^T dt, complex n x n solves against the
    numpy path's batched solve of the same system; the kept eliminations (``sine_factors``)
    replayed give the solves' columns to the bit."""
    _, compiled_window = walk_module
    rng = np.random.default_rng(7)
    n, K, T = 5, 40, 0.031
    B = rng.normal(size=(n, n)) - 2 * np.eye(n)
    d, omega = rng.uniform(0.5, 2.0, n), rng.uniform(1.0, 600.0, K)
    w0, wT = rng.normal(size=n), rng.normal(size=n)
    a = rng.normal(size=2 * K) + 1j * rng.normal(size=2 * K)

    class Part:                                    # a core without an eigenbasis (a restriction)
        balanced, eigenbasis = (B, d), None
    Part.omega = omega
    monkeypatch.setattr(kernels, "core_sine_integral", lambda *args: None)      # the numpy reference
    ref = propagator._core_sine_integral(Part, w0, wT, a, np.repeat(omega, 2), T)
    got = compiled_window.core_sine_integral(B, d, omega, w0, wT, a, T)
    assert np.abs(got - ref).max() <= 1e-13 * np.abs(ref).max()
    # the elimination kept per restriction and replayed on a piece's right-hand side: the same bits
    kept = compiled_window.core_sine_factored(*compiled_window.sine_factors(B, omega), d, omega, w0, wT, a, T)
    assert np.array_equal(kept, got)


@numba_installed
def test_the_compiled_window_piece_is_the_numpy_piece(walk_module):
    """A piece's moment parts (Van Loan, core-sine block, rotated sines) and its quadratic forms
    on the car's power rows, restricted to their states (no eigenbasis), on both paths."""
    from regshock_net.sim.trajectory import _power_rows
    model = rn.Model(rn.loads_netlist(CAR.replace("n_frequencies: 100", "n_frequencies: 20")).network)
    traj = rn.simulate(model, 0.3).trajectory
    seg = traj.segments[-1]
    aug = model.augmented(seg.key)
    rows = _power_rows(aug)
    parts = {}
    for path in ("numpy", "numba"):
        kernels.use(path)
        p = aug.propagator.moment_parts(seg.z0, 0.043, rows.support)
        parts[path] = (p, p.pairs(p.in_basis(rows.flow), p.in_basis(rows.across)))
    kernels.use("numba")
    (ref, e_ref), (got, e_got) = parts["numpy"], parts["numba"]
    assert aug.propagator._part(rows.support).eigenbasis is None
    for name in ("core", "cross", "zT", "start", "end"):
        a, b = getattr(ref, name), getattr(got, name)
        assert np.abs(b - a).max() <= 1e-13 * np.abs(a).max(), name
    assert np.abs(e_got - e_ref).max() <= 1e-13 * np.abs(e_ref).max()


@numba_installed
def test_the_modal_curve_equals_the_complex_exponentials_to_their_rounding(walk_module):
    """``compiled_search._modal_curve`` takes a sine's e^(j w tau) from ``compiled_trig.sincos_of``
    and every other mode's from the complex exp: against numpy's complex exponentials of every mode
    (an independent evaluation), each of the three rows within 4 eps of the sum of its terms'
    magnitudes, on 400 sines alone (where a sine's last bit shows) and beside core modes (complex
    and real, decaying, growing, zero)."""
    from regshock_net.sim import compiled_search

    def by_numpy(R, lam, c, tau):
        terms = (R * (c * np.exp(lam * tau))).real
        return terms.sum(axis=1), np.abs(R).sum(axis=1) * np.abs(c * np.exp(lam * tau)).max()
    rng = np.random.default_rng(3)
    sines = 1j * rng.uniform(1.0, 350.0, 400)
    core = np.concatenate([rng.normal(size=12) * 10 + 1j * rng.normal(size=12) * 50, [-3.0 + 0j, 0j, 2.0 + 0j]])
    for lam in (sines, np.concatenate([core, sines])):
        R = rng.normal(size=(3, lam.size)) + 1j * rng.normal(size=(3, lam.size))
        c = rng.normal(size=lam.size) + 1j * rng.normal(size=lam.size)
        for tau in (0.0, 1e-7, 0.37, 4.2, 19.9):
            ref, scale = by_numpy(R, lam, c, tau)
            got = compiled_search._modal_curve(R, lam, c, tau)
            assert np.all(np.abs(got - ref) <= 4 * np.finfo(float).eps * scale), (tau, got - ref)


def test_twins_pair_a_row_with_an_earlier_one_it_equals_or_negates_exactly():
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=7), rng.normal(size=7)
    rows = np.array([a, b, -a, a, b * (1 + 2.0 ** -52), -b, np.zeros(7), -np.zeros(7)])
    at, sign = kernels._twins(rows)
    assert at.tolist() == [-1, -1, 0, 0, -1, 1, -1, 6] and sign.tolist() == [1, 1, -1, 1, 1, -1, 1, 1]


@numba_installed
def test_row_values_are_the_rows_dot_the_state_with_twins_taken_from_their_pair(walk_module):
    """``compiled_walk._row_values`` (sums in any order) against numpy's products, within 4 eps
    of the terms' magnitudes, with a row that is another's exact negative over the sines."""
    from regshock_net.sim import compiled_walk
    rng = np.random.default_rng(6)
    n, K, steps = 13, 400, 3
    both_c, Q = rng.normal(size=(6, n)), rng.normal(size=(6, 2 * K))
    Q[3] = -Q[1]
    twin = kernels._twins(Q)
    assert twin[0][3] == 1
    W, XS, XC = rng.normal(size=(steps, n)), rng.normal(size=(steps, K)), rng.normal(size=(steps, K))
    out, sine = np.empty((6, steps)), np.empty(6)
    for j in range(steps):
        compiled_walk._row_values(both_c, np.ascontiguousarray(Q[:, 0::2]), np.ascontiguousarray(Q[:, 1::2]), twin,
                                  W, XS, XC, j, out, sine)
        state = np.empty(2 * K)
        state[0::2], state[1::2] = XS[j], XC[j]
        ref = both_c @ W[j] + Q @ state
        scale = np.abs(both_c) @ np.abs(W[j]) + np.abs(Q) @ np.abs(state)
        assert np.all(np.abs(out[:, j] - ref) <= 4 * np.finfo(float).eps * scale)
