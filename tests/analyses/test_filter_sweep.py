"""analyses/filter_sweep.py (issue 22 item 3): Wk and Wd carried together on the states they
need equal each filter carried alone and the filter on the whole state [z; w] (the system
before: [[M, 0], [B c, A]] of every state), on the MMR car; a node floating somewhere gives
no signal."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses import filter_sweep
from regshock_net.analyses.exact_signals import mean_square, signal_cache, window
from regshock_net.analyses.weighting import weighting_filter
from regshock_net.sim.propagator import Propagator
from helpers import MODELS


@pytest.fixture(scope="module")
def car():
    model = rn.Model(rn.load_netlist(MODELS / "quarter_car_2dof_mmr.yaml").network)
    return rn.simulate(model, 2.0, average_from=1.0)


def _whole_state_filter(result, name: str) -> list[np.ndarray]:
    """[z; w] at each window piece's start, w carried on the whole mode state (every state)."""
    A, B, C, _ = weighting_filter(name)
    t0, t1 = window(result)
    w, starts = np.zeros(A.shape[0]), []
    for seg in result.trajectory.segments:
        aug = result.model.augmented(seg.key)
        d, nf = aug.dim, A.shape[0]
        G = np.zeros((d + nf, d + nf))
        G[:d, :d], G[d:, :d], G[d:, d:] = aug.M, B @ aug.output("body")[None, :], A
        prop = Propagator(G, aug.xis.start + np.arange(2 * result.model.exo.omegas.size), result.model.exo.omegas)
        Z = np.concatenate([seg.z0, w])
        a, b = max(seg.t0, t0), min(seg.t1, t1)
        if b > a:
            starts.append((prop.propagate(a - seg.t0, Z) if a > seg.t0 else Z)[d:])
        w = prop.propagate(seg.t1 - seg.t0, Z)[d:]
    return starts


def test_filters_carried_together_equal_each_alone_and_the_whole_state(car):
    together = signal_cache(car).filtered_accelerations("body", {w: weighting_filter(w) for w in ("Wk", "Wd")})
    assert together["Wk"][0][0] is together["Wd"][0][0]               # one set of pieces
    sizes = {"Wk": weighting_filter("Wk")[0].shape[0], "Wd": weighting_filter("Wd")[0].shape[0]}
    for name, offset in (("Wk", 0), ("Wd", sizes["Wk"])):
        alone = signal_cache(car).filtered_acceleration("body", name + "-alone", weighting_filter(name))
        assert mean_square(together[name]) == pytest.approx(mean_square(alone), rel=1e-12)
        whole = _whole_state_filter(car, name)
        carried = [p.z[-sum(sizes.values()):][offset:offset + sizes[name]] for p, _ in together[name]]
        assert len(whole) == len(carried) > 10
        # both round at eps of the states that feed the filters (a tyre force of ~300 N beside w
        # of ~0.2): the filters' states agree to a few eps of those
        feeding = max(float(np.abs(p.z[:p.z.size - sum(sizes.values())]).max()) for p, _ in together[name])
        assert max(float(np.abs(a - b).max()) for a, b in zip(carried, whole)) <= 16 * np.finfo(float).eps * feeding


def test_a_carrier_keeps_only_the_states_the_filters_need(car):
    key = car.trajectory.segments[-1].key
    aug = car.model.augmented(key)
    carrier = filter_sweep.carrier(car, key, "body", [weighting_filter("Wk"), weighting_filter("Wd")])
    assert carrier.prop.dim < aug.dim + 14 and carrier.car.size < aug.dim
    assert carrier is filter_sweep.carrier(car, key, "body", [weighting_filter("Wk"), weighting_filter("Wd")])
