"""The start's impulse balance built from a per-structure template (sim/jump_system.py): the
Models of a sweep share one template per mode system, and each point's balance is the one a
Model with a cache of its own builds, to the bit, and obeys the momentum of the jump."""
from __future__ import annotations

import numpy as np
import pytest

import regshock_net as rn
from helpers import MODELS
from regshock_net.core.cache import NetworkCache
from regshock_net.sim.jump_system import JumpTemplate
from regshock_net.sim.model import Model

RIG = MODELS / "mmr_rig_velocity.yaml"
ENGAGED = (("rectifier.backward", "off"), ("rectifier.forward", "on"))


@pytest.fixture(scope="module")
def rig():
    return rn.load_netlist(RIG).network


@pytest.mark.parametrize("J_g", [0.3, 2.0])
def test_a_locked_generator_takes_the_impulse_of_its_momentum(rig, J_g):
    """Engaged at rest, the generator jumps to the shaft's speed W = 0.55 rad/s (the cosine at
    t = 0) and the shaft delivers J_g W."""
    model = Model(rig, {"J_g": J_g, "c_e": 4.0})
    x, impulses, potentials = model.consistent_jump(ENGAGED, {}, model.exo.state_at(0.0))
    assert potentials[model.node_index["w_g"]] == pytest.approx(0.55, rel=1e-15)
    assert -impulses["shaft"] == pytest.approx(J_g * 0.55, rel=1e-14)


def test_the_points_of_a_sweep_share_one_template_and_equal_a_cache_of_their_own(rig):
    shared = NetworkCache()
    points = [{"J_g": 0.3, "c_e": 1.0}, {"J_g": 2.0, "c_e": 9.0}]
    models = [Model(rig, p, cache=shared) for p in points]
    for m in models:
        rn.steady_state(m)
    systems = {m.system(k) for m in models for k in m._jump_systems}
    assert set(shared.jump_templates) == systems and len(systems) >= 2
    assert all(isinstance(t, JumpTemplate) for t in shared.jump_templates.values())
    for p, m in zip(points, models):
        alone = Model(rig, p, cache=NetworkCache())
        for key, jump in m._jump_systems.items():
            own = alone._jump_system(key)
            assert np.array_equal(jump.A, own.A) and np.array_equal(jump.solve, own.solve)
            assert jump.store_terms == own.store_terms
            assert [(i, r.tolist()) for i, r in jump.source_terms] == [(i, r.tolist()) for i, r in own.source_terms]
    rates = {m.numeric_params["generator"]["J"] for m in models}
    assert rates == {0.3, 2.0}                  # the two points kept their own values
