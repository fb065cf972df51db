"""Issue 22: the window's compiled pieces (``compiled_window``) against the numpy path: a
segment's sampled states (``kernels.sample``, ``split_samples``) equal ``trajectory._sample``'s,
and a state whose split form may cancel is left to the numpy path (which may redo it unsplit)."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import compiled_window, kernels, trajectory
from regshock_net.sim.unsplit_pieces import MOMENT_RHO
from helpers import MODELS
from test_kernels import numba_installed


@pytest.fixture(scope="module")
def rig():
    """The torque rig's run on the compiled path, its segments' modes split with an eigenbasis
    (from rest, the first segments' split forms cancel: the later ones are sampled compiled)."""
    kernels.use("numba")
    model = rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml").network)
    yield trajectory.run(model, 2.0)
    kernels.use(None)


def numpy_samples(aug, z0, dts):
    kernels.use("numpy")
    try:
        return trajectory._sample(aug, z0, dts)
    finally:
        kernels.use("numba")


@numba_installed
@pytest.mark.parametrize("dts", [np.linspace(0.0, 0.03, 65), np.array([0.004, 0.011]), np.array([0.0])])
def test_compiled_samples_equal_the_numpy_ones(rig, dts):
    assert compiled_window.split_samples is not None
    done = 0
    for seg in rig.segments[-20:]:
        aug = rig.model.augmented(seg.key)
        compiled = kernels.sample(aug, seg.z0, dts, MOMENT_RHO)
        if compiled is None:
            continue
        ref = numpy_samples(aug, seg.z0, dts)
        assert np.abs(compiled - ref).max() <= 1e-14 * np.abs(ref).max()
        done += 1
    assert done >= 10


@numba_installed
def test_a_state_whose_split_form_cancels_is_left_to_numpy(rig):
    dts = np.array([0.01])
    seg = next(s for s in reversed(rig.segments) if kernels.sample(rig.model.augmented(s.key), s.z0, dts, MOMENT_RHO)
               is not None)
    aug = rig.model.augmented(seg.key)
    p = aug.propagator
    z = np.array(seg.z0, dtype=float)
    z[p.ci] = 0.0                                 # at rest under the sines: y = 0, w = -Y xi
    assert np.abs(p.Y @ z[p.si]).max() > 0
    assert kernels.sample(aug, z, np.array([1e-9]), MOMENT_RHO) is None


@numba_installed
def test_compiled_telescoped_sine_integrals_equal_the_numpy_path():
    """``compiled_window.telescoped_integrals`` (the small modes' sums from their real parts,
    the busiest mode's from the window's ends less the others', every mode's divisors, in one
    pass over the upper triangles) gives ``total``'s forms within rounding; ``scale_upper`` (a
    mode on its own sums) those of the numpy path to the bit."""
    from regshock_net.sim import sine_products as sp
    rng = np.random.default_rng(8)
    w = np.sort(rng.uniform(1.0, 300.0, 90))
    w[5] = w[4] * (1 + 1e-4)                                   # a near pair
    a0 = rng.normal(size=w.size) + 1j * rng.normal(size=w.size)
    modes = [sp.SineProducts(w) for _ in range(3)]
    t, start = 0.0, a0
    for k, T in enumerate(rng.uniform(0.005, 0.08, 17)):
        end = a0 * np.exp(1j * w * (t + T))
        modes[[0, 1, 0, 2][k % 4]].add(start, end, T)
        t, start = t + T, end
    left, right = rng.normal(size=(6, 2 * w.size)), rng.normal(size=(6, 2 * w.size))
    forms = {}
    try:
        for path in ("numpy", "numba"):
            kernels.use(path)
            for telescoped in (False, True):
                sums = sp.window_sums(modes, a0, start, upper=True) if telescoped else [None] * 3
                assert all(s is None or s.scaled == (path == "numba") for s in sums)
                forms[path, telescoped] = [sp.SinePairs(m, s, owned=True, upper=True)(left, right)
                                           for m, s in zip(modes, sums)]
    finally:
        kernels.use(None)
    for telescoped in (False, True):
        for i, m in enumerate(modes):
            want = np.einsum("ij,ij->i", left @ m.total(), right)
            got, numpy_path = forms["numba", telescoped][i], forms["numpy", telescoped][i]
            assert np.abs(got - want).max() <= 1e-13 * np.abs(want).max()
            if not telescoped:                 # a mode's own sums: the same products, scaled alike
                assert np.array_equal(got, numpy_path)


@numba_installed
@pytest.mark.parametrize("dts", [np.linspace(0.0, 0.03, 65), np.array([0.004, 0.011]), np.array([0.0, 0.02])])
def test_compiled_store_samples_equal_the_store_rows_of_the_states(rig, dts):
    """``kernels.store_sample`` (the store rows from the free response and the rotated sines
    alone, ``compiled_window.store_samples``) against the store rows times the states the
    numpy path samples (``trajectory._sample``), and left to the numpy path exactly where the
    compiled states are (``kernels.sample`` None), on the rig and on the car's 40-sine road."""
    kernels.use("numba")                          # (the telescoping test above returns to the default)
    text = (MODELS / "quarter_car_2dof_mmr.yaml").read_text().replace("n_frequencies: 100", "n_frequencies: 40")
    car = trajectory.run(rn.Model(rn.loads_netlist(text).network), 0.4)
    done = 0
    for traj in (rig, car):
        for seg in traj.segments[-20:]:
            aug = traj.model.augmented(seg.key)
            rows = aug.store_rows[1]
            got = kernels.store_sample(aug, rows, seg.z0, dts, MOMENT_RHO)
            assert (got is None) == (kernels.sample(aug, seg.z0, dts, MOMENT_RHO) is None)
            if got is None:
                continue
            ref = rows @ numpy_samples(aug, seg.z0, dts)
            assert np.abs(got - ref).max() <= 1e-13 * np.abs(ref).max()
            done += 1
    assert done >= 20
