"""sim.frozen_model and sim.frozen_codec: a model rebuilt from its numeric snapshot (plain JSON
data) repeats the run of the symbolic model it was taken from, to the bit; what the snapshot
does not hold is asked for as ModeNotCached, and malformed data is refused, never executed."""
from __future__ import annotations

import json

import numpy as np
import pytest

from regshock_net.analyses.results import simulate
from regshock_net.core import waveforms
from regshock_net.core.errors import TopologyError
from regshock_net.io.netlist import load_netlist
from regshock_net.sim.frozen_codec import array_data, array_of, error_data, error_of, value_data, value_of
from regshock_net.sim.frozen_model import FrozenModel, ModeNotCached, freeze, thaw
from regshock_net.sim.model import Model

from helpers import MODELS


@pytest.fixture(scope="module")
def torque_rig():
    """(symbolic model after a 1 s run, that run's result, the snapshot as JSON text)."""
    model = Model(load_netlist(MODELS / "mmr_rig_torque.yaml").network)
    result = simulate(model, 1.0, points=101)
    return model, result, json.dumps(freeze(model), allow_nan=False)


def test_the_snapshot_repeats_the_run_exactly(torque_rig):
    model, result, text = torque_rig
    frozen = thaw(json.loads(text))
    assert isinstance(frozen, FrozenModel) and frozen.nodes == model.nodes
    again = simulate(frozen, 1.0, points=101)
    assert again.to_json() == result.to_json()                           # every number, bit for bit
    assert [(e.t, e.element, e.state) for e in again.trajectory.events] == \
        [(e.t, e.element, e.state) for e in result.trajectory.events] and len(result.trajectory.events) >= 2
    key = next(iter(model._systems))
    assert np.array_equal(frozen.augmented(key).M, model.augmented(key).M)


def test_what_the_snapshot_lacks_is_asked_for(torque_rig):
    model, _, text = torque_rig
    body = json.loads(text)
    body["modes"] = body["modes"][:1]
    frozen = thaw(body)
    missing = next(k for k in model._systems if k not in frozen._frozen)
    with pytest.raises(ModeNotCached):
        frozen.system(missing)
    with pytest.raises(ModeNotCached):
        frozen.mode_key({"no_such_switch": "on"})
    with pytest.raises(ModeNotCached):
        frozen.coef(object())


def test_malformed_snapshots_are_refused(torque_rig):
    body = json.loads(torque_rig[2])
    for damage in (lambda b: b.update(format=99), lambda b: b["elements"][0].update(type="os.system"),
                   lambda b: b["modes"][0]["T"].update(data="!!"), lambda b: b["modes"][0]["T"].update(shape=[7, 7])):
        broken = json.loads(json.dumps(body))
        damage(broken)
        with pytest.raises((ValueError, TypeError, KeyError)):
            thaw(broken).numeric(tuple(tuple(p) for p in broken["modes"][0]["key"]))


def test_codec_keeps_every_bit_and_refuses_unknown_classes():
    a = np.array([[1.0, -0.0, np.nan], [np.inf, 5e-324, 1 / 3]])
    back = array_of(json.loads(json.dumps(array_data(a))))
    assert back.tobytes() == a.tobytes() and back.flags.writeable
    wave = waveforms.Multisine([waveforms.Sine(1.5, 2.0, 0.25), waveforms.Cosine(0.1, 7.0)], offset=0.5)
    assert value_of(json.loads(json.dumps(value_data(wave)))) == wave
    with pytest.raises(ValueError):
        value_of({"class": "subprocess.Popen", "fields": {"args": "true"}})
    err = error_of(error_data(TopologyError("a loop of sources", element="d1")))
    assert isinstance(err, TopologyError) and str(err) == "element 'd1': a loop of sources"
    with pytest.raises(ValueError):
        error_of(["SystemExit", "x", None, None, None])
