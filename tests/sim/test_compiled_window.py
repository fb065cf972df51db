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
