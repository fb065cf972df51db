"""Issue 22: stretches of replayed events in one compiled call (``replay``, ``compiled_replay``)
against the numpy reference path: the same events and progress, each transition of a second
run replayed inside one call; where the call hands an event back (the numpy walk, a missing
record) the run goes on exactly; the packed buffers read back as they went in; the rounding
computed in the kernel is ``propagation_rounding``'s."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import compiled_loop, kernels, replay
from regshock_net.sim.mode_selection import propagation_rounding
from regshock_net.sim.model import ROUNDING
from regshock_net.sim.segments import Event, Segment
from helpers import MODELS
from test_kernels import assert_same_run, numba_installed


@pytest.fixture(scope="module")
def module():
    kernels.use("numba")
    yield kernels.replay_module()
    kernels.use(None)


def torque_run(path: str, model: rn.Model, t_end: float, progress=None):
    kernels.use(path)
    try:
        return rn.simulate(model, t_end, average_from=t_end / 2, progress=progress)
    finally:
        kernels.use("numba")


def torque_model() -> rn.Model:
    return rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml").network)


@numba_installed
def test_a_second_run_is_replayed_in_one_call_with_the_numpy_runs_events_and_progress(module, monkeypatch):
    seen_numpy, seen = [], []
    ref = torque_run("numpy", torque_model(), 1.5, seen_numpy.append)
    model = torque_model()
    torque_run("numba", model, 1.5)                       # records the transitions
    calls = []
    inner = module.replay
    monkeypatch.setattr(module, "replay", lambda *a: calls.append(a[1]) or inner(*a))
    before = dict(model.logic.loop_plans["stats"])
    fast = torque_run("numba", model, 1.5, seen.append)
    stats = model.logic.loop_plans["stats"]
    assert len(ref.events) > 40 and len(calls) == 1                # every event of the run in one call
    assert stats["replayed"] - before["replayed"] == len(fast.events) and stats["selected"] == before["selected"]
    assert_same_run(ref, fast)
    assert len(seen) == len(seen_numpy) and np.abs(np.subtract(seen, seen_numpy)).max() <= 1e-14
    assert all(isinstance(e, Event) and type(e.t) is float for e in fast.events)
    assert all(isinstance(s, Segment) for s in fast.trajectory.segments)


@numba_installed
def test_a_stretch_that_hands_every_event_to_the_numpy_walk_gives_the_same_run(module, monkeypatch):
    ref = torque_run("numpy", torque_model(), 0.6)
    model = torque_model()
    torque_run("numba", model, 0.6)
    fallback = (0, compiled_loop.FALLBACK, 0.0, np.zeros(0), 0, np.zeros(0), np.zeros(0, dtype=np.int64),
                np.zeros((0, 1)))
    monkeypatch.setattr(module, "replay", lambda *a: fallback)
    before = dict(model.logic.loop_plans["stats"])
    fast = torque_run("numba", model, 0.6)
    assert_same_run(ref, fast)
    assert model.logic.loop_plans["stats"]["walk_fallbacks"] - before["walk_fallbacks"] == len(fast.trajectory.segments)


def test_the_end_codes_and_the_rounding_are_the_kernels():
    """compiled_loop keeps copies (it must not import numba); they are the kernels' values."""
    from regshock_net.sim import compiled_candidates, compiled_replay, mode_selection
    from regshock_net.sim import compiled_loop_kernels as loop_kernels
    assert (compiled_loop.NONE, compiled_loop.FALLBACK) == (loop_kernels.NONE, loop_kernels.FALLBACK)
    assert (compiled_loop.LOCATED, compiled_loop.STOPPED) == (compiled_replay.LOCATED, compiled_replay.STOPPED)
    assert compiled_candidates.ROUNDING == ROUNDING
    for module in (compiled_candidates, loop_kernels):
        assert (module.ZERO, module.TIME_TOL) == (mode_selection.ZERO, mode_selection.TIME_TOL)


@numba_installed
def test_the_kernels_rounding_is_propagation_roundings(module):
    model = torque_model()
    torque_run("numba", model, 0.3)
    rng = np.random.default_rng(5)
    for key, pack in model.logic.loop_plans["modes"].items():
        z = rng.standard_normal(model.augmented(key).dim)
        split, ci, si, Yt = pack.rounding
        assert np.array_equal(Yt.T, pack.walk[18])
        ref = propagation_rounding(model.augmented(key), z)
        assert np.allclose(module.rounding(z, split, ci, si, Yt), ref, rtol=1e-14, atol=0)


@numba_installed
def test_the_flat_buffers_read_back_as_they_went_in(module):
    rng = np.random.default_rng(2)
    items = [rng.standard_normal((3, 4)), rng.standard_normal((2, 3, 2)) + 1j, 7, True, 0.25,
             np.array([True, False, True]), np.arange(5), np.zeros((0, 3))]
    flat = replay.Flat()
    assert flat.add(items[:2]) == 0 and flat.add(items[2:]) == 2
    F, C, I, B, meta = flat.buffers()
    assert np.array_equal(module._f2(F, meta, 0), items[0]) and np.array_equal(module._c3(C, meta, 1), items[1])
    assert I[meta[2, 0]] == 7 and I[meta[3, 0]] == 1 and F[meta[4, 0]] == 0.25
    assert np.array_equal(module._f1(B, meta, 5), items[5]) and np.array_equal(module._f1(I, meta, 6), items[6])
    assert module._f2(F, meta, 7).shape == (0, 3)


@numba_installed
def test_the_table_is_rebuilt_when_a_records_candidates_are_replaced(module):
    model = torque_model()
    torque_run("numba", model, 0.3)
    plans = model.logic.loop_plans
    first = replay.table(plans, model)
    assert replay.table(plans, model) is first and first.index and first.paths
    path = next(p for p in plans["paths"].values() if p is not None)
    path.candidates = list(path.candidates)
    assert replay.table(plans, model) is not first


@numba_installed
def test_the_chatter_budget_stops_a_replayed_stretch_at_the_same_event(module, monkeypatch):
    """The budget is kept per replayed event: with a budget the rig's ordinary switching trips
    (30 instants within 1 s), the replayed run stops with the numpy run's message."""
    from regshock_net.core.errors import SimulationError
    from regshock_net.sim import switching
    from regshock_net.sim.trajectory import run

    def stopped(path: str, logic) -> str:
        kernels.use(path)
        with pytest.raises(SimulationError) as info:
            run(logic.model, 1.5, switching=logic)
        kernels.use("numba")
        return str(info.value)
    model = torque_model()
    logic = switching.SwitchingLogic(model, chatter_events=30)
    kernels.use("numba")
    run(model, 1.5, switching=logic)                          # records the transitions
    monkeypatch.setattr(switching, "CHATTER_WINDOW", 1.0)
    ref = stopped("numpy", switching.SwitchingLogic(torque_model(), chatter_events=30))
    replayed = []
    inner = module.replay
    monkeypatch.setattr(module, "replay", lambda *a: (lambda out: replayed.append(out[0]) or out)(inner(*a)))
    assert "chattering" in ref and stopped("numba", logic) == ref
    assert max(replayed) >= 30                                # the 30th instant came out of a replayed stretch


@numba_installed
def test_a_run_that_replays_nothing_packs_no_table(module):
    """A sweep point (a new model, a few events, each transition new) pays nothing for the
    stretches: a mode goes to ``replay`` only once one of its transitions was replayed."""
    kernels.use("numba")
    model = rn.Model(rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network, {"c_e": 0.7})
    rn.steady_state(model)
    plans = model.logic.loop_plans
    assert plans["stats"]["selected"] >= 3 and plans["stats"]["replayed"] == 0
    assert "replay" not in plans and not plans["starts"]
