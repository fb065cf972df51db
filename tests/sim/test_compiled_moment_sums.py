"""Issue 22 item 3: the compiled window sums of comfort (``compiled_moment_sums``) against their
numpy reference: a mode's pieces' core x core and core x sines parts (``piece_sums`` against
``analyses.moment_sums.piece_sums``) and the filters carried through the run (``sweep``
against ``Propagator.propagate`` segment by segment), on the MMR car on its 100-sine road."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses import filter_sweep, moment_sums
from regshock_net.analyses.exact_signals import signal_cache
from regshock_net.analyses.weighting import weighting_filter
from regshock_net.sim import kernels
from helpers import MODELS
from test_kernels import numba_installed


@pytest.fixture(scope="module")
def car():
    """The car's run (numpy path), 2 s, window [1, 2] s, and its Wk and Wd on one carrier."""
    kernels.use("numpy")
    model = rn.Model(rn.load_netlist(MODELS / "quarter_car_2dof_mmr.yaml").network)
    result = rn.simulate(model, 2.0, average_from=1.0)
    sigs = signal_cache(result).filtered_accelerations("body", {w: weighting_filter(w) for w in ("Wk", "Wd")})
    yield result, list(sigs.values())
    kernels.use(None)


@numba_installed
def test_piece_sums_equal_the_numpy_reference(car):
    from regshock_net.sim import compiled_moment_sums
    _, sigs = car
    rows = np.array([sig[0][1] for sig in sigs])
    done = 0
    for prop in {id(p.prop): p.prop for p, _ in sigs[0]}.values():
        batch = moment_sums.Batch(prop, rows, rows[::-1], False)       # two different rows: both sides
        pieces = [p for p, _ in sigs[0] if p.prop is prop]
        Z0, Ts = np.array([p.z for p in pieces]), np.array([p.T for p in pieces])
        args = batch._arguments()
        ref, ref_flags = moment_sums.piece_sums(Z0, Ts, *args)
        got, flags = compiled_moment_sums.piece_sums(Z0, Ts, *args)
        assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()
        assert np.array_equal(flags, ref_flags)
        done += len(pieces)
    assert done == len(sigs[0]) > 10


@numba_installed
def test_the_compiled_sweep_carries_the_filters_as_propagate_does(car):
    result, sigs = car
    filters = [weighting_filter(w) for w in ("Wk", "Wd")]
    segments = result.trajectory.segments
    carriers = {seg.key: filter_sweep.carrier(result, seg.key, "body", filters) for seg in segments}
    w0 = np.zeros(sum(f[0].shape[0] for f in filters))
    ref = filter_sweep.sweep(segments, carriers, w0)                  # numpy: Propagator.propagate
    kernels.use("numba")
    try:
        got = filter_sweep.sweep(segments, carriers, w0)
    finally:
        kernels.use("numpy")
    assert len(got) == len(segments) + 1 > 40
    scale = max(float(np.abs(w).max()) for w in ref)
    assert max(float(np.abs(a - b).max()) for a, b in zip(got, ref)) <= 1e-13 * scale
