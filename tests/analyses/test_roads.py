"""ISO 8608 roads and the random response of linear networks (issue 11, part 4).

Independent references: ISO 8608 Table 1 (class roughness), the class PSD integrated in
closed form, a Welch estimate of the sampled road, the test-only phasor solver
(tests/reference/phasor.py, which shares no code with regshock_net), the closed form of the
power a quarter car dissipates on a white road velocity (derived below), the published figures
the thesis quotes for ISO roads at 30 km/h, and exact time simulation with a statistical error
computed from the sine set.

The closed form: the road's velocity v_r is white with two-sided intensity q = G_v / 2,
G_v = (2 pi n0)^2 G_d(n0) V. The tyre force F = k_t (x_r - x_us) is a state that jumps by
k_t dW, so E[F v_r] = k_t q / 2 (half the jump). In the stationary state the mean stored
energy does not change, so every watt the road puts in is dissipated:
P = k_t G_v / 4 = pi^2 n0^2 G_d(n0) V k_t, whatever the masses, springs and dampers.
"""
from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

import regshock_net as rn
from reference.phasor import phasors, steady_state_powers
from regshock_net.analyses.random_response import (random_response, road_convergence, road_for, road_peaks,
                                                   white_road_response)
from regshock_net.cli import main
from regshock_net.core.errors import AnalysisError, NetlistError, ParameterError
from regshock_net.core.waveforms import (ISO8608_N0, RoadProfile, iso8608, iso8608_psd, iso8608_roughness,
                                         iso8608_velocity_psd)

from helpers import ROOT
CAR = {"m_s": 240.0, "m_us": 36.0, "k_s": 16000.0, "k_t": 160000.0, "c": 980.0, "b": 500.0}   # Table 6-1
INERTER_LINE = "  - {name: inerter, type: inerter, nodes: [wheel, body], b: b}\n"


def car_text(inerter: bool = True) -> str:
    text = (ROOT / "models" / "quarter_car_2dof.yaml").read_text()
    return text if inerter else text.replace(INERTER_LINE, "")


@lru_cache(maxsize=None)
def car(inerter: bool = True):
    return rn.loads_netlist(car_text(inerter))


@lru_cache(maxsize=None)
def spectral(inerter: bool, road_class: str = "C", speed: float = 20.0):
    return random_response(car(inerter), "road", road_class=road_class, speed=speed, convergence=False)


def reference_car(waveform, inerter: bool = True, p: dict = CAR) -> dict:
    """The car for the test-only phasor solver, driven by the sines of `waveform`."""
    sines, _ = waveform.terms()
    comps = [{"amplitude": s.amplitude, "frequency": s.omega / (2 * math.pi), "phase": s.phase} for s in sines]
    els = [{"name": "road", "type": "displacement_source", "nodes": ["r", "ground"],
            "waveform": {"shape": "multisine", "components": comps}},
           {"name": "tyre", "type": "spring", "nodes": ["r", "wheel"], "k": p["k_t"]},
           {"name": "unsprung", "type": "mass", "nodes": ["wheel"], "m": p["m_us"]},
           {"name": "suspension", "type": "spring", "nodes": ["wheel", "body"], "k": p["k_s"]},
           {"name": "damper", "type": "damper", "nodes": ["wheel", "body"], "c": p["c"]},
           {"name": "sprung", "type": "mass", "nodes": ["body"], "m": p["m_s"]}]
    if inerter:
        els.append({"name": "inerter", "type": "inerter", "nodes": ["wheel", "body"], "b": p["b"]})
    return {"elements": els}


def long_run_damper_power(waveform, inerter: bool = True) -> float:
    """Long-run mean damper power of a multisine road: the sum of each sine's mean (phasors)."""
    return steady_state_powers(reference_car(waveform, inerter))["damper"]


# --- ISO 8608 classes and the realised PSD ---------------------------------------------------------

# ISO 8608 Table 1, degree of roughness G_d(n0) [1e-6 m^3] at n0 = 0.1 cycles/m (waviness 2):
# lower limit, geometric mean, upper limit of each class
ISO8608_TABLE_1 = {"A": (None, 16, 32), "B": (32, 64, 128), "C": (128, 256, 512), "D": (512, 1024, 2048),
                   "E": (2048, 4096, 8192), "F": (8192, 16384, 32768), "G": (32768, 65536, 131072),
                   "H": (131072, 262144, None)}


@pytest.mark.parametrize("road_class", sorted(ISO8608_TABLE_1))
def test_class_roughness_is_the_geometric_mean_of_iso8608_table_1(road_class):
    lower, mean, upper = ISO8608_TABLE_1[road_class]
    assert iso8608_roughness(road_class) == pytest.approx(mean * 1e-6, rel=1e-15)
    assert iso8608_roughness(road_class.lower()) == iso8608_roughness(road_class)
    if lower and upper:
        assert math.sqrt(lower * upper) == mean
    assert iso8608_psd(road_class, ISO8608_N0) == pytest.approx(mean * 1e-6, rel=1e-15)
    assert iso8608_psd(road_class, 2 * ISO8608_N0) == pytest.approx(mean * 1e-6 / 4, rel=1e-15)   # waviness 2


def octaves(lo: float, hi: float) -> list[tuple[float, float]]:
    """Octave bands from lo, the last one stretched to end at hi."""
    edges = lo * 2.0 ** np.arange(0, math.floor(math.log2(hi / lo)) + 1)
    edges[-1] = hi
    return list(zip(edges[:-1], edges[1:]))


@pytest.mark.parametrize("spacing", ["log", "adaptive", "linear"])
def test_realised_psd_per_octave_is_the_class_psd(spacing):
    """The sines' power in every octave of the band against the integral of G_d(n0) (n/n0)^-2,
    within what the two bins a band edge can cut hold, plus the midpoint rule's error."""
    road = iso8608("C", 20.0, n_frequencies=200, spacing=spacing, peaks=[(4.54, 0.0436), (0.73, 0.1)])
    power, edges = road.powers(), np.array(road.edges)
    for a, b in octaves(*road.band):
        exact = road_class_integral("C", a, b)
        cut = ((edges[:-1] < a) & (edges[1:] > a)) | ((edges[:-1] < b) & (edges[1:] > b))
        assert abs(road.band_power(a, b) - exact) <= power[cut].sum() + 1e-3 * exact, (a, b)
        assert road.psd_power(a, b) == pytest.approx(exact, rel=1e-12)


def road_class_integral(road_class: str, a: float, b: float) -> float:
    """int_a^b G_d(n) dn in closed form [m^2]."""
    return iso8608_roughness(road_class) * ISO8608_N0 ** 2 * (1 / a - 1 / b)


def test_log_road_variance_is_the_midpoint_rule_of_the_class_psd_exactly():
    """Equal log steps h: the midpoint rule of int e^-x dx gives (h/2)/sinh(h/2) of the
    exact variance, so the realised road variance is known in closed form."""
    road = iso8608("D", 15.0, n_frequencies=120)
    lo, hi = road.band
    h = math.log(hi / lo) / 120
    ratio = road.powers().sum() / road_class_integral("D", lo, hi)
    assert ratio == pytest.approx((h / 2) / math.sinh(h / 2), rel=1e-12)
    assert lo == pytest.approx(0.011) and hi == pytest.approx(2.83)
    assert iso8608("D", 15.0, length=50.0).band[0] == pytest.approx(1 / 50)        # 1 / length


def welch(x: np.ndarray, fs: float, nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD: Hann-windowed segments overlapping by half, periodograms averaged."""
    w = np.hanning(nperseg + 1)[:-1]
    starts = range(0, len(x) - nperseg + 1, nperseg // 2)
    P = np.mean([np.abs(np.fft.rfft(w * (x[i:i + nperseg] - x[i:i + nperseg].mean()))) ** 2 for i in starts], axis=0)
    G = 2 * P / (fs * (w ** 2).sum())
    G[0] /= 2
    return np.fft.rfftfreq(nperseg, 1 / fs), G


def test_welch_psd_of_the_sampled_road_is_the_class_psd():
    """An independent estimate: sample the road height in time (f = n V) and integrate its
    Welch PSD over bands of 12 whole bins from 1 Hz up. Against G_d integrated over the same
    bands it must show the midpoint rule's closed-form factor (h/2)/sinh(h/2) (1.28e-4 low);
    Hann sidelobes (-31 dB) of the two sines next to a band's edges, each 1/12 of the band's
    power and 2.8 Welch bins or more away, move it by less than 1e-4."""
    V, fs = 20.0, 128.0                        # the sines end at 56.6 Hz, below fs / 2
    road = iso8608("B", V, n_frequencies=100, seed=7)
    t = np.arange(0, 400.0, 1 / fs)
    f, G = welch(road(t), fs, int(100 * fs))
    h = math.log(2.83 / 0.011) / 100
    edges = np.array(road.edges)
    edges = edges[edges * V >= 1.0][::12]
    for a, b in zip(edges[:-1], edges[1:]):
        band = (f >= a * V) & (f < b * V)
        estimate = G[band].sum() * (f[1] - f[0])
        assert estimate / road_class_integral("B", a, b) == pytest.approx((h / 2) / math.sinh(h / 2), abs=1e-4)


def test_velocity_road_is_the_exact_derivative_and_carries_the_white_velocity_psd():
    road = iso8608("C", 20.0, n_frequencies=50, spacing="adaptive", peaks=[(4.5, 0.05)])
    vel = road.velocity()
    t = np.linspace(0, 30, 3001)
    assert np.allclose(vel(t), road.value(t, 1), rtol=0, atol=1e-12 * np.abs(vel(t)).max())
    assert vel.derivative == 1 and isinstance(vel, RoadProfile)
    f = np.array([1.0, 10.0, 40.0])
    assert vel.psd(f) == pytest.approx([iso8608_velocity_psd("C", 20.0)] * 3, rel=1e-12)
    assert road.psd(f) * (2 * math.pi * f) ** 2 == pytest.approx(vel.psd(f), rel=1e-12)
    with pytest.raises(ParameterError, match="already a velocity"):
        vel.velocity()


@pytest.mark.parametrize("kwargs, words", [
    ({"road_class": "Z"}, "A-H"), ({"speed": -1}, "speed"), ({"length": 0}, "length"),
    ({"n_frequencies": 0}, "n_frequencies"), ({"spacing": "cubic"}, "spacing"), ({"seed": -2}, "seed"),
    ({"band": (2.0, 1.0)}, "band"), ({"band": (0.1,)}, "band"), ({"peaks": [(-1.0, 0.1)]}, "peak")])
def test_bad_road_parameters_are_named(kwargs, words):
    args = {"road_class": "C", "speed": 20.0, **kwargs}
    with pytest.raises(ParameterError, match=words):
        iso8608(**args)


# --- sine placement: the issue's figures and convergence -------------------------------------------

def old_equal_spacing_road(road_class="C", speed=20.0, n=200, seed=0):
    """The road before this change: 200 equally spaced sines, amplitude sqrt(2 G_d(n) dn)."""
    rng = np.random.default_rng(seed)
    ns = np.linspace(0.011, 2.83, n)
    dn = ns[1] - ns[0]
    gd0 = iso8608_roughness(road_class)
    return rn.Multisine(components=[rn.Sine(amplitude=math.sqrt(2 * gd0 * (x / 0.1) ** -2 * dn), frequency=x * speed,
                                            phase=float(rng.uniform(0, 2 * math.pi))) for x in ns])


def test_issue_figures_equal_spacing_missed_the_inerter_mode_by_28_percent():
    """Issue 11: on the Table 6-1 car with b = 500 kg the old road's long-run damper power was
    about 58 W, the spectral integral about 81 W; without the inerter the two agreed."""
    old = long_run_damper_power(old_equal_spacing_road(), inerter=True)
    exact = spectral(True).mean_power["damper"]
    assert old == pytest.approx(57.96, abs=0.01)
    assert exact == pytest.approx(80.85, abs=0.01)
    assert long_run_damper_power(old_equal_spacing_road(), inerter=False) == \
        pytest.approx(spectral(False).mean_power["damper"], rel=2e-3)
    peaks = road_peaks(car(True))
    fd, width = min(peaks, key=lambda p: p[1] / p[0])
    assert fd == pytest.approx(4.5445, abs=1e-3) and width / fd < 0.01       # the 1 %-damped mode
    assert 20 * (2.83 - 0.011) / 199 > 6 * width     # old spacing 0.28 Hz: six half widths


@pytest.mark.parametrize("inerter", [True, False])
def test_adaptive_sines_converge_to_the_spectral_integral(inerter):
    """Long-run mean damper power (phasor solver) of the road road_for builds, against the
    spectral integral: converging with N, within 1e-6 at 200 sines, and the convergence
    figure |Q_N - Q_N/2| bounds the error |Q_N - exact|."""
    exact = spectral(inerter).mean_power["damper"]
    values = {n: long_run_damper_power(road_for(car(inerter), "C", 20.0, n_frequencies=n), inerter)
              for n in (25, 50, 100, 200)}
    errors = [abs(values[n] / exact - 1) for n in (50, 100, 200)]
    assert errors[-1] < 1e-6
    assert errors[2] <= errors[1] <= errors[0] or errors[0] < 1e-6
    for n in (50, 100, 200):
        assert abs(values[n] - exact) <= abs(values[n] - values[n // 2]) + 1e-9 * exact


def test_log_and_linear_spacing_are_not_enough_for_a_one_percent_mode_adaptive_is():
    exact = spectral(True).mean_power["damper"]
    off = {sp: abs(long_run_damper_power(iso8608("C", 20.0, n_frequencies=200, spacing=sp)) / exact - 1)
           for sp in ("linear", "log")}
    assert off["linear"] > 0.05 and off["log"] > 0.05
    assert abs(long_run_damper_power(road_for(car(True), "C", 20.0)) / exact - 1) < 1e-6


def test_convergence_field_matches_the_phasor_long_run_values():
    nl = rn.loads_netlist(car_text(True).replace(
        "waveform: {shape: sine, amplitude: X, frequency: f}", "waveform: {shape: iso8608, road_class: C, speed: 20, "
        "n_frequencies: 60, seed: 4}"))
    road = nl.network.elements["road"].waveform
    assert road.spacing == "adaptive" and road.peaks == tuple(road_peaks(nl))      # refined at load
    r = random_response(nl, quantities=["body.a"])
    conv = r.convergence
    assert conv["n_frequencies"] == 60 and conv["half"] == 30
    assert conv["mean_power"]["damper"][0] == pytest.approx(long_run_damper_power(road), rel=1e-9)
    assert conv["mean_power"]["damper"][1] == pytest.approx(long_run_damper_power(road.with_n_frequencies(30)),
                                                            rel=1e-9)
    lin = road_convergence(nl, ["damper.mean_power", "body.a.rms"])
    assert lin["metrics"]["damper.mean_power"]["value"] == pytest.approx(conv["mean_power"]["damper"][0], rel=1e-12)
    assert lin["metrics"]["body.a.rms"]["half"] == pytest.approx(conv["rms"]["body.a"][1], rel=1e-12)


# --- closed forms: white road velocity ---------------------------------------------------------

def closed_form_power(road_class: str, speed: float, k_t: float) -> float:
    return math.pi ** 2 * ISO8608_N0 ** 2 * iso8608_roughness(road_class) * speed * k_t


@pytest.mark.parametrize("inerter, overrides", [
    (True, {}), (False, {}), (True, {"c": 300.0, "m_s": 400.0, "b": 50.0}),
    (False, {"c": 4000.0, "m_us": 20.0, "k_s": 40000.0}), (True, {"k_t": 250000.0, "c": 1500.0})])
def test_white_road_dissipation_is_pi2_n0_2_gd_v_kt_whatever_the_car(inerter, overrides):
    r = white_road_response(car(inerter), road_class="D", speed=25.0, overrides=overrides)
    k_t = overrides.get("k_t", CAR["k_t"])
    expected = closed_form_power("D", 25.0, k_t)
    assert r.mean_power["damper"] == pytest.approx(expected, rel=1e-9)
    assert -r.mean_power["road"] == pytest.approx(expected, rel=1e-9)
    assert r.dissipated == pytest.approx(expected, rel=1e-9)


# 2e-8 Hz to 2e7 Hz at 20 m/s. The slowest tails leave out about f_c / f_hi at the top (|H|^2 ~
# f^-2: a wheel acceleration; 7e-6 if the band stops at 2e5 Hz) and f_lo / f_c at the bottom (a body
# that follows the road's white velocity; 4e-6 from 2e-5 Hz): below 1e-7 here
WIDE = (1e-9, 1e6)


@pytest.mark.parametrize("inerter", [True, False])
def test_spectral_integral_over_a_wide_band_is_the_lyapunov_closed_form(inerter):
    qs = ["body.a", "wheel.a", "suspension.flow", "damper.across", "tyre.flow"]
    white = white_road_response(car(inerter), road_class="C", speed=20.0, quantities=qs)
    wide = random_response(car(inerter), road_class="C", speed=20.0, band=WIDE, quantities=qs, convergence=False)
    assert wide.error < 1e-8
    assert wide.mean_power["damper"] == pytest.approx(white.mean_power["damper"], rel=1e-8)
    for q in qs:
        assert wide.rms[q] == pytest.approx(white.rms[q], rel=1e-6), q
    assert sum(wide.mean_power[e.name] for e in car(inerter).network.flat_elements()) == \
        pytest.approx(0.0, abs=1e-10 * wide.dissipated)


def test_white_road_unbounded_quantities():
    """A damper straight across a velocity source: its power and the body acceleration have
    white feedthrough (inf); the body velocity is finite and matches the wide-band integral."""
    text = """regshock: 1
name: base-excited
elements:
  - {name: road, type: velocity_source, nodes: [r, ground], waveform: {shape: iso8608, road_class: C, speed: 20}}
  - {name: spring, type: spring, nodes: [body, r], k: 16000}
  - {name: damper, type: damper, nodes: [body, r], c: 1000}
  - {name: sprung, type: mass, nodes: [body], m: 240}
"""
    nl = rn.loads_netlist(text)
    assert nl.network.elements["road"].waveform.derivative == 1          # the road's velocity
    white = white_road_response(nl, quantities=["body", "body.a", "road.across"])
    assert math.isinf(white.mean_power["damper"]) and math.isinf(white.rms["body.a"])
    assert math.isinf(white.rms["road.across"])
    wide = random_response(nl, band=WIDE, quantities=["body"], convergence=False)
    assert wide.rms["body"] == pytest.approx(white.rms["body"], rel=1e-6)
    with pytest.raises(AnalysisError, match="no quantity 'body.x'"):
        white_road_response(nl, quantities=["body.x"])         # a displacement: not stationary
    with pytest.raises(AnalysisError, match="free mode"):
        height_driven()


def height_driven():
    """A spring from the road straight to ground: its force follows the road's height, a
    random walk under a white road velocity."""
    text = """regshock: 1
name: height
elements:
  - {name: road, type: displacement_source, nodes: [r, ground], waveform: {shape: iso8608, road_class: C, speed: 20}}
  - {name: spring, type: spring, nodes: [r, ground], k: 1000}
  - {name: tyre, type: spring, nodes: [r, body], k: 16000}
  - {name: damper, type: damper, nodes: [body, ground], c: 1000}
  - {name: sprung, type: mass, nodes: [body], m: 240}
"""
    return white_road_response(rn.loads_netlist(text), quantities=["spring.flow"])


# --- published values ----------------------------------------------------------------------------

@pytest.mark.parametrize("road_class, published", [("A", 2.08), ("B", 8.33), ("C", 33.35), ("D", 133.37),
                                                   ("E", 533.21)])
def test_recoverable_power_at_30_km_h_quoted_by_the_thesis(road_class, published):
    """Thesis chapter 1 quotes (its ref. [15]) the power per wheel on ISO classes A-E at 30 km/h.
    The Table 6-1 car without inerter on the ISO band gives it within 0.1 % (the band-limited
    value moves 0.5 % for c from 500 to 1500 N s/m, so this pins the model, not just k_t); the
    white-road closed form is 1.1 % higher (the ISO band stops at 23.6 Hz). Allowed: 0.1 % and
    the rounding of the printed value (half its last digit, 0.005)."""
    r = random_response(car(False), road_class=road_class, speed=30 / 3.6, convergence=False)
    assert abs(r.dissipated - published) <= 1e-3 * published + 0.005
    assert closed_form_power(road_class, 30 / 3.6, CAR["k_t"]) / r.dissipated == pytest.approx(1.0104, abs=1e-3)


# --- time domain against random_response ---------------------------------------------------------

def window_statistics(U: np.ndarray, F: np.ndarray, omega: np.ndarray, t0: float, t1: float) -> tuple[float, float]:
    """For u = sum Re(U_k e^{j w_k t}), f likewise: the exact mean of u f over [t0, t1] (all
    cross terms), and the standard deviation of that mean over uniform random phases."""
    T = t1 - t0

    def avg(w):          # window mean of e^{j w t}
        w = np.asarray(w, dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            m = (np.exp(1j * w * t1) - np.exp(1j * w * t0)) / (1j * w * T)
        return np.where(w == 0, 1.0, m)
    d = omega[:, None] - omega[None, :]
    s = omega[:, None] + omega[None, :]
    mean = 0.5 * np.real(U[:, None] * np.conj(F)[None, :] * avg(d) + U[:, None] * F[None, :] * avg(s)).sum()
    k, l = np.triu_indices(len(U), 1)
    var = (np.abs((U[k] * np.conj(F[l]) + np.conj(U[l]) * F[k]) * avg(d[k, l])) ** 2).sum() \
        + (np.abs((U[k] * F[l] + U[l] * F[k]) * avg(s[k, l])) ** 2).sum() + (np.abs(U * F * avg(2 * omega)) ** 2).sum()
    return float(mean), math.sqrt(var / 8)


@pytest.mark.parametrize("inerter", [True, False])
def test_exact_time_simulation_on_the_road_agrees_with_random_response(inerter):
    """Mean damper power of an exact run of the car on a 100-sine road over [40, 240] s:
    (1) the phasor solver's exact window mean of the same sines (all cross terms): equal but
    for the start-up transient (slowest pole e^-(2 pi 0.0436 40) < 2e-5); (2) random_response:
    within 4 sigma of the cross terms' scatter over random phases (computed from the sines),
    plus the sine rule's quadrature error (bounded by its half-N change), plus the transient."""
    t0, t1 = 40.0, 240.0
    nl = rn.loads_netlist(car_text(inerter))
    road = road_for(nl, "C", 20.0, n_frequencies=100, seed=3)
    nl.network.elements["road"].waveform = road
    sim = rn.simulate(nl, t1, average_from=t0).mean_power("damper")
    sines, _ = road.terms()
    omega = np.array([s.omega for s in sines])
    U, F = [], []
    ref = reference_car(road, inerter)
    for w in omega:
        elems = phasors(ref, w)[1]
        U.append(elems["damper"]["across"])
        F.append(elems["damper"]["flow"])
    window, sigma = window_statistics(np.array(U), np.array(F), omega, t0, t1)
    transient = 1e-4 * abs(window)
    assert sim == pytest.approx(window, abs=transient)
    rr = spectral(inerter).mean_power["damper"]
    q_n = long_run_damper_power(road, inerter)
    quadrature = abs(q_n - long_run_damper_power(road.with_n_frequencies(50), inerter))
    assert abs(q_n - rr) <= quadrature
    assert abs(sim - rr) <= 4 * sigma + quadrature + transient
    assert sigma < (0.05 if inerter else 0.005) * rr          # the test has teeth


# --- the MMR quarter car and the road: shorthand -------------------------------------------------

def test_shipped_2dof_mmr_car_carries_a_class_c_road_and_each_linear_mode_dissipates_the_closed_form():
    nl = rn.load_netlist(ROOT / "models" / "quarter_car_2dof_mmr.yaml")
    road = nl.network.elements["road"].waveform
    assert isinstance(road, RoadProfile) and (road.road_class, road.speed, road.seed) == ("C", 20.0, 1)
    assert road.n_frequencies == 100 and road.spacing == "adaptive" and road.peaks
    assert nl.analyses[0].type == "transient"
    with pytest.raises(AnalysisError, match="linear network"):
        random_response(nl)
    engaged = {"rectifier.forward": "on", "rectifier.backward": "off"}
    white = white_road_response(nl, mode=engaged)
    assert white.dissipated == pytest.approx(closed_form_power("C", 20.0, 160000.0), rel=1e-9)
    assert white.mean_power["electrical"] > 0 and white.mean_power["mechanical"] > 0
    conv = road_convergence(nl, ["electrical.mean_power", "body.rms"], t_end=1.0)      # two exact runs
    run = rn.simulate(nl, 1.0)
    assert run.events and run.energy_balance_residual < 1e-9
    assert conv["n_frequencies"] == 100 and conv["half"] == 50
    assert conv["metrics"]["electrical.mean_power"]["value"] == pytest.approx(run.mean_power("electrical"), rel=1e-12)
    assert conv["metrics"]["body.rms"]["half"] != conv["metrics"]["body.rms"]["value"]
    assert nl.network.elements["road"].waveform is road                    # the road is put back


def road_yaml(road: str, source_type: str = "displacement_source", waveform: str = "") -> str:
    return f"""regshock: 1
name: roadtest
parameters: {{V: 72 km/h}}
road: {road}
elements:
  - {{name: road, type: {source_type}, nodes: [r, ground]{waveform}}}
  - {{name: tyre, type: spring, nodes: [r, wheel], k: 160000}}
  - {{name: unsprung, type: mass, nodes: [wheel], m: 36}}
  - {{name: suspension, type: spring, nodes: [wheel, body], k: 16000}}
  - {{name: damper, type: damper, nodes: [wheel, body], c: 980}}
  - {{name: sprung, type: mass, nodes: [body], m: 240}}
"""


def test_road_shorthand_puts_the_network_adapted_road_on_the_source():
    nl = rn.loads_netlist(road_yaml("{class: d, speed: V, seed: 5, n_frequencies: 40, length: 50 m}"))
    road = nl.network.elements["road"].waveform
    assert (road.road_class, road.speed, road.seed, road.n_frequencies) == ("D", 20.0, 5, 40)
    assert road.band[0] == pytest.approx(1 / 50) and road.derivative == 0
    same = road_for(nl, "D", 20.0, n_frequencies=40, seed=5, length=50.0)
    assert [c.frequency for c in road.components] == [c.frequency for c in same.components]
    assert [c.amplitude for c in road.components] == [c.amplitude for c in same.components]
    over = rn.loads_netlist(road_yaml("{class: C, speed: V, source: road}"), {"V": 30.0})
    assert over.network.elements["road"].waveform.speed == 30.0
    vel = rn.loads_netlist(road_yaml("{class: C, speed: 20, spacing: log}", "velocity_source"))
    assert vel.network.elements["road"].waveform.derivative == 1
    assert vel.network.elements["road"].waveform.spacing == "log"


@pytest.mark.parametrize("road, source_type, waveform, words", [
    ("{class: C, speed: 20, source: tyre}", "displacement_source", "", ("tyre", "spring", "displacement_source")),
    ("{class: C, speed: 20, source: bump}", "displacement_source", "", ("bump", "not an element")),
    ("{class: Q, speed: 20}", "displacement_source", "", ("class", "A-H")),
    ("{class: C}", "displacement_source", "", ("speed",)),
    ("{class: C, speed: 20 kg}", "displacement_source", "", ("speed", "m/s")),
    ("{class: C, speed: -3}", "displacement_source", "", ("speed", "> 0")),
    ("{class: C, speed: 20, seed: 1.5}", "displacement_source", "", ("seed", "whole")),
    ("{class: C, speed: 20, spacing: cubic}", "displacement_source", "", ("spacing",)),
    ("{class: C, speed: 20, lanes: 2}", "displacement_source", "", ("lanes",)),
    ("{class: C, speed: 20, band: [3, 1]}", "displacement_source", "", ("band",)),
    ("[C, 20]", "displacement_source", "", ("mapping",)),
    ("{class: C, speed: 20}", "force_source", ", waveform: {shape: sine}", ("source", "none")),
    ("{class: C, speed: 20}", "displacement_source", ", waveform: {shape: sine}", ("road", "remove one")),
])
def test_road_shorthand_errors_name_what_is_wrong(road, source_type, waveform, words):
    with pytest.raises((NetlistError, ParameterError)) as info:
        rn.loads_netlist(road_yaml(road, source_type, waveform), path="car.yaml")
    message = str(info.value)
    assert "car.yaml:" in message
    for w in words:
        assert w in message, message


def test_iso8608_waveform_only_on_road_sources():
    text = road_yaml("{class: C, speed: 20}").replace("road: {class: C, speed: 20}\n", "")
    bad = text.replace("type: displacement_source, nodes: [r, ground]",
                       "type: force_source, nodes: [r, ground], waveform: {shape: iso8608}")
    with pytest.raises(NetlistError, match="road profile"):
        rn.loads_netlist(bad)


# --- random_response: API errors and the command line --------------------------------------------

def test_random_response_errors_are_typed_and_say_what_to_do():
    with pytest.raises(AnalysisError, match="carries no ISO 8608 road"):
        random_response(car(True))                              # a sine on the source, no class given
    with pytest.raises(AnalysisError, match="spring"):
        random_response(car(True), "tyre", road_class="C", speed=20.0)
    with pytest.raises(AnalysisError, match="no such element"):
        random_response(car(True), "bump", road_class="C", speed=20.0)
    with pytest.raises(ParameterError, match="A-H"):
        random_response(car(True), road_class="K", speed=20.0)
    with pytest.raises(AnalysisError, match="speed"):
        random_response(car(True), road_class="C", speed=0.0)
    with pytest.raises(AnalysisError, match="band"):
        random_response(car(True), road_class="C", speed=20.0, band=(1.0, 0.5))
    with pytest.raises(AnalysisError, match="quantity 'body.power'"):
        random_response(car(True), road_class="C", speed=20.0, quantities=["body.power"])
    net = rn.loads_netlist(car_text(True)).network
    net.elements["road"].waveform = iso8608("C", 20.0, n_frequencies=10).velocity()
    with pytest.raises(AnalysisError, match="velocity"):
        random_response(net)


def test_cli_random_response_json_and_text(capsys, tmp_path):
    model = tmp_path / "car.yaml"
    model.write_text(car_text(True).replace("waveform: {shape: sine, amplitude: X, frequency: f}",
                                            "waveform: {shape: iso8608, road_class: D, speed: 10, n_frequencies: 80}"))
    code = main(["random-response", str(model), "--quantity", "body.a", "--speed", "72 km/h", "--class", "C",
                 "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["method"] == "spectral" and doc["road"]["speed"] == pytest.approx(20.0)
    assert doc["elements"]["damper"]["mean_power"] == pytest.approx(spectral(True).mean_power["damper"], rel=1e-8)
    assert doc["dissipated"] == pytest.approx(-doc["elements"]["road"]["mean_power"], rel=1e-9)
    assert doc["convergence"]["n_frequencies"] == 80 and doc["convergence"]["relative_change"] < 1e-3
    assert doc["rms"]["body.a"] > 0
    assert main(["random-response", str(model), "--band", "3:1"]) == 2
    assert "--band" in capsys.readouterr().err
    assert main(["random-response", str(model), "--band", "1 Hz:50 Hz"]) == 2     # Hz needs --speed
    assert main(["random-response", str(model), "--class", "X"]) == 1
    assert "A-H" in capsys.readouterr().err
    code = main(["random-response", str(model), "--class", "B", "--speed", "15", "--band", "0.5 Hz:40 Hz",
                 "--quantity", "body.a"])
    text = capsys.readouterr().out
    assert code == 0 and "class B" in text and "damper" in text and "rms body.a" in text
    assert "0.5 to 40 Hz" in text
    mmr = str(ROOT / "models" / "quarter_car_2dof_mmr.yaml")
    assert main(["random-response", mmr]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "linear network" in err and "--mode" in err
