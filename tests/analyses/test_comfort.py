"""Ride comfort metrics (issue 11, part 3) against independent references: the ISO 2631-1
weighting table, closed-form sine responses, closed-form 1- and 2-DOF frequency responses, the
two modes' accelerations at a clutch engagement, and a different solver (scipy lsim) for the
weighted RMS across switching events. Nothing expected here is taken from the engine."""
from __future__ import annotations

import json
import math
import pickle
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.analyses.comfort import (COMFORT_METRICS, accel_peak, accel_rms, accel_steps, check_subjects,
                                           comfort_report, jerk_peak, jerk_rms, load_peak, load_rms, travel_peak,
                                           travel_rms, vdv_with_check, weighted_rms)
from regshock_net.analyses.weighting import (comfort_band, comfort_bands, weighting_filter, weighting_response,
                                             weighting_sections)
from regshock_net.cli import main
from regshock_net.components import Damper, DisplacementSource, Mass, Spring, VelocitySource

from helpers import MODELS

# --- 1. the weightings against ISO 2631-1:1997 Table 3 ------------------------------------------
# Weighting factors x 1000 at the nominal one-third-octave frequencies 0.1 ... 400 Hz, as ISO
# 2631-1:1997 Table 3 prints them. Found with the project's `search` tool in two independent
# public transcriptions of the table (a Python ride-comfort script listing both columns from
# 0.1 Hz, and a C# ride-comfort tool listing 0.5-80 Hz); they agree with each other entry by
# entry. The filter parameters (Annex A) were checked against the table of ISO 8041 reproduced
# in the Larson Davis HVM200 reference manual (Table 3.1, Wd and Wk rows).
TABLE_F = [0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8,
           10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315, 400]
TABLE_WK = ("31.2 48.6 79.0 121 182 263 352 418 459 477 482 484 494 531 631 804 967 1039 1054 1036 988 902 768 "
            "636 513 405 314 246 186 132 88.7 54.0 28.5 15.2 7.90 3.98 1.95").split()
TABLE_WD = ("62.4 97.3 158 243 365 530 713 853 944 992 1011 1008 968 890 776 642 512 409 323 253 212 161 125 "
            "100 80.0 63.2 49.4 38.8 29.5 21.1 14.1 8.63 4.55 2.43 1.26 0.64 0.31").split()
WD_MISPRINT = 10.0      # Wd at 10 Hz is printed 212; its neighbours and Annex A give 202 (below)


def _last_digit(text: str) -> float:
    return 10.0 ** -len(text.partition(".")[2])


@pytest.mark.parametrize("name, table", [("Wk", TABLE_WK), ("Wd", TABLE_WD)])
def test_weighting_magnitudes_match_iso_2631_table_3(name, table):
    got = 1000 * np.abs(weighting_response(name, TABLE_F))
    units = np.array([abs(g - float(t)) / _last_digit(t) for g, t in zip(got, table)])
    keep = np.array([not (name == "Wd" and f == WD_MISPRINT) for f in TABLE_F])
    # The printed table is the Annex A formula rounded to its last digit, except two Wk entries
    # one unit off (1.25 Hz: formula 484.55, printed 484; 16 Hz: 768.70, printed 768), as other
    # implementations of the standard also find: at most 1.5 units of the last printed digit,
    # and all but those two within half a unit.
    assert np.max(units[keep]) <= 1.5, dict(zip(np.array(TABLE_F)[keep], units[keep]))
    assert np.sum(units[keep] > 0.5) <= 2


def test_wd_at_10_hz_follows_its_neighbours_not_the_misprint():
    # above the 2 Hz a-v transition Wd falls as 1/f: the log-midpoint of the printed 8 Hz and
    # 12.5 Hz entries (sqrt(253 x 161) = 201.8 at sqrt(8 x 12.5) = 10 Hz) is the 10 Hz value
    got = 1000 * abs(weighting_response("Wd", 10.0))
    assert got == pytest.approx(math.sqrt(253 * 161), rel=2e-3)
    assert abs(got - 212) > 9


@pytest.mark.parametrize("name, order", [("Wk", 8), ("Wd", 6)])
def test_state_space_is_minimal_and_has_the_closed_form_response(name, order):
    A, B, C, D = weighting_filter(name)
    assert A.shape == (order, order) and len(weighting_sections(name)) == order // 2
    for lam in np.linalg.eigvals(A):            # PBH: no mode uncontrollable or unobservable
        shifted = A - lam * np.eye(order)
        for test in (np.hstack([shifted, B]), np.vstack([shifted, C])):
            sv = np.linalg.svd(test, compute_uv=False)
            assert sv[order - 1] > 1e-6 * sv[0]
    assert np.all(np.linalg.eigvals(A).real < 0)
    f = np.geomspace(0.05, 500, 41)
    ss = [(C @ np.linalg.solve(2j * np.pi * fi * np.eye(order) - A, B) + D)[0, 0] for fi in f]
    np.testing.assert_allclose(ss, weighting_response(name, f), rtol=1e-10)
    # upward step of Wk: DC gain (f5/f6)^2 of the step times the a-v transition; Wd has none
    assert abs(weighting_response("wk", 1.0)) == pytest.approx(0.4825, abs=5e-4)


def test_unknown_weighting_names_the_available_ones():
    with pytest.raises(rn.AnalysisError, match="available: Wk, Wd"):
        weighting_filter("Wb")


# --- 2. the comfort bands of thesis Table 6-5 ----------------------------------------------------

@pytest.mark.parametrize("a_w, labels", [
    (0.0, ["not uncomfortable"]), (0.3149, ["not uncomfortable"]), (0.315, ["a little uncomfortable"]),
    (0.55, ["a little uncomfortable", "fairly uncomfortable"]), (0.7, ["fairly uncomfortable"]),
    (0.9, ["fairly uncomfortable", "uncomfortable"]), (1.0, ["fairly uncomfortable", "uncomfortable"]),
    (1.3, ["uncomfortable", "very uncomfortable"]), (2.0, ["very uncomfortable"]),
    (2.2, ["very uncomfortable", "extremely uncomfortable"]), (9.0, ["extremely uncomfortable"])])
def test_comfort_bands_read_as_table_6_5(a_w, labels):
    assert comfort_bands(a_w) == labels
    assert comfort_band(a_w) == " / ".join(labels)


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf"), "loud", None])
def test_comfort_band_rejects_what_is_not_an_rms_acceleration(bad):
    with pytest.raises(rn.AnalysisError, match="comfort band"):
        comfort_band(bad)


# --- 3. a single sine: closed forms over an arbitrary window ------------------------------------

def _sine_mean(A, om, ph, t0, t1, power):
    """Mean over [t0, t1] of (A cos(om t + ph))^power for power 2 or 4 (exact)."""
    x0, x1, T = om * t0 + ph, om * t1 + ph, t1 - t0
    if power == 2:
        return A ** 2 * (0.5 + (math.sin(2 * x1) - math.sin(2 * x0)) / (4 * om * T))
    return A ** 4 * (3 / 8 + (math.sin(2 * x1) - math.sin(2 * x0)) / (4 * om * T)
                     + (math.sin(4 * x1) - math.sin(4 * x0)) / (32 * om * T))


@pytest.mark.parametrize("f", [0.5, 1.6, 5.0, 12.5, 40.0])
def test_weighted_rms_and_vdv_of_a_sine_acceleration(f):
    V, t0, t1 = 0.1, 25.3, 40.0       # velocity V sin(wt): acceleration A cos(wt), A = V w
    net = rn.Network("shaker").add(VelocitySource("shaker", ["seat", "ground"], waveform=rn.Sine(V, f)),
                                   Damper("cushion", ["seat", "ground"], c=1.0))
    r = rn.simulate(net, t1, average_from=t0)     # the slowest filter pole decays as exp(-1.78 t)
    om = 2 * math.pi * f
    A = V * om
    assert accel_rms(r, "seat") == pytest.approx(math.sqrt(_sine_mean(A, om, 0, t0, t1, 2)), rel=1e-12)
    assert accel_peak(r, "seat") == pytest.approx(A, rel=1e-12)
    assert jerk_rms(r, "seat") == pytest.approx(math.sqrt(_sine_mean(A * om, om, math.pi / 2, t0, t1, 2)), rel=1e-12)
    assert jerk_peak(r, "seat") == pytest.approx(A * om, rel=1e-12)
    for name in ("Wk", "Wd"):
        W = complex(weighting_response(name, f))
        expected = math.sqrt(_sine_mean(A * abs(W), om, np.angle(W), t0, t1, 2))
        assert expected == pytest.approx(A * abs(W) / math.sqrt(2), rel=0.02)   # the sqrt(2) rule
        assert weighted_rms(r, "seat", name) == pytest.approx(expected, rel=1e-10)
    W = complex(weighting_response("Wk", f))
    dose, check = vdv_with_check(r, "seat")
    assert dose == pytest.approx((_sine_mean(A * abs(W), om, np.angle(W), t0, t1, 4) * (t1 - t0)) ** 0.25, rel=1e-10)
    assert check < 1e-10


def test_weighted_rms_of_a_sine_in_steady_state_is_amplitude_times_w_over_sqrt2():
    """Steady state: the filter starts on its periodic orbit, so one period suffices."""
    f, V = 4.0, 0.05
    net = rn.Network("shaker").add(VelocitySource("shaker", ["seat", "ground"], waveform=rn.Sine(V, f)),
                                   Damper("cushion", ["seat", "ground"], c=1.0))
    r = rn.steady_state(net)
    A = V * 2 * math.pi * f
    for name in ("Wk", "Wd"):
        assert weighted_rms(r, "seat", name) == pytest.approx(A * abs(weighting_response(name, f)) / math.sqrt(2),
                                                               rel=1e-10)


# --- 4. a mass-spring-damper on a moving base: the closed-form transmissibility ------------------

def test_acceleration_rms_of_a_base_excited_oscillator_against_its_frequency_response():
    m, k, c, X, f = 2.0, 800.0, 16.0, 0.01, 3.0          # zeta = 0.2, decay exp(-4 t)
    net = rn.Network("oscillator").add(
        DisplacementSource("base", ["b", "ground"], waveform=rn.Sine(X, f)),
        Spring("spring", ["b", "mass"], k=k), Damper("damper", ["b", "mass"], c=c), Mass("body", ["mass"], m=m))
    t0, t1 = 12.0, 17.3
    r = rn.simulate(net, t1, average_from=t0)
    w = 2 * math.pi * f
    H = (k + 1j * w * c) / (k - m * w ** 2 + 1j * w * c)         # x_mass / x_base
    a = -w ** 2 * X * H                                          # base x = X sin(wt): a = Re(a e^{jwt - j pi/2})
    expected = math.sqrt(_sine_mean(abs(a), w, np.angle(a) - math.pi / 2, t0, t1, 2))
    assert accel_rms(r, "mass") == pytest.approx(expected, rel=1e-9)
    assert accel_peak(r, "mass") == pytest.approx(abs(a), rel=1e-9)
    Wk = complex(weighting_response("Wk", f))
    assert weighted_rms(r, "mass") == pytest.approx(
        math.sqrt(_sine_mean(abs(a * Wk), w, np.angle(a * Wk) - math.pi / 2, t0, t1, 2)), rel=1e-9)
    travel = X * (1 - H)                                          # deflection x_b - x_mass
    assert travel_peak(r, "spring") == pytest.approx(abs(travel), rel=1e-9)
    assert load_rms(r, "damper") == pytest.approx(
        math.sqrt(_sine_mean(abs(c * w * travel), w, np.angle(travel), t0, t1, 2)), rel=1e-9)


# --- 5. the Table 6-1 quarter car: travel and tyre load against the 2-DOF frequency response -----

@lru_cache(maxsize=None)
def car(f: float):
    return rn.steady_state(rn.load_netlist(MODELS / "quarter_car_2dof.yaml", {"f": f}).network)


def _car_phasors(f: float):
    """(road, wheel, body) displacement phasors of the Table 6-1 car for X = 10 mm at f."""
    m_s, m_us, k_s, k_t, c, b, X = 240, 36, 16e3, 160e3, 980, 500, 0.01
    s = 2j * math.pi * f
    Z = k_s + c * s + b * s ** 2                                  # suspension impedance on displacement
    K = np.array([[m_us * s ** 2 + k_t + Z, -Z], [-Z, m_s * s ** 2 + Z]])
    wheel, body = np.linalg.solve(K, [k_t * X, 0.0])
    return X, wheel, body, s


@pytest.mark.parametrize("f", [1.0, 8.0])
def test_quarter_car_travel_load_and_body_metrics_against_the_2dof_response(f):
    r = car(f)
    X, wheel, body, s = _car_phasors(f)
    a_body = abs(s ** 2 * body)
    travel, load = abs(wheel - body), 160e3 * abs(X - wheel)
    assert travel_rms(r, "suspension") == pytest.approx(travel / math.sqrt(2), rel=1e-9)
    assert travel_peak(r, "suspension") == pytest.approx(travel, rel=1e-9)
    assert travel_rms(r, "damper") == pytest.approx(travel / math.sqrt(2), rel=1e-9)    # x_a - x_b, not f / k
    assert travel_peak(r, "damper") == pytest.approx(travel, rel=1e-9)
    assert load_rms(r, "tyre") == pytest.approx(load / math.sqrt(2), rel=1e-9)
    assert load_peak(r, "tyre") == pytest.approx(load, rel=1e-9)
    assert accel_rms(r, "body") == pytest.approx(a_body / math.sqrt(2), rel=1e-9)
    assert jerk_peak(r, "body") == pytest.approx(a_body * abs(s), rel=1e-9)
    for name in ("Wk", "Wd"):
        assert weighted_rms(r, "body", name) == pytest.approx(
            a_body * abs(weighting_response(name, f)) / math.sqrt(2), rel=1e-9)
    aw = a_body * abs(weighting_response("Wk", f))
    assert vdv_with_check(r, "body")[0] == pytest.approx(aw * (3 / 8 / f) ** 0.25, rel=1e-9)


def test_transient_travel_of_a_spring_equals_its_nodes_relative_displacement():
    r = rn.simulate(rn.load_netlist(MODELS / "quarter_car_2dof.yaml").network, 3.0, average_from=1.0)
    t = np.linspace(1.0, 3.0, 4001)
    s = r.series(["wheel.x", "body.x"], t)
    rel = s["wheel.x"] - s["body.x"]
    assert travel_peak(r, "suspension") == pytest.approx(np.max(np.abs(rel)), rel=1e-5)
    assert travel_peak(r, "suspension") >= np.max(np.abs(rel)) * (1 - 1e-12)
    assert travel_rms(r, "suspension") == pytest.approx(travel_rms(r, "damper"), rel=1e-9)


def test_stroke_limit_is_flagged_not_raised():
    r = car(1.0)
    peak = travel_peak(r, "suspension")
    assert comfort_report(r, "body", element="suspension", stroke=1.01 * peak).stroke_exceeded is False
    assert comfort_report(r, "body", element="suspension", stroke=0.99 * peak).stroke_exceeded is True
    with pytest.raises(rn.AnalysisError, match="stroke limit needs an element"):
        comfort_report(r, "body", stroke=0.1)
    with pytest.raises(rn.AnalysisError, match="finite value > 0"):
        comfort_report(r, "body", element="suspension", stroke=-1.0)


# --- 6. the MMR quarter car: the jump at engagement and a different solver ------------------------

@lru_cache(maxsize=None)
def mmr_car():
    return rn.steady_state(rn.load_netlist(MODELS / "quarter_car_mmr.yaml").network)


def test_acceleration_step_at_engagement_equals_the_two_modes_accelerations():
    """Body KCL: m_s a + b_1 (a - a_r) + k_s z + c_m u [+ b_2 (a - a_r) + c_e u when engaged] = 0
    (lead 2 pi m: b_2 and c_e act as themselves; the reverser does not change them)."""
    r = mmr_car()
    m_s, c_m, c_e, b_1, b_2, X, f = 240, 750, 400, 60, 70, 0.05, 1.0
    steps = accel_steps(r, "body")
    events = [e for e in r.events if r.window.t0 <= e.t <= r.window.t1]
    assert [t for t, _ in steps] == pytest.approx([e.t for e in events], abs=1e-12)
    for (t, step), event in zip(steps, events):
        q = r.series(["body", "r", "suspension.flow"], np.array([t]))
        u = q["body"][0] - q["r"][0]
        spring = q["suspension.flow"][0]                       # k_s z
        a_r = -X * (2 * math.pi * f) ** 2 * math.sin(2 * math.pi * f * t)
        free = (b_1 * a_r - spring - c_m * u) / (m_s + b_1)
        engaged = ((b_1 + b_2) * a_r - spring - (c_m + c_e) * u) / (m_s + b_1 + b_2)
        expected = engaged - free if event.state == "on" else free - engaged
        assert step == pytest.approx(expected, abs=1e-9 * abs(engaged))
        if event.state == "on":
            assert abs(step) > 0.1               # engagement at unequal accelerations: a jump
        else:
            assert abs(step) < 1e-9              # the clutch torque vanishes continuously
    rep = comfort_report(r, "body")
    assert rep.accel_step == pytest.approx(max(abs(s) for _, s in steps))
    assert rep.accel_step_time in [t for t, _ in steps]


def test_weighted_rms_across_switching_matches_a_discrete_filter_of_the_sampled_acceleration():
    """A different solver: each weighting section discretised by the bilinear (trapezoidal) rule
    and run as second-order sections over the body acceleration sampled from the mass's flow
    (m_s a), repeated over 12 periods so that the filter forgets its start."""
    from scipy import signal
    r = mmr_car()
    n = 20000                               # samples per period: 50 us, warping (w T / 2)^2 / 3 < 1e-4
    t = np.arange(n) / n
    a = r.series(["sprung.flow"], t)["sprung.flow"] / 240.0
    assert accel_rms(r, "body") == pytest.approx(math.sqrt(np.mean(a ** 2)), rel=1e-4)
    assert accel_peak(r, "body") >= np.max(np.abs(a)) * (1 - 1e-12)
    assert accel_peak(r, "body") == pytest.approx(np.max(np.abs(a)), rel=1e-4)
    reps = 12
    for name in ("Wk", "Wd"):
        sos = []
        for sec in weighting_sections(name):
            den = np.array([1.0, sec.w / sec.Q, sec.w ** 2])
            bz, az = signal.bilinear(sec.d * den + [0.0, sec.b1, sec.b0], den, fs=n)
            sos.append(np.concatenate([bz, az]) / az[0])
        y = signal.sosfilt(np.array(sos), np.tile(a, reps))
        assert weighted_rms(r, "body", name) == pytest.approx(math.sqrt(np.mean(y[-n:] ** 2)), rel=2e-4)


def test_comfort_metrics_table_matches_the_report():
    r = mmr_car()
    rep = comfort_report(r, "body", element="suspension")
    subjects = {"travel_rms": "suspension", "travel_peak": "suspension"}
    for suffix, fn in COMFORT_METRICS.items():
        if suffix.startswith("load"):
            continue
        value = fn(r, subjects.get(suffix, "body"))
        assert isinstance(value, float) and value == pytest.approx(getattr(rep, suffix), rel=1e-12), suffix
    assert set(COMFORT_METRICS) >= {"accel_rms", "accel_peak", "wk_rms", "wd_rms", "vdv", "jerk_rms", "jerk_peak",
                                    "accel_step", "travel_rms", "travel_peak", "load_rms", "load_peak"}
    assert rep.wk_band == comfort_band(rep.wk_rms) and rep.vdv_check < 1e-10
    assert pickle.loads(pickle.dumps(COMFORT_METRICS)) == COMFORT_METRICS      # for process pools


# --- 7. adversarial subjects ---------------------------------------------------------------------

def test_bad_subjects_are_typed_errors_naming_what_exists():
    r = car(1.0)
    with pytest.raises(rn.AnalysisError, match=r"no node 'bdy'.*nodes: r, wheel, body"):
        COMFORT_METRICS["wk_rms"](r, "bdy")
    with pytest.raises(rn.AnalysisError, match=r"no node 'ground'"):
        accel_rms(r, "ground")
    with pytest.raises(rn.AnalysisError, match=r"no two-terminal element 'sprung'.*suspension"):
        COMFORT_METRICS["travel_peak"](r, "sprung")
    with pytest.raises(rn.AnalysisError, match=r"no one-branch element 'wheel'.*tyre"):
        COMFORT_METRICS["load_rms"](r, "wheel")
    with pytest.raises(rn.AnalysisError, match="Result of simulate or steady_state"):
        accel_rms({"t": [0.0]}, "body")
    rig = rn.steady_state(rn.load_netlist(MODELS / "mmr_rig_torque.yaml").network)
    with pytest.raises(rn.AnalysisError, match="'w_in' is rotational.*translational"):
        weighted_rms(rig, "w_in")
    assert comfort_report(rig, "w_in").wk_rms is None         # the report leaves the weighting out
    with pytest.raises(rn.AnalysisError, match="no node"):
        check_subjects(rig.model, node="body")


# --- 8. the command line ------------------------------------------------------------------------

def _run(capsys, *argv):
    try:
        code = main(list(argv))
    except SystemExit as exc:              # argparse usage errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_prints_every_metric_with_its_unit_and_the_band(capsys):
    code, out, err = _run(capsys, "comfort", str(MODELS / "quarter_car_2dof.yaml"), "--node", "body",
                          "--element", "suspension", "--tyre", "tyre", "--stroke", "5 mm")
    assert code == 0, err
    rep = comfort_report(car(1.0), "body", element="suspension", tyre="tyre", stroke=0.005)
    assert f"{rep.wk_rms:.8g} m/s^2   not uncomfortable" in out
    assert f"{rep.vdv:.8g} m/s^1.75" in out and f"{rep.jerk_rms:.8g} m/s^3" in out
    assert f"{rep.travel_peak:.8g} m   EXCEEDS the stroke limit 0.005 m" in out
    assert f"{rep.load_rms:.8g} N" in out and "(no event in the window)" in out


def test_cli_json_equals_the_python_report(capsys):
    code, out, _ = _run(capsys, "comfort", str(MODELS / "quarter_car_2dof.yaml"), "--node", "body",
                        "--tyre", "tyre", "--json")
    assert code == 0
    doc = json.loads(out)
    rep = comfort_report(car(1.0), "body", tyre="tyre")
    assert doc["wk_rms"] == pytest.approx(rep.wk_rms, rel=1e-12) and doc["wk_band"] == rep.wk_band
    assert doc["load_peak"] == pytest.approx(rep.load_peak, rel=1e-12)
    assert doc["accel_step_time"] is None and doc["units"]["accel"] == "m/s^2"


@pytest.mark.parametrize("argv, code, words", [
    (["--node", "bdy"], 1, "no node 'bdy' (ground does not move); nodes: r, wheel, body"),
    (["--node", "body", "--element", "wheel"], 1, "no two-terminal element 'wheel'"),
    ([], 2, "the following arguments are required: --node"),
    (["--node", "body", "--stroke", "0.1"], 2, "--stroke needs --element"),
    (["--node", "body", "--element", "suspension", "--stroke", "3 s"], 2, "[length]"),
    (["--node", "body", "--average-from", "0.5"], 2, "(--average-from) applies to a transient"),
    (["--node", "body", "--t-end", "1", "--average-from", "2"], 2, "must be before t_end"),
])
def test_cli_errors_are_one_line_with_the_right_exit_code(capsys, argv, code, words):
    got, out, err = _run(capsys, "comfort", str(MODELS / "quarter_car_2dof.yaml"), *argv)
    assert got == code and out == ""
    assert words in err and len(err.strip().splitlines()) == 1
