"""Issue 22: the compiled per-event loop (``compiled_loop``) against the numpy reference path:
the same events to 1e-14 s and mean powers to 1e-13 on the clutch rigs and the diode bridge,
with the events really located and the transitions really replayed compiled; a replay whose
candidates do not reproduce the recorded outcomes leaves the choice to the numpy selection;
the compiled propagation equals the propagator's. (tests/sim/test_kernels.py runs the shipped
models, the switching corpus and random circuits through both paths as well.)
"""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.sim import compiled_loop, kernels
from helpers import MODELS
from test_kernels import assert_same_run, numba_installed

RIGS = {"mmr_rig_torque": 2.0, "mmr_rig_velocity": 1.0, "mmr_rig_two_harmonics": 1.0, "rectifier_bridge": 0.1}


@pytest.fixture(scope="module")
def loop():
    """The compiled loop's kernels, loaded once (compiled the first time on this machine)."""
    kernels.use("numba")
    module = kernels.loop_module()
    from regshock_net.sim import compiled_loop_kernels
    assert module is compiled_loop_kernels
    yield module
    kernels.use(None)


def run_on(path: str, model: rn.Model, t_end: float):
    kernels.use(path)
    try:
        return rn.simulate(model, t_end, average_from=t_end / 2)
    finally:
        kernels.use("numba")


@numba_installed
@pytest.mark.parametrize("stem", sorted(RIGS))
def test_compiled_loop_equals_numpy(stem, loop):
    t_end = RIGS[stem]
    ref = run_on("numpy", rn.Model(rn.load_netlist(MODELS / f"{stem}.yaml").network), t_end)
    model = rn.Model(rn.load_netlist(MODELS / f"{stem}.yaml").network)
    run_on("numba", model, t_end)                    # sees the transitions (a short run: most of them once)
    seen = dict(model.logic.loop_plans["stats"])
    run_on("numba", model, t_end)                    # records them: the second time each is seen
    first = dict(model.logic.loop_plans["stats"])
    fast = run_on("numba", model, t_end)             # replays them
    assert ref.events
    assert_same_run(ref, fast)
    stats = model.logic.loop_plans["stats"]
    assert stats["walked"] > first["walked"]                  # events located compiled
    assert stats["replayed"] > first["replayed"] and stats["selected"] == first["selected"]
    assert first["selected"] - seen["selected"] <= seen["selected"]    # recorded: at most those seen


@numba_installed
@pytest.mark.parametrize("n_sines", [10, 100])
def test_the_road_cars_transitions_are_replayed_compiled(n_sines, loop):
    """The car's modes have no modal form at K = 100 (their events are the exact walk's), but
    their transitions are recorded and replayed all the same: the same run as numpy, and every
    transition of the second run replayed."""
    text = (MODELS / "quarter_car_2dof_mmr.yaml").read_text().replace("n_frequencies: 100",
                                                                        f"n_frequencies: {n_sines}")
    model = rn.Model(rn.loads_netlist(text).network)
    ref = run_on("numpy", model, 1.2)                # packs nothing (test_the_numpy_path_never_packs)
    run_on("numba", model, 1.2)                      # records the transitions
    first = dict(model.logic.loop_plans["stats"])
    fast = run_on("numba", model, 1.2)               # replays them
    assert len(ref.events) >= 10
    assert_same_run(ref, fast)
    stats = model.logic.loop_plans["stats"]
    assert stats["replayed"] - first["replayed"] == len(fast.events) and stats["selected"] == first["selected"]


@numba_installed
def test_a_transition_seen_once_is_not_recorded(loop):
    """A sweep point's run (the velocity rig's period: 4 transitions, each once) records none
    of them: the numpy selection makes each, and the second sighting would record it."""
    model = rn.Model(rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network)
    ref = run_on("numpy", rn.Model(rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network), 0.9)
    fast = run_on("numba", model, 0.9)
    plans = model.logic.loop_plans
    assert len(fast.events) >= 3 and not plans["paths"]
    assert len(plans["seen"]) == plans["stats"]["selected"] == len(fast.events)
    assert all(pack is None or pack.before is None for pack in plans["modes"].values())    # no store rows formed
    assert_same_run(ref, fast)


@numba_installed
def test_a_replay_that_does_not_reproduce_its_outcomes_is_decided_by_numpy(loop):
    model = rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml").network)
    ref = run_on("numpy", rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml").network), 1.0)
    run_on("numba", model, 1.0)
    paths = model.logic.loop_plans["paths"]
    assert paths and all(p is not None for p in paths.values())
    for path in paths.values():                      # every candidate now expects the wrong guard signs
        path.candidates = [arrays[:-1] + (~arrays[-1],) if arrays[-1].size else arrays
                           for arrays in path.candidates]
    before = dict(model.logic.loop_plans["stats"])
    fast = run_on("numba", model, 1.0)
    stats = model.logic.loop_plans["stats"]
    assert stats["selected"] - before["selected"] == len(fast.events)
    assert stats["replayed"] == before["replayed"]
    assert_same_run(ref, fast)


@numba_installed
def test_compiled_propagation_equals_the_propagator(loop):
    model = rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml").network)
    run_on("numba", model, 0.3)
    rng = np.random.default_rng(7)
    for key, pack in model.logic.loop_plans["modes"].items():
        assert pack is not None
        aug = model.augmented(key)
        z = rng.standard_normal(aug.dim)
        for h in (1e-4, 0.013, 0.4):
            exact = aug.propagate(h, z)
            assert np.allclose(loop.propagate(h, z, *pack.walk[15:24]), exact, rtol=1e-13, atol=1e-14 * np.abs(exact).max())


def test_the_numpy_path_never_packs(monkeypatch):
    monkeypatch.setenv("REGSHOCK_KERNELS", "numpy")
    kernels.use(None)
    model = rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml").network)
    rn.simulate(model, 0.2)
    assert not model.logic.loop_plans.get("paths") and not model.logic.loop_plans.get("modes")
    assert not compiled_loop.Stepper(model.logic).usable


@numba_installed
def test_a_light_generator_replays_as_numpy_selects_within_the_propagations_rounding(loop):
    """The torque rig with J_g = 1e-6, c_e = 1e4 (tests/sim/test_guard_curves.py): its generator
    follows the input within 1e-10 s of each reversal, so every event reads slips near the
    propagation's rounding, which the replayed transitions take into account as the numpy
    selection does (``propagation_rounding``). The same run as numpy, and the closed form of
    the rigid lock."""
    values = {"J_g": 1e-6, "c_e": 1e4}
    ref = run_on("numpy", rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml", values).network), 1.2)
    model = rn.Model(rn.load_netlist(MODELS / "mmr_rig_torque.yaml", values).network)
    run_on("numba", model, 1.2)
    fast = run_on("numba", model, 1.2)
    assert_same_run(ref, fast)
    assert model.logic.loop_plans["stats"]["replayed"] > 0
    w, c_m, c_e, J = 2 * np.pi * 10, 15.0, 1e4, 0.105 + 1e-6
    assert fast.mean_power("electrical") == pytest.approx(c_e * 0.5 / ((c_m + c_e) ** 2 + (J * w) ** 2), rel=1e-10)
