"""core/road_tracks.py and the road: shorthand for several wheels: a wheel behind another sees
the same road delayed by distance / speed (checked as values of the waveforms at shifted
times), and the right track's coherence with the left is the model's, read from the sines'
amplitudes and phases. The isotropic model is checked against a direct numerical integration
of the isotropic surface's two-dimensional spectrum (not the Bessel closed form)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate

import regshock_net as rn
from helpers import MODELS
from regshock_net.core import road_tracks as rt
from regshock_net.core.errors import NetlistError, ParameterError
from regshock_net.io.netlist import load_netlist, loads_netlist


def _isotropic_by_quadrature(n: float, width: float) -> float:
    """gamma(n) = int S2(sqrt(n^2 + m^2)) cos(2 pi m B) dm / int S2(...) dm with the isotropic
    two-dimensional spectrum S2(k) = k^-3 of the waviness-2 road, over m in [0, inf)."""
    s2 = lambda m: (n * n + m * m) ** -1.5  # noqa: E731
    cross, _ = scipy.integrate.quad(s2, 0, np.inf, weight="cos", wvar=2 * math.pi * width, limit=400)
    auto, _ = scipy.integrate.quad(s2, 0, np.inf, limit=400)
    return cross / auto


@pytest.mark.parametrize("n", [0.011, 0.05, 0.1, 0.3, 1.0])
def test_isotropic_coherence_is_the_isotropic_surface_integrated_across(n):
    got = float(rt.track_coherence("isotropic", [n], 1.5)[0])
    assert got == pytest.approx(_isotropic_by_quadrature(n, 1.5), rel=1e-7, abs=1e-9)


def test_coherence_limits_and_models():
    n = np.array([1e-6, 0.1, 10.0])
    iso = rt.track_coherence("isotropic", n, 1.5)
    assert iso[0] == pytest.approx(1.0, abs=1e-9) and 0 < iso[1] < 1 and iso[2] < 1e-30
    assert np.all(np.diff(iso) < 0)
    assert np.all(rt.track_coherence("independent", n, 1.5) == 0)
    assert np.all(rt.track_coherence("identical", n, 1.5) == 1)
    with pytest.raises(ParameterError, match="coherence model"):
        rt.track_coherence("ammon", n, 1.5)
    with pytest.raises(ParameterError, match="track width"):
        rt.track_coherence("isotropic", n, 0.0)


def test_a_delayed_road_is_the_same_road_later():
    road = rn.iso8608("C", speed=20.0, n_frequencies=80, seed=4)
    behind = rt.delayed(road, 2.7)
    t = np.linspace(0.0, 5.0, 777)
    lag = 2.7 / 20.0
    assert np.max(np.abs(behind(t) - road(t - lag))) <= 1e-13 * np.max(np.abs(road(t)))
    v, v_behind = road.velocity(), behind.velocity()
    assert np.max(np.abs(v_behind(t) - v(t - lag))) <= 1e-12 * np.max(np.abs(v(t)))
    assert isinstance(behind, rn.RoadProfile) and behind.road_class == "C" and behind.edges == road.edges


def test_the_parallel_track_has_the_sines_and_the_model_coherence_of_each():
    road = rn.iso8608("C", speed=20.0, n_frequencies=200, seed=2)
    right = rt.parallel_track(road, 1.5, "isotropic")
    gamma = rt.track_coherence("isotropic", road.spatial_frequencies(), 1.5)
    ratio = rt.co_spectrum_ratio(road, right)           # checks the same frequencies and amplitudes
    assert np.max(np.abs(ratio - gamma)) <= 1e-12
    # the heave (sum) and roll (difference) inputs have the exact PSDs 2 G (1 +- gamma), sine by sine
    t = np.linspace(0, 40, 4001)
    powers = road.powers()
    phase = lambda road: np.array([c.phase for c in road.components])  # noqa: E731
    roll = powers * np.abs(np.exp(1j * phase(road)) - np.exp(1j * phase(right))) ** 2
    heave = powers * np.abs(np.exp(1j * phase(road)) + np.exp(1j * phase(right))) ** 2
    assert np.max(np.abs(roll - 2 * powers * (1 - gamma))) <= 1e-12 * powers.max()
    assert np.max(np.abs(heave - 2 * powers * (1 + gamma))) <= 1e-12 * powers.max()
    assert np.all(rt.co_spectrum_ratio(road, rt.parallel_track(road, 1.5, "identical")) == pytest.approx(1.0))
    assert np.allclose(rt.co_spectrum_ratio(road, rt.parallel_track(road, 1.5, "independent")), 0.0, atol=1e-15)
    assert np.isfinite(right(t)).all()
    with pytest.raises(ParameterError, match="share"):
        rt.co_spectrum_ratio(road, rn.iso8608("C", speed=20.0, n_frequencies=100, seed=2))


def test_half_car_rear_wheel_sees_the_front_road_a_wheelbase_later():
    nl = load_netlist(MODELS / "half_car_mmr.yaml")
    front, rear = nl.network.elements["road_f"].waveform, nl.network.elements["road_r"].waveform
    lag = (nl.parameters["a"] + nl.parameters["b"]) / nl.parameters["V"]
    t = np.linspace(0.0, 10.0, 1001)
    assert np.max(np.abs(rear(t) - front(t - lag))) <= 1e-13 * np.max(np.abs(front(t)))
    faster = load_netlist(MODELS / "half_car_mmr.yaml", {"V": 30.0}).network.elements
    lag = (nl.parameters["a"] + nl.parameters["b"]) / 30.0
    assert np.max(np.abs(faster["road_r"].waveform(t) - faster["road_f"].waveform(t - lag))) <= \
        1e-13 * np.max(np.abs(front(t)))


def test_full_car_tracks_are_delayed_and_coherent():
    nl = load_netlist(MODELS / "full_car_mmr.yaml")
    el = nl.network.elements
    p = nl.parameters
    lag = (p["a"] + p["b"]) / p["V"]
    t = np.linspace(0.0, 10.0, 1001)
    for side in "lr":
        front, rear = el[f"road_f{side}"].waveform, el[f"road_r{side}"].waveform
        assert np.max(np.abs(rear(t) - front(t - lag))) <= 1e-13 * np.max(np.abs(front(t)))
    left, right = el["road_fl"].waveform, el["road_fr"].waveform
    gamma = rt.track_coherence("isotropic", left.spatial_frequencies(), p["w_t"])
    assert np.max(np.abs(rt.co_spectrum_ratio(left, right) - gamma)) <= 1e-12
    assert np.max(np.abs(rt.co_spectrum_ratio(el["road_rl"].waveform, el["road_rr"].waveform) - gamma)) <= 1e-12


ONE = """
regshock: 1
parameters: {L: 2.7 m}
road: %s
elements:
  - {name: ra, type: displacement_source, nodes: [a, ground]}
  - {name: rb, type: displacement_source, nodes: [b, ground]}
  - {name: ka, type: spring, nodes: [a, m], k: 1000}
  - {name: kb, type: spring, nodes: [b, m], k: 1000}
  - {name: mass, type: mass, nodes: [m], m: 1}
  - {name: d, type: damper, nodes: [m, ground], c: 1}
"""


@pytest.mark.parametrize("road, match", [
    ("{class: C, speed: 20, source: ra, sources: {ra: 0, rb: L}}", "not both"),
    ("{class: C, speed: 20, left: {ra: 0}}", "both 'left:' and 'right:'"),
    ("{class: C, speed: 20, sources: {ra: 0, rb: L}, track_width: 1.5}", "two-track"),
    ("{class: C, speed: 20, left: {ra: 0}, right: {rb: 0}}", "track_width"),
    ("{class: C, speed: 20, left: {ra: 0}, right: {rb: 0}, track_width: 1.5, coherence: ammon}", "coherence must"),
    ("{class: C, speed: 20, sources: {ra: 0, rc: L}}", "'rc' is not an element"),
    ("{class: C, speed: 20, sources: {ra: 0, mass: L}}", "is a mass"),
    ("{class: C, speed: 20, left: {ra: 0}, right: {ra: 1}, track_width: 1.5}", "placed twice"),
    ("{class: C, speed: 20, sources: []}", "map each source"),
    ("{class: C, speed: 20, sources: {ra: 0, rb: 2 kg}}", "dimension"),
])
def test_road_placement_errors_name_the_line(road, match):
    with pytest.raises((NetlistError, ParameterError), match=match) as err:
        loads_netlist(ONE % road)
    assert err.value.line is not None


def test_two_tracks_from_the_shorthand_independent_model_needs_no_width():
    net = loads_netlist(ONE % "{class: C, speed: 20, left: {ra: 0}, right: {rb: 0}, coherence: independent, "
                              "spacing: log, n_frequencies: 40}").network
    ratio = rt.co_spectrum_ratio(net.elements["ra"].waveform, net.elements["rb"].waveform)
    assert np.allclose(ratio, 0.0, atol=1e-15)
