"""Issue 22: a recorded transition's candidates re-evaluated over sparse rows
(``compiled_candidates``, through ``compiled_replay.transition``) give the outcomes and the
carried states, bit for bit, of the dense sums in column order that they replace, at the
states of real events (the road car, the torque rig) and at random states (where outcomes
differ); so do the guards' boundary bits; the propagation's rounding is the dense one's in k
order; a state that is not finite is left to the numpy selection."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import compiled_loop, kernels
from regshock_net.sim.compiled_loop import sparse_rows
from helpers import MODELS
from test_kernels import numba_installed

ZERO, TIME_TOL, ROUNDING = 1e-9, 1e-12, 64 * np.finfo(np.float64).eps


@pytest.fixture(scope="module")
def module():
    kernels.use("numba")
    yield kernels.replay_module()
    kernels.use(None)


def dense(start: np.ndarray, col: np.ndarray, val: np.ndarray, width: int) -> np.ndarray:
    out = np.zeros((start.size - 1, width))
    for i in range(start.size - 1):
        out[i, col[start[i]:start[i + 1]]] = val[start[i]:start[i + 1]]
    return out


def dot(row: np.ndarray, x: np.ndarray, acc: float = 0.0, subtract: bool = False) -> float:
    """acc plus (or less) row[b] x[b], one term at a time in column order, zeros included."""
    for a, b in zip(row.tolist(), x.tolist()):
        acc = acc - a * b if subtract else acc + a * b
    return acc


def dense_rounding(z, split, ci, si, Yt) -> np.ndarray:
    noise = ROUNDING * np.abs(z)
    if split and Yt.size:
        for a in range(ci.size):
            forced, terms = dot(Yt[:, a], z[si]), dot(np.abs(Yt[:, a]), np.abs(z[si]))
            noise[ci[a]] += ROUNDING * (abs(z[ci[a]] - forced) + terms)
    return noise


def dense_candidate(z, nz, t, before: tuple, arrays: tuple) -> tuple[bool, np.ndarray]:
    """The candidate's test on dense rows, every sum over the whole state in column order (the
    kernel before its rows were sparse)."""
    R, RM, absR = (dense(*before[3 * k:3 * k + 3], z.size) for k in range(3))
    qs0, xis0 = before[9:]
    values, rates = np.array([dot(r, z) for r in R]), np.array([dot(r, z) for r in RM])
    noise_v = np.array([dot(r, nz) for r in absR])
    source, rest, rest_q, rest_c, dependent = arrays[:5]
    care, jump, n_x = arrays[11:14]
    dim = n_x + z.size - qs0
    D, T, DR = (dense(*arrays[k:k + 3], dim) for k in (5, 8, 14))
    DX = dense(*arrays[17:20], z.size - xis0)
    V, S = dense(*arrays[20:23], dim), dense(*arrays[23:26], dim)
    levels, negative = arrays[26:]
    zc = np.concatenate([values[source], z[qs0:]])
    nc = np.concatenate([noise_v[source], nz[qs0:]])
    for a in range(rest.size):
        zc[rest[a]] = dot(rest_q[a], z[qs0:xis0], rest_c[a])
        nc[rest[a]] = dot(np.abs(rest_q[a]), nz[qs0:xis0])
    dt = TIME_TOL * max(1.0, abs(t))
    for a in range(dependent.size):
        old = values[dependent[a]]
        res = dot(D[a], zc, old, subtract=True)
        drift = dot(DX[a], z[xis0:], dot(D[a, :n_x], rates[source]))
        tol = ZERO * (abs(old) + dot(T[a], np.abs(zc))) + dt * (abs(rates[dependent[a]]) + abs(dot(DR[a], zc)) +
                                                               abs(drift)) + 1e-300 + dot(np.abs(D[a]), nc, noise_v[dependent[a]])
        if care[a] and (abs(res) > tol) != jump[a]:
            return False, zc
    rs = negative.size
    for i in range(rs):
        sign = 0.0
        for k in range(i, levels * rs, rs):
            v, mag = dot(V[k], zc), ZERO * dot(S[k], np.abs(zc)) + dot(S[k], nc)
            if abs(v) > mag + dt * abs(dot(V[k + rs], zc)) + 1e-300:
                sign = 1.0 if v > 0 else -1.0
                break
        if (sign < 0) != negative[i]:
            return False, zc
    return True, zc


def event_states(model: rn.Model, result) -> list[tuple]:
    """(mode, state, time) just before each event of a run: its segment's start propagated."""
    ends = {e.t for e in result.events}
    return [(s.key, model.augmented(s.key).propagate(s.t1 - s.t0, s.z0), s.t1)
            for s in result.trajectory.segments if s.t1 in ends]


def compare_at(module, model: rn.Model, states: list[tuple], rng=None) -> tuple[int, int]:
    """(transitions compared, outcomes that differ from the recorded) at `states`, each
    perturbed to a random state of the same size and scale where rng is given."""
    loop, plans = kernels.loop_module(), model.logic.loop_plans
    compared = differ = 0
    for key, z, t in states:
        pack = plans["modes"].get(key)
        if pack is None:
            continue
        z = np.ascontiguousarray(z, dtype=float)
        path = plans["paths"].get((key, loop.boundary_rows(z, t, *pack.rows)))
        if path is None:
            continue
        if rng is not None:
            z = rng.standard_normal(z.size) * np.abs(z).max()
        assert module.boundary_bits(z, t, *pack.boundary()) == loop.boundary_rows(z, t, *pack.rows)
        same, zc = module.transition(z, t, *pack.rounding, *path.buffers())
        nz = module.rounding(z, *pack.rounding)
        assert np.array_equal(nz, dense_rounding(z, *pack.rounding))
        for arrays in path.candidates:
            ref_same, ref_zc = dense_candidate(z, nz, t, path.before, arrays)
            if not ref_same:
                break
        assert same == ref_same and np.array_equal(zc, ref_zc)
        compared += 1
        differ += not same
    return compared, differ


@numba_installed
@pytest.mark.parametrize("stem, t_end, sines", [("quarter_car_2dof_mmr", 1.2, 10), ("mmr_rig_torque", 0.6, None)])
def test_sparse_candidates_are_the_dense_sums_bit_for_bit(module, stem, t_end, sines):
    text = (MODELS / f"{stem}.yaml").read_text()
    if sines:
        text = text.replace("n_frequencies: 100", f"n_frequencies: {sines}")
    model = rn.Model(rn.loads_netlist(text).network)
    result = rn.simulate(model, t_end)               # records the transitions (numba: module fixture)
    states = event_states(model, result)
    compared, differ = compare_at(module, model, states)
    assert compared >= 10 and differ == 0            # the events' own states: the recorded outcomes
    compared, differ = compare_at(module, model, states, np.random.default_rng(3))
    assert compared >= 10 and differ > 0             # random states: outcomes that differ, as the dense ones do


@numba_installed
def test_a_state_that_is_not_finite_is_left_to_the_numpy_selection(module):
    model = rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml").network)
    result = rn.simulate(model, 0.3)
    key, z, t = event_states(model, result)[-1]
    pack, loop = model.logic.loop_plans["modes"][key], kernels.loop_module()
    path = model.logic.loop_plans["paths"][(key, loop.boundary_rows(np.ascontiguousarray(z), t, *pack.rows))]
    assert module.transition(np.ascontiguousarray(z), t, *pack.rounding, *path.buffers())[0]
    from regshock_net.sim import compiled_candidates          # numba: imported once the compiled path is on
    for bad in (np.inf, np.nan):
        z_bad = np.array(z, dtype=float)
        z_bad[-1] = bad
        assert not compiled_candidates.finite(z_bad) and compiled_candidates.finite(np.asarray(z, dtype=float))
        assert not module.transition(z_bad, t, *pack.rounding, *path.buffers())[0]


def test_sparse_rows_keep_each_rows_nonzeros_in_column_order():
    A = np.array([[0.0, 2.0, -0.0, 3.0], [0.0, 0.0, 0.0, 0.0], [np.nan, 0.0, 1e-300, -1.0]])
    start, col, val = sparse_rows(A)
    assert start.tolist() == [0, 2, 2, 5] and col.tolist() == [1, 3, 0, 2, 3]
    assert np.array_equal(dense(start, col, val, 4), np.where(A == 0, 0.0, A), equal_nan=True)
    assert [a.dtype for a in sparse_rows(np.zeros((0, 5)))] == [np.int64, np.int64, np.float64]
    assert compiled_loop.sparse_rows(np.zeros((0, 5)))[0].tolist() == [0]
