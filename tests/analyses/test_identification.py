"""Identification (issue 12): `rn.fit` / `regshock fit` recover known parameters from
synthetic records with seeded noise, within their reported 95 % intervals.

The records are made independently of the engine: closed forms of the damper-inerter(-Coulomb)
blocked force F = b a + c v + f_c sgn(v) under x = X sin(2 pi f t), and, for the MMR prototype,
a semi-analytic event loop (engaged: generator locked to |w_in|; overrunning: exponential
decay; events by root finding on the closed forms). For the models linear in their
parameters the fitted values and standard errors are also checked against ordinary linear
least squares on the regressors (numpy), which is the exact answer there.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import regshock_net as rn
from regshock_net.analyses.identification import fit
from regshock_net.analyses.identification_records import (Record, RecordError, fourier_fit,
                                                           harmonic_waveform)
from regshock_net.io.records import read_record, write_record

from helpers import ROOT
PROTOTYPE = ROOT / "models" / "prototype_rig.yaml"

BLOCKED = """regshock: 1
name: blocked-force
parameters: {{X: {X} m, f: {f} Hz, b: {b} kg, c: {c} N*s/m{extra}}}
elements:
  - {{name: actuator, type: displacement_source, nodes: [x, ground],
     waveform: {{shape: sine, amplitude: X, frequency: f}}}}
  - {{name: load_cell, type: velocity_source, nodes: [cell, ground], waveform: {{shape: constant, value: 0}}}}
  - {{name: inertance, type: inerter, nodes: [x, cell], b: b}}
  - {{name: damping, type: damper, nodes: [x, cell], c: c}}
{friction}"""
FRICTION = "  - {name: friction, type: coulomb_friction, nodes: [x, cell], f_c: f_c}\n"


def blocked_netlist(b=5.0, c=150.0, f_c=None, X=0.01, f=1.0):
    extra = f", f_c: {f_c} N" if f_c is not None else ""
    return rn.loads_netlist(BLOCKED.format(X=X, f=f, b=b, c=c, extra=extra, friction=FRICTION if f_c else ""))


def kinematics(t, X, f):
    w = 2 * math.pi * f
    return X * np.sin(w * t), X * w * np.cos(w * t), -X * w * w * np.sin(w * t)


def closed_form_record(t, X, f, b, c, f_c=0.0, noise=0.0, seed=0):
    """x, v, a and the blocked force of eq 5-1, with seeded Gaussian noise on the force."""
    x, v, a = kinematics(t, X, f)
    F = b * a + c * v + f_c * np.sign(v) + np.random.default_rng(seed).normal(0.0, noise, t.size)
    return x, v, a, F


def linear_lstsq(A, y):
    """Ordinary least squares: estimate and standard errors sigma^2 (A^T A)^-1, sigma^2 = SSR/(n-p)."""
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    r = y - A @ coef
    s2 = float(r @ r) / (y.size - A.shape[1])
    return coef, np.sqrt(np.diag(s2 * np.linalg.inv(A.T @ A)))


def assert_inside(result, truth, width=0.1):
    for name, value in truth.items():
        lo, hi = result.parameters[name].ci95
        assert lo <= value <= hi, f"{name}: truth {value} outside [{lo}, {hi}]"
        assert hi - lo < width * abs(value), f"{name}: interval [{lo}, {hi}] is too wide to mean anything"


# --- (a) linear damper-inerter ------------------------------------------------------------------------

T_LIN = (np.arange(400) + 0.37) / 200.0            # 2 s at 1 Hz, off the velocity zeros


def test_damper_inerter_fit_is_the_linear_least_squares_answer_and_covers_the_truth():
    truth = {"b": 8.0, "c": 180.0}
    x, v, a, F = closed_form_record(T_LIN, 0.01, 1.0, noise=0.4, seed=0, **truth)
    res = fit(blocked_netlist(b=5.0, c=150.0), {"t": T_LIN, "load_cell.flow": F}, ["b", "c"])
    (b, c), (sb, sc) = linear_lstsq(np.column_stack([a, v]), F)
    assert res.converged and res.dof == T_LIN.size - 2
    assert res.parameters["b"].value == pytest.approx(b, rel=1e-6)
    assert res.parameters["c"].value == pytest.approx(c, rel=1e-6)
    assert res.parameters["b"].stderr == pytest.approx(sb, rel=1e-4)
    assert res.parameters["c"].stderr == pytest.approx(sc, rel=1e-4)
    assert res.residual_rms == pytest.approx(0.4, rel=0.1)
    assert_inside(res, truth)


def test_fourier_route_agrees_with_least_squares_on_linear_data():
    truth = {"b": 8.0, "c": 180.0}
    x, v, a, F = closed_form_record(T_LIN, 0.01, 1.0, noise=0.4, seed=0, **truth)
    rec = {"t": T_LIN, "load_cell.flow": F, "x.x": x}
    ls = fit(blocked_netlist(), rec, ["b", "c"], quantities=["load_cell.flow"])
    four = fourier_fit(rec, "load_cell.flow", 1.0, displacement="x.x")
    assert four.inertance == pytest.approx(ls.parameters["b"].value, abs=0.2 * ls.parameters["b"].stderr)
    assert four.equivalent_damping == pytest.approx(ls.parameters["c"].value, abs=0.2 * ls.parameters["c"].stderr)
    assert abs(four.friction) < 3 * 0.4 / math.sqrt(four.zero_velocity_samples)      # no friction: noise only


def test_fourier_route_is_exact_for_the_damper_inerter_coulomb_model():
    """Thesis 5.3.1's numbers as the truth (2 Hz, 5 mm, 45.5 kg, 640 N s/m) with 17 N of
    friction and a 3 N load-cell offset, sampled at 500 Hz with the friction jumps between
    samples."""
    t = (np.arange(1000) + 0.3) / 500.0
    x, v, a, F = closed_form_record(t, 0.005, 2.0, 45.5, 640.0, f_c=17.0)
    V = 0.005 * 4 * math.pi
    res = fourier_fit({"t": t, "F": F + 3.0}, "F", 2.0, velocity_amplitude=V)
    assert res.periods == 4
    assert res.inertance == pytest.approx(45.5, rel=1e-9)
    assert res.damping == pytest.approx(640.0, rel=1e-9)
    assert res.friction == pytest.approx(17.0, rel=1e-9)
    # raw fundamental in phase with velocity: c_v + 4 f_c / (pi V); a square wave sampled 250 times a
    # period has a fundamental within 4e-6 of 4/pi, i.e. 1.5e-6 of this sum
    assert res.equivalent_damping == pytest.approx(640.0 + 4 * 17.0 / (math.pi * V), rel=5e-6)


# --- (b) Coulomb friction ------------------------------------------------------------------------------

def test_coulomb_friction_fit_through_the_hybrid_simulation():
    truth = {"b": 7.2, "c": 205.0, "f_c": 17.0}
    x, v, a, F = closed_form_record(T_LIN, 0.01, 1.0, noise=0.5, seed=0, **truth)
    res = fit(blocked_netlist(b=5.0, c=150.0, f_c=10.0), {"t": T_LIN, "load_cell.flow": F}, "b,c,f_c")
    coef, se = linear_lstsq(np.column_stack([a, v, np.sign(v)]), F)
    for k, name in enumerate(["b", "c", "f_c"]):
        assert res.parameters[name].value == pytest.approx(coef[k], rel=1e-6)
        assert res.parameters[name].stderr == pytest.approx(se[k], rel=1e-3)
    assert_inside(res, truth)
    four = fourier_fit({"t": T_LIN, "F": F, "x": x}, "F", 1.0, displacement="x")
    assert four.inertance == pytest.approx(res.parameters["b"].value, abs=res.parameters["b"].stderr)
    assert four.damping == pytest.approx(res.parameters["c"].value, abs=2 * res.parameters["c"].stderr)
    assert four.friction == pytest.approx(res.parameters["f_c"].value, abs=2 * res.parameters["f_c"].stderr)


@pytest.mark.parametrize("at_reversal", ["before", "after", "sgn(0) = 0"])
def test_samples_at_a_friction_reversal_are_left_out(at_reversal):
    """A rig clock sampling t = k dt hits the velocity reversals (t = T/4, 3T/4) exactly, where the
    friction force is set-valued: whatever the record holds there (the value before, after, or
    eq 2-6's sgn(0) = 0), the estimate is least squares on the other samples."""
    t = np.arange(400) / 200.0
    x, v, a, F = closed_form_record(t, 0.01, 1.0, 7.2, 205.0, f_c=17.0, noise=0.5, seed=0)
    rev = np.isclose(np.mod(t, 0.5), 0.25)
    assert rev.sum() == 4
    side = {"before": -1.0, "after": 1.0, "sgn(0) = 0": 0.0}[at_reversal]
    F = np.where(rev, F - 17.0 * np.sign(v) + 17.0 * side * np.sign(np.cos(2 * math.pi * (t + 0.01))), F)
    res = fit(blocked_netlist(b=5.0, c=150.0, f_c=10.0), {"t": t, "load_cell.flow": F}, ["b", "c", "f_c"])
    A = np.column_stack([a, v, np.sign(v)])[~rev]
    coef, se = linear_lstsq(A, F[~rev])
    assert res.dof == t.size - 3 - 4
    for k, name in enumerate(["b", "c", "f_c"]):
        assert res.parameters[name].value == pytest.approx(coef[k], rel=1e-6)
        assert res.parameters[name].stderr == pytest.approx(se[k], rel=1e-3)


# --- (c) the MMR prototype -----------------------------------------------------------------------------

def mmr_prototype_record(t, p):
    """Blocked force and load voltage of models/prototype_rig.yaml from rest, by an event loop
    on closed forms (not the engine): w_in = n v; engaged, the generator turns at |w_in| with
    torque J d|w_in|/dt + c |w_in| >= 0; overrunning, w_g = w_off exp(-(t - t_off) / tau)."""
    n, w = 2 * math.pi / p["lead"], 2 * math.pi * p["f"]
    J, c = p["b_g"] / n ** 2, p["c_g"] / n ** 2 + p["k_e"] ** 2 / (p["R_L"] + p["r_i"])
    speed = lambda s: n * p["X"] * w * abs(math.cos(w * s))                       # noqa: E731
    torque = lambda s: J * (-n * p["X"] * w * w * math.sin(w * s) * np.sign(math.cos(w * s))) + c * speed(s)  # noqa
    grid = np.linspace(0.0, t[-1] + 1e-3, 40001)
    segments, s0, engaged = [], 0.0, True                     # (t0, t1, engaged, w_off)
    while s0 < grid[-1]:
        if engaged:
            g = lambda s: torque(s)                            # noqa: E731
        else:
            w_off = speed(s0)
            g = lambda s, w_off=w_off, s0=s0: speed(s) - w_off * math.exp(-(s - s0) * c / J) if s > s0 + 1e-9 else -1.0  # noqa
        later = grid[grid > s0 + 1e-9]
        vals = np.array([g(s) for s in later])
        cross = np.nonzero((vals < 0) if engaged else (vals >= 0))[0]
        s1 = grid[-1] if cross.size == 0 else brentq(g, later[cross[0] - 1] if cross[0] else s0 + 1e-9,
                                                     later[cross[0]], xtol=1e-13)
        segments.append((s0, s1, engaged, speed(s0)))
        s0, engaged = s1, not engaged
    x, v, a = kinematics(t, p["X"], p["f"])
    F = p["b_s"] * a + p["c_s"] * v + p["f_c"] * np.sign(v)
    w_g = np.empty(t.size)
    for i, s in enumerate(t):
        s0, _, on, w_off = next(seg for seg in segments if seg[0] <= s <= seg[1])
        w_g[i] = speed(s) if on else w_off * math.exp(-(s - s0) * c / J)
        if on:
            F[i] += n * torque(s) * np.sign(math.cos(w * s))
    return F, p["k_e"] * w_g * p["R_L"] / (p["R_L"] + p["r_i"])


def test_mmr_prototype_fit_through_the_hybrid_simulation():
    """Generator rotor + flywheel inertance and loss behind the one-way clutches, from the
    blocked force and the load voltage (the voltage alone fixes only their ratio: the
    overrunning decay time)."""
    truth = {"b_g": 7.2, "c_g": 9.0}
    p = {"lead": 0.025, "X": 0.005, "f": 2.0, "b_s": 38.0, "c_s": 435.0, "f_c": 25.0, "k_e": 0.0191,
         "r_i": 1.63, "R_L": 100.0, **truth}
    t = 0.0023 + np.arange(240) * 0.0025                      # 0.6 s from rest: 1.2 periods, 7 events
    F, V = mmr_prototype_record(t, p)
    engine = rn.simulate(rn.load_netlist(PROTOTYPE, {"X": 0.005, "f": 2.0}).network, t[-1], points=2)
    assert len(engine.events) >= 6                             # the clutches switch: a hybrid run
    same = engine.series(["load_cell.flow", "load.across"], t)  # the two simulators agree
    assert np.max(np.abs(same["load_cell.flow"] - F)) < 1e-9 * np.max(np.abs(F))
    assert np.max(np.abs(same["load.across"] - V)) < 1e-9 * np.max(np.abs(V))
    rng = np.random.default_rng(0)
    rec = {"t": t, "load_cell.flow": F + rng.normal(0, 0.3, t.size), "load.across": V + rng.normal(0, 0.001, t.size)}
    nl = rn.load_netlist(PROTOTYPE, {"X": 0.005, "f": 2.0, "b_g": 5.0, "c_g": 6.0})
    res = fit(nl, rec, ["b_g", "c_g"], start="rest")
    assert res.converged and res.start == "rest"
    # the two samples around each engagement (where the force jumps) share one sample's weight
    # (a cost smooth through the instants): 240 samples pin both within 10 %
    assert_inside(res, truth)
    assert res.residuals["load_cell.flow"] == pytest.approx(0.3, rel=0.2)
    assert res.residuals["load.across"] == pytest.approx(0.001, rel=0.2)


# --- what the record does not determine, bounds, inputs --------------------------------------------------

def test_parameters_that_trade_off_exactly_get_no_interval():
    text = BLOCKED.format(X=0.01, f=1.0, b=5.0, c=100.0, extra=", c2: 50 N*s/m", friction="").rstrip() + \
        "\n  - {name: damping2, type: damper, nodes: [x, cell], c: c2}\n"
    x, v, a, F = closed_form_record(T_LIN, 0.01, 1.0, 5.0, 150.0)
    res = fit(rn.loads_netlist(text), {"t": T_LIN, "load_cell.flow": F}, ["c", "c2"])
    assert any("does not determine c, c2" in w for w in res.warnings)
    doc = res.to_json()
    assert doc["parameters"]["c"]["stderr"] is None and doc["parameters"]["c2"]["ci95"] == [None, None]
    assert res.values["c"] + res.values["c2"] == pytest.approx(150.0, rel=1e-8)


def test_a_recorded_input_column_is_left_out_of_the_fit():
    """The actuator displacement x.x is recorded (noiselessly) beside the force: no parameter
    changes it, so it is left out with a note instead of getting an unbounded weight."""
    x, v, a, F = closed_form_record(T_LIN, 0.01, 1.0, 8.0, 180.0, noise=0.4, seed=0)
    both = fit(blocked_netlist(), {"t": T_LIN, "load_cell.flow": F, "x.x": x}, ["b", "c"])
    force = fit(blocked_netlist(), {"t": T_LIN, "load_cell.flow": F}, ["b", "c"])
    assert both.quantities == ["load_cell.flow"] and any("left out x.x" in w for w in both.warnings)
    assert both.parameters["b"].stderr == pytest.approx(force.parameters["b"].stderr, rel=1e-9)
    with pytest.raises(rn.AnalysisError, match=r"no fitted parameter \(b, c\) changes x.x"):
        fit(blocked_netlist(), {"t": T_LIN, "x.x": x}, ["b", "c"], quantities=["x.x"])


def test_bounds_come_from_the_declared_ranges_of_the_values_fed():
    from regshock_net.analyses.identification import _bounds
    text = """regshock: 1
name: bounds
parameters: {b: 5 kg, R0: 10 ohm, k: -0.5 V*s/m, c0: 0 N*m*s/rad}
elements:
  - {name: f, type: force_source, nodes: [x, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: m, type: mass, nodes: [x], m: b}
  - {name: d, type: damper, nodes: [x, ground], c: 1}
  - {name: g, type: linear_machine, nodes: [x, ground, p, ground], k: k}
  - {name: r, type: resistor, nodes: [p, ground], R: R0 - 2}
  - {name: spare, type: dc_generator, nodes: [w, ground, q, ground], k: 1, c_v: c0}
  - {name: rr, type: resistor, nodes: [q, ground], R: 1}
  - {name: ws, type: angular_velocity_source, nodes: [w, ground], waveform: {shape: constant, value: 1}}
"""
    net = rn.loads_netlist(text).network
    names = ["b", "R0", "k", "c0"]
    lo, hi = _bounds(net, names, np.array([5.0, 10.0, -0.5, 0.0]), {"b": (1.0, 7.0)})
    assert list(lo) == [1.0, 2.0, -math.inf, 0.0]        # m > 0 (cut to 1), R0 - 2 > 0, c_v >= 0
    assert list(hi) == [7.0, math.inf, 0.0, math.inf]    # k nonzero: stays negative


def test_record_input_drives_the_source_instead_of_the_netlist_waveform():
    """The record was made with X = 12 mm and a second harmonic; the netlist says 10 mm, pure
    sine. Driven by the record's displacement column (fitted by harmonics) the fit recovers b
    and c; driven by the netlist waveform it cannot."""
    w = 2 * math.pi
    x = 0.012 * np.sin(w * T_LIN) + 0.001 * np.sin(2 * w * T_LIN + 0.3)
    v = 0.012 * w * np.cos(w * T_LIN) + 0.002 * w * np.cos(2 * w * T_LIN + 0.3)
    a = -0.012 * w * w * np.sin(w * T_LIN) - 0.004 * w * w * np.sin(2 * w * T_LIN + 0.3)
    F = 8.0 * a + 180.0 * v
    rec = Record(T_LIN, {"x.x": x, "load_cell.flow": F})
    assert harmonic_waveform(rec, "x.x", 1.0, 4).value(T_LIN, 2) == pytest.approx(a, abs=1e-9)
    res = fit(blocked_netlist(), rec, ["b", "c"], inputs={"actuator": "x.x"}, harmonics=4)
    assert res.quantities == ["load_cell.flow"]
    assert res.values["b"] == pytest.approx(8.0, rel=1e-7) and res.values["c"] == pytest.approx(180.0, rel=1e-7)
    plain = fit(blocked_netlist(), rec, ["b", "c"], quantities=["load_cell.flow"])
    assert abs(plain.values["c"] - 180.0) > 20


def test_record_input_without_a_period_is_a_table_of_the_samples():
    """A velocity source whose netlist waveform is constant, driven by an irregular record
    column: piecewise linear between samples, so a damper's force is c v exactly at them."""
    t = np.linspace(0.0, 1.0, 81)
    v = np.cumsum(np.random.default_rng(0).normal(0, 0.01, t.size))
    net = rn.loads_netlist("""regshock: 1
name: table-drive
parameters: {c: 50 N*s/m}
elements:
  - {name: drive, type: velocity_source, nodes: [x, ground], waveform: {shape: constant, value: 0}}
  - {name: damping, type: damper, nodes: [x, ground], c: c}
""")
    res = fit(net, {"t": t, "v": v, "damping.flow": 120.0 * v}, ["c"], inputs={"drive": "v"})
    assert res.quantities == ["damping.flow"] and res.values["c"] == pytest.approx(120.0, rel=1e-9)
    # a displacement source would jump in velocity at every sample of a table: refused
    text = BLOCKED.format(X=0.01, f=1.0, b=5.0, c=150.0, extra="", friction="").replace(
        "{shape: sine, amplitude: X, frequency: f}", "{shape: constant, value: 0}")
    with pytest.raises(RecordError, match="a displacement source.* needs a periodic netlist waveform"):
        fit(rn.loads_netlist(text), {"t": t, "x.x": v, "load_cell.flow": v}, ["b"], inputs={"actuator": "x.x"})


def test_steady_state_start_reads_the_record_on_the_orbit():
    t = 3.0 + (np.arange(200) + 0.37) / 100.0               # a record taken long after the start
    x, v, a, F = closed_form_record(t, 0.01, 1.0, 8.0, 180.0, noise=0.2, seed=0)
    res = fit(blocked_netlist(), {"t": t, "load_cell.flow": F}, ["b", "c"], start="steady_state")
    (b, c), _ = linear_lstsq(np.column_stack([a, v]), F)
    assert res.start == "steady_state"
    assert res.values["b"] == pytest.approx(b, rel=1e-6) and res.values["c"] == pytest.approx(c, rel=1e-6)


# --- bad records: typed errors naming what is wrong ------------------------------------------------------

def _write(tmp_path, text, name="rec.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_unsorted_time_names_the_line(tmp_path):
    path = _write(tmp_path, "t,load_cell.flow\n0,1\n0.2,2\n0.1,3\n")
    with pytest.raises(RecordError, match=r"rec.csv:4: time goes back .*sort the record"):
        read_record(path)


def test_nan_names_the_line_and_column(tmp_path):
    path = _write(tmp_path, "# a rig record\nt,load_cell.flow\n0,1\n0.1,nan\n")
    with pytest.raises(RecordError, match=r"rec.csv:4: column 'load_cell.flow' is nan"):
        read_record(path)


def test_non_numeric_cell_names_file_and_line(tmp_path):
    path = _write(tmp_path, "t,load_cell.flow\n0,1\n0.1,12,5\n")
    with pytest.raises(RecordError, match=r"rec.csv:3: 3 cells but the header has 2"):
        read_record(path)
    path = _write(tmp_path, "t,load_cell.flow\n0,1\n0.1,1O.5\n")
    with pytest.raises(RecordError, match=r"rec.csv:3: column 'load_cell.flow': '1O.5' is not a number"):
        read_record(path)


def test_header_problems(tmp_path):
    with pytest.raises(RecordError, match="no time column 't'"):
        read_record(_write(tmp_path, "time,F\n0,1\n1,2\n"))
    with pytest.raises(RecordError, match="header row"):
        read_record(_write(tmp_path, "0,1\n1,2\n"))
    with pytest.raises(RecordError, match="'F' appears twice"):
        read_record(_write(tmp_path, "t,F,F\n0,1,1\n1,2,2\n"))
    with pytest.raises(RecordError, match="empty"):
        read_record(_write(tmp_path, "\n# nothing\n"))


def test_record_shorter_than_one_period_is_refused():
    t = np.linspace(0, 0.6, 50)
    with pytest.raises(RecordError, match=r"spans 0.612245 s, less than one period .*\(1 s\)"):
        fit(blocked_netlist(), {"t": t, "load_cell.flow": np.sin(t)}, ["b"])
    with pytest.raises(RecordError, match="less than one period"):
        fourier_fit({"t": t, "F": np.sin(t)}, "F", 1.0, velocity_amplitude=1.0)


def test_unknown_quantity_lists_the_nearest_names():
    t = np.linspace(0, 2, 50)
    with pytest.raises(RecordError, match=r"column 'load_cel.flow' names no quantity .*nearest: load_cell.flow"):
        fit(blocked_netlist(), {"t": t, "load_cel.flow": np.sin(t)}, ["b"])


def test_parameter_errors_are_clear():
    t = np.linspace(0, 2, 50)
    rec = {"t": t, "load_cell.flow": np.sin(t)}
    with pytest.raises(rn.AnalysisError, match=r"no parameter 'bb' .*did you mean b"):
        fit(blocked_netlist(), rec, ["bb"])
    with pytest.raises(rn.AnalysisError, match="parameter 'X' enters no element value"):
        fit(blocked_netlist(), rec, ["X"])
    with pytest.raises(rn.AnalysisError, match="named twice"):
        fit(blocked_netlist(), rec, ["b", "b"])
    with pytest.raises(RecordError, match=r"row 2: time repeats"):
        fit(blocked_netlist(), {"t": [0, 0, 1], "load_cell.flow": [1, 2, 3]}, ["b"])


# --- the command line -----------------------------------------------------------------------------------

def _cli(capsys, *args):
    """`regshock fit ARGS` in this process: (exit code, stdout, stderr)."""
    from regshock_net.cli import main
    capsys.readouterr()
    try:
        code = main(["fit", *map(str, args)])
    except SystemExit as exc:                  # argparse usage errors
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_json_shape_and_plot(tmp_path, capsys):
    net = tmp_path / "blocked.yaml"
    net.write_text(BLOCKED.format(X=0.01, f=1.0, b=5.0, c=150.0, extra="", friction=""))
    t = (np.arange(200) + 0.37) / 100.0
    x, v, a, F = closed_form_record(t, 0.01, 1.0, 8.0, 180.0, noise=0.3, seed=0)
    write_record(tmp_path / "rec.csv", t, {"load_cell.flow": F})
    code, out, err = _cli(capsys, net, "--data", tmp_path / "rec.csv", "--params", "b,c", "--json",
                          "--plot", tmp_path / "fit.png")
    assert code == 0, err
    doc = json.loads(out)
    assert set(doc["parameters"]) == {"b", "c"} and doc["quantities"] == ["load_cell.flow"]
    for e in doc["parameters"].values():
        assert set(e) >= {"value", "stderr", "ci95"} and e["ci95"][0] < e["value"] < e["ci95"][1]
    (b, c), (sb, _) = linear_lstsq(np.column_stack([a, v]), F)
    assert doc["parameters"]["b"]["value"] == pytest.approx(b, rel=1e-6)
    assert doc["parameters"]["b"]["stderr"] == pytest.approx(sb, rel=1e-3)
    assert doc["residual_rms"] == pytest.approx(0.3, rel=0.15)
    assert (tmp_path / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, out, err = _cli(capsys, net, "--data", tmp_path / "rec.csv", "--fourier", "load_cell.flow", "--json")
    assert code == 0, err
    assert json.loads(out)["inertance"] == pytest.approx(b, abs=sb)
    code, out, err = _cli(capsys, net, "--data", tmp_path / "rec.csv", "--params", "b,c")
    assert code == 0 and "95 % interval" in out and out.count("\n") >= 4


def test_cli_exit_codes(tmp_path, capsys):
    net = tmp_path / "blocked.yaml"
    net.write_text(BLOCKED.format(X=0.01, f=1.0, b=5.0, c=150.0, extra="", friction=""))
    write_record(tmp_path / "rec.csv", [0.0, 0.5, 1.0, 1.5], {"load_cell.flow": [1.0, 2.0, 3.0, 4.0]})
    bad = _write(tmp_path, "t,load_cell.flow\n0,1\n2,2\n1,3\n", "bad.csv")
    usage = [("--params", ""), ("--params", "b", "--bound", "b=3"), ("--params", "b", "--steady-state", "--from-rest"),
             ("--params", "b", "--fourier", "load_cell.flow"), ()]
    for extra in usage:
        code, out, err = _cli(capsys, net, "--data", tmp_path / "rec.csv", *extra)
        assert code == 2 and err.count("\n") == 1 and not out, (extra, err)
    code, out, err = _cli(capsys, net, "--data", bad, "--params", "b")
    assert code == 1 and "bad.csv:4: time goes back" in err and err.count("\n") == 1
    code, out, err = _cli(capsys, net, "--data", tmp_path / "rec.csv", "--params", "nosuch")
    assert code == 1 and "no parameter 'nosuch'" in err
    code, out, err = _cli(capsys, net, "--data", tmp_path / "missing.csv", "--params", "b", "--plot", tmp_path / "p.png")
    assert code == 1 and "cannot read record" in err and not (tmp_path / "p.png").exists()
