"""Mode selection at an event (sim/mode_selection.py) against hand-worked cases: the event-time
tolerance, the lexicographic signs of guard rows on integrator chains (whose derivatives are
read off by hand), which stores a mode would force to jump (a capacitor made dependent on a
source by an ideal diode), and the pivoting against the enumeration of every mode and the sign
of a half-wave rectifier's source, worked out by hand."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.components import Capacitor, Diode, Resistor, VoltageSource
from regshock_net.sim.mode_selection import (TIME_TOL, ZERO, Before, Candidate, LexicographicRows,
                                             carried_state, time_tolerance)
from regshock_net.sim.model import Model
from regshock_net.sim.switching import SwitchingLogic

V, R_S, R_L = 10.0, 1.0, 10.0           # V sin(2 pi t) through R_s and a diode into R_L


def shift(n: int) -> np.ndarray:
    """z' = M z for the chain z_0' = z_1, ..., z_(n-2)' = z_(n-1), z_(n-1)' = 0."""
    return np.eye(n, k=1)


# --- the event-time tolerance -------------------------------------------------------------------

@pytest.mark.parametrize("t, expected", [(0.0, 1e-12), (0.5, 1e-12), (-1.0, 1e-12), (10.0, 1e-11),
                                         (-2500.0, 2.5e-9)])
def test_time_tolerance_is_relative_beyond_one_second(t, expected):
    assert TIME_TOL == 1e-12
    assert time_tolerance(t) == pytest.approx(expected, rel=1e-15)


# --- lexicographic signs --------------------------------------------------------------------------

@pytest.mark.parametrize("z, sign", [((0.0, 1.0), 1.0), ((0.0, -2.0), -1.0), ((0.0, 0.0), 0.0),
                                     ((3.0, -100.0), 1.0), ((-1e-3, 5.0), -1.0)])
def test_first_nonzero_derivative_decides(z, sign):
    """g = x on x' = v: the sign of x, or of v where x is zero."""
    lex = LexicographicRows(shift(2), np.array([[1.0, 0.0]]))
    assert lex.signs(np.array(z), dt=0.0) == [sign]


def test_third_derivative_of_a_triple_integrator():
    """g = z_0 with z_0 = z_1 = 0: g'' = z_2 decides; all zero gives 0."""
    lex = LexicographicRows(shift(3), np.array([[1.0, 0.0, 0.0]]))
    assert lex.signs(np.array([0.0, 0.0, -4.0]), dt=0.0) == [-1.0]
    assert lex.signs(np.array([0.0, 0.0, 0.5]), dt=0.0) == [1.0]
    assert lex.signs(np.zeros(3), dt=0.0) == [0.0]


def test_a_value_inside_the_event_time_uncertainty_is_zero():
    """x = 1e-20 while v = -1: within dt = 1e-12 of the event x is indistinguishable from 0, so
    the rate decides (-1); without the time uncertainty the value's own sign does (+1); a value
    well beyond dt |v| keeps its sign."""
    lex = LexicographicRows(shift(2), np.array([[1.0, 0.0]]))
    z = np.array([1e-20, -1.0])
    assert lex.signs(z, dt=1e-12) == [-1.0]
    assert lex.signs(z, dt=0.0) == [1.0]
    assert lex.signs(np.array([1e-9, -1.0]), dt=1e-12) == [1.0]


def test_a_difference_that_cancels_to_rounding_is_zero():
    """g = z_0 - z_1 with z_0 = 1, z_1 = 1 + 1e-15: |g| is below ZERO (|z_0| + |z_1|), and a
    constant state (M = 0) has no derivative to decide it."""
    lex = LexicographicRows(np.zeros((2, 2)), np.array([[1.0, -1.0]]))
    assert 1e-15 < ZERO * 2
    assert lex.signs(np.array([1.0, 1.0 + 1e-15]), dt=0.0) == [0.0]
    assert lex.signs(np.array([1.0, 1.1]), dt=0.0) == [-1.0]


def test_rows_are_decided_independently():
    lex = LexicographicRows(shift(2), np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]))
    assert lex.signs(np.array([0.0, -3.0]), dt=0.0) == [-1.0, -1.0, 1.0]


def test_a_candidate_is_consistent_only_with_a_state_and_nothing_wrong():
    z = np.zeros(2)
    assert Candidate((), z).consistent
    assert not Candidate((), None).consistent
    assert not Candidate((), z, violated=[("d", 0)]).consistent
    assert not Candidate((), z, impacts=["cap"]).consistent


# --- a half-wave rectifier: which mode is consistent -------------------------------------------------

def _before(model: Model, t: float, stores: dict | None = None) -> Before:
    return Before.of(model, stores or {}, None, np.zeros(len(model.nodes)), model.exo.state_at(t), t)


def test_before_orders_stores_as_the_model_with_a_trailing_zero():
    model = Model(_peak_detector())
    before = _before(model, 0.1, {"cap": 2.5})
    assert model.store_names == ["cap"]
    assert before.stores.tolist() == [2.5, 0.0] and before.rates.tolist() == [0.0, 0.0]
    assert before.t == 0.1


def _rectifier() -> rn.Network:
    return rn.Network("half-wave").add(
        VoltageSource("src", ["a", "ground"], waveform=rn.Sine(amplitude=V, frequency=1.0)),
        Resistor("rs", ["a", "b"], R=R_S), Diode("d", ["b", "out"]), Resistor("load", ["out", "ground"], R=R_L))


@pytest.mark.parametrize("t, mode", [
    (0.25, "on"),     # source +V: the diode would carry V / (R_s + R_L) > 0
    (0.75, "off"),    # source -V: reverse-biased by V; closed, it would carry -V / (R_s + R_L) < 0
    (0.0, "on"),      # source 0 and rising: the current's first derivative is positive
    (0.5, "off"),     # source 0 and falling
])
def test_pivoting_finds_the_one_consistent_mode_of_a_half_wave_rectifier(t, mode):
    model = Model(_rectifier())
    selector = SwitchingLogic(model).selector
    before = _before(model, t)
    found = selector.pivot({}, ["d"], before, None)
    assert found is not None and found.consistent
    assert found.key == model.mode_key({"d": mode})
    assert [c.key for c in selector.enumerate({}, ["d"], before, None)] == [found.key]


def _peak_detector() -> rn.Network:
    return rn.Network("peak").add(
        VoltageSource("src", ["a", "ground"], waveform=rn.Sine(amplitude=V, frequency=1.0)),
        Diode("d", ["a", "out"]), Capacitor("cap", ["out", "ground"], C=1e-3),
        Resistor("load", ["out", "ground"], R=R_L))


def test_an_ideal_diode_closing_onto_a_capacitor_at_another_voltage_forces_a_jump():
    """With the diode on the capacitor's voltage is the source's (V at t = 1/4 s): carried at
    2 V it would have to jump; carried at V it need not. Open, the capacitor is a state and
    nothing jumps; its value is carried unchanged."""
    model = Model(_peak_detector())
    on, off = model.mode_key({"d": "on"}), model.mode_key({"d": "off"})
    low, at_peak = _before(model, 0.25, {"cap": 2.0}), _before(model, 0.25, {"cap": V * math.sin(math.pi / 2)})
    assert carried_state(model, on, low)[1] == ["cap"]
    assert carried_state(model, on, at_peak)[1] == []
    z, jumps = carried_state(model, off, low)
    assert jumps == [] and z[0] == 2.0
    assert carried_state(model, on, low, stores_of=set())[1] == []      # only the stores asked about


def test_at_the_peak_the_diode_closes_to_feed_the_load():
    """Capacitor at the source's peak V (t = 1/4 s, dV/dt = 0). Open, the diode's forward voltage
    V_src - v_cap is 0 and rises at dV/dt - dv_cap/dt = 0 + V / (R_L C) > 0 (the capacitor
    discharges into the load while the source is flat): not consistent. Closed, it carries
    C dV/dt + V / R_L = V / R_L > 0: consistent, and the only mode. The pivoting starts open
    (the rest state) and flips to it."""
    model = Model(_peak_detector())
    selector = SwitchingLogic(model).selector
    before = _before(model, 0.25, {"cap": V})
    on = model.mode_key({"d": "on"})
    assert [c.key for c in selector.enumerate({}, ["d"], before, None)] == [on]
    found = selector.pivot({}, ["d"], before, None)
    assert found is not None and found.key == on
    assert selector.implicated == ["d"]          # flipped once: the open mode was violated by d


# --- the rounding a propagation leaves in the state -------------------------------------------------

def test_a_value_within_its_rounding_is_zero_and_the_next_derivative_decides():
    """g = x on x' = v at x = -5.6e-17, v = 1e-8: judged against its own size x is negative (a
    clutch reversal); known only within 1e-16 (the rounding of the sums that formed it) it is
    zero and v decides (+1). Rounding on v alone does not hide a value beyond it."""
    lex = LexicographicRows(shift(2), np.array([[1.0, 0.0]]))
    z = np.array([-5.6e-17, 1e-8])
    assert lex.signs(z, dt=0.0) == [-1.0]
    assert lex.signs(z, dt=0.0, noise=np.array([1e-16, 0.0])) == [1.0]
    assert lex.signs(z, dt=0.0, noise=np.array([0.0, 1e-16])) == [-1.0]
    assert lex.signs(np.array([-5.6e-17, 1e-17]), dt=0.0, noise=np.array([1e-16, 1e-16])) == [0.0]


def _forced_oscillator() -> rn.Network:
    from regshock_net.components import Damper, ForceSource, Mass, Spring
    return rn.Network("forced").add(
        ForceSource("drive", ["x", "ground"], waveform=rn.Sine(amplitude=1.0, frequency=3.0)),
        Mass("m", ["x"], m=0.25), Spring("k", ["x", "ground"], k=400.0), Damper("c", ["x", "ground"], c=0.7))


def test_propagation_rounding_bounds_the_error_of_a_start_on_a_sine():
    """From rest under a sine force, 1e-5 s in, the mass's velocity (3.8e-9 m/s) is the
    difference of the free response and the forced one (each 0.06 m/s): its rounding is that of
    those terms, far above its own size. Against a 40-digit expm of the same M, every
    component's error is within ``propagation_rounding``, 64 eps of the terms, not of the value."""
    import mpmath
    from regshock_net.sim.mode_selection import propagation_rounding
    from regshock_net.sim.model import ROUNDING
    model = Model(_forced_oscillator())
    aug = model.augmented(model.mode_key(None))
    assert aug.propagator.split                     # the sine is split off: z = w + Y xi
    z0 = np.zeros(aug.dim)
    z0[aug.xis] = model.exo.state_at(0.0)
    h = 1e-5
    z = aug.propagate(h, z0)
    with mpmath.workdps(40):
        exact = mpmath.expm(mpmath.matrix(aug.M.tolist()) * h) * mpmath.matrix(z0.tolist())
        exact = np.array([float(v) for v in exact])
    noise = propagation_rounding(aug, z)
    assert np.all(np.abs(z - exact) <= noise)
    v = aug.output("x")
    assert abs(v @ z) < 1e-8 and np.abs(v) @ noise > 1e6 * ROUNDING * abs(v @ z)
