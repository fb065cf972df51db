"""analyses/results.py: `simulate` and `steady_state` return a Result whose powers, energies,
node summaries and JSON form (DESIGN section 8, `simulate --json`) are the closed forms of
small linear networks: a damper and a spring on a velocity source, a body on a damper."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.results import Result, simulate, steady_state
from regshock_net.components import Damper, Mass, Spring, VelocitySource

# DESIGN section 8: the keys of `simulate --json`; a steady state adds its period and residual
JSON_KEYS = {"model", "analysis", "t_end", "window", "elements", "switches", "initial_modes", "nodes",
             "energy_balance_residual", "initial_jump_energy", "events"}
V, C, K = 0.2, 50.0, 1000.0


def rig() -> rn.Network:
    """v_x = V sin(2 pi t) across a damper c and a spring k in parallel."""
    net = rn.Network("rig")
    net.add(VelocitySource("v", ["x", "ground"], waveform=rn.Sine(amplitude=V, frequency=1)),
            Damper("d", ["x", "ground"], c=C), Spring("k", ["x", "ground"], k=K))
    return net


def test_simulate_returns_a_result_with_the_documented_json():
    res = simulate(rig(), 3.0, average_from=1.0, points=31)
    assert isinstance(res, Result) and res.analysis == "transient" and res.t_end == 3.0
    doc = json.loads(json.dumps(res.to_json(), default=float))
    assert set(doc) == JSON_KEYS
    assert (doc["model"], doc["analysis"], doc["t_end"], doc["window"]) == ("rig", "transient", 3.0, [1.0, 3.0])
    assert set(doc["elements"]) == {"v", "d", "k"}
    # over whole periods: the damper absorbs c V^2 / 2, the source delivers it, the spring nets 0
    p = C * V**2 / 2
    assert doc["elements"]["d"] == {"mean_power": pytest.approx(p, rel=1e-12), "energy": pytest.approx(2 * p, rel=1e-12)}
    assert doc["elements"]["v"]["mean_power"] == pytest.approx(-p, rel=1e-12)
    assert abs(doc["elements"]["k"]["energy"]) < 1e-12 * p
    assert doc["nodes"]["x"]["rms"] == pytest.approx(V / math.sqrt(2), rel=1e-12)
    assert (doc["switches"], doc["initial_modes"], doc["events"]) == ({}, {}, [])
    assert doc["energy_balance_residual"] < 1e-10 and doc["initial_jump_energy"] == 0
    assert res.mean_power("d") == pytest.approx(p, rel=1e-12) and res.energy("d") == pytest.approx(2 * p, rel=1e-12)
    assert res.rms("d.flow") == pytest.approx(C * V / math.sqrt(2), rel=1e-12)


def test_result_series_are_sampled_exactly():
    res = simulate(rig(), 1.0, points=11)
    series = res.series(["x", "k.flow"])
    assert list(series) == ["t", "x", "k.flow"]
    t = series["t"]
    np.testing.assert_allclose(t, np.linspace(0, 1, 11), atol=1e-15)
    w = 2 * math.pi
    np.testing.assert_allclose(series["x"], V * np.sin(w * t), atol=1e-14)
    np.testing.assert_allclose(series["k.flow"], K * V / w * (1 - np.cos(w * t)), atol=1e-12)   # k int v dt


def test_steady_state_of_a_body_on_a_damper():
    net = rn.Network("md")
    net.add(VelocitySource("base", ["r", "ground"], waveform=rn.Sine(amplitude=0.1, frequency=2)),
            Damper("s", ["r", "body"], c=30), Mass("bm", ["body"], m=2))
    res = steady_state(net)
    assert isinstance(res, Result) and res.analysis == "steady_state"
    doc = res.to_json()
    assert set(doc) == JSON_KEYS | {"period", "steady_state_residual"}
    assert doc["period"] == pytest.approx(0.5, rel=1e-12) and doc["window"] == [0.0, pytest.approx(0.5, rel=1e-12)]
    w = 4 * math.pi
    rel = abs(1j * w * 2 / (30 + 1j * w * 2)) * 0.1           # relative velocity amplitude
    assert res.mean_power("s") == pytest.approx(30 * rel**2 / 2, rel=1e-10)
    assert res.rms("body") == pytest.approx(abs(30 / (30 + 1j * w * 2)) * 0.1 / math.sqrt(2), rel=1e-10)
    with pytest.raises(rn.SimulationError, match="t_end must be a time from 1e-09 s"):
        simulate(net, -1.0)
