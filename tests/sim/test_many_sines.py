"""Many-sine inputs (issue 10, item 3): the split propagation (each sine's forced response from
the mode's frequency response) against the phasor closed form of a mass-spring-damper."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.components import Damper, ForceSource, Mass, Spring

M, K, C = 2.0, 500.0, 3.0          # omega_n = 15.8 rad/s, damping ratio 0.047


def _net(n_sines: int, seed: int = 4):
    rng = np.random.default_rng(seed)
    freqs = 0.1 * rng.choice(np.arange(3, 200), n_sines, replace=False)     # harmonics of 0.1 Hz
    amps = rng.uniform(0.5, 5.0, n_sines)
    phases = rng.uniform(0, 2 * math.pi, n_sines)
    wave = rn.Multisine([rn.Sine(a, f, p) for a, f, p in zip(amps, freqs, phases)])
    net = rn.Network("multisine-oscillator").add(ForceSource("push", ["x", "ground"], waveform=wave),
                                                 Mass("body", ["x"], m=M), Spring("spring", ["x", "ground"], k=K),
                                                 Damper("damper", ["x", "ground"], c=C))
    return net, freqs, amps


def _velocity_phasors(freqs, amps):
    w = 2 * math.pi * freqs
    return amps / (C + 1j * (M * w - K / w))          # V = F / (c + j (m w - k / w))


@pytest.mark.parametrize("n_sines", [1, 12, 60])
def test_multisine_steady_state_against_phasors(n_sines):
    net, freqs, amps = _net(n_sines)
    r = rn.steady_state(net)                           # common period 10 s
    V = _velocity_phasors(freqs, amps)
    assert r.mean_power("damper") == pytest.approx(0.5 * C * np.sum(np.abs(V) ** 2), rel=1e-10)
    assert r.rms("x") == pytest.approx(math.sqrt(0.5 * np.sum(np.abs(V) ** 2)), rel=1e-10)
    assert r.mean_power("push") == pytest.approx(-r.mean_power("damper"), rel=1e-10)
    if n_sines > 1:
        aug = next(iter(r.model._augmented.values()))
        assert aug.propagator.split                    # the sines were split off the mode


def test_multisine_samples_against_phasors():
    net, freqs, amps = _net(40, seed=7)
    r = rn.steady_state(net)
    t = np.linspace(0, 10, 777)
    V = _velocity_phasors(freqs, amps)
    rng = np.random.default_rng(7)
    rng.choice(np.arange(3, 200), 40, replace=False)
    rng.uniform(0.5, 5.0, 40)
    phases = rng.uniform(0, 2 * math.pi, 40)
    exact = np.sum(np.abs(V)[:, None] * np.sin(2 * math.pi * freqs[:, None] * t + phases[:, None]
                                               + np.angle(V)[:, None]), axis=0)
    got = r.series(["x"], t)["x"]
    assert np.max(np.abs(got - exact)) <= 1e-10 * np.max(np.abs(exact))


def test_a_given_period_must_hold_whole_periods_of_every_sine():
    """steady_state(period=T): T = 2 s of a 1 Hz drive is the same orbit (the phasor power);
    0.3 s or 0.5 s would average a run that is not periodic, and 0 or NaN is no period: each
    is refused with what is wrong (before, 0.3 s returned a power 5x too small)."""
    net, freqs, amps = _net(1)
    V = _velocity_phasors(freqs, amps)
    base = 1 / freqs[0]
    r = rn.steady_state(net, period=2 * base)
    assert r.mean_power("damper") == pytest.approx(0.5 * C * np.sum(np.abs(V) ** 2), rel=1e-10)
    for bad, words in [(0.3 * base, "not a whole number"), (0.5 * base, "not a whole number"),
                       (0.0, "positive time"), (float("nan"), "positive time")]:
        with pytest.raises(rn.AnalysisError, match=words):
            rn.steady_state(net, period=bad)
